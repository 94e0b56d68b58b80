// The component runtime (see runtime.hpp).
#include "components/runtime.hpp"
#include "components/stop_signals.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>

#include <detour/heartbeat_t.hpp>
#include <detour/lockstep_ack_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/sim_status_t.hpp>

#include "components/fault_options.hpp"
#include "components/lockstep.hpp"

namespace detour {

std::atomic<bool>& Component::stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

static void on_stop_signal(int) { Component::stop_requested().store(true); }

void install_stop_signals(void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

constexpr double kHeartbeatPeriodS = 0.2;  // 5 Hz

Component::Component(std::string name, ProcessArgs args, config::Document config)
    : name_(std::move(name)), args_(std::move(args)), config_(std::move(config)) {
  install_stop_signals(on_stop_signal);
  bus_ = std::make_unique<Bus>(args_.lcm_url, args_.run_id);
  heartbeat_ = std::make_unique<HeartbeatThread>(args_.lcm_url, kHeartbeatPeriodS, progress_);
  bus_->on_dropped([this] { add_progress(); });  // a dropped input is handled (faults: drop)
  // Heard from now on (state starting), before anything that can block: the first subscription
  // of each LCM instance runs LCM's self test, which waits (asleep, so not "starved" for the
  // supervisor) for its own datagram; on a loaded machine that took seconds.
  refresh_heartbeat(true);
  loop_ = std::make_unique<Loop>(*bus_, clock_);
  bus_->subscribe<sim_status_t>(channel::kSimStatus, std::function<void(const sim_status_t&)>([this](const sim_status_t& s) {
                                  if (!follow_clock_) return;
                                  if (lockstep_) on_sim_status(s.utime, s.paused);
                                  else clock_.update(s.utime);
                                }));
  // The loop refreshes what only it may read; the heartbeat thread publishes on its own beat.
  loop_->every(kHeartbeatPeriodS, [this] { refresh_heartbeat(false); }, TimeBase::kWall);
  setup_message_faults();
  setup_lockstep();
  refresh_heartbeat(true);  // heard while setup runs (building a world can take seconds on a loaded machine)
}

void Component::setup_lockstep() {
  // Read raw: the simulator and the supervisor check the `sim` section strictly.
  if (!scenario_lockstep(config_)) return;
  bus_->use_lockstep_bus();
  const config::Section sim = config_.section("sim");
  std::vector<std::string> members{"mapper", "planner", "master"};
  if (sim.has("lockstep_components")) members = sim.node()["lockstep_components"].as<std::vector<std::string>>();
  if (std::find(members.begin(), members.end(), name_) == members.end()) return;
  lockstep_ = true;
  // SIM_STATUS steps; RUN_EVENT comes from the supervisor on the wall clock, while the simulator
  // holds for the mission start (and the start must be handled there, at the first step's time).
  bus_->defer({channel::kSimStatus, channel::kRunEvent, channel::kLockstep}, {channel::kVehicleState, channel::kDepthImage});
  loop_->set_sim_timers_external(true);
  // The others' acknowledgements: what they published before them, which this process must have
  // received before it handles the next step (LockstepDelivery).
  delivery_ = std::make_unique<LockstepDelivery>(name_);
  bus_->subscribe<lockstep_ack_t>(channel::kLockstep, std::function<void(const lockstep_ack_t&)>([this](const lockstep_ack_t& a) {
    delivery_->on_ack(a.component, a.utime, a.published_channels, a.published);
    if (pending_utime_ >= 0) try_step();
  }));
  bus_->on_held([this] {
    if (pending_utime_ >= 0) try_step();
  });
  bus_->subscribe<run_event_t>(channel::kRunEvent, std::function<void(const run_event_t&)>([this](const run_event_t& e) {
    // The same condition as the master's: a start without a clock is not a start.
    if (e.event == run_event_t::EVENT_START_MISSION && clock_.valid()) mission_started_ = true;
  }));
}

// One SIM_STATUS in lockstep. Paused (the simulator holds, e.g. for the mission start): the clock
// is set, nothing runs. A new step T: once every message the others counted in their
// acknowledgements of the step before (and the simulator in its own of T) has arrived (try_step),
// the messages held since the last step, in lockstep order, then the clock, then every sim timer
// due at T, then the acknowledgement. A repeated step (the simulator resends while it waits, for a
// lost acknowledgement or a component that joins): the acknowledgement again, nothing else (the
// held messages wait for the next step, so that they are always handled in one batch).
void Component::on_sim_status(int64_t utime, bool paused) {
  if (clock_.valid() && utime < clock_.now_us()) return;  // an old step
  if (pending_utime_ >= 0) {
    if (utime == pending_utime_) {
      try_step();  // the resend every 0.2 s: also the clock of the wait
      return;
    }
    try_step();  // a newer step cannot come before this one is acknowledged; if it does, no waiting
  }
  if (paused || (stepped_ && utime == stepped_utime_)) {
    const bool was_valid = clock_.valid();
    clock_.update(utime);
    if (!was_valid) publish_heartbeat();  // now ready (see publish_heartbeat)
    publish_ack(utime);
    return;
  }
  pending_utime_ = utime;
  pending_prev_utime_ = clock_.valid() ? clock_.now_us() : -1;
  pending_since_ = std::chrono::steady_clock::now();
  pending_late_ = false;
  try_step();
}

void Component::try_step() {
  // A datagram that has not come after this long (wall) is lost: reported, and the step goes on.
  constexpr double kLostAfterS = 2.0;  // under the supervisor's progress_timeout_s (5 s)
  const int64_t utime = pending_utime_;
  const auto check = delivery_->check(pending_prev_utime_, utime, bus_->arrived(),
                                      [this](const std::string& ch) { return bus_->reads(ch); });
  if (!check.complete() && !pending_late_) {
    // Late: before this check, such a message was handled a step later than in a run without it.
    pending_late_ = true;
    for (const auto& g : check.gaps) {
      late_[g.channel] += g.expected - g.arrived;
      set_counter("late." + g.channel, static_cast<double>(late_[g.channel]));
    }
    if (!check.waiting_for.empty()) set_counter(std::string("late.") + channel::kLockstep, ++late_acks_);
  }
  if (!check.complete()) {
    if (std::chrono::steady_clock::now() - pending_since_ < std::chrono::duration<double>(kLostAfterS)) return;
    std::cerr << name_ << ": lockstep: step t = " << utime * 1e-6 << " s handled without";
    for (const auto& w : check.waiting_for) std::cerr << " the acknowledgement of " << w << ";";
    for (const auto& g : check.gaps) {
      std::cerr << " " << g.expected - g.arrived << " lost " << g.channel << " (" << g.arrived << " of " << g.expected << ");";
      lost_[g.channel] += g.expected - g.arrived;
      set_counter("lost." + g.channel, static_cast<double>(lost_[g.channel]));
    }
    std::cerr << " after waiting " << kLostAfterS << " s" << std::endl;
    delivery_->give_up(check);
    set_counter("lockstep_lost", static_cast<double>(delivery_->lost()));
  }
  pending_utime_ = -1;
  bus_->flush_deferred(check.limits);
  const bool was_valid = clock_.valid();
  clock_.update(utime);
  loop_->fire_sim_timers();
  stepped_ = true;
  stepped_utime_ = utime;
  if (!was_valid) publish_heartbeat();
  publish_ack(utime);
}

void Component::publish_ack(int64_t utime) {
  lockstep_ack_t a{};
  a.utime = utime;
  a.component = name_;
  a.progress = bus_->received();
  a.mission_started = mission_started_;
  bus_->counted_published(a.published_channels, a.published);
  a.num_published = static_cast<int32_t>(a.published.size());
  bus_->publish(channel::kLockstep, a);
}

void Component::setup_message_faults() {
  const auto fo = config::load<faults::FaultOptions>(config_, "faults");
  const uint64_t seed = scenario_seed(config_) * 1000003u + static_cast<uint64_t>(fo.seed);
  for (const auto* list : {&fo.drop, &fo.delay})
    for (const auto& f : *list) {
      if (f.component != name_) continue;
      MessageFault m{f.channel, f.fraction, f.delay_s, f.from_s, f.until_s, false};
      m.seed = static_cast<uint32_t>(seed + std::hash<std::string>{}(f.channel) + message_faults_.size());
      message_faults_.push_back(m);
    }
  if (message_faults_.empty()) return;
  // Switched on sim time (so windows mean the same at any real-time factor), only on transitions.
  loop_->every(0.01, [this] {
    const double t = clock_.now_s();
    for (auto& m : message_faults_) {
      const bool on = t >= m.from_s && t < m.until_s;
      if (on == m.active) continue;
      m.active = on;
      if (m.fraction > 0) bus_->set_drop_fraction(m.channel, on ? m.fraction : 0.0, m.seed);
      if (m.delay_s > 0) bus_->set_delay(m.channel, on ? m.delay_s : 0.0);
    }
  });
}

Component::~Component() = default;

void Component::set_state(State s, const std::string& detail) {
  bool changed = s != state_ || detail != detail_;
  state_ = s;
  detail_ = detail;
  if (changed) publish_heartbeat();
}

void Component::refresh_heartbeat(bool now) {
  heartbeat_t hb{};
  hb.utime = clock_.valid() ? clock_.now_us() : 0;
  hb.run_id = bus_->run_id();
  hb.component = name_;
  hb.pid = static_cast<int32_t>(::getpid());
  // Lockstep: not ready before the simulator's clock is known, so that the supervisor starts the
  // mission only when every lockstep component handles the start at the first step's time.
  hb.state = static_cast<int8_t>(lockstep_ && !clock_.valid() && state_ == State::kReady ? State::kStarting : state_);
  hb.detail = detail_;
  std::map<std::string, double> c = counters_;
  c["msgs_in"] = static_cast<double>(bus_->received());
  c["msgs_out"] = static_cast<double>(bus_->published());
  c["decode_errors"] = static_cast<double>(bus_->decode_errors());
  c["foreign_run"] = static_cast<double>(bus_->foreign_run());
  // Per channel, so that the supervisor can tell messages lost on the way from messages never sent.
  for (const auto& [ch, st] : bus_->stats()) {
    if (st.published) c["pub." + ch] = static_cast<double>(st.published);
    if (st.received) c["rx." + ch] = static_cast<double>(st.received);
    if (st.dropped) c["drop." + ch] = static_cast<double>(st.dropped);
    if (st.delayed) c["delay." + ch] = static_cast<double>(st.delayed);
    if (st.foreign_run) c["foreign." + ch] = static_cast<double>(st.foreign_run);
  }
  for (const auto& [k, v] : c) {
    hb.counter_names.push_back(k);
    hb.counter_values.push_back(v);
  }
  heartbeat_->update(std::move(hb), now);
}

// ---- the heartbeat thread ----------------------------------------------------------------------

namespace {
int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

HeartbeatThread::HeartbeatThread(const std::string& lcm_url, double period_s, const std::atomic<int64_t>& progress)
    : period_s_(period_s), progress_(progress) {
  // Publish only: an LCM instance without subscriptions opens no receive socket (and no thread).
  try {
    transport_ = std::make_unique<LcmTransport>(lcm_url);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("cannot start LCM on '" + lcm_url + "' for the heartbeat");
  }
  thread_ = std::thread([this] { run(); });
}

HeartbeatThread::~HeartbeatThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void HeartbeatThread::update(heartbeat_t snapshot, bool now) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    snapshot_ = std::move(snapshot);
    snapshot_wall_us_ = steady_us();
    have_snapshot_ = true;
    publish_now_ = publish_now_ || now;
  }
  if (now) cv_.notify_all();
}

void HeartbeatThread::run() {
  std::unique_lock<std::mutex> lock(mu_);
  auto next = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s_));
  while (true) {
    cv_.wait_until(lock, next, [this] { return stop_ || publish_now_; });
    const bool beat = std::chrono::steady_clock::now() >= next;
    if (publish_now_ || beat) publish_locked(lock);
    if (beat) {
      next += period;
      if (next < std::chrono::steady_clock::now()) next = std::chrono::steady_clock::now() + period;
    }
    if (stop_) return;  // after the last publish: the stopping state goes out
  }
}

void HeartbeatThread::publish_locked(std::unique_lock<std::mutex>& lock) {
  publish_now_ = false;
  if (!have_snapshot_) return;
  heartbeat_t hb = snapshot_;
  const int64_t age_us = steady_us() - snapshot_wall_us_;
  lock.unlock();
  hb.wall_utime = wall_utime();
  // Live figures, whatever the loop is doing: the work done, the CPU used, and how long ago the
  // loop last refreshed the snapshot (a busy loop shows here, and only here, before it is late).
  hb.counter_names.push_back("progress");
  hb.counter_values.push_back(static_cast<double>(progress_.load(std::memory_order_relaxed)));
  hb.counter_names.push_back("loop_age_s");
  hb.counter_values.push_back(age_us * 1e-6);
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) == 0) {
    hb.counter_names.push_back("cpu_s");
    hb.counter_values.push_back(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec));
    hb.counter_names.push_back("max_rss_kb");
    hb.counter_values.push_back(static_cast<double>(ru.ru_maxrss));
  }
  hb.num_counters = static_cast<int32_t>(hb.counter_names.size());
  const int size = hb.getEncodedSize();
  buffer_.resize(static_cast<std::size_t>(size));
  hb.encode(buffer_.data(), 0, size);
  if (transport_->publish(channel::kHeartbeat, buffer_.data(), size)) published_.fetch_add(1);
  lock.lock();
}

int Component::run() {
  loop_->run(stop_requested());
  set_state(State::kStopping);
  return 0;
}

int component_main(int argc, char** argv, const std::string& name, const std::string& usage,
                   const std::function<void(Component&)>& setup,
                   const std::function<void(const config::Document&)>& check) {
  try {
    ProcessArgs args = parse_process_args(argc, argv, name, usage);
    // A bad value is reported as such, not after (or instead of) a complaint about the bus.
    config::Document doc = load_scenario(args);
    config::load<faults::FaultOptions>(doc, "faults");
    if (check) check(doc);
    Component c(name, args, std::move(doc));
    setup(c);
    return c.run();
  } catch (const config::Error& e) {
    std::cerr << name << ": configuration error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace detour
