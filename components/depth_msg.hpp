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
  m.width = f.width;
  m.height = f.height;
  m.fx = f.fx;
  m.fy = f.fy;
  m.cx = f.cx;
  m.cy = f.cy;
  m.min_range = f.min_range;
  m.max_range = f.max_range;
  m.encoding = static_cast<int8_t>(encoding);
  to_array(f.position, m.sensor_position);
  m.sensor_orientation[0] = f.orientation.w();
  m.sensor_orientation[1] = f.orientation.x();
  m.sensor_orientation[2] = f.orientation.y();
  m.sensor_orientation[3] = f.orientation.z();
  m.data = mapper::encode_depth(f.depth_m, encoding);
  m.data_size = static_cast<int32_t>(m.data.size());
  return m;
}

}  // namespace detour
