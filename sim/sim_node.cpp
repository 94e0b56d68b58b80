// The simulator process's policy (see sim_node.hpp): the pacing against the wall clock or, in
// lockstep, against the components' acknowledgements.
#include "sim/sim_node.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <iostream>

#include <detour/depth_image_t.hpp>
#include <detour/lockstep_ack_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_command_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/depth_msg.hpp"
#include "components/lockstep.hpp"
#include "components/vec_msg.hpp"
#include "components/core/depth_codec.hpp"
#include "components/core/mission.hpp"

namespace detour {

SimSetup load_sim_setup(const config::Document& doc) {
  SimSetup s;
  s.opts = config::load<sim::SimOptions>(doc, "sim");
  s.world = config::load<sim::WorldSpec>(doc, "world");
  s.vehicle = config::load<sim::VehicleParams>(doc, "vehicle");
  // One source for the cruise speed: MPC_XY_CRUISE follows the mission's unless the vehicle sets it.
  if (!doc.section("vehicle").has("MPC_XY_CRUISE")) {
    s.vehicle.mpc_xy_cruise = load_mission(doc).cruise_speed;
    config::validate(s.vehicle, "vehicle");
  }
  s.camera = config::load<sim::CameraOptions>(doc, "camera");
  s.start = s.opts.start.size() == 3 ? from_array(s.opts.start.data())
                                     : build_mission(load_mission(doc)).waypoints.front();
  return s;
}

// Paces the simulator against the wall clock at the requested real-time factor, or, in lockstep,
// steps whenever every lockstep component has acknowledged the last step.
class SimNode::Impl {
 public:
  Impl(NodeHost& c, const SimSetup& s)
      : c_(c), opts_(s.opts), encoding_(*mapper::parse_encoding(s.camera.encoding)), barrier_(s.opts.lockstep_components) {
    sim_ = std::make_unique<sim::Simulator>(opts_, s.world, s.vehicle, s.camera, s.start,
                                            opts_.start_yaw_deg * M_PI / 180.0);
    c.follow_sim_clock(false);
    state_period_us_ = static_cast<int64_t>(std::llround(1e6 / opts_.state_hz));

    c.bus().subscribe<setpoint_t>(channel::kSetpoint, std::function<void(const setpoint_t&)>([this](const setpoint_t& m) {
      on_setpoint(m);
    }));
    c.bus().subscribe<sim_command_t>(channel::kSimCommand, std::function<void(const sim_command_t&)>(
                                                        [this](const sim_command_t& m) { on_command(m); }));
    if (opts_.lockstep) {
      c.bus().subscribe<lockstep_ack_t>(channel::kLockstep, std::function<void(const lockstep_ack_t&)>(
                                                               [this](const lockstep_ack_t& a) {
                                                                 barrier_.on_ack(a.component, a.utime, a.mission_started);
                                                                 delivery_.on_ack(a.component, a.utime, a.published_channels,
                                                                                  a.published);
                                                               }));
      c.bus().subscribe<run_event_t>(channel::kRunEvent, std::function<void(const run_event_t&)>([this](const run_event_t& e) {
        if (e.event != run_event_t::EVENT_START_MISSION || saw_start_) return;
        saw_start_ = true;
        resend_now_ = true;  // ask at once for acknowledgements that have seen it
      }));
    }
    c.loop().set_idle([this] { return opts_.lockstep ? advance_lockstep() : advance(); });
    c.set_counter("physics_hz", opts_.physics_hz);
    wall_start_ = std::chrono::steady_clock::now();
  }

 private:
  void on_setpoint(const setpoint_t& m) {
    sim::SetpointCmd sp;
    sp.position = from_array(m.position);
    sp.yaw = m.yaw;
    sp.has_velocity = m.has_velocity;
    sp.velocity = from_array(m.velocity);
    sp.max_speed = m.max_speed;
    if (!sp.position.allFinite() || !std::isfinite(sp.yaw) || (sp.has_velocity && !sp.velocity.allFinite())) {
      ++bad_setpoints_;
      c_.set_counter("bad_setpoints", bad_setpoints_);
      return;
    }
    sim_->set_setpoint(sp);
  }

  void on_command(const sim_command_t& m) {
    switch (m.command) {
      case sim_command_t::COMMAND_PAUSE: paused_ = true; break;
      case sim_command_t::COMMAND_RESUME: paused_ = false; break;
      case sim_command_t::COMMAND_RESET:
        sim_->reset();
        collision_reported_ = false;
        break;
      case sim_command_t::COMMAND_GUST: {
        Eigen::Vector3d f(m.gust_force[0], m.gust_force[1], m.gust_force[2]);
        if (f.allFinite() && std::isfinite(m.gust_duration) && m.gust_duration >= 0 && f.norm() < 1e4)
          sim_->add_gust(f, m.gust_duration);
        break;
      }
      default: break;
    }
  }

  // Steps the physics up to where sim time should be; returns how long the loop may sleep [ms].
  int advance() {
    using clock = std::chrono::steady_clock;
    auto now = clock::now();
    double wall_s = std::chrono::duration<double>(now - wall_start_).count();
    if (paused_) {
      // Time stands still: restart the pacing from here when resumed.
      wall_start_ = now - std::chrono::duration_cast<clock::duration>(
                              std::chrono::duration<double>(sim_->time_s() / opts_.real_time_factor));
      return publish_paused_status(now);
    }
    double target_s = wall_s * opts_.real_time_factor;
    // Never run more than 50 ms of wall time in one go, so messages keep flowing; if the
    // machine cannot keep up, the achieved factor drops and is reported.
    auto deadline = now + std::chrono::milliseconds(50);
    while (sim_->time_s() + 1e-12 < target_s && clock::now() < deadline) {
      sim_->step();
      if (sim_->time_us() >= next_state_us_) {
        publish_state();
        next_state_us_ += state_period_us_;
      }
      if (sim_->camera_due()) publish_frame();
      report_collision();
    }
    if (sim_->time_s() + 1e-12 < target_s) {
      // Behind: rebase so that we do not try to catch up a backlog forever.
      wall_start_ = clock::now() - std::chrono::duration_cast<clock::duration>(
                                       std::chrono::duration<double>(sim_->time_s() / opts_.real_time_factor));
    }
    update_rtf(now);
    double next_wall = (sim_->time_s() + sim_->dt()) / opts_.real_time_factor;
    double wait_s = next_wall - std::chrono::duration<double>(clock::now() - wall_start_).count();
    return std::max(0, static_cast<int>(wait_s * 1000.0));
  }

  // Lockstep. First, silently, the settling time after spawn (no component sees it, so it cannot
  // depend on who has started yet), then the hold: SIM_STATUS(T0) marked paused until every
  // lockstep component has acknowledged it having seen the mission start, so that the mission
  // starts at T0 in every run. Then, per state period: step the physics, publish DEPTH_IMAGE when
  // due, VEHICLE_STATE and SIM_STATUS last, and wait for every acknowledgement of that step
  // (handling SETPOINTs meanwhile), resending SIM_STATUS every kResendS of wall time so that a
  // lost acknowledgement or a respawned component cannot stall the run.
  int advance_lockstep() {
    using clock = std::chrono::steady_clock;
    constexpr double kResendS = 0.2;
    const auto now = clock::now();
    if (!settled_) {
      settle();
      return 0;
    }
    if (waiting_) {
      const bool done = (holding_for_start_ ? saw_start_ && barrier_.started(wait_utime_) : barrier_.acked(wait_utime_)) &&
                        delivered(now);
      if (!done) {
        const double since = std::chrono::duration<double>(now - last_status_).count();
        if (resend_now_ || since >= kResendS) {
          resend_now_ = false;
          publish_status();
          last_status_ = now;
          ++resends_;
          c_.set_counter("lockstep_resends", static_cast<double>(resends_));
          if (resends_ % 25 == 0 && !holding_for_start_) {  // every 5 s of waiting: say for whom
            std::string who;
            for (const auto& m : barrier_.missing(wait_utime_)) who += " " + m;
            std::cerr << "sim: lockstep: waiting at t = " << sim_->time_s() << " s for" << who << std::endl;
          }
          return static_cast<int>(kResendS * 1000);
        }
        return std::max(1, static_cast<int>((kResendS - since) * 1000));
      }
      waiting_ = false;
      holding_for_start_ = false;
    }
    if (paused_) return publish_paused_status(now);
    while (sim_->time_us() < next_state_us_) {
      sim_->step();
      if (sim_->camera_due()) publish_frame();
      report_collision();
    }
    next_state_us_ += state_period_us_;
    publish_state();
    wait_for_step(now);
    update_rtf(now);
    return 0;
  }

  // Every SETPOINT the acknowledgements of the step count has arrived (LockstepDelivery; one lost
  // is reported in sim.log and the lockstep_lost counter after kLostAfterS, and the step goes on).
  bool delivered(std::chrono::steady_clock::time_point now) {
    constexpr double kLostAfterS = 2.0;  // as the components' (Component::try_step)
    const auto check = delivery_.check(wait_utime_, wait_utime_, c_.bus().arrived(),
                                       [this](const std::string& ch) { return c_.bus().reads(ch); });
    if (check.gaps.empty()) return true;
    if (std::chrono::duration<double>(now - wait_since_).count() < kLostAfterS) return false;
    std::cerr << "sim: lockstep: t = " << sim_->time_s() << " s: stepping on without";
    for (const auto& g : check.gaps) std::cerr << " " << g.expected - g.arrived << " lost " << g.channel;
    std::cerr << std::endl;
    delivery_.give_up(check);
    c_.set_counter("lockstep_lost", static_cast<double>(delivery_.lost()));
    return true;
  }

  void settle() {
    // Bounded: a vehicle that never settles leaves the simulator not ready (the supervisor's
    // ready timeout reports it) rather than stepping forever here.
    const int64_t max_steps = static_cast<int64_t>(60.0 * opts_.physics_hz);
    for (int64_t i = 0; i < max_steps && !sim_->ready(); ++i) {
      sim_->step();
      if (sim_->camera_due()) sim_->render(&frame_);  // keeps the camera's schedule; not published
    }
    settled_ = true;
    next_state_us_ = sim_->time_us() + state_period_us_;
    c_.clock().update(sim_->time_us());
    if (sim_->ready()) c_.set_state(NodeState::kReady);
    holding_for_start_ = true;
    wait_for_step(std::chrono::steady_clock::now());
    publish_status();
  }

  void wait_for_step(std::chrono::steady_clock::time_point now) {
    waiting_ = true;
    wait_utime_ = sim_->time_us();
    last_status_ = wait_since_ = now;
  }

  void update_rtf(std::chrono::steady_clock::time_point now) {
    rtf_samples_.push_back({now, sim_->time_s()});
    while (rtf_samples_.size() > 2 && now - rtf_samples_.front().first > std::chrono::seconds(1)) rtf_samples_.pop_front();
    double dw = std::chrono::duration<double>(rtf_samples_.back().first - rtf_samples_.front().first).count();
    if (dw > 0.2) achieved_rtf_ = (rtf_samples_.back().second - rtf_samples_.front().second) / dw;
  }

  void publish_state() {
    const sim::VehicleState s = sim_->state();
    vehicle_state_t m{};
    m.utime = sim_->time_us();
    to_array(s.position, m.position);
    to_array(s.velocity, m.velocity);
    to_array(s.acceleration, m.acceleration);
    to_array(s.orientation, m.orientation);
    to_array(s.angular_velocity, m.angular_velocity);
    m.yaw = s.yaw;
    m.holding = sim_->holding();
    c_.bus().publish(channel::kVehicleState, m);
    publish_status();  // last: in lockstep it closes the step
    c_.clock().update(sim_->time_us());
    if (sim_->ready() && c_.state() == NodeState::kStarting) c_.set_state(NodeState::kReady);
  }

  // While paused: SIM_STATUS every kPausedPeriodMs of wall time, not at every loop iteration (each
  // message that arrives, its own SIM_STATUS and the acknowledgements it draws, wakes the loop);
  // returns how long the loop may sleep [ms].
  int publish_paused_status(std::chrono::steady_clock::time_point now) {
    constexpr int kPausedPeriodMs = 10;
    const auto since = std::chrono::duration_cast<std::chrono::milliseconds>(now - last_paused_status_).count();
    if (since < kPausedPeriodMs) return static_cast<int>(kPausedPeriodMs - since);
    publish_status();
    last_paused_status_ = now;
    return kPausedPeriodMs;
  }

  void publish_status() {
    sim_status_t st{};
    st.utime = sim_->time_us();
    st.wall_utime = wall_utime();
    st.real_time_factor = opts_.real_time_factor;
    st.achieved_rtf = achieved_rtf_;
    st.paused = paused_ || holding_for_start_;  // lockstep: time stands still until the mission start
    st.ready = sim_->ready();
    st.holding = sim_->holding();
    st.steps = sim_->steps();
    to_array(sim_->wind_force(), st.wind_force);
    if (const auto& col = sim_->collision()) {
      st.collided = true;
      st.collision_utime = static_cast<int64_t>(col->time_s * 1e6);
      to_array(col->point, st.collision_point);
      st.collision_object = col->object;
    }
    if (opts_.lockstep) {
      // What this step's SIM_STATUS closes: every lockstep component waits for it (LockstepDelivery).
      lockstep_ack_t a{};
      a.utime = st.utime;
      a.component = "sim";
      a.progress = sim_->steps();
      c_.bus().counted_published(a.published_channels, a.published);
      a.num_published = static_cast<int32_t>(a.published.size());
      c_.bus().publish(channel::kLockstep, a);
    }
    c_.bus().publish(channel::kSimStatus, st);
    c_.add_progress();  // clock ticks (resent while it waits in lockstep, sent while paused)
    c_.set_counter("achieved_rtf", achieved_rtf_);
  }

  void publish_frame() {
    auto t0 = std::chrono::steady_clock::now();
    sim_->render(&frame_);
    depth_image_t m = to_depth_message(frame_, sim_->time_us(), frames_++, encoding_);
    c_.bus().publish(channel::kDepthImage, m);
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    c_.set_counter("frames", static_cast<double>(frames_));
    c_.set_counter("render_ms", ms);
  }

  void report_collision() {
    if (collision_reported_ || !sim_->collision()) return;
    collision_reported_ = true;
    run_event_t e{};
    e.utime = sim_->time_us();
    e.event = run_event_t::EVENT_COLLIDED;
    e.component = c_.name();
    const auto& col = *sim_->collision();
    char buf[200];
    std::snprintf(buf, sizeof buf, "collision with %s at (%.2f, %.2f, %.2f), t = %.2f s", col.object.c_str(),
                  col.point.x(), col.point.y(), col.point.z(), col.time_s);
    e.detail = buf;
    c_.bus().publish(channel::kRunEvent, e);
    if (!opts_.lockstep) publish_status();  // in lockstep the step's own SIM_STATUS follows
  }

  NodeHost& c_;
  sim::SimOptions opts_;
  mapper::DepthEncoding encoding_;  // camera.encoding (a choice of the codec's names)
  std::unique_ptr<sim::Simulator> sim_;
  sim::DepthFrame frame_;
  int64_t state_period_us_ = 10000, next_state_us_ = 0;
  int64_t frames_ = 0;
  bool paused_ = false;
  bool collision_reported_ = false;
  double achieved_rtf_ = 0.0;
  double bad_setpoints_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
  std::chrono::steady_clock::time_point last_paused_status_;
  // Lockstep.
  LockstepBarrier barrier_;
  LockstepDelivery delivery_{"sim"};
  bool settled_ = false, waiting_ = false, holding_for_start_ = false, saw_start_ = false, resend_now_ = false;
  int64_t wait_utime_ = 0, resends_ = 0;
  std::chrono::steady_clock::time_point last_status_, wait_since_;
  std::deque<std::pair<std::chrono::steady_clock::time_point, double>> rtf_samples_;
};

SimNode::SimNode(NodeHost& host, const SimSetup& setup) : impl_(std::make_unique<Impl>(host, setup)) {}
SimNode::~SimNode() = default;

}  // namespace detour
