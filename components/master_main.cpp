// detour-master: flies the mission. Streams SETPOINT, asks for plans (PLAN_REQUEST) when the line
// is blocked or the drone is off course, follows SAFE_PATH, triggers photos, reports MASTER_STATUS.
#include <cmath>

#include <detour/camera_trigger_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/grid_msg.hpp"
#include "components/runtime.hpp"
#include "components/vec_msg.hpp"
#include "planner/master/master.hpp"
#include "components/core/mission.hpp"
#include "sim/vehicle.hpp"

namespace detour {
namespace {

class MasterProcess {
 public:
  MasterProcess(Component& c, MasterOptions opts, Mission mission)
      : c_(c), opts_(std::move(opts)), mission_(std::move(mission)) {
    master_ = std::make_unique<Master>(opts_, mission_);
    c.bus().subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>(
                                                            [this](const vehicle_state_t& m) { on_vehicle(m); }));
    c.bus().subscribe<occupancy_grid_t>(channel::kLocalMap, std::function<void(const occupancy_grid_t&)>(
                                                         [this](const occupancy_grid_t& m) {
                                                           if (!grid_problem(m).empty()) {
                                                             c_.set_counter("bad_maps", ++bad_maps_);
                                                             return;
                                                           }
                                                           master_->on_local_map(to_grid(m), c_.clock().now_s(), m.utime * 1e-6);
                                                         }));
    c.bus().subscribe<path_t>(channel::kSafePath, std::function<void(const path_t&)>([this](const path_t& m) { on_path(m); }));
    c.bus().subscribe<run_event_t>(channel::kRunEvent, std::function<void(const run_event_t&)>([this](const run_event_t& e) {
      // The supervisor found the mapper dead or respawned it (EVENT_FAULT, component mapper; both
      // come before the successor exists): wait for the successor's recovered map.
      if (e.event == run_event_t::EVENT_FAULT && e.component == "mapper" && started_) {
        master_->on_mapper_restarted(e.utime * 1e-6);
        c_.set_counter("mapper_restarts", ++mapper_restarts_);
      }
      if (e.event == run_event_t::EVENT_START_MISSION && !started_ && c_.clock().valid()) {
        // Ids from sim milliseconds: above any id a predecessor (killed, respawned) has used.
        master_->set_first_request_id(c_.clock().now_us() / 1000 + 1);
        // The supervisor repeats the start as "resume" while the master idles (a lost start or a
        // respawned master): fly on from where the drone is rather than from the first waypoint.
        if (e.detail == "resume") master_->resume(c_.clock().now_s());
        else master_->start(c_.clock().now_s());
        started_ = true;
        c_.set_counter("resumed", e.detail == "resume" ? 1 : 0);
      }
    }));
    c.loop().every(1.0 / kRateHz, [this] { tick(); });
    c.loop().every(1.0, [this] { publish_mission(); });
    c.set_state(Component::State::kReady);
  }

 private:
  static constexpr double kRateHz = 30.0;  // setpoint stream (PX4 wants >= 2 Hz offboard; the issue >= 20 Hz)

  void on_vehicle(const vehicle_state_t& m) {
    VehicleIn v;
    v.t = m.utime * 1e-6;
    v.position = from_array(m.position);
    v.velocity = from_array(m.velocity);
    v.yaw = m.yaw;
    if (!v.position.allFinite() || !v.velocity.allFinite()) return;
    master_->on_vehicle(v);
  }

  void on_path(const path_t& m) {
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

  void tick() {
    const double t = c_.clock().now_s();
    Master::Output out = master_->step(t);
    c_.add_progress();  // steps of the mission logic: each streams a setpoint once the mission runs
    const int64_t now = c_.clock().now_us();
    if (out.setpoint) {
      setpoint_t sp{};
      sp.utime = now;
      to_array(out.setpoint->position, sp.position);
      sp.yaw = out.setpoint->yaw;
      sp.max_speed = out.setpoint->max_speed;
      sp.has_velocity = out.setpoint->has_velocity;
      to_array(out.setpoint->velocity, sp.velocity);
      c_.bus().publish(channel::kSetpoint, sp);
    }
    for (const auto& r : out.plan_requests) {
      plan_request_t m{};
      m.utime = now;
      m.request_id = r.request_id;
      m.active = r.active;
      m.escalation = static_cast<int8_t>(r.escalation);
      to_array(r.start, m.start);
      to_array(r.target, m.target);
      c_.bus().publish(channel::kPlanRequest, m);
    }
    for (const auto& tr : out.triggers) {
      camera_trigger_t m{};
      m.utime = now;
      m.index = tr.index;
      to_array(tr.planned, m.planned);
      to_array(tr.actual, m.actual);
      m.reflown = tr.reflown;
      c_.bus().publish(channel::kCameraTrigger, m);
      c_.set_counter("photos", ++photos_);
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
      c_.bus().publish(channel::kMasterStatus, s);
    }
    c_.set_counter("paths_accepted", master_->paths_accepted());
    c_.set_counter("paths_rejected", master_->paths_rejected());
  }

  void publish_mission() {
    mission_t m{};
    m.utime = c_.clock().now_us();
    for (const auto& w : mission_.waypoints) m.waypoints.push_back({w.x(), w.y(), w.z()});
    for (const auto& p : mission_.photos) m.photo_positions.push_back({p.x(), p.y(), p.z()});
    m.num_waypoints = static_cast<int32_t>(m.waypoints.size());
    m.num_photos = static_cast<int32_t>(m.photo_positions.size());
    m.cruise_speed = mission_.cruise_speed;
    c_.bus().publish(channel::kMission, m);
  }

  Component& c_;
  MasterOptions opts_;
  Mission mission_;
  std::unique_ptr<Master> master_;
  bool started_ = false;
  int64_t ticks_ = 0;
  double bad_maps_ = 0, photos_ = 0, mapper_restarts_ = 0;
};

// One source for the braking limits: the vehicle's own PX4 parameters (the supervisor and the
// simulator check the vehicle section's ranges).
void brake_like_the_vehicle(const config::Document& d, MasterOptions& o) {
  const sim::VehicleParams defaults;
  const config::Section v = d.section("vehicle");
  auto value = [&](const char* key, double fallback) { return v.has(key) ? v.child(key).node().as<double>() : fallback; };
  o.brake_accel = value("MPC_ACC_HOR", defaults.mpc_acc_hor);
  o.brake_jerk = value("MPC_JERK_AUTO", defaults.mpc_jerk_auto);
}

}  // namespace
}  // namespace detour

int main(int argc, char** argv) {
  std::unique_ptr<detour::MasterProcess> p;
  detour::MasterOptions opts;
  detour::Mission mission;
  return detour::component_main(
      argc, argv, "master", "Mission master: flies the survey, detours, returns.",
      [&](detour::Component& c) { p = std::make_unique<detour::MasterProcess>(c, opts, mission); },
      [&](const detour::config::Document& d) {
        opts = detour::config::load<detour::MasterOptions>(d, "master");
        detour::brake_like_the_vehicle(d, opts);
        mission = detour::build_mission(detour::load_mission(d));
      });
}
