// Eigen vectors to and from the fixed double[3] fields of the message types.
#pragma once

#include <Eigen/Core>

namespace detour {

inline void to_array(const Eigen::Vector3d& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

inline Eigen::Vector3d from_array(const double* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

}  // namespace detour
