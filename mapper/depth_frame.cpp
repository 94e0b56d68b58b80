// Depth frame validation and camera orientation helper (see depth_frame.hpp).
#include "mapper/depth_frame.hpp"

#include <cmath>

namespace detour::mapper {

namespace {
bool finite(double x) { return std::isfinite(x); }
}  // namespace

std::string validate(const DepthFrame& f) {
  if (f.width <= 0 || f.height <= 0)
    return "image size " + std::to_string(f.width) + "x" + std::to_string(f.height) + " is empty";
  if (f.width > 16384 || f.height > 16384) return "image size " + std::to_string(f.width) + "x" +
                                                  std::to_string(f.height) + " is implausibly large";
  const std::size_t n = static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  if (f.depth_m.size() != n)
    return "depth has " + std::to_string(f.depth_m.size()) + " values for a " + std::to_string(f.width) + "x" +
           std::to_string(f.height) + " image (" + std::to_string(n) + " expected)";
  if (!(finite(f.fx) && finite(f.fy) && f.fx > 0 && f.fy > 0)) return "focal lengths must be positive and finite";
  if (!(finite(f.cx) && finite(f.cy))) return "principal point is not finite";
  if (!(finite(f.min_range) && f.min_range >= 0)) return "min_range must be finite and >= 0";
  if (!(finite(f.max_range) && f.max_range > f.min_range)) return "max_range must be finite and above min_range";
  if (!f.position.allFinite()) return "sensor position is not finite";
  if (std::abs(f.position.x()) > 1e5 || std::abs(f.position.y()) > 1e5 || std::abs(f.position.z()) > 1e5)
    return "sensor position is outside +-100 km";
  if (!f.orientation.coeffs().allFinite()) return "sensor orientation is not finite";
  const double qn = f.orientation.norm();
  if (qn < 0.5 || qn > 2.0) return "sensor orientation is not a unit quaternion (norm " + std::to_string(qn) + ")";
  if (!finite(f.stamp_s)) return "stamp is not finite";
  return "";
}

Eigen::Quaterniond forward_camera_orientation(double yaw_rad, double pitch_rad) {
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const Eigen::Vector3d z(cp * cy, cp * sy, -sp);  // optical axis
  const Eigen::Vector3d x(sy, -cy, 0.0);            // image right
  const Eigen::Vector3d y = z.cross(x);             // image down
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Eigen::Quaterniond(r);
}

}  // namespace detour::mapper
