// The byte encodings of a depth frame on the bus (depth_image_t's ENCODING_*): float metres, 16-bit
// millimetres, and 16-bit millimetres compressed losslessly with zstd (the default: ~100× smaller).
// Shared by the simulator (encode), the mapper and detour-inspect (decode); no LCM here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace detour::mapper {

// Values are those of depth_image_t::ENCODING_* (components/ checks that they agree).
enum class DepthEncoding : int {
  kUint16Mm = 0,      // little-endian uint16 millimetres, 0 = no return
  kFloat32M = 1,      // little-endian float metres, 0 = no return (logs before the zstd default)
  kUint16MmZstd = 2,  // kUint16Mm's bytes as one zstd frame (content size and checksum included)
};

// The pinhole intrinsics that a depth frame (the simulator's and the mapper's), DEPTH_IMAGE and the
// ray caster's camera share by name, grouped as the frames declare them: the frame size [px], then
// the focal lengths and the principal point [px].
template <class From, class To>
void copy_pinhole(const From& from, To& to) {
  to.width = from.width, to.height = from.height;
  to.fx = from.fx, to.fy = from.fy, to.cx = from.cx, to.cy = from.cy;
}

// Config names: "uint16_mm", "float32_m", "uint16_mm_zstd".
const char* encoding_name(DepthEncoding e);
std::optional<DepthEncoding> parse_encoding(std::string_view name);
inline const std::vector<std::string>& encoding_names() {
  static const std::vector<std::string> names = {"uint16_mm_zstd", "uint16_mm", "float32_m"};
  return names;
}

// The largest depth a millimetre encoding holds [m]; deeper returns are clamped to it.
constexpr double kMaxDepthMm = 65535.0;

// depth_m (row-major, metres, 0 = no return) as bytes of `e`. The millimetre encodings round to
// the nearest millimetre and clamp to [0, 65.535] m; NaN and negative values become 0.
std::vector<uint8_t> encode_depth(const std::vector<float>& depth_m, DepthEncoding e);

// Decodes `size` bytes of encoding `encoding` (the raw message field, so unknown values are
// possible) for a width × height frame into depth_m (metres, 0 = no return; millimetres read as
// mm · 0.001f). Returns "" or why the bytes are not such a frame (unknown encoding, wrong size,
// corrupt or truncated zstd data, bytes over); depth_m is then unspecified. Never throws on bad input.
std::string decode_depth(int encoding, const uint8_t* data, std::size_t size, int width, int height,
                         std::vector<float>* depth_m);

}  // namespace detour::mapper
