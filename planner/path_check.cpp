// Point and segment validity on a Grid2D (see path_check.hpp).
#include "planner/path_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace detour {

void GridChecker::reset(const Grid2D& grid, GridRule rule) {
  grid_ = &grid;
  rule_ = rule;
  for (int u = 0; u < 256; ++u) {
    const int v = static_cast<int8_t>(static_cast<uint8_t>(u));
    const bool blocked = v == cell::kUnknown ? !rule.unknown_is_free : v >= rule.blocked_from;
    blocked_lut_[u] = blocked ? 1 : 0;
  }
}

std::optional<Eigen::Vector2d> GridChecker::nearest_free(const Eigen::Vector2d& p) const {
  const Grid2D& g = *grid_;
  if (point_free(p)) return p;
  if (g.width <= 0 || g.height <= 0) return std::nullopt;
  // Ring search around p's cell (clamped into the grid); every cell centre on the ring at
  // Chebyshev distance r is at least r - 1 cells from p, which bounds when the search may stop.
  const int cx = std::clamp(g.cell_x(p.x()), 0, g.width - 1), cy = std::clamp(g.cell_y(p.y()), 0, g.height - 1);
  const double px = (p.x() - g.origin_x) / g.resolution, py = (p.y() - g.origin_y) / g.resolution;
  double best = std::numeric_limits<double>::infinity();
  int bx = -1, by = -1;
  const int max_r = std::max(g.width, g.height);
  auto consider = [&](int ix, int iy) {
    if (!cell_free(ix, iy)) return;
    const double dx = ix + 0.5 - px, dy = iy + 0.5 - py, d = dx * dx + dy * dy;
    if (d < best) best = d, bx = ix, by = iy;
  };
  for (int r = 0; r <= max_r; ++r) {
    const double lower = std::max(0.0, r - 1.0);
    if (bx >= 0 && lower * lower > best) break;
    for_each_cell_on_ring(cx, cy, r, consider);
  }
  if (bx < 0) return std::nullopt;
  return Eigen::Vector2d(g.center_x(bx), g.center_y(by));
}

double path_length(const std::vector<Eigen::Vector2d>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

}  // namespace detour
