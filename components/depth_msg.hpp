// A depth frame as the DEPTH_IMAGE message carries it: the simulator's frame (sim/camera.hpp) and
// the mapper's (mapper/depth_frame.hpp) share the field names, so one conversion serves both.
#pragma once

#include <cstdint>

#include <detour/depth_image_t.hpp>

#include "components/vec_msg.hpp"
#include "components/core/depth_codec.hpp"

namespace detour {

static_assert(static_cast<int>(mapper::DepthEncoding::kUint16MmZstd) == depth_image_t::ENCODING_UINT16_MM_ZSTD);

template <class Frame>
depth_image_t to_depth_message(const Frame& f, int64_t utime, int64_t index, mapper::DepthEncoding encoding) {
  depth_image_t m{};
  m.utime = utime;
  m.frame_index = index;
  mapper::copy_pinhole(f, m);
  m.min_range = f.min_range;
  m.max_range = f.max_range;
  m.encoding = static_cast<int8_t>(encoding);
  to_array(f.position, m.sensor_position);
  to_array(f.orientation, m.sensor_orientation);
  m.data = mapper::encode_depth(f.depth_m, encoding);
  m.data_size = static_cast<int32_t>(m.data.size());
  return m;
}

}  // namespace detour
