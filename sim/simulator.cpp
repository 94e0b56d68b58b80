// The whole simulated flight (see simulator.hpp).
#include "sim/simulator.hpp"

#include <btBulletDynamicsCommon.h>

#include <cmath>

namespace detour::sim {

Simulator::Simulator(const SimOptions& sim, const WorldSpec& world, const VehicleParams& vehicle,
                     const CameraOptions& camera, const Eigen::Vector3d& start, double start_yaw)
    : opts_(sim), vehicle_params_(vehicle), start_(start), start_yaw_(start_yaw) {
  world_ = std::make_unique<World>(world);
  vehicle_ = std::make_unique<Vehicle>(world_->dynamics(), vehicle_params_, start_, start_yaw_);
  camera_ = std::make_unique<DepthCamera>(camera, *world_);
  dt_us_ = static_cast<int64_t>(std::llround(1e6 / opts_.physics_hz));
  dt_ = static_cast<double>(dt_us_) * 1e-6;
}

Simulator::~Simulator() {
  // The vehicle removes its body from the world: destroy it first.
  camera_.reset();
  vehicle_.reset();
  world_.reset();
}

void Simulator::set_setpoint(const SetpointCmd& sp) {
  vehicle_->set_setpoint(sp);
  last_setpoint_s_ = time_s();
  holding_ = false;
}

void Simulator::add_gust(const Eigen::Vector3d& force_n, double duration_s) {
  runtime_gusts_.push_back({time_s() + duration_s, force_n});
}

void Simulator::reset() {
  vehicle_.reset();
  vehicle_ = std::make_unique<Vehicle>(world_->dynamics(), vehicle_params_, start_, start_yaw_);
  collision_.reset();
  runtime_gusts_.clear();
  last_setpoint_s_ = -1.0;
  holding_ = true;
  ready_ = false;
  stable_since_s_ = -1.0;
}

Eigen::Vector3d Simulator::gust_force(double t) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& g : opts_.gusts) {
    if (t < g.start_s || t >= g.start_s + g.duration_s) continue;
    if (g.force_n.size() == 3) f += Eigen::Vector3d(g.force_n[0], g.force_n[1], g.force_n[2]);
    else f += vehicle_params_.drag_n_per_mps * Eigen::Vector3d(g.wind_mps[0], g.wind_mps[1], g.wind_mps[2]);
  }
  for (const auto& g : runtime_gusts_)
    if (t < g.until_s) f += g.force;
  return f;
}

void Simulator::step() {
  const double t = time_s();
  // PX4's offboard-loss failsafe: a setpoint stream silent for too long -> loiter where it is.
  if (!holding_ && last_setpoint_s_ >= 0 && t - last_setpoint_s_ > opts_.stale_setpoint_s) {
    vehicle_->hold();
    holding_ = true;
  }
  wind_force_ = gust_force(t);
  vehicle_->pre_step(dt_, wind_force_);
  world_->dynamics().stepSimulation(static_cast<btScalar>(dt_), 0);
  ++steps_;
  check_collision();
  if (!ready_) {
    if (vehicle_->stable()) {
      if (stable_since_s_ < 0) stable_since_s_ = time_s();
      if (time_s() - stable_since_s_ >= opts_.ready_stable_s) ready_ = true;
    } else {
      stable_since_s_ = -1.0;
    }
  }
}

void Simulator::check_collision() {
  if (collision_) return;  // the first contact is what counts
  btDispatcher* d = world_->dynamics().getDispatcher();
  const btCollisionObject* me = vehicle_->body();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const btCollisionObject* a = m->getBody0();
    const btCollisionObject* b = m->getBody1();
    if (a != me && b != me) continue;
    const btCollisionObject* other = a == me ? b : a;
    if (world_->index_of(other) < 0) continue;  // the ground is not an obstacle
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const btManifoldPoint& p = m->getContactPoint(k);
      if (p.getDistance() > 0.0) continue;
      const btVector3& w = a == me ? p.getPositionWorldOnB() : p.getPositionWorldOnA();
      collision_ = Collision{time_s(), Eigen::Vector3d(w.x(), w.y(), w.z()), world_->name_of(other)};
      return;
    }
  }
}

void Simulator::render(DepthFrame* frame) {
  VehicleState s = vehicle_->state();
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  world_from_body.linear() = s.orientation.toRotationMatrix();
  world_from_body.translation() = s.position;
  camera_->render(world_from_body, frame);
  next_frame_s_ += camera_->period_s();
  if (next_frame_s_ < time_s()) next_frame_s_ = time_s() + camera_->period_s();
}

}  // namespace detour::sim
