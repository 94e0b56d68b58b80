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
  double range = 0;  // |point - origin| as octomath computes it (float sums, double root)
};

// Deprojects the pixels of one valid frame. kInvalid: not finite, negative, or a return closer
// than min_range (such pixels are ignored entirely).
class Deprojector {
 public:
  explicit Deprojector(const DepthFrame& f)
      : f_(f), r_(f.orientation.normalized().toRotationMatrix()), origin_(f.position.cast<float>()) {
    col_.resize(f.width);
    for (int u = 0; u < f.width; ++u) col_[u] = r_.col(0) * ((u - f.cx) / f.fx);
  }
  const Eigen::Vector3f& origin() const { return origin_; }
  // Camera-frame ray ((u - cx)/fx, (v - cy)/fy, 1) in the world frame, not normalised.
  Eigen::Vector3d ray(int u, int v) const { return col_[u] + row(v); }
  Eigen::Vector3d row(int v) const { return r_.col(1) * ((v - f_.cy) / f_.fy) + r_.col(2); }

  PixelRay at(int u, int v) const { return at(u, v, row(v)); }
  // `row_ray` = row(v), hoisted out of a loop over u.
  PixelRay at(int u, int v, const Eigen::Vector3d& row_ray) const {
    PixelRay out;
    const float d = f_.depth_m[static_cast<std::size_t>(v) * f_.width + u];
    const Eigen::Vector3d ray = col_[u] + row_ray;
    if (!(d >= 0.0f) || !std::isfinite(d)) return out;
    if (d == 0.0f) {
      out.kind = PixelRay::kNoReturn;
      out.dir = ray.normalized().cast<float>();
      return out;
    }
    out.point = (f_.position + ray * static_cast<double>(d)).cast<float>();
    const Eigen::Vector3f diff = out.point - origin_;
    out.range = std::sqrt(static_cast<double>(diff.x() * diff.x() + diff.y() * diff.y() + diff.z() * diff.z()));
    if (!(out.range >= f_.min_range) || out.range == 0.0) return out;
    out.kind = PixelRay::kReturn;
    out.dir = diff * static_cast<float>(1.0 / out.range);
    return out;
  }

 private:
  const DepthFrame& f_;
  Eigen::Matrix3d r_;
  Eigen::Vector3f origin_;
  std::vector<Eigen::Vector3d> col_;
};

// A pixel without return stands for a return just beyond the range cap `cap_m` along its ray,
// so that OctoMap's maxrange rule clears the ray up to the cap (the point octomap_server's
// cloud would hold for it).
inline Eigen::Vector3f no_return_point(const Eigen::Vector3f& origin, const PixelRay& p, double cap_m) {
  return origin + p.dir * static_cast<float>(cap_m + 1.0);
}

}  // namespace detour::mapper
