// PX4-like cascaded position controller in ENU, including its thrust saturation priorities and
// integrator anti-windup, so that saturated manoeuvres (hard braking) behave as on PX4.
#include "sim/position_control.hpp"

#include <algorithm>
#include <cmath>

namespace detour::sim {

Eigen::Vector3d limit_tilt(const Eigen::Vector3d& body_z, double max_angle) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const double dot = std::clamp(body_z.dot(up), -1.0, 1.0);
  const double angle = std::min(std::acos(dot), max_angle);
  Eigen::Vector3d rejection = body_z - dot * up;
  if (rejection.squaredNorm() < 1e-12) rejection = Eigen::Vector3d::UnitX();
  return std::cos(angle) * up + std::sin(angle) * rejection.normalized();
}

Eigen::Quaterniond bodyz_to_attitude(Eigen::Vector3d body_z, double yaw) {
  if (body_z.squaredNorm() < 1e-12) body_z = Eigen::Vector3d::UnitZ();
  body_z.normalize();
  // The nose lies in the plane spanned by body z and the yaw direction.
  const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
  Eigen::Vector3d body_x = y_c.cross(body_z);
  if (body_z.z() < 0.0) body_x = -body_x;
  if (std::abs(body_z.z()) < 1e-6) body_x = Eigen::Vector3d::UnitZ();
  body_x.normalize();
  const Eigen::Vector3d body_y = body_z.cross(body_x);
  Eigen::Matrix3d r;
  r.col(0) = body_x;
  r.col(1) = body_y;
  r.col(2) = body_z;
  return Eigen::Quaterniond(r).normalized();
}

Eigen::Vector2d constrain_xy(const Eigen::Vector2d& v0, const Eigen::Vector2d& v1, double max) {
  if ((v0 + v1).norm() <= max) return v0 + v1;
  if (v0.norm() >= max) return v0.normalized() * max;
  if ((v1 - v0).norm() < 1e-3) return v0.normalized() * max;
  if (v0.norm() < 1e-3) return v1.normalized() * max;
  // Largest s with |v0 + s u1| = max.
  const Eigen::Vector2d u1 = v1.normalized();
  const double m = u1.dot(v0);
  const double c = v0.dot(v0) - max * max;
  return v0 + u1 * (-m + std::sqrt(m * m - c));
}

ControlOutput PositionControl::update(double dt, const ControlSetpoint& sp, const Eigen::Vector3d& pos,
                                      const Eigen::Vector3d& vel, const Eigen::Vector3d& acc) {
  ControlOutput out;

  // Position P; the position term has priority over the feed-forward when limiting speed.
  const Eigen::Vector3d vel_from_pos = (sp.position - pos).cwiseProduct(g_.pos_p);
  Eigen::Vector3d vel_sp = vel_from_pos + sp.velocity;
  vel_sp.head<2>() = constrain_xy(vel_from_pos.head<2>(), sp.velocity.head<2>(), g_.vel_max_xy);
  vel_sp.z() = std::clamp(vel_sp.z(), -g_.vel_max_down, g_.vel_max_up);

  // Velocity PID, D on the measured acceleration.
  vel_int_.z() = std::clamp(vel_int_.z(), -kGravity, kGravity);
  Eigen::Vector3d vel_err = vel_sp - vel;
  const Eigen::Vector3d acc_sp =
      sp.acceleration + vel_err.cwiseProduct(g_.vel_p) + vel_int_ - acc.cwiseProduct(g_.vel_d);

  // Acceleration → thrust: tilt from the horizontal demand against standard gravity.
  const Eigen::Vector3d body_z =
      limit_tilt(Eigen::Vector3d(acc_sp.x(), acc_sp.y(), kGravity).normalized(), g_.tilt_max);
  double collective = (acc_sp.z() * (g_.thr_hover / kGravity) + g_.thr_hover) / body_z.z();
  collective = std::max(collective, g_.thr_min);
  Eigen::Vector3d thr = body_z * collective;

  // Vertical integrator stops when the thrust saturates in the direction it pushes.
  if ((thr.z() <= g_.thr_min && vel_err.z() <= 0.0) || (thr.z() >= g_.thr_max && vel_err.z() >= 0.0))
    vel_err.z() = 0.0;

  // Vertical first, keeping a horizontal margin; horizontal gets what is left.
  const double thr_xy_norm = thr.head<2>().norm();
  const double max2 = g_.thr_max * g_.thr_max;
  const double xy_alloc = std::min(thr_xy_norm, g_.thr_xy_margin);
  thr.z() = std::min(thr.z(), std::sqrt(std::max(max2 - xy_alloc * xy_alloc, 0.0)));
  const double thr_max_xy = std::sqrt(std::max(max2 - thr.z() * thr.z(), 0.0));
  if (thr_xy_norm > thr_max_xy) thr.head<2>() *= thr_max_xy / thr_xy_norm;

  // Tracking anti-windup horizontally: a saturated output unwinds the integrator.
  const Eigen::Vector2d acc_xy_limited = thr.head<2>() * (kGravity / g_.thr_hover);
  const double arw_gain = 2.0 / g_.vel_p.x();
  vel_err.head<2>() -= arw_gain * (acc_sp.head<2>() - acc_xy_limited);
  vel_int_ += vel_err.cwiseProduct(g_.vel_i) * dt;

  out.thrust = thr;
  out.collective = thr.norm();
  out.attitude = bodyz_to_attitude(thr, sp.yaw);
  out.velocity_sp = vel_sp;
  out.acceleration_sp = acc_sp;
  return out;
}

}  // namespace detour::sim
