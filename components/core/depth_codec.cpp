// Depth frame byte encodings (see depth_codec.hpp).
#include "components/core/depth_codec.hpp"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace detour::mapper {

namespace {

// zstd's default level: on world 1's frames level 1 is 3 % larger, level 19 22 % smaller for 100×
// the encoding time; decoding costs the same at every level.
constexpr int kZstdLevel = 3;
// The camera's largest image (camera.width/height <= 4096): more pixels are not a frame of ours,
// and a small zstd frame must not make us allocate more.
constexpr std::size_t kMaxPixels = 4096u * 4096u;

struct CCtxFree {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxFree {
  void operator()(ZSTD_DCtx* c) const { ZSTD_freeDCtx(c); }
};

// One context per thread, reused: creating one per frame costs more than decoding a frame.
ZSTD_CCtx* cctx() {
  thread_local std::unique_ptr<ZSTD_CCtx, CCtxFree> c([] {
    ZSTD_CCtx* x = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(x, ZSTD_c_compressionLevel, kZstdLevel);
    ZSTD_CCtx_setParameter(x, ZSTD_c_checksumFlag, 1);  // a damaged frame is refused, not misread
    ZSTD_CCtx_setParameter(x, ZSTD_c_contentSizeFlag, 1);
    return x;
  }());
  return c.get();
}
ZSTD_DCtx* dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, DCtxFree> d(ZSTD_createDCtx());
  return d.get();
}

void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v & 0xff);
  p[1] = static_cast<uint8_t>(v >> 8);
}

// depth_m as little-endian uint16 millimetres into out[0 .. 2n). A float times 1000 and that plus
// 0.5 are exact in double, so truncating mm + 0.5 is std::round(mm) for every mm > 0 (and
// 0 < mm < 0.5 gives 0 either way), without a libm call per pixel; NaN and mm <= 0 give 0.
void millimetres(const std::vector<float>& depth_m, uint8_t* out) {
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    const double mm = static_cast<double>(depth_m[i]) * 1000.0;
    const uint16_t v = mm > 0 ? (mm >= kMaxDepthMm - 0.5 ? static_cast<uint16_t>(kMaxDepthMm) : static_cast<uint16_t>(mm + 0.5)) : 0;
    put_u16(&out[2 * i], v);
  }
}

std::vector<uint8_t> millimetres(const std::vector<float>& depth_m) {
  std::vector<uint8_t> out(depth_m.size() * 2);
  millimetres(depth_m, out.data());
  return out;
}

void from_millimetres(const uint8_t* p, std::size_t n, std::vector<float>* depth_m) {
  depth_m->resize(n);
  float* d = depth_m->data();
  for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<float>(p[2 * i] | (p[2 * i + 1] << 8)) * 0.001f;
}

std::string size_problem(std::size_t size, std::size_t want, const char* what) {
  return std::string(what) + " data has " + std::to_string(size) + " bytes, the frame needs " + std::to_string(want);
}

std::string decode_zstd(const uint8_t* data, std::size_t size, std::size_t n, std::vector<float>* depth_m) {
  const std::size_t want = 2 * n;
  const unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR) return "zstd data is not a zstd frame";
  if (content == ZSTD_CONTENTSIZE_UNKNOWN) return "zstd frame does not declare its size";
  if (content != want) return size_problem(static_cast<std::size_t>(content), want, "decompressed zstd");
  const std::size_t frame = ZSTD_findFrameCompressedSize(data, size);
  if (ZSTD_isError(frame)) return std::string("zstd frame is damaged: ") + ZSTD_getErrorName(frame);
  if (frame != size) return std::to_string(size - frame) + " bytes after the zstd frame";
  thread_local std::vector<uint8_t> raw;
  raw.resize(want);
  const std::size_t got = ZSTD_decompressDCtx(dctx(), raw.data(), raw.size(), data, size);
  if (ZSTD_isError(got)) return std::string("zstd frame is damaged: ") + ZSTD_getErrorName(got);
  if (got != want) return size_problem(got, want, "decompressed zstd");
  from_millimetres(raw.data(), n, depth_m);
  return "";
}

}  // namespace

const char* encoding_name(DepthEncoding e) {
  switch (e) {
    case DepthEncoding::kUint16Mm: return "uint16_mm";
    case DepthEncoding::kFloat32M: return "float32_m";
    case DepthEncoding::kUint16MmZstd: return "uint16_mm_zstd";
  }
  return "unknown";
}

std::optional<DepthEncoding> parse_encoding(std::string_view name) {
  for (DepthEncoding e : {DepthEncoding::kUint16Mm, DepthEncoding::kFloat32M, DepthEncoding::kUint16MmZstd})
    if (name == encoding_name(e)) return e;
  return std::nullopt;
}

std::vector<uint8_t> encode_depth(const std::vector<float>& depth_m, DepthEncoding e) {
  switch (e) {
    case DepthEncoding::kUint16Mm: return millimetres(depth_m);
    case DepthEncoding::kFloat32M: {
      std::vector<uint8_t> out(depth_m.size() * 4);
      std::memcpy(out.data(), depth_m.data(), out.size());  // little-endian hosts only, as the bus
      return out;
    }
    case DepthEncoding::kUint16MmZstd: {
      // Scratch buffers reused per thread: a new zero-filled pair per frame (some 400 KB) showed
      // as memset and page faults in the simulator's profile.
      thread_local std::vector<uint8_t> raw, packed;
      if (raw.size() < depth_m.size() * 2) raw.resize(depth_m.size() * 2);
      millimetres(depth_m, raw.data());
      const std::size_t raw_size = depth_m.size() * 2;
      if (packed.size() < ZSTD_compressBound(raw_size)) packed.resize(ZSTD_compressBound(raw_size));
      const std::size_t n = ZSTD_compress2(cctx(), packed.data(), packed.size(), raw.data(), raw_size);
      // Only a bug (or no memory) makes zstd fail on a buffer of its own bound.
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      return std::vector<uint8_t>(packed.begin(), packed.begin() + static_cast<std::ptrdiff_t>(n));
    }
  }
  throw std::logic_error("encode_depth: unknown encoding");
}

std::string decode_depth(int encoding, const uint8_t* data, std::size_t size, int width, int height,
                         std::vector<float>* depth_m) {
  if (width <= 0 || height <= 0) return "image size " + std::to_string(width) + "x" + std::to_string(height) + " is empty";
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (n > kMaxPixels) return "image size " + std::to_string(width) + "x" + std::to_string(height) + " is implausibly large";
  if (size > 0 && data == nullptr) return "no data";
  switch (encoding) {
    case static_cast<int>(DepthEncoding::kUint16Mm):
      if (size != 2 * n) return size_problem(size, 2 * n, "uint16_mm");
      from_millimetres(data, n, depth_m);
      return "";
    case static_cast<int>(DepthEncoding::kFloat32M):
      if (size != 4 * n) return size_problem(size, 4 * n, "float32_m");
      depth_m->resize(n);
      std::memcpy(depth_m->data(), data, 4 * n);
      return "";
    case static_cast<int>(DepthEncoding::kUint16MmZstd):
      if (size == 0) return "uint16_mm_zstd data is empty";
      return decode_zstd(data, size, n, depth_m);
    default:
      return "unknown encoding " + std::to_string(encoding);
  }
}

}  // namespace detour::mapper
