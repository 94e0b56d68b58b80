// Visibility-graph shortest path on the grid (see optimum.hpp).
#include "planner/optimum.hpp"

#include <algorithm>
#include <limits>
#include <queue>

namespace detour {

namespace {

struct Corner {
  Eigen::Vector2d p;
  int quadrant_sign;  // +1: blocked cell is in the (+,+) or (-,-) quadrant, -1: (+,-) or (-,+)
};

// A corner vertex can only lie on a shortest path if the line through it stays out of its
// blocked quadrant on both sides (the path wraps around the corner, it does not turn into it).
bool tangent_at(const Corner& c, const Eigen::Vector2d& d) {
  const double s = d.x() * d.y();
  return c.quadrant_sign > 0 ? s <= 0.0 : s >= 0.0;
}

}  // namespace

OptimumResult shortest_path(const GridChecker& checker, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                            double corner_offset_m) {
  OptimumResult out;
  if (!checker.point_free(start) || !checker.point_free(goal)) return out;
  const Grid2D& g = checker.grid();
  // Vertex 0 = start, 1 = goal, then the corners.
  std::vector<Corner> v{{start, 0}, {goal, 0}};
  for (int j = 1; j < g.height; ++j) {
    for (int i = 1; i < g.width; ++i) {
      const bool b00 = !checker.cell_free(i - 1, j - 1), b10 = !checker.cell_free(i, j - 1);
      const bool b01 = !checker.cell_free(i - 1, j), b11 = !checker.cell_free(i, j);
      if (b00 + b10 + b01 + b11 != 1) continue;
      // Offset away from the one blocked cell, into the diagonally opposite free cell.
      const double sx = (b00 || b01) ? 1.0 : -1.0, sy = (b00 || b10) ? 1.0 : -1.0;
      const Eigen::Vector2d p(g.origin_x + i * g.resolution + sx * corner_offset_m,
                              g.origin_y + j * g.resolution + sy * corner_offset_m);
      v.push_back({p, (b00 || b11) ? 1 : -1});
    }
  }
  const int n = static_cast<int>(v.size());
  out.corner_vertices = n - 2;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(n, inf);
  std::vector<int> prev(n, -1);
  std::vector<char> closed(n, 0);
  using Item = std::pair<double, int>;  // (f = g + h, vertex)
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[0] = 0.0;
  open.push({(goal - start).norm(), 0});
  while (!open.empty()) {
    const auto [f, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == 1) break;
    for (int w = 1; w < n; ++w) {
      if (closed[w]) continue;
      const Eigen::Vector2d d = v[w].p - v[u].p;
      const double nd = dist[u] + d.norm();
      if (nd >= dist[w]) continue;
      if (u >= 2 && !tangent_at(v[u], d)) continue;
      if (w >= 2 && !tangent_at(v[w], d)) continue;
      if (!checker.segment_free(v[u].p, v[w].p)) continue;
      dist[w] = nd;
      prev[w] = u;
      open.push({nd + (goal - v[w].p).norm(), w});
    }
  }
  if (prev[1] < 0 && !(start == goal)) return out;
  out.found = true;
  out.length = dist[1];
  for (int u = 1; u >= 0; u = prev[u]) out.path.push_back(v[u].p);
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

}  // namespace detour
