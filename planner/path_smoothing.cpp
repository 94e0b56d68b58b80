// The master's map checks, smoothing, path cost and braking distance (see path_smoothing.hpp).
#include "planner/path_smoothing.hpp"

#include <algorithm>
#include <cmath>

#include "planner/grid_line.hpp"

namespace detour {
namespace {

// Distance along a->b at which the segment enters cell (ix, iy) (slab test on the cell's box).
double entry_distance(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ix, int iy) {
  const Eigen::Vector2d lo(g.origin_x + ix * g.resolution, g.origin_y + iy * g.resolution);
  const Eigen::Vector2d hi = lo + Eigen::Vector2d::Constant(g.resolution);
  const Eigen::Vector2d d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) continue;
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return std::clamp(t0, 0.0, 1.0) * d.norm();
}

}  // namespace

SegmentScan scan_segment(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const MapRules& rules, bool escape) {
  SegmentScan out;
  bool in_start_run = escape;
  for_each_cell_on_segment(g, a.x(), a.y(), b.x(), b.y(), [&](int ix, int iy) {
    const int v = g.inside(ix, iy) ? g.at(ix, iy) : cell::kUnknown;
    if (in_start_run && v >= rules.blocked_value && v < cell::kOccupied) return true;
    in_start_run = false;
    if (v >= rules.blocked_value) {
      out.blocked = true;
      out.blocking_value = v;
      out.blocked_at = entry_distance(g, a, b, ix, iy);
      return false;
    }
    if (v >= rules.rim_value) ++out.rim_cells;
    return true;
  });
  return out;
}

std::size_t skip_reachable_nodes(const Grid2D& g, const Eigen::Vector2d& from,
                                 const std::vector<Eigen::Vector2d>& nodes, std::size_t first,
                                 const MapRules& rules) {
  std::size_t k = first;
  while (k + 1 < nodes.size() && !scan_segment(g, from, nodes[k + 1], rules, true).blocked) ++k;
  return k;
}

PathCost path_cost(const Grid2D& g, const Eigen::Vector2d& from, const std::vector<Eigen::Vector2d>& nodes,
                   std::size_t first, const MapRules& rules) {
  PathCost out;
  out.first_node = first;
  if (first >= nodes.size()) return out;
  double length = 0.0;
  int rim = 0;
  Eigen::Vector2d a = from;
  for (std::size_t k = first; k < nodes.size(); ++k) {
    const SegmentScan s = scan_segment(g, a, nodes[k], rules, k == first);
    if (s.blocked) return out;
    rim += s.rim_cells;
    // Consecutive segments share the cell of their common node: count it once.
    if (k > first && s.rim_cells > 0) {
      const int v = g.value_at(a.x(), a.y(), cell::kUnknown);
      if (v >= rules.rim_value && v < rules.blocked_value) --rim;
    }
    length += (nodes[k] - a).norm();
    a = nodes[k];
  }
  out.valid = true;
  out.length = length;
  out.rim_cells = rim;
  out.cost = length + rim * g.resolution * rules.rim_weight;
  return out;
}

PathCost smoothed_path_cost(const Grid2D& g, const Eigen::Vector2d& from,
                            const std::vector<Eigen::Vector2d>& nodes, std::size_t first, const MapRules& rules) {
  return path_cost(g, from, nodes, skip_reachable_nodes(g, from, nodes, first, rules), rules);
}

bool should_replace(const PathCost& current, const PathCost& incoming, double hysteresis_m) {
  if (!incoming.valid) return false;
  if (!current.valid) return true;
  return incoming.cost <= current.cost - hysteresis_m;
}

double braking_distance(double v, double accel, double jerk) {
  v = std::abs(v);
  if (v <= accel * accel / jerk) return v * std::sqrt(v / jerk);  // triangular deceleration profile
  return 0.5 * v * (accel / jerk + v / accel);                      // ramp, constant accel, ramp
}

}  // namespace detour
