// The mapper's input: one depth image with intrinsics and sensor pose, its validation and
// deprojection (shared with the OctoMap peer so both insert the very same points).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

namespace detour::mapper {

// Same layout and conventions as sim::DepthFrame: pixel (u, v) (integer indices, row v) looks
// along ((u - cx)/fx, (v - cy)/fy, 1) in the camera frame (x right, y down, z forward);
// depth_m is the depth along the optical axis, 0 = no return.
struct DepthFrame {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double min_range = 0, max_range = 0;  // [m] sensor limits (Euclidean range of a return)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // camera origin, world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world_from_camera
  std::vector<float> depth_m;  // row-major, width × height
  double stamp_s = 0;          // sim time of the exposure
};

// "" when the frame can be integrated, else the reason it cannot (size/data mismatch, NaN
// pose, zero intrinsics, ...). Individual bad pixels (NaN, negative) are not a reason: they
// are skipped and counted.
std::string validate(const DepthFrame& f);

// World-from-camera orientation of a camera looking along yaw (about +z, 0 = +x) and pitch
// (positive looks down), image x to the right and y down.
Eigen::Quaterniond forward_camera_orientation(double yaw_rad, double pitch_rad = 0.0);

// What one pixel contributes. Points are in float, as OctoMap's point3d, so that the mapper
// and the OctoMap peer compute identical endpoints and ray lengths.
struct PixelRay {
  enum Kind : unsigned char { kInvalid, kNoReturn, kReturn };
  Kind kind = kInvalid;
  Eigen::Vector3f point = Eigen::Vector3f::Zero();  // the return (kind == kReturn)
  Eigen::Vector3f dir = Eigen::Vector3f::UnitZ();   // unit direction from the origin
  float range = 0;                                   // |point - origin| (kReturn)
};

// Deprojects pixel i of a valid frame. origin must be f.position.cast<float>() and
// r = f.orientation.normalized().toRotationMatrix(); kInvalid: not finite, negative, or a
// return closer than min_range (such pixels are ignored entirely).
inline PixelRay deproject(const DepthFrame& f, const Eigen::Matrix3d& r, const Eigen::Vector3f& origin, int u,
                          int v) {
  PixelRay out;
  const float d = f.depth_m[static_cast<std::size_t>(v) * f.width + u];
  const Eigen::Vector3d cam((u - f.cx) / f.fx, (v - f.cy) / f.fy, 1.0);
  if (!(d >= 0.0f) || !std::isfinite(d)) return out;
  if (d == 0.0f) {
    out.kind = PixelRay::kNoReturn;
    out.dir = (r * cam).normalized().cast<float>();
    return out;
  }
  const Eigen::Vector3d pw = f.position + r * (cam * static_cast<double>(d));
  out.point = pw.cast<float>();
  const Eigen::Vector3f diff = out.point - origin;
  out.range = diff.norm();
  if (!(out.range >= static_cast<float>(f.min_range)) || out.range == 0.0f) return out;
  out.kind = PixelRay::kReturn;
  out.dir = diff / out.range;
  return out;
}

// A pixel without return stands for a return just beyond the range cap `cap_m` along its ray,
// so that OctoMap's maxrange rule clears the ray up to the cap (the point octomap_server's
// cloud would hold for it).
inline Eigen::Vector3f no_return_point(const Eigen::Vector3f& origin, const PixelRay& p, double cap_m) {
  return origin + p.dir * static_cast<float>(cap_m + 1.0);
}

}  // namespace detour::mapper
