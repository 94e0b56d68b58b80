// PX4's auto-mode setpoint smoothing (FlightTaskAutoLineSmoothVel / PositionSmoothing): a
// jerk-, acceleration- and speed-limited trajectory toward the current position setpoint.
#pragma once

#include <Eigen/Core>

#include <array>

namespace detour::sim {

// One setpoint from the mission master: where to go and which way to face.
struct SetpointCmd {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // ENU target, m
  double yaw = 0.0;                                    // rad about +z
  bool has_velocity = false;                           // use `velocity` as feed-forward
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // the target is moving at this velocity, m/s
  double max_speed = 0.0;                              // horizontal speed limit; <= 0: MPC_XY_CRUISE
};

// A plain position setpoint: no feed-forward, at the cruise speed.
inline SetpointCmd position_setpoint(const Eigen::Vector3d& p, double yaw = 0.0) {
  SetpointCmd c;
  c.position = p;
  c.yaw = yaw;
  return c;
}

// The limits the generator obeys (PX4 names in comments; built by VehicleParams).
struct TrajectoryLimits {
  double jerk = 4.0;            // MPC_JERK_AUTO, m/s^3
  double acc_hor = 5.0;         // MPC_ACC_HOR, m/s^2
  double vel_hor_max = 12.0;    // MPC_XY_VEL_MAX, m/s: hard cap on any requested speed
  double cruise = 4.0;          // MPC_XY_CRUISE, m/s: horizontal speed when the setpoint gives none
  double vel_up = 3.0;          // MPC_Z_VEL_MAX_UP, m/s
  double vel_down = 1.0;        // MPC_Z_VEL_MAX_DN, m/s
  double acc_up = 4.0;          // MPC_ACC_UP_MAX, m/s^2
  double acc_down = 3.0;        // MPC_ACC_DOWN_MAX, m/s^2
  double yaw_rate = 0.785398;   // MPC_YAWRAUTO_MAX, rad/s
  double xy_err_max = 2.0;      // MPC_XY_ERR_MAX, m: trajectory waits for a vehicle this far behind
};

// Fastest speed from which a jerk- and acceleration-limited ramp still reaches `final_speed`
// within `distance` (PX4 math::trajectory::computeMaxSpeedFromDistance; conservative).
double max_speed_from_distance(double jerk, double accel, double distance, double final_speed);

// A 1-D jerk-limited velocity filter (PX4 VelocitySmoothing): from the current
// acceleration/velocity/position, the time-optimal profile jerk +j (T1), 0 (T2), -j (T3)
// that reaches a velocity setpoint with zero acceleration.
class VelocitySmoothing {
 public:
  struct State {
    double a = 0.0, v = 0.0, x = 0.0;
  };

  void reset(double a, double v, double x);
  void set_limits(double jerk, double accel, double vel);
  // Advances along the planned profile; time_stretch in [0, 1] slows the clock.
  void update_traj(double dt, double time_stretch = 1.0);
  // Plans the profile from the current state to `vel_setpoint` (clamped to the speed limit).
  void update_durations(double vel_setpoint);
  // Re-plans so that the profile lasts `total_time` (>= its own minimum), with the jerk and
  // acceleration limits scaled by `limit_scale` in (0, 1]; false when that profile does not
  // end on the setpoint.
  bool update_durations_given_total_time(double total_time, double limit_scale = 1.0);
  // Stretches every profile to the longest one. The others scale their jerk by their share of
  // the velocity change, so that axes starting in proportion keep the same profile shape and
  // the motion is a straight line; where that cannot work they keep the full jerk (as PX4).
  static void time_synchronization(VelocitySmoothing* traj, int n);

  const State& state() const { return state_; }
  double jerk() const { return jerk_now_; }
  double total_time() const { return t1_ + t2_ + t3_; }
  // Planned phases: rising (T1), constant (T2) and falling (T3) acceleration, and the jerk sign.
  std::array<double, 3> durations() const { return {t1_, t2_, t3_}; }
  int direction_sign() const { return dir_; }
  double max_accel() const { return max_accel_; }
  double max_vel() const { return max_vel_; }

 private:
  int direction() const;
  double t1_min_time(double a0, double dv, double j, double a_max) const;
  double t1_given_time(double total, double a0, double dv, double j, double a_max) const;
  double saturate_t1(double a0, double j, double t1, double a_max) const;
  double t2_min_time(double t1, double t3, double a0, double dv, double j) const;

  double end_velocity() const;

  double max_jerk_ = 4.0, max_accel_ = 5.0, max_vel_ = 12.0;
  double plan_jerk_ = 4.0;  // jerk magnitude of the current plan (scaled when synchronised)
  double vel_sp_ = 0.0;
  State state_, init_;
  double local_time_ = 0.0;
  double t1_ = 0.0, t2_ = 0.0, t3_ = 0.0;
  int dir_ = 0;
  double jerk_now_ = 0.0;
};

// The smoothed setpoint the position controller tracks.
struct TrajectorySample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

// Auto-mode trajectory toward one setpoint at a time. A new setpoint only changes the
// velocity target, so position, velocity and acceleration stay continuous.
class TrajectoryGenerator {
 public:
  explicit TrajectoryGenerator(const TrajectoryLimits& limits = {});

  // Restarts the trajectory at a vehicle state (spawn, or after a teleport).
  void reset(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
             const Eigen::Vector3d& acceleration, double yaw);
  void set_setpoint(const SetpointCmd& sp) {
    sp_ = sp;
    sp_age_ = 0.0;
  }
  const SetpointCmd& setpoint() const { return sp_; }
  // One control period; `vehicle_position` only slows the trajectory when the vehicle lags.
  TrajectorySample update(double dt, const Eigen::Vector3d& vehicle_position);
  TrajectorySample sample() const;
  const TrajectoryLimits& limits() const { return limits_; }

 private:
  // Where the setpoint is now: a moving target (has_velocity) moves on between two setpoints.
  Eigen::Vector3d target_position() const;
  double max_xy_speed(const Eigen::Vector3d& pos_traj) const;
  double cruise_speed() const;
  Eigen::Vector3d velocity_target(const Eigen::Vector3d& pos_traj) const;
  void update_constraints(double vz_target);

  TrajectoryLimits limits_;
  SetpointCmd sp_;
  double sp_age_ = 0.0;  // s since the setpoint arrived
  std::array<VelocitySmoothing, 3> axes_;
  double yaw_ = 0.0;
};

}  // namespace detour::sim
