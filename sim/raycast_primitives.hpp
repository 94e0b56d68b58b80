// Exact ray–primitive intersection in the primitive's own frame, inline because every depth
// pixel of the `exact` backend calls them. Rays are o + t·d (d need not be normalised); each test
// returns the entering t in (0, t_max], or +inf (also when o is inside: surfaces face outward).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace detour::sim {

namespace ray_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Narrows [tn, tf] by the slab |o + t·d| <= h along one axis; false when the ray misses it.
inline bool clip_slab(double o, double d, double h, double* tn, double* tf) {
  if (d == 0.0) return std::abs(o) <= h;
  double inv = 1.0 / d;
  double t1 = (-h - o) * inv, t2 = (h - o) * inv;
  if (t1 > t2) std::swap(t1, t2);
  *tn = std::max(*tn, t1);
  *tf = std::min(*tf, t2);
  return true;
}

inline double entering(double tn, double tf, double t_max) {
  return (tn <= tf && tn > 0.0 && tn <= t_max) ? tn : kInf;
}

// Roots of a·t² + 2b·t + c = 0 (a > 0) without cancellation; false when there are none.
inline bool quadratic(double a, double b, double c, double* t1, double* t2) {
  double disc = b * b - a * c;
  if (disc < 0.0) return false;
  double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) {
    *t1 = *t2 = 0.0;
    return true;
  }
  double r1 = q / a, r2 = c / q;
  *t1 = std::min(r1, r2);
  *t2 = std::max(r1, r2);
  return true;
}

}  // namespace ray_detail

// Axis-aligned box |x| <= half (slab test).
inline double intersect_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
                            double t_max) {
  double tn = -ray_detail::kInf, tf = ray_detail::kInf;
  for (int i = 0; i < 3; ++i)
    if (!ray_detail::clip_slab(o[i], d[i], half[i], &tn, &tf)) return ray_detail::kInf;
  return ray_detail::entering(tn, tf, t_max);
}

// Solid cylinder x² + y² <= r², |z| <= half_height.
inline double intersect_cylinder_z(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double radius,
                                   double half_height, double t_max) {
  double tn = -ray_detail::kInf, tf = ray_detail::kInf;
  double a = d.x() * d.x() + d.y() * d.y();
  double c = o.x() * o.x() + o.y() * o.y() - radius * radius;
  if (a == 0.0) {
    if (c > 0.0) return ray_detail::kInf;
  } else if (!ray_detail::quadratic(a, o.x() * d.x() + o.y() * d.y(), c, &tn, &tf)) {
    return ray_detail::kInf;
  }
  if (!ray_detail::clip_slab(o.z(), d.z(), half_height, &tn, &tf)) return ray_detail::kInf;
  return ray_detail::entering(tn, tf, t_max);
}

// Solid sphere |x| <= r.
inline double intersect_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double radius, double t_max) {
  double tn, tf;
  if (!ray_detail::quadratic(d.squaredNorm(), o.dot(d), o.squaredNorm() - radius * radius, &tn, &tf))
    return ray_detail::kInf;
  return ray_detail::entering(tn, tf, t_max);
}

// The ground plane z = 0, seen from above (in world coordinates).
inline double intersect_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) {
  if (d.z() >= 0.0 || o.z() <= 0.0) return ray_detail::kInf;
  double t = -o.z() / d.z();
  return t <= t_max ? t : ray_detail::kInf;
}

}  // namespace detour::sim
