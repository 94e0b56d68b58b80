// Footprints and coverage raster (see coverage.hpp).
#include "supervisor/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace detour::supervisor {

Quad footprint(const Eigen::Vector3d& position, double yaw, double side_per_m, double front_per_m) {
  const double h = std::max(0.0, position.z());
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), n(-u.y(), u.x());
  const Eigen::Vector2d c = position.head<2>(), f = 0.5 * front_per_m * h * u, s = 0.5 * side_per_m * h * n;
  return {c - f - s, c + f - s, c + f + s, c - f + s};
}

int required_views(double front_overlap_pct, double side_overlap_pct) {
  auto per_axis = [](double pct) { return std::max(1, static_cast<int>(std::floor(1.0 / (1.0 - pct / 100.0) + 1e-9))); };
  return per_axis(front_overlap_pct) * per_axis(side_overlap_pct);
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

namespace {
bool inside_convex(const Quad& q, const Eigen::Vector2d& p) {
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d e = q[(k + 1) % 4] - q[k], w = p - q[k];
    if (e.x() * w.y() - e.y() * w.x() < 0) return false;
  }
  return true;
}
}  // namespace

Coverage compute_coverage(const std::vector<std::vector<Eigen::Vector2d>>& area, const std::vector<Quad>& footprints,
                          int required, double res_m) {
  Coverage c;
  c.required = required;
  c.res = res_m;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& poly : area)
    for (const auto& p : poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (area.empty() || !(hi.x() > lo.x())) return c;
  c.origin = lo;
  c.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / res_m));
  c.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / res_m));
  c.views.assign(static_cast<std::size_t>(c.nx) * c.ny, -1);
  auto centre = [&](int i, int j) { return Eigen::Vector2d(lo.x() + (i + 0.5) * res_m, lo.y() + (j + 0.5) * res_m); };
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i)
      for (const auto& poly : area)
        if (inside_polygon(poly, centre(i, j))) {
          c.views[j * c.nx + i] = 0;
          break;
        }
  for (const Quad& q : footprints) {
    Eigen::Vector2d qlo = q[0], qhi = q[0];
    for (const auto& p : q) qlo = qlo.cwiseMin(p), qhi = qhi.cwiseMax(p);
    const int i0 = std::max(0, static_cast<int>(std::floor((qlo.x() - lo.x()) / res_m)));
    const int i1 = std::min(c.nx - 1, static_cast<int>(std::floor((qhi.x() - lo.x()) / res_m)));
    const int j0 = std::max(0, static_cast<int>(std::floor((qlo.y() - lo.y()) / res_m)));
    const int j1 = std::min(c.ny - 1, static_cast<int>(std::floor((qhi.y() - lo.y()) / res_m)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (int& v = c.views[j * c.nx + i]; v >= 0 && inside_convex(q, centre(i, j))) ++v;
  }
  long inside = 0, seen = 0, ok = 0;
  for (int v : c.views) {
    inside += v >= 0;
    seen += v >= 1;
    ok += v >= required;
  }
  // Unseen regions, 4-connected.
  c.gap_label.assign(c.views.size(), 0);
  long largest = 0;
  int label = 0;
  for (std::size_t s = 0; s < c.views.size(); ++s) {
    if (c.views[s] != 0 || c.gap_label[s]) continue;
    ++label;
    long n = 0;
    std::deque<std::size_t> todo{s};
    c.gap_label[s] = label;
    while (!todo.empty()) {
      const std::size_t k = todo.front();
      todo.pop_front();
      ++n;
      const int i = static_cast<int>(k % c.nx), j = static_cast<int>(k / c.nx);
      const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int a = i + di[d], b = j + dj[d];
        if (a < 0 || b < 0 || a >= c.nx || b >= c.ny) continue;
        const std::size_t m = static_cast<std::size_t>(b) * c.nx + a;
        if (c.views[m] == 0 && !c.gap_label[m]) c.gap_label[m] = label, todo.push_back(m);
      }
    }
    if (n > largest) largest = n, c.largest_label = label;
  }
  if (inside > 0) {
    c.coverage_pct = 100.0 * seen / inside;
    c.overlap_ok_pct = 100.0 * ok / inside;
  }
  c.largest_gap_m2 = largest * res_m * res_m;
  return c;
}

}  // namespace detour::supervisor
