// Helpers of the depth camera's test and benchmark (camera_test.cpp, camera_bench.cpp): poses to
// look at the worlds from, and the reference depth every backend is compared against.
#pragma once

#include <Eigen/Geometry>

#include <cmath>

#include "sim/camera.hpp"
#include "sim/world.hpp"

namespace detour::sim::testkit {

// A body pose at (x, y, z): yaw about z, then pitch about the body's y axis [degrees].
inline Eigen::Isometry3d body_pose(double x, double y, double z, double yaw_deg = 0, double pitch_deg = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY()))
                   .matrix();
  return t;
}

// The depth of pixel (u, v) of frame f by the brute-force double-precision World::raycast along
// its ray (world_from_camera: f.orientation as a matrix), 0 when nothing is hit within
// [min_range, max_range].
inline double reference_depth(const World& world, const DepthFrame& f, const Eigen::Matrix3d& world_from_camera, int u,
                              int v) {
  const Eigen::Vector3d d = world_from_camera * Eigen::Vector3d((u - f.cx) / f.fx, (v - f.cy) / f.fy, 1.0);
  const double t = world.raycast(f.position, d, f.max_range);
  return (std::isfinite(t) && t >= f.min_range) ? t : 0.0;
}

}  // namespace detour::sim::testkit
