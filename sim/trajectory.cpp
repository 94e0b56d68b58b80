// PX4-like auto-mode trajectory: jerk-limited velocity smoothing per axis, the axes
// time-synchronised, with a velocity target that always leaves room to stop at the setpoint.
#include "sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace detour::sim {
namespace {

constexpr double kEps = 1e-9;
constexpr double kMaxExtrapolation = 0.25;  // s a moving target is moved on without a new setpoint

int sign(double x) { return (x > 0.0) - (x < 0.0); }

double wrap_pi(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0.0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

// Constant-jerk motion for time t.
VelocitySmoothing::State integrate(const VelocitySmoothing::State& s, double j, double t) {
  return {s.a + j * t, s.v + s.a * t + 0.5 * j * t * t, s.x + s.v * t + 0.5 * s.a * t * t + j * t * t * t / 6.0};
}

// Scales the whole vector down when one part exceeds its limit, keeping its direction.
void clamp_xy_norm(Eigen::Vector3d& v, double max_xy) {
  const double n = v.head<2>().norm();
  if (n > max_xy && n > kEps) v *= max_xy / n;
}
void clamp_z_norm(Eigen::Vector3d& v, double max_z) {
  const double n = std::abs(v.z());
  if (n > max_z && n > kEps) v *= max_z / n;
}

}  // namespace

double max_speed_from_distance(double jerk, double accel, double distance, double final_speed) {
  // v^2 = vf^2 + 2 a (d - v * 2a/j): a constant-deceleration stop that starts late by the
  // time a jerk-limited ramp needs to reach `accel` from the opposite acceleration.
  const double b = 4.0 * accel * accel / jerk;
  const double c = -2.0 * accel * std::max(distance, 0.0) - final_speed * final_speed;
  const double v = 0.5 * (-b + std::sqrt(b * b - 4.0 * c));
  return std::max(v, final_speed);
}

// ---- VelocitySmoothing -------------------------------------------------------------------

void VelocitySmoothing::reset(double a, double v, double x) {
  state_ = init_ = {a, v, x};
  local_time_ = 0.0;
  t1_ = t2_ = t3_ = 0.0;
  dir_ = 0;
  jerk_now_ = 0.0;
  vel_sp_ = v;
}

void VelocitySmoothing::set_limits(double jerk, double accel, double vel) {
  max_jerk_ = jerk;
  max_accel_ = accel;
  max_vel_ = vel;
}

void VelocitySmoothing::update_traj(double dt, double time_stretch) {
  local_time_ += dt * time_stretch;
  const double t = local_time_;
  const double j = dir_ * plan_jerk_;
  State s = init_;
  const double p1 = std::min(t, t1_);
  s = integrate(s, j, p1);
  jerk_now_ = j;
  if (t > t1_) {
    s = integrate(s, 0.0, std::min(t - t1_, t2_));
    jerk_now_ = 0.0;
  }
  if (t > t1_ + t2_) {
    s = integrate(s, -j, std::min(t - t1_ - t2_, t3_));
    jerk_now_ = -j;
  }
  if (t > t1_ + t2_ + t3_) {
    // The profile ends with zero acceleration; drop the rounding residue so it cannot drift.
    s.a = 0.0;
    s = integrate(s, 0.0, t - t1_ - t2_ - t3_);
    jerk_now_ = 0.0;
  }
  state_ = s;
}

int VelocitySmoothing::direction() const {
  // Velocity reached if the acceleration were cancelled right now at full jerk.
  double v_zero_acc = state_.v;
  if (std::abs(state_.a) > kEps) {
    const double j = -sign(state_.a) * max_jerk_;
    const double t = -state_.a / j;
    v_zero_acc = state_.v + state_.a * t + 0.5 * j * t * t;
  }
  const int d = sign(vel_sp_ - v_zero_acc);
  return d != 0 ? d : sign(state_.a);
}

double VelocitySmoothing::saturate_t1(double a0, double j, double t1, double a_max) const {
  const double a1 = a0 + j * t1;
  if (a1 > a_max) return (a_max - a0) / j;
  if (a1 < -a_max) return (-a_max - a0) / j;
  return t1;
}

double VelocitySmoothing::t1_min_time(double a0, double dv, double j, double a_max) const {
  // Without a constant-acceleration phase: dv = 2 a0 T1 + j T1^2 + a0^2 / (2 j).
  const double delta = 2.0 * a0 * a0 + 4.0 * j * dv;
  double t1 = 0.0;
  if (delta >= 0.0) {
    const double sq = std::sqrt(delta);
    const double plus = (-a0 + 0.5 * sq) / j;
    const double minus = (-a0 - 0.5 * sq) / j;
    if (plus >= 0.0 && a0 / j + plus >= 0.0)
      t1 = plus;
    else if (minus >= 0.0 && a0 / j + minus >= 0.0)
      t1 = minus;
  }
  return std::max(saturate_t1(a0, j, t1, a_max), 0.0);
}

double VelocitySmoothing::t1_given_time(double total, double a0, double dv, double j, double a_max) const {
  // With T3 = a0/j + T1 and T2 = total - T1 - T3: -j T1^2 + (j total - a0) T1 + c = 0.
  const double a = -j;
  const double b = j * total - a0;
  double delta = total * total * j * j + 2.0 * total * a0 * j - a0 * a0 - 4.0 * j * dv;
  // A triangular profile is a double root: let rounding not turn it into "no solution".
  const double scale = total * total * j * j + a0 * a0 + std::abs(4.0 * j * dv);
  if (delta < 0.0 && delta > -1e-9 * scale) delta = 0.0;
  if (delta < 0.0) return 0.0;
  const double sq = std::sqrt(delta);
  const double plus = std::max((-b + sq) / (2.0 * a), 0.0);
  const double minus = std::max((-b - sq) / (2.0 * a), 0.0);
  // Keep the root whose ramps fit into the total time (T2 >= 0).
  double t1 = 0.0;
  if (plus + a0 / j + plus > total)
    t1 = minus;
  else if (minus + a0 / j + minus > total)
    t1 = plus;
  else
    t1 = std::min(plus, minus);
  return std::max(saturate_t1(a0, j, t1, a_max), 0.0);
}

double VelocitySmoothing::t2_min_time(double t1, double t3, double a0, double dv, double j) const {
  const double den = a0 + j * t1;
  if (std::abs(den) < kEps) return 0.0;
  const double t2 = (dv - a0 * t1 - 0.5 * j * t1 * t1 - a0 * t3 - j * t1 * t3 + 0.5 * j * t3 * t3) / den;
  return std::max(t2, 0.0);
}

void VelocitySmoothing::update_durations(double vel_setpoint) {
  vel_sp_ = std::clamp(vel_setpoint, -max_vel_, max_vel_);
  local_time_ = 0.0;
  init_ = state_;
  dir_ = direction();
  plan_jerk_ = max_jerk_;
  if (dir_ == 0) {
    t1_ = t2_ = t3_ = 0.0;
    return;
  }
  const double j = dir_ * max_jerk_;
  const double dv = vel_sp_ - state_.v;
  t1_ = t1_min_time(state_.a, dv, j, max_accel_);
  t3_ = std::max(state_.a / j + t1_, 0.0);
  t2_ = t2_min_time(t1_, t3_, state_.a, dv, j);
}

double VelocitySmoothing::end_velocity() const {
  const double j = dir_ * plan_jerk_;
  const double a1 = init_.a + j * t1_;
  return init_.v + init_.a * t1_ + 0.5 * j * t1_ * t1_ + a1 * t2_ + a1 * t3_ - 0.5 * j * t3_ * t3_;
}

bool VelocitySmoothing::update_durations_given_total_time(double total_time, double limit_scale) {
  if (dir_ == 0) return true;
  plan_jerk_ = max_jerk_ * limit_scale;
  const double j = dir_ * plan_jerk_;
  const double dv = vel_sp_ - state_.v;
  t1_ = t1_given_time(total_time, state_.a, dv, j, max_accel_ * limit_scale);
  t3_ = std::max(state_.a / j + t1_, 0.0);
  t2_ = std::max(total_time - t1_ - t3_, 0.0);
  // Tolerances: synchronised axes may end a microsecond apart or a few um/s off.
  return t1_ + t3_ <= total_time + 1e-6 && std::abs(end_velocity() - vel_sp_) <= 1e-5 * (1.0 + std::abs(dv));
}

void VelocitySmoothing::time_synchronization(VelocitySmoothing* traj, int n) {
  int longest = 0;
  double desired = 0.0;
  for (int i = 0; i < n; ++i) {
    if (traj[i].total_time() > desired) {
      desired = traj[i].total_time();
      longest = i;
    }
  }
  if (desired <= kEps) return;
  const double dv_longest = std::abs(traj[longest].vel_sp_ - traj[longest].state_.v);
  for (int i = 0; i < n; ++i) {
    if (i == longest) continue;
    const double dv = std::abs(traj[i].vel_sp_ - traj[i].state_.v);
    const double scale = dv_longest > kEps ? std::clamp(dv / dv_longest, 1e-6, 1.0) : 1.0;
    const VelocitySmoothing before = traj[i];
    if (!traj[i].update_durations_given_total_time(desired, scale)) {
      traj[i] = before;
      traj[i].update_durations_given_total_time(desired, 1.0);
    }
  }
}

// ---- TrajectoryGenerator -----------------------------------------------------------------

TrajectoryGenerator::TrajectoryGenerator(const TrajectoryLimits& limits) : limits_(limits) {
  reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
}

void TrajectoryGenerator::reset(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                const Eigen::Vector3d& acceleration, double yaw) {
  for (int i = 0; i < 3; ++i) axes_[i].reset(acceleration[i], velocity[i], position[i]);
  update_constraints(0.0);
  yaw_ = yaw;
  sp_ = SetpointCmd{};
  sp_.position = position;
  sp_.yaw = yaw;
}

double TrajectoryGenerator::cruise_speed() const {
  const double want = sp_.max_speed > 0.0 ? sp_.max_speed : limits_.cruise;
  return std::min(want, limits_.vel_hor_max);
}

Eigen::Vector3d TrajectoryGenerator::target_position() const {
  if (!sp_.has_velocity) return sp_.position;
  // The master streams the target at >= 20 Hz; a silent one stops moving after kMaxExtrapolation
  // (the offboard failsafe takes over later).
  return sp_.position + sp_.velocity * std::min(sp_age_, kMaxExtrapolation);
}

double TrajectoryGenerator::max_xy_speed(const Eigen::Vector3d& pos_traj) const {
  // A single setpoint is always a stop (PX4's computeXYSpeedFromWaypoints with no next waypoint).
  const double d = (target_position() - pos_traj).head<2>().norm();
  return std::min(cruise_speed(), max_speed_from_distance(limits_.jerk, limits_.acc_hor, d, 0.0));
}

Eigen::Vector3d TrajectoryGenerator::velocity_target(const Eigen::Vector3d& pos_traj) const {
  const Eigen::Vector3d to_target = target_position() - pos_traj;
  const double dist = to_target.norm();
  const Eigen::Vector3d u = dist > kEps ? Eigen::Vector3d(to_target / dist) : Eigen::Vector3d::Zero();
  const bool up = to_target.z() > 0.0;
  const double z_vel = up ? limits_.vel_up : limits_.vel_down;
  const double z_acc = up ? limits_.acc_up : limits_.acc_down;
  const double xy_speed = max_xy_speed(pos_traj);
  const double z_speed =
      std::min(z_vel, max_speed_from_distance(limits_.jerk, z_acc, std::abs(to_target.z()), 0.0));
  Eigen::Vector3d v = u * std::hypot(xy_speed, z_speed);
  clamp_xy_norm(v, xy_speed);
  clamp_z_norm(v, z_speed);
  if (sp_.has_velocity) {
    // A moving target: its velocity plus the way to it, within the setpoint's speed limit.
    v += sp_.velocity;
    clamp_xy_norm(v, std::max(cruise_speed(), sp_.velocity.head<2>().norm()));
  }
  return v;
}

void TrajectoryGenerator::update_constraints(double vz_target) {
  for (int i = 0; i < 2; ++i) axes_[i].set_limits(limits_.jerk, limits_.acc_hor, limits_.vel_hor_max);
  if (vz_target > 0.0)
    axes_[2].set_limits(limits_.jerk, limits_.acc_up, limits_.vel_up);
  else
    axes_[2].set_limits(limits_.jerk, limits_.acc_down, limits_.vel_down);
}

TrajectorySample TrajectoryGenerator::update(double dt, const Eigen::Vector3d& vehicle_position) {
  // Let the trajectory wait (PX4 time stretch) for a vehicle that fell behind, e.g. in a gust.
  const Eigen::Vector2d drone_to_traj =
      Eigen::Vector2d(axes_[0].state().x, axes_[1].state().x) - vehicle_position.head<2>();
  const Eigen::Vector2d vel_traj(axes_[0].state().v, axes_[1].state().v);
  double stretch = 1.0 - std::clamp(drone_to_traj.norm() / limits_.xy_err_max, 0.0, 1.0);
  if (drone_to_traj.dot(vel_traj) < 0.0) stretch = 1.0;
  for (auto& ax : axes_) ax.update_traj(dt, stretch);
  sp_age_ += dt;

  const Eigen::Vector3d pos_traj(axes_[0].state().x, axes_[1].state().x, axes_[2].state().x);
  const Eigen::Vector3d v_target = velocity_target(pos_traj);
  update_constraints(v_target.z());
  for (int i = 0; i < 3; ++i) axes_[i].update_durations(v_target[i]);
  VelocitySmoothing::time_synchronization(axes_.data(), 3);

  const double max_step = limits_.yaw_rate * dt;
  yaw_ = wrap_pi(yaw_ + std::clamp(wrap_pi(sp_.yaw - yaw_), -max_step, max_step));
  return sample();
}

TrajectorySample TrajectoryGenerator::sample() const {
  TrajectorySample s;
  for (int i = 0; i < 3; ++i) {
    s.position[i] = axes_[i].state().x;
    s.velocity[i] = axes_[i].state().v;
    s.acceleration[i] = axes_[i].state().a;
    s.jerk[i] = axes_[i].jerk();
  }
  s.yaw = yaw_;
  return s;
}

}  // namespace detour::sim
