// The master node (master_node.hpp): the Master on the bus.
#include "planner/master/master_node.hpp"

#include <cmath>

#include <detour/camera_trigger_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/setpoint_t.hpp>

#include "components/grid_msg.hpp"
#include "components/vec_msg.hpp"
#include "sim/vehicle.hpp"

namespace detour {

MasterNode::MasterNode(NodeHost& host, MasterOptions opts, Mission mission)
    : host_(host), opts_(std::move(opts)), mission_(std::move(mission)) {
  master_ = std::make_unique<Master>(opts_, mission_);
  Bus& bus = host_.bus();
  bus.subscribe<vehicle_state_t>(channel::kVehicleState, [this](const vehicle_state_t& m) { on_vehicle(m); });
  bus.subscribe<occupancy_grid_t>(channel::kLocalMap, [this](const occupancy_grid_t& m) {
    if (!grid_problem(m).empty()) {
      host_.set_counter("bad_maps", ++bad_maps_);
      return;
    }
    master_->on_local_map(to_grid(m), host_.clock().now_s(), m.utime * 1e-6);
  });
  bus.subscribe<path_t>(channel::kSafePath, [this](const path_t& m) { on_path(m); });
  bus.subscribe<run_event_t>(channel::kRunEvent, [this](const run_event_t& e) { on_run_event(e); });
  host_.loop().every(1.0 / kRateHz, [this] { tick(); });
  host_.loop().every(1.0, [this] { publish_mission(); });
  host_.set_state(NodeState::kReady);
}

MasterOptions MasterNode::run_options(const config::Document& d) {
  MasterOptions o = config::load<MasterOptions>(d, "master");
  const sim::VehicleParams defaults;
  const config::Section v = d.section("vehicle");
  auto value = [&](const char* key, double fallback) { return v.has(key) ? v.child(key).node().as<double>() : fallback; };
  o.brake_accel = value("MPC_ACC_HOR", defaults.mpc_acc_hor);
  o.brake_jerk = value("MPC_JERK_AUTO", defaults.mpc_jerk_auto);
  return o;
}

void MasterNode::on_vehicle(const vehicle_state_t& m) {
  VehicleIn v;
  v.t = m.utime * 1e-6;
  v.position = from_array(m.position);
  v.velocity = from_array(m.velocity);
  v.acceleration = from_array(m.acceleration);
  v.yaw = m.yaw;
  if (!v.position.allFinite() || !v.velocity.allFinite()) return;
  if (!v.acceleration.allFinite()) v.acceleration.setZero();
  master_->on_vehicle(v);
}

void MasterNode::on_path(const path_t& m) {
  PathMsg p;
  p.request_id = m.request_id;
  p.plan_id = m.plan_id;
  p.length = m.length;
  p.status = m.status;
  for (const auto& q : m.points) {
    Eigen::Vector2d pt(q[0], q[1]);
    if (!pt.allFinite()) return;
    p.points.push_back(pt);
  }
  master_->on_path(p);
}

void MasterNode::on_run_event(const run_event_t& e) {
  // The supervisor found the mapper dead or respawned it (EVENT_FAULT, component mapper; both come
  // before the successor exists): wait for the successor's recovered map.
  if (e.event == run_event_t::EVENT_FAULT && e.component == "mapper" && started_) {
    master_->on_mapper_restarted(e.utime * 1e-6);
    host_.set_counter("mapper_restarts", ++mapper_restarts_);
  }
  if (e.event == run_event_t::EVENT_START_MISSION && !started_ && host_.clock().valid()) {
    // Ids from sim milliseconds: above any id a predecessor (killed, respawned) has used.
    master_->set_first_request_id(host_.clock().now_us() / 1000 + 1);
    // The supervisor repeats the start as "resume" while the master idles (a lost start or a
    // respawned master): fly on from where the drone is rather than from the first waypoint.
    if (e.detail == "resume") master_->resume(host_.clock().now_s());
    else master_->start(host_.clock().now_s());
    started_ = true;
    host_.set_counter("resumed", e.detail == "resume" ? 1 : 0);
  }
}

void MasterNode::tick() {
  const double t = host_.clock().now_s();
  Master::Output out = master_->step(t);
  host_.add_progress();  // steps of the mission logic: each streams a setpoint once the mission runs
  const int64_t now = host_.clock().now_us();
  if (out.setpoint) {
    setpoint_t sp{};
    sp.utime = now;
    to_array(out.setpoint->position, sp.position);
    sp.yaw = out.setpoint->yaw;
    sp.max_speed = out.setpoint->max_speed;
    sp.has_velocity = out.setpoint->has_velocity;
    to_array(out.setpoint->velocity, sp.velocity);
    host_.bus().publish(channel::kSetpoint, sp);
  }
  for (const auto& r : out.plan_requests) {
    plan_request_t m{};
    m.utime = now;
    m.request_id = r.request_id;
    m.active = r.active;
    m.escalation = static_cast<int8_t>(r.escalation);
    to_array(r.start, m.start);
    to_array(r.target, m.target);
    host_.bus().publish(channel::kPlanRequest, m);
  }
  for (const auto& tr : out.triggers) {
    camera_trigger_t m{};
    m.utime = now;
    m.index = tr.index;
    to_array(tr.planned, m.planned);
    to_array(tr.actual, m.actual);
    m.reflown = tr.reflown;
    host_.bus().publish(channel::kCameraTrigger, m);
    host_.set_counter("photos", ++photos_);
  }
  // Status at 10 Hz, and at once on every change.
  if (out.status_changed || ++ticks_ % 3 == 0) {
    master_status_t s{};
    s.utime = now;
    s.mode = static_cast<int8_t>(out.status.mode);
    s.waypoint_index = out.status.waypoint_index;
    s.num_waypoints = out.status.num_waypoints;
    to_array(out.status.target, s.target);
    s.deviation = out.status.deviation;
    s.path_cost = out.status.path_cost;
    s.request_id = out.status.request_id;
    s.reason = out.status.reason;
    s.escalation = static_cast<int8_t>(out.status.escalation);
    s.segments_skipped = out.status.segments_skipped;
    s.photos_skipped = out.status.photos_skipped;
    s.photos_unreachable = out.status.photos_unreachable;
    host_.bus().publish(channel::kMasterStatus, s);
  }
  host_.set_counter("paths_accepted", master_->paths_accepted());
  host_.set_counter("paths_rejected", master_->paths_rejected());
}

void MasterNode::publish_mission() {
  mission_t m{};
  m.utime = host_.clock().now_us();
  for (const auto& w : mission_.waypoints) m.waypoints.push_back({w.x(), w.y(), w.z()});
  for (const auto& p : mission_.photos) m.photo_positions.push_back({p.x(), p.y(), p.z()});
  m.num_waypoints = static_cast<int32_t>(m.waypoints.size());
  m.num_photos = static_cast<int32_t>(m.photo_positions.size());
  m.cruise_speed = mission_.cruise_speed;
  host_.bus().publish(channel::kMission, m);
}

}  // namespace detour
