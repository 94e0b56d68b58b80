// `exact` backend: analytic ray–primitive intersection in double precision. Per frame, obstacles
// out of range or behind the camera are dropped and each kept one gets its image rectangle, so a
// pixel only tests the few primitives whose projection covers it.
#include <array>
#include <cmath>

#include "sim/raycast_backends.hpp"
#include "sim/raycast_primitives.hpp"

namespace detour::sim {
namespace {

class ExactCaster final : public RayCaster {
 public:
  explicit ExactCaster(const World& world) : ground_(world.has_ground()) {
    for (const Obstacle& o : world.obstacles()) {
      Prim p;
      p.shape = o.shape;
      p.half = o.half_extents;
      p.center = o.center;
      p.obstacle_from_world = o.rotation().transpose();
      p.aabb = o.aabb();
      // The oriented bounding box; its hull contains the solid (for spheres it is the cube).
      Eigen::Matrix3d r = o.rotation();
      for (int i = 0; i < 8; ++i) {
        Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        p.corners[i] = o.center + r * s.cwiseProduct(o.half_extents);
      }
      prims_.push_back(p);
    }
  }

  void begin_frame(const Frame& f) override {
    f_ = f;
    origin_ = f.world_from_camera.translation();
    world_from_camera_ = f.world_from_camera.linear();
    const Eigen::Matrix3d camera_from_world = world_from_camera_.transpose();
    const Intrinsics& k = f.k;
    visible_.clear();
    // Depth is camera z, so a corner pixel's ray reaches max_range · |d| from the origin.
    const double corner_x = std::max(k.cx, k.width - 1 - k.cx) / k.fx;
    const double corner_y = std::max(k.cy, k.height - 1 - k.cy) / k.fy;
    const double reach = f.max_range * std::sqrt(1.0 + corner_x * corner_x + corner_y * corner_y);
    for (const Prim& p : prims_) {
      if (p.aabb.exteriorDistance(origin_) > reach) continue;
      double zmin = kInf, zmax = -kInf, umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
      for (const Eigen::Vector3d& c : p.corners) {
        Eigen::Vector3d q = camera_from_world * (c - origin_);
        zmin = std::min(zmin, q.z());
        zmax = std::max(zmax, q.z());
        if (q.z() > 0.0) {
          double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
          umin = std::min(umin, u), umax = std::max(umax, u);
          vmin = std::min(vmin, v), vmax = std::max(vmax, v);
        }
      }
      // Every ray point has camera z = t in (0, max_range].
      if (zmax <= 0.0 || zmin > f.max_range) continue;
      Visible vis;
      vis.shape = p.shape;
      vis.half = p.half;
      vis.local_from_camera = p.obstacle_from_world * world_from_camera_;
      vis.origin = p.obstacle_from_world * (origin_ - p.center);
      vis.zmin = zmin;
      if (zmin > 1e-9) {  // all corners in front: the hull projects inside the corners' rectangle
        vis.u0 = std::max(0, static_cast<int>(std::floor(umin)));
        vis.u1 = std::min(k.width - 1, static_cast<int>(std::ceil(umax)));
        vis.v0 = std::max(0, static_cast<int>(std::floor(vmin)));
        vis.v1 = std::min(k.height - 1, static_cast<int>(std::ceil(vmax)));
        if (vis.u0 > vis.u1 || vis.v0 > vis.v1) continue;
      } else {
        vis.u0 = 0, vis.u1 = k.width - 1, vis.v0 = 0, vis.v1 = k.height - 1;
      }
      visible_.push_back(vis);
    }
    // Nearest first: an early hit shortens t_max for the rest.
    std::sort(visible_.begin(), visible_.end(), [](const Visible& a, const Visible& b) { return a.zmin < b.zmin; });
  }

  void cast_rows(int slot, int stride, float* depth) override {
    const Intrinsics& k = f_.k;
    const double t_max = f_.max_range;
    std::vector<const Visible*> active;
    active.reserve(visible_.size());
    std::vector<Eigen::Vector3d> row_base(visible_.size());
    const Eigen::Vector3d wz = world_from_camera_.row(2).transpose();  // world z of a camera ray
    const bool ground = ground_ && origin_.z() > 0.0;
    for (int v = slot; v < k.height; v += stride) {
      const double y = (v - k.cy) / k.fy;
      active.clear();
      for (const Visible& vis : visible_) {
        if (v < vis.v0 || v > vis.v1) continue;
        row_base[active.size()] = vis.local_from_camera.col(1) * y + vis.local_from_camera.col(2);
        active.push_back(&vis);
      }
      const double dz0 = wz.y() * y + wz.z();
      float* out = depth + static_cast<std::size_t>(v) * k.width;
      for (int u = 0; u < k.width; ++u) {
        const double x = (u - k.cx) / k.fx;
        double best = kInf;
        if (ground) {
          double dz = dz0 + wz.x() * x;
          if (dz < 0.0) {
            double t = -origin_.z() / dz;
            if (t <= t_max) best = t;
          }
        }
        for (std::size_t i = 0; i < active.size(); ++i) {
          const Visible& vis = *active[i];
          if (u < vis.u0 || u > vis.u1 || vis.zmin >= best) continue;
          const Eigen::Vector3d d = row_base[i] + vis.local_from_camera.col(0) * x;
          const double limit = std::min(best, t_max);
          double t;
          switch (vis.shape) {
            case Obstacle::Shape::kBox: t = intersect_box(vis.origin, d, vis.half, limit); break;
            case Obstacle::Shape::kCylinder:
              t = intersect_cylinder_z(vis.origin, d, vis.half.x(), vis.half.z(), limit);
              break;
            default: t = intersect_sphere(vis.origin, d, vis.half.x(), limit); break;
          }
          if (t < best) best = t;
        }
        out[u] = std::isfinite(best) ? static_cast<float>(best) : 0.0f;
      }
    }
  }

 private:
  struct Prim {
    Obstacle::Shape shape;
    Eigen::Vector3d half, center;
    Eigen::Matrix3d obstacle_from_world;
    Eigen::AlignedBox3d aabb;
    std::array<Eigen::Vector3d, 8> corners;
  };
  struct Visible {
    Obstacle::Shape shape;
    Eigen::Vector3d half;
    Eigen::Matrix3d local_from_camera;  // turns a camera-frame ray direction into the obstacle's frame
    Eigen::Vector3d origin;             // camera origin in the obstacle's frame
    double zmin;                        // nearest camera depth of its bounding box
    int u0, u1, v0, v1;                 // image rectangle that can see it
  };
  std::vector<Prim> prims_;
  bool ground_;
  Frame f_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_from_camera_ = Eigen::Matrix3d::Identity();
  std::vector<Visible> visible_;
};

}  // namespace

std::unique_ptr<RayCaster> make_exact_caster(const World& world) { return std::make_unique<ExactCaster>(world); }

}  // namespace detour::sim
