// The simulated multicopter: a Bullet rigid body driven by thrust and torques, flown by a
// PX4-like auto mode (trajectory smoothing → position controller → attitude → rate loop).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "sim/position_control.hpp"
#include "sim/trajectory.hpp"

class btBoxShape;
class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btDiscreteDynamicsWorld;
class btRigidBody;
class btSequentialImpulseConstraintSolver;

namespace detour::sim {

// Section `vehicle` (config/vehicle.yaml). PX4 parameters keep their PX4 names (as keys; the
// fields are the same names in lower case) and PX4's units (degrees for angles).
struct VehicleParams {
  // Airframe (ours, roughly a 3DR Iris).
  double mass_kg = 1.5;                            // rigid body mass
  std::vector<double> size_m = {0.5, 0.5, 0.2};    // collision box x, y, z (also sets inertia)
  double drag_n_per_mps = 0.2;                     // linear drag: F = -drag * v
  double motor_tau_s = 0.05;                       // first-order lag of the collective thrust
  double attitude_tau_s = 0.1;                     // roll/pitch attitude response time constant
  double yaw_tau_s = 0.3;                          // yaw attitude response time constant
  double rate_tau_s = 0.02;                        // body-rate loop time constant
  double rate_max_dps = 220.0;                     // body-rate limit (MC_ROLLRATE_MAX)
  // PX4 auto-mode trajectory (the paper's values where it gives them).
  double mpc_xy_cruise = 4.0;      // m/s
  double mpc_xy_vel_max = 12.0;    // m/s
  double mpc_acc_hor = 5.0;        // m/s^2
  double mpc_jerk_auto = 4.0;      // m/s^3
  double mpc_z_vel_max_up = 3.0;   // m/s
  double mpc_z_vel_max_dn = 1.0;   // m/s
  double mpc_acc_up_max = 4.0;     // m/s^2
  double mpc_acc_down_max = 3.0;   // m/s^2
  double mpc_yawrauto_max = 45.0;  // deg/s
  double mpc_xy_err_max = 2.0;     // m
  // PX4 position controller.
  double mpc_xy_p = 0.95;
  double mpc_xy_vel_p_acc = 1.8;
  double mpc_xy_vel_i_acc = 0.4;
  double mpc_xy_vel_d_acc = 0.2;
  double mpc_z_p = 1.0;
  double mpc_z_vel_p_acc = 4.0;
  double mpc_z_vel_i_acc = 2.0;
  double mpc_z_vel_d_acc = 0.0;
  double mpc_tiltmax_air = 45.0;   // deg
  double mpc_thr_hover = 0.5;      // normalised thrust that hovers (sets the maximum thrust)
  double mpc_thr_min = 0.12;
  double mpc_thr_max = 1.0;
  double mpc_thr_xy_marg = 0.3;

  template <class V>
  void visit(V& v) {
    v.param("mass_kg", mass_kg, 0.05, 100.0, "kg", "rigid body mass");
    v.vec("size_m", size_m, 3, 3, 0.01, 10.0, "m", "collision box edge lengths [x, y, z]; sets the inertia");
    v.param("drag_n_per_mps", drag_n_per_mps, 0.0, 100.0, "N/(m/s)", "linear air drag F = -drag * v");
    v.param("motor_tau_s", motor_tau_s, 0.0, 1.0, "s", "first-order lag of the collective thrust (0: none)");
    v.param("attitude_tau_s", attitude_tau_s, 0.01, 2.0, "s", "roll/pitch attitude response time constant");
    v.param("yaw_tau_s", yaw_tau_s, 0.01, 5.0, "s", "yaw attitude response time constant");
    v.param("rate_tau_s", rate_tau_s, 0.004, 0.5, "s", "body-rate loop time constant (>= 4 physics steps)");
    v.param("rate_max_dps", rate_max_dps, 10.0, 2000.0, "deg/s", "body-rate limit (PX4 MC_ROLLRATE_MAX)");
    v.param("MPC_XY_CRUISE", mpc_xy_cruise, 0.1, 30.0, "m/s", "horizontal cruise speed in auto mode");
    v.param("MPC_XY_VEL_MAX", mpc_xy_vel_max, 0.1, 30.0, "m/s", "maximum horizontal speed");
    v.param("MPC_ACC_HOR", mpc_acc_hor, 0.1, 20.0, "m/s^2", "horizontal acceleration limit in auto mode");
    v.param("MPC_JERK_AUTO", mpc_jerk_auto, 0.1, 80.0, "m/s^3", "jerk limit in auto mode");
    v.param("MPC_Z_VEL_MAX_UP", mpc_z_vel_max_up, 0.1, 10.0, "m/s", "maximum climb rate");
    v.param("MPC_Z_VEL_MAX_DN", mpc_z_vel_max_dn, 0.1, 10.0, "m/s", "maximum descent rate");
    v.param("MPC_ACC_UP_MAX", mpc_acc_up_max, 0.1, 15.0, "m/s^2", "upward acceleration limit");
    v.param("MPC_ACC_DOWN_MAX", mpc_acc_down_max, 0.1, 15.0, "m/s^2", "downward acceleration limit");
    v.param("MPC_YAWRAUTO_MAX", mpc_yawrauto_max, 1.0, 360.0, "deg/s", "yaw rate limit in auto mode");
    v.param("MPC_XY_ERR_MAX", mpc_xy_err_max, 0.1, 10.0, "m",
            "trajectory stops advancing when the vehicle lags this far behind");
    v.param("MPC_XY_P", mpc_xy_p, 0.0, 5.0, "1/s", "horizontal position gain");
    v.param("MPC_XY_VEL_P_ACC", mpc_xy_vel_p_acc, 0.1, 10.0, "1/s", "horizontal velocity P gain");
    v.param("MPC_XY_VEL_I_ACC", mpc_xy_vel_i_acc, 0.0, 10.0, "1/s^2", "horizontal velocity I gain");
    v.param("MPC_XY_VEL_D_ACC", mpc_xy_vel_d_acc, 0.0, 2.0, "-", "horizontal velocity D gain");
    v.param("MPC_Z_P", mpc_z_p, 0.0, 5.0, "1/s", "vertical position gain");
    v.param("MPC_Z_VEL_P_ACC", mpc_z_vel_p_acc, 0.1, 20.0, "1/s", "vertical velocity P gain");
    v.param("MPC_Z_VEL_I_ACC", mpc_z_vel_i_acc, 0.0, 10.0, "1/s^2", "vertical velocity I gain");
    v.param("MPC_Z_VEL_D_ACC", mpc_z_vel_d_acc, 0.0, 2.0, "-", "vertical velocity D gain");
    v.param("MPC_TILTMAX_AIR", mpc_tiltmax_air, 1.0, 89.0, "deg", "maximum tilt");
    v.param("MPC_THR_HOVER", mpc_thr_hover, 0.1, 0.8, "-", "hover thrust; maximum thrust = m g / this");
    v.param("MPC_THR_MIN", mpc_thr_min, 0.0, 0.5, "-", "minimum collective thrust");
    v.param("MPC_THR_MAX", mpc_thr_max, 0.1, 1.0, "-", "maximum collective thrust");
    v.param("MPC_THR_XY_MARG", mpc_thr_xy_marg, 0.0, 0.5, "-", "thrust kept for horizontal control");
  }
  std::string check() const;

  TrajectoryLimits trajectory_limits() const;
  PositionControlGains control_gains() const;
};

// Ground truth published as VEHICLE_STATE.
struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // centre of mass, ENU, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();      // over the last physics step, m/s^2
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body (FLU) to world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world frame, rad/s
  double yaw = 0.0;                                            // rad
};

class Vehicle {
 public:
  // Adds the body to `world` (which must outlive the vehicle), hovering at `start`.
  // Throws config::Error when `p` breaks its declared ranges or check().
  Vehicle(btDiscreteDynamicsWorld& world, const VehicleParams& p, const Eigen::Vector3d& start, double yaw);
  ~Vehicle();
  Vehicle(const Vehicle&) = delete;
  Vehicle& operator=(const Vehicle&) = delete;

  // A new target; the trajectory continues smoothly from where it is. A setpoint with a
  // non-finite field is refused (false) and the previous one stays.
  bool set_setpoint(const SetpointCmd& sp);
  // Failsafe: stop and hold the current position and heading.
  void hold();
  // Call before every world.stepSimulation(dt, 0): runs trajectory, controller and motors and
  // applies thrust, drag, `external_force_world` (gusts) and torques for this step.
  void pre_step(double dt, const Eigen::Vector3d& external_force_world);

  VehicleState state() const;
  btRigidBody* body() { return body_.get(); }
  const btRigidBody* body() const { return body_.get(); }
  // At rest and level (|v| < 0.1 m/s, tilt < 5 deg): ready for a mission to start.
  bool stable() const;

  // Introspection for tests, logging and plots.
  const TrajectorySample& trajectory() const { return traj_sample_; }
  const ControlOutput& control() const { return control_; }
  const SetpointCmd& setpoint() const { return generator_.setpoint(); }
  double thrust_n() const { return thrust_n_; }
  const VehicleParams& params() const { return p_; }

 private:
  Eigen::Vector3d body_torque(const Eigen::Quaterniond& q, const Eigen::Vector3d& w_body) const;

  btDiscreteDynamicsWorld& world_;
  VehicleParams p_;
  std::unique_ptr<btBoxShape> shape_;
  std::unique_ptr<btRigidBody> body_;
  Eigen::Vector3d inertia_ = Eigen::Vector3d::Ones();
  TrajectoryGenerator generator_;
  PositionControl controller_;
  TrajectorySample traj_sample_;
  ControlOutput control_;
  double max_thrust_n_ = 0.0;
  double thrust_n_ = 0.0;
  Eigen::Vector3d vel_before_step_ = Eigen::Vector3d::Zero();
  double last_dt_ = 0.0;
};

// A minimal Bullet world (gravity -9.81 z, optional ground plane z = 0) for tests and
// benchmarks of the vehicle alone; the simulator builds its own in sim/world.hpp.
class StandaloneWorld {
 public:
  explicit StandaloneWorld(bool ground = true);
  ~StandaloneWorld();
  StandaloneWorld(const StandaloneWorld&) = delete;
  StandaloneWorld& operator=(const StandaloneWorld&) = delete;
  btDiscreteDynamicsWorld& world() { return *world_; }
  // vehicle.pre_step + stepSimulation(dt, 0), as the simulator does it.
  void step(Vehicle& vehicle, double dt, const Eigen::Vector3d& external_force = Eigen::Vector3d::Zero());

 private:
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btCollisionShape> ground_shape_;
  std::unique_ptr<btRigidBody> ground_;
};

// ---- Standard manoeuvres: the paper's figures, checked by vehicle_test and vehicle_bench ----

struct BrakingResult {
  double speed_mps = 0.0;     // speed when the stop was commanded
  double distance_m = 0.0;    // furthest travel past the stop point, along the flight direction
  double duration_s = 0.0;    // from the stop command until the speed first fell below 0.1 m/s
  bool reached_speed = false; // cruise speed was reached before the stop
};
// Cruise along +x at `speed` (MPC_XY_CRUISE = speed), then replace the setpoint by "stop here".
BrakingResult measure_braking(VehicleParams p, double speed, double dt);

// Largest distance from the spawn point while hovering for `duration_s`.
double measure_hover_error(const VehicleParams& p, double duration_s, double dt);

struct StepResult {
  double overshoot_m = 0.0;    // furthest travel beyond the target along the step
  double settle_s = 0.0;       // time after which the error stays below `tolerance_m`; -1: never
  double final_error_m = 0.0;  // error at the end of the run
};
// From hover, a setpoint `step` away; run for `duration_s`.
StepResult measure_step(const VehicleParams& p, const Eigen::Vector3d& step, double dt, double duration_s,
                        double tolerance_m = 0.2);

}  // namespace detour::sim
