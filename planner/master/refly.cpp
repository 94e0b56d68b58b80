// Re-fly order and reachable photo positions (see refly.hpp).
#include "planner/master/refly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace detour {

LegMatrix refly_legs(const Grid2D& g, const MapRules& rules, const std::vector<Eigen::Vector2d>& points) {
  const std::size_t n = points.size();
  LegMatrix d(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double len = (points[j] - points[i]).norm();
      d[i][j] = d[j][i] = scan_segment(g, points[i], points[j], rules).blocked ? kBlockedLegFactor * len : len;
    }
  return d;
}

double via_extra_m(const Grid2D& g, const MapRules& rules, const Eigen::Vector2d& start, const Eigen::Vector2d& via,
                   const Eigen::Vector2d& target) {
  const LegMatrix d = refly_legs(g, rules, {start, via, target});
  return d[0][1] + d[1][2] - d[0][2];
}

double tour_length(const LegMatrix& d, const std::vector<int>& order, bool has_end) {
  double len = 0.0;
  int prev = 0;
  for (int i : order) {
    len += d[prev][i + 1];
    prev = i + 1;
  }
  if (has_end) len += d[prev][d.size() - 1];
  return len;
}

std::vector<int> nearest_first_order(const LegMatrix& d, int n) {
  std::vector<int> order;
  std::vector<bool> used(n, false);
  int prev = 0;
  for (int k = 0; k < n; ++k) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (!used[i] && (best < 0 || d[prev][i + 1] < d[prev][best + 1])) best = i;
    used[best] = true;
    order.push_back(best);
    prev = best + 1;
  }
  return order;
}

std::vector<int> refly_order(const LegMatrix& d, int n, bool has_end) {
  std::vector<int> order = nearest_first_order(d, n);
  // Tour nodes in matrix indices: start, photos..., [end]. Reversing nodes[i..j] changes two legs
  // (one when j is the open end).
  std::vector<int> nodes{0};
  for (int i : order) nodes.push_back(i + 1);
  if (has_end) nodes.push_back(n + 1);
  const int last = static_cast<int>(nodes.size()) - (has_end ? 2 : 1);  // last movable position
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 1; i < last; ++i) {
      for (int j = i + 1; j <= last; ++j) {
        const int a = nodes[i - 1], b = nodes[i], c = nodes[j];
        const bool open = j + 1 >= static_cast<int>(nodes.size());
        const double before = d[a][b] + (open ? 0.0 : d[c][nodes[j + 1]]);
        const double after = d[a][c] + (open ? 0.0 : d[b][nodes[j + 1]]);
        if (after < before - 1e-9) {
          std::reverse(nodes.begin() + i, nodes.begin() + j + 1);
          improved = true;
        }
      }
    }
  }
  std::vector<int> out;
  for (int k = 1; k <= last; ++k) out.push_back(nodes[k] - 1);
  return out;
}

std::optional<Eigen::Vector2d> reachable_photo_position(const Grid2D& g, int rim_value, const Eigen::Vector2d& planned,
                                                        double max_shift_m) {
  if (g.value_at(planned.x(), planned.y(), cell::kUnknown) < rim_value) return planned;
  const int r = static_cast<int>(std::ceil(max_shift_m / g.resolution));
  const int cx = g.cell_x(planned.x()), cy = g.cell_y(planned.y());
  std::optional<Eigen::Vector2d> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int iy = cy - r; iy <= cy + r; ++iy)
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      if (!g.inside(ix, iy) || g.at(ix, iy) >= rim_value) continue;
      const Eigen::Vector2d c(g.center_x(ix), g.center_y(iy));
      const double dist = (c - planned).norm();
      if (dist <= max_shift_m && dist < best_d) {
        best_d = dist;
        best = c;
      }
    }
  return best;
}

std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> replacement_pair(const Grid2D& g, int rim_value,
                                                                            const Eigen::Vector2d& planned,
                                                                            const Eigen::Vector2d& along, double max_sum_m) {
  if (!(max_sum_m > 0.0)) return std::nullopt;
  // Steps of a quarter cell, so that no cell along the way is stepped over.
  const double step = 0.25 * g.resolution;
  auto first_free = [&](double sign) -> std::optional<double> {
    for (double d = step; d <= max_sum_m + 1e-9; d += step) {
      const Eigen::Vector2d q = planned + sign * d * along;
      if (!g.inside(g.cell_x(q.x()), g.cell_y(q.y()))) return std::nullopt;
      if (g.value_at(q.x(), q.y(), cell::kUnknown) < rim_value) return d;
    }
    return std::nullopt;
  };
  const auto a = first_free(-1.0);
  if (!a) return std::nullopt;
  const auto b = first_free(1.0);
  if (!b || *a + *b > max_sum_m + 1e-9) return std::nullopt;
  return std::make_pair(Eigen::Vector2d(planned - *a * along), Eigen::Vector2d(planned + *b * along));
}

double refly_shift_limit(double footprint_m, double overlap_min, double cap_m, double line_m) {
  if (footprint_m <= 0.0) return line_m;
  return std::min(footprint_m * (1.0 - overlap_min), cap_m);
}

}  // namespace detour
