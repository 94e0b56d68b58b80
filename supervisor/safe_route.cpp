// Shortest safe route on the true inflated geometry (see safe_route.hpp).
#include "supervisor/safe_route.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "planner/optimum.hpp"

namespace detour::supervisor {

Grid2D true_inflated_slice(const sim::World& world, double z, double d_safe_m, double res_m,
                           const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const int w = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / res_m)));
  const int h = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / res_m)));
  Grid2D g(lo.x(), lo.y(), res_m, w, h, cell::kFree);
  for (const sim::Obstacle& o : world.obstacles()) {
    const Eigen::AlignedBox3d box = o.aabb();
    if (box.max().z() < z - kBelowToleranceM || box.min().z() > z + kBelowToleranceM) continue;
    // The cross-section at the obstacle's height nearest z (the same as at z when z is inside it).
    const double zs = std::clamp(z, box.min().z(), box.max().z());
    const double reach = d_safe_m + res_m;
    const int ix0 = std::max(0, g.cell_x(box.min().x() - reach)), ix1 = std::min(w - 1, g.cell_x(box.max().x() + reach));
    const int iy0 = std::max(0, g.cell_y(box.min().y() - reach)), iy1 = std::min(h - 1, g.cell_y(box.max().y() + reach));
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        int8_t& c = g.at(ix, iy);
        if (c == cell::kOccupied) continue;
        const double d = o.signed_distance_2d(Eigen::Vector3d(g.center_x(ix), g.center_y(iy), zs));
        if (d <= 0.0) c = cell::kOccupied;
        else if (d <= d_safe_m) c = cell::kSafety;
      }
    }
  }
  return g;
}

SafeRoute shortest_safe_route(const sim::World& world, const std::vector<Eigen::Vector3d>& waypoints,
                              double d_safe_m, double res_m) {
  SafeRoute out;
  if (waypoints.empty()) {
    out.why = "no waypoints";
    return out;
  }
  Eigen::Vector2d lo = waypoints.front().head<2>(), hi = lo;
  for (const auto& p : waypoints) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  lo.array() -= kSliceMarginM;
  hi.array() += kSliceMarginM;
  std::map<double, Grid2D> slices;  // by altitude: a survey flies all its legs in one
  auto slice = [&](double z) -> const Grid2D& {
    auto it = slices.find(z);
    if (it == slices.end()) it = slices.emplace(z, true_inflated_slice(world, z, d_safe_m, res_m, lo, hi)).first;
    return it->second;
  };
  const GridRule rule;  // the rim and up are blocked; our slices hold 0, 80 and 100 only
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(waypoints.size()); ++i) {
    const GridChecker checker(slice(waypoints[i].z()), rule);
    if (checker.point_free(waypoints[i].head<2>())) kept.push_back(i);
    else out.skipped.push_back(i);
  }
  if (kept.empty()) {
    out.why = "every waypoint lies within d_safe of an obstacle";
    return out;
  }
  out.path.push_back(waypoints[kept.front()].head<2>());
  for (std::size_t k = 1; k < kept.size(); ++k) {
    const Eigen::Vector3d& a = waypoints[kept[k - 1]];
    const Eigen::Vector3d& b = waypoints[kept[k]];
    Grid2D both = slice(a.z());
    if (b.z() != a.z()) {
      const Grid2D& other = slice(b.z());
      for (std::size_t c = 0; c < both.cells.size(); ++c) both.cells[c] = std::max(both.cells[c], other.cells[c]);
    }
    const GridChecker checker(both, rule);
    const OptimumResult leg = shortest_path(checker, a.head<2>(), b.head<2>());
    if (!leg.found) {
      std::ostringstream why;
      why.precision(1);
      why << std::fixed << "no route from waypoint " << kept[k - 1] << " (" << a.x() << ", " << a.y() << ", " << a.z()
          << ") to waypoint " << kept[k] << " (" << b.x() << ", " << b.y() << ", " << b.z() << ") with d_safe "
          << d_safe_m << " m";
      out.why = why.str();
      out.path.clear();
      out.length_m = 0.0;
      return out;
    }
    out.length_m += leg.length;
    out.path.insert(out.path.end(), leg.path.begin() + 1, leg.path.end());
  }
  out.found = true;
  return out;
}

}  // namespace detour::supervisor
