// Re-fly order and reachable photo positions (see refly.hpp).
#include "planner/master/refly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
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

std::vector<int> tour_order(const Grid2D& g, const MapRules& rules, const Eigen::Vector2d& start,
                            const std::vector<Eigen::Vector2d>& stops, const std::optional<Eigen::Vector2d>& end) {
  std::vector<Eigen::Vector2d> points{start};
  points.insert(points.end(), stops.begin(), stops.end());
  if (end) points.push_back(*end);
  return refly_order(refly_legs(g, rules, points), static_cast<int>(stops.size()), end.has_value());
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

SubstituteSet substitute_photo_set(const Grid2D& g, int rim_value, const Eigen::Vector2d& planned, double yaw,
                                   double front_m, double side_m, double margin_m, int max_photos, double min_share,
                                   bool allow_across, const std::function<bool(const Eigen::Vector2d&)>& usable,
                                   const std::function<int(const Eigen::Vector2d&)>& needed, const SubstituteReach* reach,
                                   const SubstituteGround& ground) {
  SubstituteSet out;
  // Everything in the photo's frame: a along its heading, c across; every footprint is then the same
  // axis-aligned rectangle, half sizes hf x hs, and the ground a grid of n_a x n_c cells centred on the photo,
  // half sizes gf x gs.
  const double hf = 0.5 * front_m - margin_m, hs = 0.5 * side_m - margin_m;
  if (!(hf > 0.0) || !(hs > 0.0)) return out;
  const double gf = ground.half_front_m > 0.0 ? ground.half_front_m : hf;
  const double gs = ground.half_side_m > 0.0 ? ground.half_side_m : hs;
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), n(-u.y(), u.x());
  const double res = std::max(0.1, std::min(hf, hs) / 20.0);
  out.res_m = res;
  const int na = std::max(1, static_cast<int>(std::ceil(2.0 * gf / res)));
  const int nc = std::max(1, static_cast<int>(std::ceil(2.0 * gs / res)));
  const double ra = 2.0 * gf / na, rc = 2.0 * gs / nc;  // exact cell sizes
  auto world = [&](double a, double c) -> Eigen::Vector2d { return planned + a * u + c * n; };
  std::vector<int> need(static_cast<std::size_t>(na) * nc, 0);
  long demand = 0;
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < na; ++i) {
      const Eigen::Vector2d p = world(-gf + (i + 0.5) * ra, -gs + (j + 0.5) * rc);
      if (g.value_at(p.x(), p.y(), cell::kUnknown) >= cell::kOccupied) continue;
      const int v = needed ? needed(p) : 1;
      if (v <= 0) continue;
      need[j * na + i] = v, demand += v, ++out.ground_cells;
    }
  out.views_needed = demand;
  if (out.ground_cells == 0) {
    out.share = 1.0;
    return out;
  }
  if (max_photos <= 0) return out;  // the ground only
  // Candidates: lattice positions (two cells apart) on known free cells whose footprint meets the ground,
  // with the photo's heading or across it (turned 90 degrees: the footprint's sides swap).
  struct Cand {
    Eigen::Vector2d at;  // world
    double yaw;
    int i0, i1, j0, j1;  // ground cells inside its footprint, inclusive ranges
    double dist;         // from the planned position (across: plus a little, so that ties keep the heading)
  };
  std::vector<Cand> cands;
  const double step = 2.0 * std::min(ra, rc);
  for (const bool across : {false, true}) {
    if (across && !allow_across) continue;
    const double ha = across ? hs : hf, hc = across ? hf : hs;  // the candidate's half sizes along a and c
    const int ka = static_cast<int>(std::floor((gf + ha) / step)), kc = static_cast<int>(std::floor((gs + hc) / step));
    for (int y = -kc; y <= kc; ++y)
      for (int x = -ka; x <= ka; ++x) {
        const double a = x * step, c = y * step;
        const Eigen::Vector2d p = world(a, c);
        const int v = g.value_at(p.x(), p.y(), cell::kUnknown);
        if (v < cell::kFree || v >= rim_value || (usable && !usable(p))) continue;
        // Cell centres -gf + (i + 0.5) ra within [a - ha, a + ha], likewise across.
        const int i0 = std::max(0, static_cast<int>(std::ceil((a - ha + gf) / ra - 0.5 - 1e-9)));
        const int i1 = std::min(na - 1, static_cast<int>(std::floor((a + ha + gf) / ra - 0.5 + 1e-9)));
        const int j0 = std::max(0, static_cast<int>(std::ceil((c - hc + gs) / rc - 0.5 - 1e-9)));
        const int j1 = std::min(nc - 1, static_cast<int>(std::floor((c + hc + gs) / rc - 0.5 + 1e-9)));
        if (i0 > i1 || j0 > j1) continue;
        cands.push_back({p, across ? yaw + M_PI / 2 : yaw, i0, i1, j0, j1, std::hypot(a, c) + (across ? 1e-3 : 0.0)});
      }
  }
  // Each candidate's reach cost (SubstituteReach): its way from the tour's own points, then from the positions chosen.
  const bool costed = reach && reach->from;
  std::vector<double> reach_m(cands.size(), 0.0);
  if (costed)
    for (std::size_t k = 0; k < cands.size(); ++k) reach_m[k] = reach->from(cands[k].at);
  // Marginal: beyond the way to the nearest candidate, which the re-fly flies whichever is chosen.
  if (costed && !cands.empty()) {
    const double least = *std::min_element(reach_m.begin(), reach_m.end());
    for (double& m : reach_m) m -= least;
  }
  const std::vector<int> need0 = need;
  const long wanted = static_cast<long>(std::ceil(min_share * demand - 1e-9));
  // Greedy: prefix sums of the ground still unseen give each candidate's gain in O(1).
  std::vector<int> sum(static_cast<std::size_t>(na + 1) * (nc + 1), 0);
  auto S = [&](int i, int j) -> int& { return sum[static_cast<std::size_t>(j) * (na + 1) + i]; };
  auto greedy = [&](bool per_metre) {
    SubstituteSet s = out;
    need = need0;
    std::vector<double> r = reach_m;
    std::vector<bool> used(cands.size(), false);  // a position and heading once: twice is the same picture
    long seen = 0;
    while (static_cast<int>(s.positions.size()) < max_photos && seen < wanted) {
      for (int j = 0; j < nc; ++j)
        for (int i = 0; i < na; ++i) S(i + 1, j + 1) = (need[j * na + i] > 0) + S(i, j + 1) + S(i + 1, j) - S(i, j);
      int best = -1, best_gain = 0;
      double best_score = 0.0;
      for (std::size_t k = 0; k < cands.size(); ++k) {
        const Cand& q = cands[k];
        const int gain = S(q.i1 + 1, q.j1 + 1) - S(q.i0, q.j1 + 1) - S(q.i1 + 1, q.j0) + S(q.i0, q.j0);
        if (gain <= 0 || used[k]) continue;
        const double score = per_metre ? gain / (reach->stop_m + r[k] + 1e-6) : gain;
        if (best < 0 || score > best_score * (1 + 1e-9) ||
            (score >= best_score * (1 - 1e-9) && q.dist < cands[best].dist - 1e-9))
          best = static_cast<int>(k), best_gain = gain, best_score = score;
      }
      if (best < 0) break;  // no position sees any more of it
      const Cand& q = cands[best];
      used[best] = true;
      for (int j = q.j0; j <= q.j1; ++j)
        for (int i = q.i0; i <= q.i1; ++i) need[j * na + i] = std::max(0, need[j * na + i] - 1);
      seen += best_gain;
      s.positions.push_back(q.at);
      s.yaws.push_back(std::remainder(q.yaw, 2 * M_PI));
      if (per_metre)
        for (std::size_t k = 0; k < cands.size(); ++k)
          r[k] = std::min(r[k], reach->leg ? reach->leg(q.at, cands[k].at) : (cands[k].at - q.at).norm());
    }
    s.share = static_cast<double>(seen) / demand;
    return s;
  };
  if (!costed) return greedy(false);
  SubstituteSet cheap = greedy(true);
  if (cheap.share >= min_share - 1e-12) return cheap;
  SubstituteSet most = greedy(false);
  return most.share > cheap.share ? most : cheap;
}

std::vector<double> way_lengths(const Grid2D& g, int pass_value, const Eigen::Vector2d& from) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(g.cells.size(), inf);
  const int sx = g.cell_x(from.x()), sy = g.cell_y(from.y());
  if (!g.inside(sx, sy)) return d;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  d[g.index(sx, sy)] = 0.0;  // the drone's own cell passes whatever its value (it may stand in the rim)
  open.push({0.0, g.index(sx, sy)});
  const double r = g.resolution, diag = std::sqrt(2.0) * g.resolution;
  while (!open.empty()) {
    const auto [dist, k] = open.top();
    open.pop();
    if (dist > d[k]) continue;
    const int x = static_cast<int>(k % g.width), y = static_cast<int>(k / g.width);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !g.inside(x + dx, y + dy) || g.at(x + dx, y + dy) >= pass_value) continue;
        const std::size_t n = g.index(x + dx, y + dy);
        const double nd = dist + (dx != 0 && dy != 0 ? diag : r);
        if (nd < d[n]) d[n] = nd, open.push({nd, n});
      }
  }
  return d;
}

double refly_shift_limit(double footprint_m, double overlap_min, double cap_m, double line_m) {
  if (footprint_m <= 0.0) return line_m;
  return std::min(footprint_m * (1.0 - overlap_min), cap_m);
}

}  // namespace detour
