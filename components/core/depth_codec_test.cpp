// Depth encodings: lossless round trips at millimetre resolution, and bad bytes refused, never a crash.
#include "components/core/depth_codec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace detour::mapper {
namespace {

constexpr int kW = 424, kH = 240;

// A frame like the simulator's: no return (0) above the horizon, a ground ramp, a pillar, the range
// cap and the largest millimetre value; every value a whole number of millimetres.
std::vector<float> frame_mm(int w = kW, int h = kH) {
  std::vector<float> d(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      int mm = 0;
      if (v > h / 2) mm = 2000 + 30000 / (v - h / 2);        // ground: one depth per row
      if (u > w / 3 && u < w / 2) mm = 4000 + (u - w / 3) * 7;  // a pillar
      d[static_cast<std::size_t>(v) * w + u] = static_cast<float>(mm) * 0.001f;
    }
  d[0] = 0.0f;          // no return
  d[1] = 10.0f;         // max range of the default camera
  d[2] = 0.2f;          // min range
  d[3] = 0.001f;        // one millimetre
  d[4] = 65.535f;       // the largest value a millimetre encoding holds
  return d;
}

int64_t mm(float m) { return std::llround(static_cast<double>(m) * 1000.0); }

std::vector<float> decode(DepthEncoding e, const std::vector<uint8_t>& bytes, int w = kW, int h = kH) {
  std::vector<float> out;
  const std::string why = decode_depth(static_cast<int>(e), bytes.data(), bytes.size(), w, h, &out);
  EXPECT_EQ(why, "") << encoding_name(e);
  return out;
}

TEST(DepthCodecTest, ZstdRoundTripIsLosslessAtMillimetres) {
  const std::vector<float> in = frame_mm();
  const std::vector<uint8_t> z = encode_depth(in, DepthEncoding::kUint16MmZstd);
  const std::vector<float> out = decode(DepthEncoding::kUint16MmZstd, z);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) ASSERT_EQ(mm(out[i]), mm(in[i])) << "pixel " << i;
  EXPECT_EQ(out[0], 0.0f);                   // no return stays no return
  EXPECT_EQ(mm(out[1]), 10000);              // max range
  EXPECT_EQ(mm(out[4]), 65535);
  // The same floats as the raw millimetres give: the mapper sees the very same frame.
  const std::vector<float> raw = decode(DepthEncoding::kUint16Mm, encode_depth(in, DepthEncoding::kUint16Mm));
  EXPECT_EQ(std::memcmp(raw.data(), out.data(), out.size() * sizeof(float)), 0);
  EXPECT_LT(z.size() * 5, in.size() * 2) << "compressed " << z.size() << " bytes";
}

TEST(DepthCodecTest, EveryMillimetreValueSurvives) {
  std::vector<float> in(65536);
  for (int i = 0; i < 65536; ++i) in[i] = static_cast<float>(i) * 0.001f;
  for (DepthEncoding e : {DepthEncoding::kUint16Mm, DepthEncoding::kUint16MmZstd}) {
    const std::vector<float> out = decode(e, encode_depth(in, e), 256, 256);
    ASSERT_EQ(out.size(), in.size());
    for (int i = 0; i < 65536; ++i) ASSERT_EQ(mm(out[i]), i) << encoding_name(e);
  }
}

TEST(DepthCodecTest, MillimetresRoundAndClamp) {
  const std::vector<float> in = {0.0004f, 0.0006f, 1.2344f, 1.2346f, 70.0f, -1.0f, NAN, INFINITY};
  const std::vector<float> out = decode(DepthEncoding::kUint16MmZstd, encode_depth(in, DepthEncoding::kUint16MmZstd), 8, 1);
  const std::vector<int64_t> want = {0, 1, 1234, 1235, 65535, 0, 0, 65535};
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(mm(out[i]), want[i]) << "pixel " << i;
}

// The encoder rounds without libm: the same millimetres as std::round for any float, at half
// millimetres, near the clamp, and for frames of changing size (its buffers are reused).
TEST(DepthCodecTest, MillimetresEqualStdRoundForAnyFloat) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> depth(-1.0f, 70.0f);
  for (std::size_t n : {std::size_t{4096}, std::size_t{17}, std::size_t{8192}}) {
    std::vector<float> in(n);
    for (auto& d : in) d = depth(rng);
    for (std::size_t i = 0; i + 1 < n && i < 40; i += 2) {
      in[i] = (static_cast<float>(i) + 0.5f) * 0.001f;       // half millimetres (as floats)
      in[i + 1] = 65.5345f + static_cast<float>(i) * 1e-5f;  // around the clamp
    }
    for (DepthEncoding e : {DepthEncoding::kUint16Mm, DepthEncoding::kUint16MmZstd}) {
      const std::vector<float> out = decode(e, encode_depth(in, e), static_cast<int>(n), 1);
      for (std::size_t i = 0; i < n; ++i) {
        const double r = std::round(static_cast<double>(in[i]) * 1000.0);
        const int64_t want = r > 0 ? static_cast<int64_t>(std::min(r, kMaxDepthMm)) : 0;
        ASSERT_EQ(mm(out[i]), want) << encoding_name(e) << " pixel " << i << " depth " << in[i];
      }
    }
  }
}

TEST(DepthCodecTest, FloatStaysExact) {
  std::vector<float> in = frame_mm();
  in[5] = 3.14159274f;  // not a whole millimetre: float keeps it
  const std::vector<float> out = decode(DepthEncoding::kFloat32M, encode_depth(in, DepthEncoding::kFloat32M));
  EXPECT_EQ(std::memcmp(in.data(), out.data(), in.size() * sizeof(float)), 0);
}

TEST(DepthCodecTest, NamesRoundTrip) {
  for (const std::string& n : encoding_names()) {
    auto e = parse_encoding(n);
    ASSERT_TRUE(e) << n;
    EXPECT_EQ(encoding_name(*e), n);
  }
  EXPECT_FALSE(parse_encoding("png"));
}

std::string why(int encoding, const std::vector<uint8_t>& bytes, int w = kW, int h = kH) {
  std::vector<float> out;
  return decode_depth(encoding, bytes.data(), bytes.size(), w, h, &out);
}

TEST(DepthCodecTest, BadBytesAreRefusedWithAReason) {
  const std::vector<uint8_t> z = encode_depth(frame_mm(), DepthEncoding::kUint16MmZstd);
  const int zstd = static_cast<int>(DepthEncoding::kUint16MmZstd);
  EXPECT_EQ(why(zstd, {}), "uint16_mm_zstd data is empty");
  EXPECT_EQ(why(zstd, {1, 2, 3, 4, 5, 6, 7, 8}), "zstd data is not a zstd frame");
  EXPECT_NE(why(zstd, z, kW, kH + 1).find("decompressed zstd data has 203520 bytes, the frame needs 204368"),
            std::string::npos);
  std::vector<uint8_t> cut(z.begin(), z.end() - 3);
  EXPECT_NE(why(zstd, cut).find("zstd frame is damaged"), std::string::npos) << why(zstd, cut);
  std::vector<uint8_t> over = z;
  over.push_back(0);
  EXPECT_EQ(why(zstd, over), "1 bytes after the zstd frame");
  EXPECT_EQ(why(0, std::vector<uint8_t>(10)), "uint16_mm data has 10 bytes, the frame needs 203520");
  EXPECT_EQ(why(1, std::vector<uint8_t>(2 * kW * kH)), "float32_m data has 203520 bytes, the frame needs 407040");
  EXPECT_EQ(why(7, z), "unknown encoding 7");
  EXPECT_EQ(why(-1, z), "unknown encoding -1");
  EXPECT_EQ(why(zstd, z, 0, kH), "image size 0x240 is empty");
  EXPECT_EQ(why(zstd, z, 1 << 20, 1 << 20), "image size 1048576x1048576 is implausibly large");
}

// Every damaged copy (flipped bytes, cut short) is refused or decodes to a frame of the right size;
// the checksum makes refusal the rule.
TEST(DepthCodecTest, DamagedZstdNeverCrashes) {
  const std::vector<uint8_t> z = encode_depth(frame_mm(), DepthEncoding::kUint16MmZstd);
  std::mt19937 rng(7);
  int refused = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<uint8_t> b = z;
    if (k % 3 == 0) b.resize(rng() % b.size());
    for (int f = 0; f < 1 + k % 4 && !b.empty(); ++f) b[rng() % b.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    std::vector<float> out;
    const std::string r = decode_depth(2, b.data(), b.size(), kW, kH, &out);
    if (r.empty()) {
      ASSERT_EQ(out.size(), static_cast<std::size_t>(kW * kH));
    } else {
      ++refused;
    }
  }
  EXPECT_GE(refused, 1990);
}

}  // namespace
}  // namespace detour::mapper
