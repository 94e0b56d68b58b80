// Multicopter rigid body in Bullet: PX4-like trajectory + position control, then an attitude
// and body-rate loop that turn the attitude setpoint into torques, and a lagged thrust.
#include "sim/vehicle.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "components/core/config.hpp"

namespace detour::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kStableSpeed = 0.1;   // m/s
constexpr double kStableTilt = 5.0 * kDegToRad;
constexpr double kStableRate = 0.1;    // rad/s

Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}

double yaw_of(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

std::string VehicleParams::check() const {
  if (mpc_xy_cruise > mpc_xy_vel_max) return "MPC_XY_CRUISE must not exceed MPC_XY_VEL_MAX";
  if (!(mpc_thr_min < mpc_thr_hover && mpc_thr_hover < mpc_thr_max))
    return "need MPC_THR_MIN < MPC_THR_HOVER < MPC_THR_MAX";
  // The attitude loops assume the rate loop settles well within their own time constant.
  if (rate_tau_s * 2.0 > attitude_tau_s || rate_tau_s * 2.0 > yaw_tau_s)
    return "rate_tau_s must be at most half of attitude_tau_s and yaw_tau_s";
  return "";
}

TrajectoryLimits VehicleParams::trajectory_limits() const {
  TrajectoryLimits l;
  l.jerk = mpc_jerk_auto;
  l.acc_hor = mpc_acc_hor;
  l.vel_hor_max = mpc_xy_vel_max;
  l.cruise = mpc_xy_cruise;
  l.vel_up = mpc_z_vel_max_up;
  l.vel_down = mpc_z_vel_max_dn;
  l.acc_up = mpc_acc_up_max;
  l.acc_down = mpc_acc_down_max;
  l.yaw_rate = mpc_yawrauto_max * kDegToRad;
  l.xy_err_max = mpc_xy_err_max;
  return l;
}

PositionControlGains VehicleParams::control_gains() const {
  PositionControlGains g;
  g.pos_p = {mpc_xy_p, mpc_xy_p, mpc_z_p};
  g.vel_p = {mpc_xy_vel_p_acc, mpc_xy_vel_p_acc, mpc_z_vel_p_acc};
  g.vel_i = {mpc_xy_vel_i_acc, mpc_xy_vel_i_acc, mpc_z_vel_i_acc};
  g.vel_d = {mpc_xy_vel_d_acc, mpc_xy_vel_d_acc, mpc_z_vel_d_acc};
  g.vel_max_xy = mpc_xy_vel_max;
  g.vel_max_up = mpc_z_vel_max_up;
  g.vel_max_down = mpc_z_vel_max_dn;
  g.thr_hover = mpc_thr_hover;
  g.thr_min = mpc_thr_min;
  g.thr_max = mpc_thr_max;
  g.thr_xy_margin = mpc_thr_xy_marg;
  g.tilt_max = mpc_tiltmax_air * kDegToRad;
  return g;
}

Vehicle::Vehicle(btDiscreteDynamicsWorld& world, const VehicleParams& p, const Eigen::Vector3d& start,
                 double yaw)
    : world_(world), p_(p), generator_(p.trajectory_limits()), controller_(p.control_gains()) {
  config::validate(p_, "vehicle");
  shape_ = std::make_unique<btBoxShape>(
      btVector3(btScalar(p_.size_m[0] / 2), btScalar(p_.size_m[1] / 2), btScalar(p_.size_m[2] / 2)));
  btVector3 inertia(0, 0, 0);
  shape_->calculateLocalInertia(btScalar(p_.mass_kg), inertia);
  inertia_ = to_eigen(inertia);

  btTransform start_tf;
  start_tf.setIdentity();
  start_tf.setOrigin(to_bt(start));
  start_tf.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(yaw)));
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(p_.mass_kg), nullptr, shape_.get(), inertia);
  info.m_startWorldTransform = start_tf;
  info.m_restitution = 0;  // touching the ground must never bounce
  info.m_friction = btScalar(0.8);
  info.m_linearDamping = 0;  // drag is applied explicitly, in SI units
  info.m_angularDamping = 0;
  body_ = std::make_unique<btRigidBody>(info);
  body_->setActivationState(DISABLE_DEACTIVATION);
  // Swept-sphere CCD so a fast vehicle cannot tunnel through thin walls in one step.
  const double min_edge = std::min({p_.size_m[0], p_.size_m[1], p_.size_m[2]});
  body_->setCcdMotionThreshold(btScalar(min_edge / 2));
  body_->setCcdSweptSphereRadius(btScalar(min_edge / 2));
  world_.addRigidBody(body_.get());

  max_thrust_n_ = p_.mass_kg * PositionControl::kGravity / p_.mpc_thr_hover;
  thrust_n_ = p_.mass_kg * PositionControl::kGravity;  // spawned hovering
  generator_.reset(start, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), yaw);
  traj_sample_ = generator_.sample();
}

Vehicle::~Vehicle() { world_.removeRigidBody(body_.get()); }

bool Vehicle::set_setpoint(const SetpointCmd& sp) {
  const bool finite = sp.position.allFinite() && std::isfinite(sp.yaw) && std::isfinite(sp.max_speed) &&
                      (!sp.has_velocity || sp.velocity.allFinite());
  if (!finite) return false;
  generator_.set_setpoint(sp);
  return true;
}

void Vehicle::hold() {
  SetpointCmd sp;
  sp.position = state().position;
  sp.yaw = traj_sample_.yaw;
  generator_.set_setpoint(sp);
}

VehicleState Vehicle::state() const {
  VehicleState s;
  const btTransform& tf = body_->getCenterOfMassTransform();
  s.position = to_eigen(tf.getOrigin());
  const btQuaternion q = tf.getRotation();
  s.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.velocity = to_eigen(body_->getLinearVelocity());
  s.angular_velocity = to_eigen(body_->getAngularVelocity());
  if (last_dt_ > 0.0) s.acceleration = (s.velocity - vel_before_step_) / last_dt_;
  s.yaw = yaw_of(s.orientation);
  return s;
}

bool Vehicle::stable() const {
  const VehicleState s = state();
  const double tilt = std::acos(std::clamp(s.orientation.toRotationMatrix()(2, 2), -1.0, 1.0));
  return s.velocity.norm() < kStableSpeed && tilt < kStableTilt && s.angular_velocity.norm() < kStableRate;
}

Eigen::Vector3d Vehicle::body_torque(const Eigen::Quaterniond& q, const Eigen::Vector3d& w_body) const {
  // Attitude error as a body-frame rotation vector, taking the short way round.
  Eigen::Quaterniond q_err = q.conjugate() * control_.attitude;
  if (q_err.w() < 0.0) q_err.coeffs() = -q_err.coeffs();
  const double vec_norm = q_err.vec().norm();
  const Eigen::Vector3d err =
      vec_norm > 1e-12 ? Eigen::Vector3d(q_err.vec() / vec_norm * 2.0 * std::atan2(vec_norm, q_err.w()))
                       : Eigen::Vector3d::Zero();
  const double rate_max = p_.rate_max_dps * kDegToRad;
  Eigen::Vector3d rate_sp(err.x() / p_.attitude_tau_s, err.y() / p_.attitude_tau_s, err.z() / p_.yaw_tau_s);
  rate_sp = rate_sp.cwiseMax(-rate_max).cwiseMin(rate_max);
  // Rate loop with gyroscopic compensation (Bullet integrates the gyroscopic term itself).
  const Eigen::Vector3d iw = inertia_.cwiseProduct(w_body);
  return inertia_.cwiseProduct(rate_sp - w_body) / p_.rate_tau_s + w_body.cross(iw);
}

void Vehicle::pre_step(double dt, const Eigen::Vector3d& external_force_world) {
  const VehicleState s = state();
  traj_sample_ = generator_.update(dt, s.position);
  const ControlSetpoint csp{traj_sample_.position, traj_sample_.velocity, traj_sample_.acceleration,
                            traj_sample_.yaw};
  control_ = controller_.update(dt, csp, s.position, s.velocity, s.acceleration);

  const double thrust_cmd = control_.collective * max_thrust_n_;
  const double alpha = p_.motor_tau_s > 0.0 ? 1.0 - std::exp(-dt / p_.motor_tau_s) : 1.0;
  thrust_n_ += (thrust_cmd - thrust_n_) * alpha;

  const Eigen::Matrix3d r = s.orientation.toRotationMatrix();
  const Eigen::Vector3d force =
      r.col(2) * thrust_n_ - p_.drag_n_per_mps * s.velocity + external_force_world;
  const Eigen::Vector3d w_body = r.transpose() * s.angular_velocity;
  const Eigen::Vector3d torque = r * body_torque(s.orientation, w_body);
  body_->applyCentralForce(to_bt(force));
  body_->applyTorque(to_bt(torque));

  vel_before_step_ = s.velocity;
  last_dt_ = dt;
}

}  // namespace detour::sim

namespace detour::sim {

StandaloneWorld::StandaloneWorld(bool ground)
    : config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
      world_(std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                       config_.get())) {
  world_->setGravity(btVector3(0, 0, btScalar(-PositionControl::kGravity)));
  if (ground) {
    ground_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, ground_shape_.get());
    info.m_friction = 1;
    ground_ = std::make_unique<btRigidBody>(info);
    world_->addRigidBody(ground_.get());
  }
}

StandaloneWorld::~StandaloneWorld() {
  if (ground_) world_->removeRigidBody(ground_.get());
}

void StandaloneWorld::step(Vehicle& vehicle, double dt, const Eigen::Vector3d& external_force) {
  vehicle.pre_step(dt, external_force);
  world_->stepSimulation(btScalar(dt), 0);
}

BrakingResult measure_braking(VehicleParams p, double speed, double dt) {
  p.mpc_xy_cruise = speed;
  p.mpc_xy_vel_max = std::max(p.mpc_xy_vel_max, speed);
  StandaloneWorld w;
  const Eigen::Vector3d start(0, 0, 5);
  Vehicle v(w.world(), p, start, 0.0);
  SetpointCmd far;
  far.position = start + Eigen::Vector3d(1000, 0, 0);
  v.set_setpoint(far);
  BrakingResult r;
  r.speed_mps = speed;
  // Cruise until the speed has been steady for a second (or give up after 30 s).
  double steady_s = 0.0;
  for (double t = 0; t < 30.0 && steady_s < 1.0; t += dt) {
    w.step(v, dt);
    steady_s = std::abs(v.state().velocity.x() - speed) < 0.05 ? steady_s + dt : 0.0;
  }
  r.reached_speed = steady_s >= 1.0;
  const VehicleState at_stop = v.state();
  r.speed_mps = at_stop.velocity.head<2>().norm();
  const Eigen::Vector3d dir = at_stop.velocity.normalized();
  SetpointCmd stop;
  stop.position = at_stop.position;
  v.set_setpoint(stop);
  bool stopped = false;
  for (double t = 0; t < 15.0; t += dt) {
    w.step(v, dt);
    const VehicleState s = v.state();
    r.distance_m = std::max(r.distance_m, (s.position - at_stop.position).dot(dir));
    if (!stopped && s.velocity.dot(dir) < 0.1) {
      stopped = true;
      r.duration_s = t + dt;
    }
  }
  return r;
}

double measure_hover_error(const VehicleParams& p, double duration_s, double dt) {
  StandaloneWorld w;
  const Eigen::Vector3d start(0, 0, 5);
  Vehicle v(w.world(), p, start, 0.0);
  double err = 0.0;
  for (double t = 0; t < duration_s; t += dt) {
    w.step(v, dt);
    err = std::max(err, (v.state().position - start).norm());
  }
  return err;
}

StepResult measure_step(const VehicleParams& p, const Eigen::Vector3d& step, double dt, double duration_s,
                        double tolerance_m) {
  StandaloneWorld w;
  const Eigen::Vector3d start(0, 0, 5);
  Vehicle v(w.world(), p, start, 0.0);
  SetpointCmd sp;
  sp.position = start + step;
  v.set_setpoint(sp);
  const Eigen::Vector3d dir = step.normalized();
  StepResult r;
  double last_outside = 0.0;
  double t = 0.0;
  for (; t < duration_s; t += dt) {
    w.step(v, dt);
    const Eigen::Vector3d err = v.state().position - sp.position;
    r.overshoot_m = std::max(r.overshoot_m, err.dot(dir));
    if (err.norm() >= tolerance_m) last_outside = t + dt;
    r.final_error_m = err.norm();
  }
  r.settle_s = r.final_error_m < tolerance_m ? last_outside : -1.0;
  return r;
}

}  // namespace detour::sim
