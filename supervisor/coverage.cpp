// Footprints and coverage raster (see coverage.hpp).
#include "supervisor/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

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

std::optional<double> overlap_vs_plan_pct(const Coverage& actual, const Coverage& plan,
                                          const std::function<bool(const Eigen::Vector2d&)>& ground_free) {
  if (actual.nx != plan.nx || actual.ny != plan.ny || actual.views.size() != plan.views.size() ||
      !actual.origin.isApprox(plan.origin) || actual.res != plan.res)
    throw std::invalid_argument("overlap_vs_plan_pct: the two coverages are on different rasters");
  long ref = 0, ok = 0;
  for (int j = 0; j < plan.ny; ++j)
    for (int i = 0; i < plan.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * plan.nx + i;
      if (plan.views[k] < plan.required) continue;
      if (!ground_free(plan.origin + Eigen::Vector2d(i + 0.5, j + 0.5) * plan.res)) continue;
      ++ref;
      ok += actual.views[k] >= actual.required;
    }
  if (ref == 0) return std::nullopt;
  return 100.0 * static_cast<double>(ok) / static_cast<double>(ref);
}

std::optional<double> obstacle_free_overlap_ok_pct(const Coverage& c,
                                                   const std::function<bool(const Eigen::Vector2d&)>& ground_free) {
  long free = 0, ok = 0;
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) {
      const int v = c.views[static_cast<std::size_t>(j) * c.nx + i];
      if (v < 0 || !ground_free(c.origin + Eigen::Vector2d(i + 0.5, j + 0.5) * c.res)) continue;
      ++free;
      ok += v >= c.required;
    }
  if (free == 0) return std::nullopt;
  return 100.0 * static_cast<double>(ok) / static_cast<double>(free);
}

std::optional<double> obstacle_free_seeable_pct(const Coverage& c,
                                                const std::function<bool(const Eigen::Vector2d&)>& ground_free,
                                                const std::function<bool(const Eigen::Vector2d&)>& position_free,
                                                const std::function<double(const Eigen::Vector2d&)>& yaw_at,
                                                double half_front_m, double half_side_m, double step_m) {
  if (!(step_m > 0.0) || !(half_front_m > 0.0) || !(half_side_m > 0.0) || c.nx <= 0 || c.ny <= 0) return std::nullopt;
  // Positions on a lattice over the area grown by the footprint, each asked once (lazily: -1 not yet asked).
  const double reach = std::ceil(std::hypot(half_front_m, half_side_m) / step_m) * step_m;
  const Eigen::Vector2d lo = c.origin - Eigen::Vector2d::Constant(reach);  // lattice points k * step_m from the origin
  const int mx = static_cast<int>(std::ceil((c.nx * c.res + 2.0 * reach) / step_m)) + 1;
  const int my = static_cast<int>(std::ceil((c.ny * c.res + 2.0 * reach) / step_m)) + 1;
  std::vector<signed char> free(static_cast<std::size_t>(mx) * my, -1);
  auto free_at = [&](const Eigen::Vector2d& p) {
    const int i = static_cast<int>(std::lround((p.x() - lo.x()) / step_m));
    const int j = static_cast<int>(std::lround((p.y() - lo.y()) / step_m));
    if (i < 0 || j < 0 || i >= mx || j >= my) return false;
    signed char& f = free[static_cast<std::size_t>(j) * mx + i];
    if (f < 0) f = position_free(lo + Eigen::Vector2d(i, j) * step_m) ? 1 : 0;
    return f == 1;
  };
  // Offsets in the footprint's frame (a along the heading, b across), nearest first: most cells end at the first.
  std::vector<Eigen::Vector2d> offsets;
  const double hmax = std::max(half_front_m, half_side_m);
  for (double a = -hmax; a <= hmax + 1e-9; a += step_m)
    for (double b = -hmax; b <= hmax + 1e-9; b += step_m) {
      const bool along = std::abs(a) <= half_front_m && std::abs(b) <= half_side_m;
      const bool across = std::abs(a) <= half_side_m && std::abs(b) <= half_front_m;
      if (along || across) offsets.emplace_back(a, b);
    }
  std::sort(offsets.begin(), offsets.end(), [](const auto& x, const auto& y) { return x.squaredNorm() < y.squaredNorm(); });
  long ground = 0, seeable = 0;
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) {
      const Eigen::Vector2d q = c.origin + Eigen::Vector2d(i + 0.5, j + 0.5) * c.res;
      if (c.views[static_cast<std::size_t>(j) * c.nx + i] < 0 || !ground_free(q)) continue;
      ++ground;
      const double yaw = yaw_at(q);
      const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), n(-u.y(), u.x());
      for (const auto& o : offsets)
        if (free_at(q + o.x() * u + o.y() * n)) {
          ++seeable;
          break;
        }
    }
  if (ground == 0) return std::nullopt;
  return 100.0 * static_cast<double>(seeable) / static_cast<double>(ground);
}

Quad inset_rectangle(const Quad& q, double d_m) {
  const Eigen::Vector2d a = q[1] - q[0], b = q[3] - q[0];
  const double la = a.norm(), lb = b.norm();
  const Eigen::Vector2d c = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  if (la <= 2.0 * d_m || lb <= 2.0 * d_m) return {c, c, c, c};
  const Eigen::Vector2d u = a / la * d_m, n = b / lb * d_m;
  return {q[0] + u + n, q[1] - u + n, q[2] - u - n, q[3] + u - n};
}

double nearest_leg_yaw(const std::vector<Eigen::Vector3d>& waypoints, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity(), yaw = 0.0;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector2d a = waypoints[i].head<2>(), d = waypoints[i + 1].head<2>() - a;
    if (d.norm() < 1e-6) continue;
    const double t = std::clamp((p.head<2>() - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (a + d * t - p.head<2>()).norm();
    if (dist < best - 1e-9) best = dist, yaw = std::atan2(d.y(), d.x());
  }
  return yaw;
}

}  // namespace detour::supervisor
