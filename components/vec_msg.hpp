// Eigen vectors and quaternions to and from the fixed double[3] and double[4] fields of the message
// types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace detour {

inline void to_array(const Eigen::Vector3d& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

inline Eigen::Vector3d from_array(const double* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

// Orientations travel as w, x, y, z.
inline void to_array(const Eigen::Quaterniond& q, double* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

inline Eigen::Quaterniond quaternion_from_array(const double* a) { return Eigen::Quaterniond(a[0], a[1], a[2], a[3]); }

}  // namespace detour
