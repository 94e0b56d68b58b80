// Analytic box worlds and the OctoMap peer (see synthetic_scene.hpp).
#include "mapper/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace detour::mapper::synthetic {

Box pillar(double x, double y) { return {{x - 1.0, y - 0.5, 0.0}, {x + 1.0, y + 0.5, 25.0}}; }

namespace {

// Entry parameter of the ray o + t·d into the box, or +inf.
double hit_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

}  // namespace

DepthFrame render(const Scene& scene, const Camera& c, const Eigen::Vector3d& position,
                  const Eigen::Quaterniond& world_from_camera, double stamp_s) {
  DepthFrame f;
  f.width = c.width;
  f.height = c.height;
  f.fx = 0.5 * c.width / std::tan(0.5 * c.hfov_deg * M_PI / 180.0);
  f.fy = 0.5 * c.height / std::tan(0.5 * c.vfov_deg * M_PI / 180.0);
  f.cx = 0.5 * (c.width - 1);
  f.cy = 0.5 * (c.height - 1);
  f.min_range = c.min_range;
  f.max_range = c.max_range;
  f.position = position;
  f.orientation = world_from_camera;
  f.stamp_s = stamp_s;
  f.depth_m.assign(static_cast<std::size_t>(c.width) * c.height, 0.0f);
  const Eigen::Matrix3d r = world_from_camera.normalized().toRotationMatrix();
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      // With the camera-frame direction's z = 1, the ray parameter is the optical-axis depth.
      const Eigen::Vector3d d = r * Eigen::Vector3d((u - f.cx) / f.fx, (v - f.cy) / f.fy, 1.0);
      double t = std::numeric_limits<double>::infinity();
      for (const Box& b : scene.boxes) t = std::min(t, hit_box(b, position, d));
      if (scene.ground && d.z() < 0 && position.z() > 0) t = std::min(t, -position.z() / d.z());
      const double range = t * d.norm();
      if (std::isfinite(t) && range <= c.max_range && range >= c.min_range)
        f.depth_m[static_cast<std::size_t>(v) * c.width + u] = static_cast<float>(t);
    }
  return f;
}

Scene pillars_and_wall() {
  Scene s;
  s.boxes = {pillar(8.0, 0.0), pillar(7.0, -3.5), pillar(9.0, 3.0), pillar(6.0, 6.0)};
  s.boxes.push_back({{4.0, -9.0, 0.0}, {11.0, -8.8, 25.0}});  // wall along x at the right
  s.ground = true;
  return s;
}

octomap::Pointcloud peer_cloud(const DepthFrame& f, double max_range, bool clear_no_return) {
  octomap::Pointcloud cloud;
  const Deprojector dp(f);
  const Eigen::Vector3f origin = dp.origin();
  cloud.reserve(f.depth_m.size());
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const PixelRay p = dp.at(u, v);
      if (p.kind == PixelRay::kReturn) {
        cloud.push_back(p.point.x(), p.point.y(), p.point.z());
      } else if (p.kind == PixelRay::kNoReturn && clear_no_return) {
        const Eigen::Vector3f q = no_return_point(origin, p, std::min(max_range, f.max_range));
        cloud.push_back(q.x(), q.y(), q.z());
      }
    }
  return cloud;
}

Disagreement compare_band(const octomap::OcTree& a, const octomap::OcTree& b, int z0, int z1,
                          const std::vector<Eigen::Vector3d>& centres, double radius_m) {
  Disagreement out;
  if (centres.empty()) return out;
  Eigen::Vector3d lo = centres[0], hi = centres[0];
  for (const auto& c : centres) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const octomap::OcTreeKey k0 = a.coordToKey(lo.x() - radius_m, lo.y() - radius_m, lo.z());
  const octomap::OcTreeKey k1 = a.coordToKey(hi.x() + radius_m, hi.y() + radius_m, hi.z());
  auto cls = [](const octomap::OcTree& t, const octomap::OcTreeKey& k) {
    const octomap::OcTreeNode* n = t.search(k);
    return n == nullptr ? 0 : (t.isNodeOccupied(n) ? 2 : 1);
  };
  for (int z = z0; z <= z1; ++z)
    for (int y = k0[1]; y <= k1[1]; ++y)
      for (int x = k0[0]; x <= k1[0]; ++x) {
        const octomap::OcTreeKey k(x, y, z);
        const int ca = cls(a, k), cb = cls(b, k);
        ++out.compared;
        if (ca == cb) {
          if (ca != 0 && std::abs(a.search(k)->getLogOdds() - b.search(k)->getLogOdds()) > 1e-4f) ++out.log_odds_differ;
          continue;
        }
        ++out.differ;
        const int lo_c = std::min(ca, cb), hi_c = std::max(ca, cb);
        if (lo_c == 0 && hi_c == 1) ++out.free_vs_unknown;
        if (lo_c == 1 && hi_c == 2) ++out.occupied_vs_free;
        if (lo_c == 0 && hi_c == 2) ++out.occupied_vs_unknown;
      }
  return out;
}

}  // namespace detour::mapper::synthetic
