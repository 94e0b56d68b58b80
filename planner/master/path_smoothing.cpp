// The master's map checks, smoothing, path cost and braking distance (see path_smoothing.hpp).
#include "planner/master/path_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "planner/grid_line.hpp"

namespace detour {
namespace {

// The parameter interval [t0, t1] of a->b inside cell (ix, iy) (slab test on the cell's box);
// t0 > t1 when the segment misses it.
std::pair<double, double> cell_interval(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ix,
                                        int iy) {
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
  return {t0, t1};
}

// Distance along a->b at which the segment enters cell (ix, iy).
double entry_distance(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ix, int iy) {
  return std::clamp(cell_interval(g, a, b, ix, iy).first, 0.0, 1.0) * (b - a).norm();
}

// True when the part of a->b inside cell (ix, iy) comes deeper than rules.graze_m into the blocked
// cells (the union, not this cell alone): some point on it has the square of half-size graze_m
// around it wholly in blocked cells. Points are taken every graze_m / 2 along that part. A segment
// along the line between two blocked cells is deep inside; one that cuts a zone's corner is not.
bool deeply_blocked(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ix, int iy,
                    const MapRules& rules) {
  const Eigen::Vector2d d = b - a;
  const auto [t0, t1] = cell_interval(g, a, b, ix, iy);
  const double r = rules.graze_m * (1.0 - 1e-6);
  auto blocked = [&](double x, double y) { return g.value_at(x, y, cell::kUnknown) >= rules.blocked_value; };
  const double len = std::max(0.0, t1 - t0) * d.norm();
  const int n = 1 + static_cast<int>(std::ceil(len / (0.5 * rules.graze_m)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + d * (t0 + (t1 - t0) * i / n);
    if (blocked(p.x() - r, p.y() - r) && blocked(p.x() + r, p.y() - r) && blocked(p.x() - r, p.y() + r) &&
        blocked(p.x() + r, p.y() + r))
      return true;
  }
  return false;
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
    // (Occupied cells are never grazed: only the safety zone around them.)
    if (v >= rules.blocked_value &&
        (rules.graze_m <= 0.0 || v >= cell::kOccupied || deeply_blocked(g, a, b, ix, iy, rules))) {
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
