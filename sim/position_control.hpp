// PX4's multicopter position controller (mc_pos_control PositionControl): position P →
// velocity PID → acceleration → collective thrust vector and attitude setpoint.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace detour::sim {

// Gains and limits (PX4 names in comments; built by VehicleParams). Thrust is normalised:
// 1 = full thrust, `thr_hover` holds the vehicle against gravity.
struct PositionControlGains {
  Eigen::Vector3d pos_p{0.95, 0.95, 1.0};  // MPC_XY_P, MPC_Z_P, 1/s
  Eigen::Vector3d vel_p{1.8, 1.8, 4.0};    // MPC_XY_VEL_P_ACC, MPC_Z_VEL_P_ACC, 1/s
  Eigen::Vector3d vel_i{0.4, 0.4, 2.0};    // MPC_XY_VEL_I_ACC, MPC_Z_VEL_I_ACC, 1/s^2
  Eigen::Vector3d vel_d{0.2, 0.2, 0.0};    // MPC_XY_VEL_D_ACC, MPC_Z_VEL_D_ACC, s^0
  double vel_max_xy = 12.0;                // MPC_XY_VEL_MAX, m/s
  double vel_max_up = 3.0;                 // MPC_Z_VEL_MAX_UP, m/s
  double vel_max_down = 1.0;               // MPC_Z_VEL_MAX_DN, m/s
  double thr_hover = 0.5;                  // MPC_THR_HOVER
  double thr_min = 0.12;                   // MPC_THR_MIN
  double thr_max = 1.0;                    // MPC_THR_MAX
  double thr_xy_margin = 0.3;              // MPC_THR_XY_MARG
  double tilt_max = 0.785398;              // MPC_TILTMAX_AIR, rad
};

// What the controller tracks: the smoothed trajectory sample.
struct ControlSetpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // feed-forward
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // feed-forward
  double yaw = 0.0;
};

struct ControlOutput {
  Eigen::Vector3d thrust = Eigen::Vector3d::Zero();  // normalised thrust vector, world frame
  double collective = 0.0;                           // |thrust| along the body z axis
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body z along thrust, nose at yaw
  Eigen::Vector3d velocity_sp = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_sp = Eigen::Vector3d::Zero();
};

class PositionControl {
 public:
  static constexpr double kGravity = 9.81;

  explicit PositionControl(const PositionControlGains& gains = {}) : g_(gains) {}
  void reset() { vel_int_.setZero(); }
  // One control period from the measured position, velocity and acceleration (ENU).
  ControlOutput update(double dt, const ControlSetpoint& sp, const Eigen::Vector3d& pos,
                       const Eigen::Vector3d& vel, const Eigen::Vector3d& acc);
  const Eigen::Vector3d& integral() const { return vel_int_; }

 private:
  PositionControlGains g_;
  Eigen::Vector3d vel_int_ = Eigen::Vector3d::Zero();
};

// Tilts `body_z` back toward +z so that it is at most `max_angle` from vertical.
Eigen::Vector3d limit_tilt(const Eigen::Vector3d& body_z, double max_angle);
// The attitude whose body z axis is `body_z` and whose nose points at `yaw` (PX4 bodyzToAttitude).
Eigen::Quaterniond bodyz_to_attitude(Eigen::Vector3d body_z, double yaw);
// v0 + v1 limited to `max` norm, giving up v1 first (PX4 ControlMath::constrainXY).
Eigen::Vector2d constrain_xy(const Eigen::Vector2d& v0, const Eigen::Vector2d& v1, double max);

}  // namespace detour::sim
