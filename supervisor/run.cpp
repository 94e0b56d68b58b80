// One supervised run (detour-supervisor run): spawns a scenario's processes, waits until each is
// ready, starts the mission, watches heartbeats and liveness, respawns, executes the fault schedule,
// records the bus, writes the manifest, computes the metrics and the report, and stops everything.
#include "supervisor/run.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include <detour/registry.hpp>

#include "components/core/demand.hpp"
#include "components/core/mission.hpp"
#include "components/loop.hpp"
#include "components/scenario.hpp"
#include "components/transport.hpp"
#include "mapper/mapper_options.hpp"
#include "planner/master/master.hpp"
#include "planner/rrt_star.hpp"
#include "sim/simulator.hpp"
#include "supervisor/child_process.hpp"
#include "supervisor/faults.hpp"
#include "supervisor/inspect.hpp"
#include "supervisor/liveness.hpp"
#include "supervisor/mcap_export.hpp"
#include "supervisor/report.hpp"
#include "supervisor/run_manifest.hpp"
#include "supervisor/run_phases.hpp"
#include "supervisor/run_route.hpp"
#include "supervisor/supervisor_options.hpp"
#include "supervisor/sweep.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string self_dir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

// A run records its whole bus (a paper flight's bus.lcmlog is 100-300 MB): on a nearly full disk
// the recorder or the metrics would fail mid-run, so say it up front, where the run's log starts.
void warn_if_disk_low(const fs::path& dir) {
  std::error_code ec;
  const fs::space_info sp = fs::space(dir, ec);
  constexpr std::uintmax_t kLowBytes = 1024ull * 1024 * 1024;
  if (!ec && sp.available < kLowBytes)
    std::cerr << "detour-supervisor: warning: only " << sp.available / (1024 * 1024) << " MB free in " << dir.string()
              << "; a run records its bus (100-300 MB) and may fail when the disk fills" << std::endl;
}

// Loads every section once, strictly, so that a bad value stops the run before anything starts.
void validate_scenario(const config::Document& doc) {
  (void)config::load<sim::SimOptions>(doc, "sim");
  (void)config::load<sim::WorldSpec>(doc, "world");
  (void)config::load<sim::VehicleParams>(doc, "vehicle");
  (void)config::load<sim::CameraOptions>(doc, "camera");
  (void)config::load<mapper::MapperOptions>(doc, "mapper");
  (void)load_rrt_options(doc.section("planner"));
  (void)config::load<MasterOptions>(doc, "master");
  (void)build_mission(load_mission(doc));
  (void)config::load<SupervisorOptions>(doc, "supervisor");
  (void)load_metrics_options(doc);
  (void)config::load<faults::FaultOptions>(doc, "faults");
}

// The scenario with its --set values applied, its mission file resolved (the run folder's scenario.yaml must
// still find a .plan) and every section checked.
config::Document load_checked_scenario(const std::string& scenario, const std::vector<std::string>& sets) {
  ProcessArgs args;
  args.config_file = scenario;
  args.sets = sets;
  config::Document doc = load_scenario(args);
  resolve_mission_file(doc);
  validate_scenario(doc);
  return doc;
}

// p50 / p95 / max of a sample, as JSON.
std::string percentiles_json(std::vector<double> v) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  if (v.empty()) return "null";
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  o << "{\"n\": " << v.size() << ", \"p50\": " << at(0.5) << ", \"p95\": " << at(0.95) << ", \"max\": " << v.back() << "}";
  return o.str();
}

// Datagrams the kernel dropped: all cores' backlog drops (/proc/net/softnet_stat, second column;
// the whole host, so a difference over the run), summed.
int64_t softnet_dropped() {
  std::ifstream f("/proc/net/softnet_stat");
  int64_t total = 0;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string processed, dropped;
    if (in >> processed >> dropped) total += std::stoll(dropped, nullptr, 16);
  }
  return total;
}

// The run's network namespace's UDP counters (/proc/net/snmp: datagrams in, receive errors,
// socket buffer overflows, memory limits) and the host's backlog drops since softnet_at_start:
// where a lost datagram was lost, if the kernel lost it.
std::string udp_counters_json(int64_t softnet_at_start) {
  std::ifstream f("/proc/net/snmp");
  std::string names, values, line;
  while (std::getline(f, line)) {
    if (line.rfind("Udp: ", 0) != 0) continue;
    if (names.empty()) names = line;
    else values = line;
  }
  std::istringstream n(names), v(values);
  std::string key, val;
  n >> key;
  v >> val;
  std::ostringstream o;
  o << "{";
  while (n >> key && v >> val) o << "\"" << key << "\": " << val << ", ";
  o << "\"softnet_dropped\": " << softnet_dropped() - softnet_at_start << "}";
  return o.str();
}

std::string opt_json(const std::optional<double>& v) {
  if (!v) return "null";
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << *v;
  return o.str();
}

// CPU time plus run-queue wait of every thread of pid, seconds (/proc/PID/task/*/schedstat); none
// when the kernel does not say.
std::optional<double> busy_seconds(pid_t pid) {
  std::error_code ec;
  const fs::path tasks = fs::path("/proc") / std::to_string(pid) / "task";
  double ns = 0;
  bool any = false;
  for (const auto& t : fs::directory_iterator(tasks, ec)) {
    std::ifstream in(t.path() / "schedstat");
    double run = 0, wait = 0;
    if (in >> run >> wait) {
      ns += run + wait;
      any = true;
    }
  }
  if (!any) return std::nullopt;
  return ns * 1e-9;
}

struct Child {
  std::string name;
  ChildProcess proc;
  int respawns = 0;
  LivenessWatch watch;              // this incarnation: silent, or no progress while its inputs arrive
  double busy_sampled = -1;         // when its CPU + run-queue time was last read (run seconds)
  ChildState state;                 // starting, ready, or awaiting its respawn (run_phases.hpp)
  double backoff_s = 0.5;
  pid_t frozen_pid = -1;             // SIGSTOPped by a fault, not yet continued
};

class Run {
 public:
  Run(std::string scenario, std::vector<std::string> sets, std::string out, const std::atomic<bool>& stop,
      TransportFactory open_transport)
      : stop_(stop), scenario_(std::move(scenario)), open_transport_(std::move(open_transport)) {
    doc_ = load_checked_scenario(scenario_, sets);
    opts_ = config::load<SupervisorOptions>(doc_, "supervisor");
    lockstep_ = scenario_lockstep(doc_);
    if (lockstep_) {
      // The recorder is a lockstep component too (start_recorder): the simulator waits for it.
      auto members = config::load<sim::SimOptions>(doc_, "sim").lockstep_components;
      if (std::find(members.begin(), members.end(), "recorder") == members.end()) members.push_back("recorder");
      std::string list;
      for (const auto& m : members) list += (list.empty() ? "" : ", ") + m;
      doc_.apply_set("sim.lockstep_components=[" + list + "]");
    }
    fault_opts_ = config::load<faults::FaultOptions>(doc_, "faults");
    schedule_ = std::make_unique<faults::FaultSchedule>(fault_opts_.events);
    for (const auto* list : {&fault_opts_.drop, &fault_opts_.delay})
      for (const auto& f : *list) message_faults_.push_back({f, false});
    seed_ = scenario_seed(doc_);
    std::random_device rd;
    run_id_ = (static_cast<int64_t>(rd()) << 20 ^ static_cast<int64_t>(::getpid()) ^ std::time(nullptr)) & 0x7fffffffffff;
    if (run_id_ == 0) run_id_ = 1;
    if (out.empty()) {
      char ts[32];
      std::time_t now = std::time(nullptr);
      std::strftime(ts, sizeof ts, "%Y%m%d-%H%M%S", std::localtime(&now));
      out = (fs::path("runs") / (fs::path(scenario_).stem().string() + "-" + ts + "-s" + std::to_string(seed_))).string();
    }
    dir_ = fs::absolute(out);
    fs::create_directories(dir_);
    warn_if_disk_low(dir_);
    {
      std::ofstream(dir_ / "scenario.yaml") << "# resolved scenario (includes and --set applied)\n" << doc_.to_string() << "\n";
    }
    manifest_.scenario_file = fs::absolute(scenario_).string();
    manifest_.run_id = run_id_;
    manifest_.seed = seed_;
    manifest_.lockstep = lockstep_;
    manifest_.lcm_url = kDefaultLcmUrl;
    manifest_.config_json = yaml_to_json(doc_.yaml());
    char ts[40];
    std::time_t now = std::time(nullptr);
    std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&now));
    manifest_.started_at = ts;
    manifest_.write(dir_);
  }

  const fs::path& dir() const { return dir_; }

  // Returns the process exit code: 0 completed, 3 other outcomes, 130 interrupted.
  int execute() {
    t0_ = Clock::now();
    bus_ = std::make_unique<Bus>(open_transport_(kDefaultLcmUrl), run_id_);
    subscribe();
    if (opts_.record) start_recorder();
    for (const auto& name : opts_.components) spawn(name);
    phases_.spawned();
    say("run " + std::to_string(run_id_) + " in " + dir_.string());
    bool all_ready = wait_ready();
    if (all_ready && !finished()) start_mission();
    if (all_ready) monitor();
    finish();
    const std::string& outcome = phases_.outcome();
    return outcome == "completed" ? 0 : (outcome == "interrupted" ? 130 : 3);
  }

 private:
  const std::atomic<bool>& stop_;  // SIGINT / SIGTERM
  double now_s() const { return seconds_since(t0_); }
  void say(const std::string& s) { std::cout << "[" << std::fixed << std::setprecision(1) << now_s() << " s] " << s << std::endl; }
  bool finished() const { return phases_.finished(); }
  bool mission_started() const { return phases_.mission() != nullptr; }
  // The run's outcome: the first one stands (RunPhases::end).
  void end(const std::string& outcome, const std::string& detail) {
    if (!phases_.end(outcome, detail)) return;
    say("outcome: " + outcome + (detail.empty() ? "" : " (" + detail + ")"));
  }

  void subscribe() {
    bus_->subscribe<heartbeat_t>(channel::kHeartbeat, std::function<void(const heartbeat_t&, const ReceiveInfo&)>(
                                                  [this](const heartbeat_t& h, const ReceiveInfo& ri) {
      auto it = children_.find(h.component);
      if (it == children_.end()) return;
      Child& c = it->second;
      auto& counters = counters_[h.component][h.pid];
      for (int i = 0; i < h.num_counters; ++i) counters[h.counter_names[i]] = h.counter_values[i];
      hb_latency_ms_[h.component].push_back((ri.recv_utime - h.wall_utime) * 1e-3);
      update_inputs();
      if (h.pid != c.proc.pid()) return;  // a previous incarnation
      std::optional<double> progress;
      if (auto p = counters.find("progress"); p != counters.end()) progress = p->second;
      c.watch.heartbeat(now_s(), progress);
      if (h.state == heartbeat_t::STATE_READY && c.state.became_ready()) say(h.component + " ready");
      if (h.state == heartbeat_t::STATE_ERROR) end("fault", h.component + ": " + h.detail);
    }));
    // The last map the mapper published: what a respawned mapper starts from (mapper.restore_map).
    bus_->subscribe_raw(channel::kProjectedMap, [this](const RawMessage* rb, const std::string&) {
      occupancy_grid_t g;
      if (!decode_message(rb->data, static_cast<int>(rb->data_size), g) || g.run_id != run_id_) return;
      const auto* p = static_cast<const uint8_t*>(rb->data);
      last_projected_.assign(p, p + rb->data_size);
    });
    bus_->subscribe<sim_status_t>(channel::kSimStatus, std::function<void(const sim_status_t&, const ReceiveInfo&)>(
                                                    [this](const sim_status_t& s, const ReceiveInfo& ri) {
      clock_.update(s.utime);
      sim_holding_ = s.holding;
      sim_paused_ = s.paused;
      if (++clock_samples_ % 10 == 0) clock_latency_ms_.push_back((ri.recv_utime - s.wall_utime) * 1e-3);
      if (s.collided && mission_started())
        end("collided", s.collision_object + " at t = " + std::to_string(s.collision_utime * 1e-6) + " s");
    }));
    bus_->subscribe<master_status_t>(channel::kMasterStatus, std::function<void(const master_status_t&)>(
                                                          [this](const master_status_t& m) {
                                                            master_mode_ = m.mode;
                                                            if (mission_started()) schedule_->on_master_mode(m.mode, clock_.now_s());
                                                            if (m.mode == master_status_t::MODE_DONE && mission_started())
                                                              end(m.segments_skipped > 0 ? "completed_with_skips" : "completed",
                                                                  m.segments_skipped > 0 ? std::to_string(m.segments_skipped) +
                                                                                               " segment(s) skipped: " + m.reason
                                                                                         : "");
                                                            if (m.mode == master_status_t::MODE_ABORTED && mission_started())
                                                              end("aborted", m.reason);
                                                          }));
  }

  // lcm-logger; in lockstep detour-recorder, which the simulator waits for like a component, so that
  // the log loses nothing however loaded the machine is (components/recorder_main.cpp).
  void start_recorder() {
    std::vector<std::string> argv{"lcm-logger", "--lcm-url=" + std::string(kDefaultLcmUrl), "-f", "-q"};
    if (lockstep_)
      argv = {self_dir() + "/detour-recorder", "--lcm-url", kDefaultLcmUrl, "--run-id", std::to_string(run_id_),
              "--lockstep"};
    if (!opts_.record_depth_images) {
      argv.push_back(lockstep_ ? "--exclude" : "-v");
      argv.push_back(lockstep_ ? channel::kDepthImage : "--channel=DEPTH_IMAGE");
    }
    if (lockstep_) argv.push_back("--out");
    argv.push_back((dir_ / kLogFile).string());
    SpawnOptions so;
    so.log_file = (dir_ / "recorder.log").string();
    recorder_ = ChildProcess::spawn(argv, so);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // subscribed before anything talks
  }

  void spawn(const std::string& name) {
    Child& c = children_[name];
    c.name = name;
    SpawnOptions so;
    so.log_file = (dir_ / (name + ".log")).string();
    std::vector<std::string> argv{self_dir() + "/detour-" + name, "--config", (dir_ / "scenario.yaml").string(),
                                  "--lcm-url", kDefaultLcmUrl, "--run-id", std::to_string(run_id_)};
    if (name == "mapper" && c.respawns > 0 && !last_projected_.empty()) {
      // A respawned mapper does not start blind: it starts from the last map its predecessor published.
      const fs::path file = dir_ / ("mapper_restore_" + std::to_string(c.respawns) + ".lcm");
      std::ofstream(file, std::ios::binary)
          .write(reinterpret_cast<const char*>(last_projected_.data()), static_cast<std::streamsize>(last_projected_.size()));
      argv.insert(argv.end(), {"--set", "mapper.restore_map=" + file.string()});
      manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "restore", name,
                                  "last PROJECTED_MAP handed over (" + file.filename().string() + ")"});
    }
    c.proc = ChildProcess::spawn(argv, so);
    LivenessOptions lo;
    lo.heartbeat_timeout_s = opts_.heartbeat_timeout_s;
    lo.progress_timeout_s = opts_.progress_timeout_s;
    c.watch = LivenessWatch(lo);
    c.watch.start(now_s());  // grace until the first heartbeat
    c.busy_sampled = -1;
  }

  // Feeds every watch the count of its inputs published so far (the publishers' heartbeat counters).
  void update_inputs() {
    for (auto& [name, c] : children_) {
      const ComponentInputs in = component_inputs(name);
      if (in.wall_clock) {
        c.watch.inputs(now_s(), now_s());
        continue;
      }
      double n = 0;
      for (const auto& [comp, pids] : counters_) {
        if (comp == name) continue;
        for (const auto& [pid, counters] : pids)
          for (const auto& ch : in.channels)
            if (auto it = counters.find("pub." + ch); it != counters.end()) n += it->second;
      }
      c.watch.inputs(now_s(), n);
    }
  }

  bool wait_ready() {
    while (!stop_.load() && !finished()) {
      bus_->handle(20);
      check_children(false);
      bool all = true;
      for (auto& [n, c] : children_) all = all && c.state.ready();
      if (all) return true;
      if (now_s() > opts_.ready_timeout_s) {
        std::string missing;
        for (auto& [n, c] : children_)
          if (!c.state.ready()) missing += (missing.empty() ? "" : ", ") + n;
        end("fault", "not ready within " + std::to_string(static_cast<int>(opts_.ready_timeout_s)) + " s: " + missing);
        return false;
      }
    }
    if (stop_.load()) end("interrupted", "signal before the mission started");
    return false;
  }

  void start_mission() {
    phases_.start_mission(clock_.now_s(), now_s());  // one start, and never after the outcome (demanded)
    publish_event(run_event_t::EVENT_START_MISSION, "", "");
    phases_.mission()->start_sent_s = now_s();
    say("mission started");
  }

  void publish_event(int8_t event, const std::string& component, const std::string& detail) {
    run_event_t e{};
    e.utime = clock_.now_us();
    e.event = event;
    e.component = component;
    e.detail = detail;
    bus_->publish(channel::kRunEvent, e);
  }

  // Dead or silent children: respawn per policy, or end the run.
  void check_children(bool running) {
    for (auto& [name, c] : children_) {
      if (const std::optional<double> at = c.state.respawn_at()) {
        if (now_s() >= *at) {
          ++c.respawns;
          // Before the successor exists, so that nothing it publishes can come before the news of it
          // (the master holds for a respawned mapper's recovered map).
          publish_event(run_event_t::EVENT_FAULT, name, "respawned");
          c.state.respawned();
          spawn(name);
          say("respawned " + name + " (" + std::to_string(c.respawns) + "/" + std::to_string(opts_.max_respawns) + ")");
          manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "respawn", name, ""});
        }
        continue;
      }
      if (component_inputs(name).wall_clock) c.watch.inputs(now_s(), now_s());
      if (now_s() - c.busy_sampled >= 0.1) {  // starved is not dead either (LivenessOptions::busy_share)
        c.busy_sampled = now_s();
        if (auto b = busy_seconds(c.proc.pid())) c.watch.activity(now_s(), *b);
      }
      std::string why;
      if (!c.proc.running()) why = "exited (" + (c.proc.exit_status() ? c.proc.exit_status()->str() : "?") + ")";
      else why = c.watch.verdict(now_s());
      if (why.empty()) continue;
      std::string detail = name + " " + why;
      say("fault: " + detail);
      manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "fault", name, why});
      stats_.detected(now_s());
      publish_event(run_event_t::EVENT_FAULT, name, detail);
      bool may_respawn = running && std::find(opts_.respawn.begin(), opts_.respawn.end(), name) != opts_.respawn.end() &&
                         c.respawns < opts_.max_respawns;
      if (!may_respawn) {
        end("fault", detail);
        return;
      }
      c.proc.signal(SIGKILL);  // a frozen process must not come back to life beside its successor
      c.proc.wait(1.0);
      c.frozen_pid = -1;
      c.backoff_s = opts_.respawn_backoff_s * (1 << std::min(c.respawns, 10));
      c.state.killed(now_s() + c.backoff_s);
    }
  }

  void monitor() {
    while (!finished()) {
      if (stop_.load()) {
        end("interrupted", "signal");
        break;
      }
      bus_->handle(10);
      check_children(true);
      run_faults();
      run_phase::Flying* mission = phases_.mission();  // (monitor runs only once the mission started)
      DETOUR_DEMAND(mission != nullptr);
      // The start event may be lost (or the master respawned): repeat it while the master idles.
      if (master_mode_ == master_status_t::MODE_IDLE && now_s() - mission->start_sent_s > 0.5) {
        publish_event(run_event_t::EVENT_START_MISSION, "", "resume");
        mission->start_sent_s = now_s();
      }
      if (clock_.valid() && clock_.now_s() - mission->start_sim_s > opts_.timeout_s)
        end("timed_out", "mission not done after " + std::to_string(static_cast<int>(opts_.timeout_s)) + " s sim time");
      check_lockstep_stall();
    }
  }

  // Lockstep: the sim-time timeout cannot fire when sim time stands still (a lockstep component
  // that never acknowledges, e.g. one named in sim.lockstep_components that is not started).
  void check_lockstep_stall() {
    constexpr double kStallS = 30.0;
    if (!lockstep_) return;
    if (clock_.now_us() != stall_utime_) {
      stall_utime_ = clock_.now_us();
      stall_since_ = now_s();
    } else if (now_s() - stall_since_ > kStallS) {
      end("fault", "lockstep: sim time stuck at " + std::to_string(clock_.now_s()) + " s for " +
                       std::to_string(static_cast<int>(kStallS)) + " s (sim.log names the missing acknowledgements)");
    }
  }

  void finish() {
    const std::string outcome = phases_.outcome(), detail = phases_.detail();  // ending (ended() demands it)
    if (bus_ && lockstep_) {
      // Lockstep runs as fast as it can: stop the clock rather than fly on through the grace time.
      sim_command_t cmd{};
      cmd.utime = clock_.now_us();
      cmd.command = sim_command_t::COMMAND_PAUSE;
      sim_paused_ = false;
      bus_->publish(channel::kSimCommand, cmd);
    }
    if (bus_) {
      int8_t ev = outcome == "completed" || outcome == "completed_with_skips" ? run_event_t::EVENT_COMPLETED
                  : outcome == "collided"  ? run_event_t::EVENT_COLLIDED
                  : outcome == "timed_out" ? run_event_t::EVENT_TIMED_OUT
                  : outcome == "fault"     ? run_event_t::EVENT_FAULT
                                            : run_event_t::EVENT_STOPPED;
      publish_event(ev, "supervisor", detail);
      // Lockstep: once the simulator reports the pause it steps no more, so nothing new happens;
      // the mission's messages came before its outcome, and the recorder is stopped last and
      // writes what it has queued. The grace time ends there rather than after end_grace_s.
      // (Messages already sent still need a moment to arrive: 0.2 s after the pause is seen.)
      auto until = Clock::now() + std::chrono::duration<double>(opts_.end_grace_s);
      bool pause_seen = false;
      while (Clock::now() < until) {
        bus_->handle(10);
        if (lockstep_ && sim_paused_ && !pause_seen) {
          pause_seen = true;
          const auto soon = Clock::now() + std::chrono::duration<double>(0.2);
          if (soon < until) until = soon;
        }
      }
    }
    for (auto& [name, c] : children_)
      if (c.frozen_pid > 0 && c.frozen_pid == c.proc.pid()) c.proc.signal(SIGCONT);  // so that it can stop
    for (auto& [i, load] : loads_) load.stop(0.5, 0.5);
    // Reverse start order; the recorder last so it sees everything.
    for (auto it = opts_.components.rbegin(); it != opts_.components.rend(); ++it) {
      auto c = children_.find(*it);
      if (c == children_.end()) continue;
      ExitStatus st = c->second.proc.stop(1.0, 1.0);
      if (!(st.exited && st.code == 0)) say(*it + " stopped with " + st.str());
    }
    if (bus_) bus_->handle(50);  // the last (stopping) heartbeats carry the final counters
    if (recorder_.pid() > 0) recorder_.stop(2.0, 1.0);
    manifest_.faults_json = faults_json();
    manifest_.latency_json = latency_json();
    manifest_.udp_json = udp_counters_json(softnet_at_start_);
    manifest_.messages_json = messages_json({});
    manifest_.outcome = outcome;
    manifest_.detail = detail;
    manifest_.wall_s = now_s();
    manifest_.write(dir_);  // still partial until the report is written
    if (opts_.record && fs::exists(dir_ / kLogFile)) {
      try {
        sim::World world(config::load<sim::WorldSpec>(doc_, "world"));
        RunInfo info;
        info.title = fs::path(scenario_).stem().string() + ", seed " + std::to_string(seed_) + ", outcome " + outcome;
        info.shortest_safe = shortest_safe_length(world, config::load<mapper::MapperOptions>(doc_, "mapper").d_safe_m);
        info.mission = build_mission(load_mission(doc_));
        auto analysis = write_run_report(dir_.string(), world, load_metrics_options(doc_), info);
        print_summary(analysis.metrics);
        manifest_.messages_json = messages_json(analysis.metrics.messages);
        if (opts_.export_mcap) {
          mcap::ExportOptions mo;
          mo.convert.airframe_radius_m = load_metrics_options(doc_).airframe_radius_m;
          auto r = mcap::export_log((dir_ / kLogFile).string(), (dir_ / "run.mcap").string(), mo, world.obstacles());
          std::cout << "mcap: " << (dir_ / "run.mcap").string() << " (" << r.written << " messages)" << std::endl;
        }
      } catch (const std::exception& e) {
        std::cerr << "detour-supervisor: report failed: " << e.what() << std::endl;
        manifest_.detail += (manifest_.detail.empty() ? "" : "; ") + std::string("report failed: ") + e.what();
      }
    }
    manifest_.partial = outcome == "interrupted";
    manifest_.write(dir_);
    std::cout << "report: " << (dir_ / kSummaryFile).string() << std::endl;
    phases_.ended();
  }

  // ---- fault injection -------------------------------------------------------------------

  void run_faults() {
    const double sim = clock_.now_s();
    for (const auto& a : schedule_->due(sim, now_s())) execute(a);
    for (auto& [f, announced] : message_faults_) {
      if (announced || sim < f.from_s) continue;
      announced = true;
      std::ostringstream d;
      if (f.fraction > 0) d << "drop " << f.fraction * 100 << " % of " << f.channel;
      else d << "delay " << f.channel << " by " << f.delay_s << " s";
      d << " (sim " << f.from_s << " to " << std::min(f.until_s, 1e6) << " s)";
      inject(f.component, d.str());
    }
    bool degraded = master_mode_ == master_status_t::MODE_HOLDING || sim_holding_;
    for (auto& [n, c] : children_) degraded = degraded || !c.state.ready();  // starting, or awaiting its respawn
    stats_.sample(now_s(), sim, degraded, master_mode_ == master_status_t::MODE_HOLDING || sim_holding_);
  }

  void inject(const std::string& component, const std::string& detail) {
    stats_.injected(now_s());
    say("fault injection: " + component + ": " + detail);
    manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "inject", component, detail});
  }

  void execute(const faults::FaultAction& a) {
    using K = faults::FaultAction::Kind;
    auto it = children_.find(a.component);
    Child* c = it == children_.end() ? nullptr : &it->second;
    const bool alive = c && c->proc.running() && !c->state.respawn_at();
    std::ostringstream d;
    switch (a.kind) {
      case K::kKill:
        if (!alive) {
          say("fault injection skipped: " + a.component + " is not running");
          return;
        }
        c->proc.signal(SIGKILL);
        d << "kill (SIGKILL pid " << c->proc.pid() << ")";
        break;
      case K::kStop:
        if (!alive) {
          say("fault injection skipped: " + a.component + " is not running");
          return;
        }
        c->proc.signal(SIGSTOP);
        c->frozen_pid = c->proc.pid();
        d << "freeze (SIGSTOP pid " << c->proc.pid() << " for " << a.duration_s << " s)";
        break;
      case K::kContinue:
        if (!c || c->frozen_pid <= 0) return;  // killed and respawned meanwhile: the successor runs
        if (c->frozen_pid == c->proc.pid()) c->proc.signal(SIGCONT);
        say("fault injection: " + a.component + ": SIGCONT pid " + std::to_string(c->frozen_pid));
        manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "continue", a.component,
                                    "SIGCONT pid " + std::to_string(c->frozen_pid)});
        c->frozen_pid = -1;
        return;
      case K::kGust: {
        sim_command_t cmd{};
        cmd.utime = clock_.now_us();
        cmd.command = sim_command_t::COMMAND_GUST;
        for (int i = 0; i < 3; ++i) cmd.gust_force[i] = a.force_n[i];
        cmd.gust_duration = a.duration_s;
        bus_->publish(channel::kSimCommand, cmd);
        d << "gust [" << a.force_n[0] << ", " << a.force_n[1] << ", " << a.force_n[2] << "] N for " << a.duration_s << " s";
        inject("sim", d.str());
        return;
      }
      case K::kLoadStart: {
        SpawnOptions so;
        so.log_file = (dir_ / "load.log").string();
        loads_[a.event] = ChildProcess::spawn({self_dir() + "/detour-supervisor", "busy", std::to_string(a.core)}, so);
        d << "load: busy loop pinned to core " << a.core << " for " << a.duration_s << " s";
        inject("host", d.str());
        return;
      }
      case K::kLoadStop:
        if (auto l = loads_.find(a.event); l != loads_.end()) l->second.stop(0.5, 0.5);
        manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "continue", "host", "load ended"});
        return;
    }
    inject(a.component, d.str());
  }

  std::string faults_json() const {
    std::ostringstream o;
    o << "{\"detection_s\": " << opt_json(stats_.detection_s()) << ", \"recovery_s\": " << opt_json(stats_.recovery_s())
      << ", \"held_s\": " << opt_json(stats_.held_s()) << ", \"degraded_at_end\": " << (stats_.degraded_at_end() ? "true" : "false")
      << ", \"respawns\": {";
    bool first = true;
    for (const auto& [n, c] : children_) {
      o << (first ? "" : ", ") << inspect::json_escape(n) << ": " << c.respawns;
      first = false;
    }
    o << "}}";
    return o.str();
  }

  std::string latency_json() const {
    std::ostringstream o;
    o << "{\"sim_status\": " << percentiles_json(clock_latency_ms_) << ", \"heartbeat\": {";
    bool first = true;
    for (const auto& [n, v] : hb_latency_ms_) {
      o << (first ? "" : ", ") << inspect::json_escape(n) << ": " << percentiles_json(v);
      first = false;
    }
    o << "}}";
    return o.str();
  }

  // Per channel: published (every incarnation's last heartbeat, and the supervisor's own bus),
  // recorded by lcm-logger, lost on the way to it, and received by each process.
  std::string messages_json(const std::map<std::string, int64_t>& recorded) const {
    std::map<std::string, double> published;
    std::map<std::string, std::map<std::string, double>> received, dropped, lost, late;
    for (const auto& [comp, pids] : counters_)
      for (const auto& [pid, counters] : pids)
        for (const auto& [k, v] : counters) {
          if (k.rfind("pub.", 0) == 0) published[k.substr(4)] += v;
          if (k.rfind("rx.", 0) == 0) received[k.substr(3)][comp] += v;
          if (k.rfind("drop.", 0) == 0) dropped[k.substr(5)][comp] += v;
          if (k.rfind("lost.", 0) == 0) lost[k.substr(5)][comp] += v;
          if (k.rfind("late.", 0) == 0) late[k.substr(5)][comp] += v;
        }
    for (const auto& [ch, st] : bus_->stats()) published[ch] += static_cast<double>(st.published);
    std::ostringstream o;
    o << "{";
    bool first = true;
    for (const auto& [ch, pub] : published) {
      o << (first ? "\n    " : ",\n    ") << inspect::json_escape(ch) << ": {\"published\": " << static_cast<int64_t>(pub);
      first = false;
      auto r = recorded.find(ch);
      const bool skipped = ch == channel::kDepthImage && !opts_.record_depth_images;
      if (!recorded.empty() && !skipped) {
        const int64_t rec = r == recorded.end() ? 0 : r->second;
        o << ", \"recorded\": " << rec << ", \"lost_by_recorder\": " << std::max<int64_t>(0, static_cast<int64_t>(pub) - rec);
      }
      auto put = [&](const char* key, const std::map<std::string, std::map<std::string, double>>& m) {
        auto it = m.find(ch);
        if (it == m.end()) return;
        o << ", \"" << key << "\": {";
        bool f = true;
        for (const auto& [comp, n] : it->second) {
          o << (f ? "" : ", ") << inspect::json_escape(comp) << ": " << static_cast<int64_t>(n);
          f = false;
        }
        o << "}";
      };
      put("received", received);
      put("dropped_on_purpose", dropped);
      put("late_in_lockstep", late);  // arrived after the step that needs them: waited for (LockstepDelivery)
      put("lost_in_lockstep", lost);  // counted in acknowledgements, never arrived
      o << "}";
    }
    o << "}";
    return o.str();
  }

  void print_summary(const RunMetrics& m) {
    auto f = [](const std::optional<double>& v, int prec = 2) {
      if (!v) return std::string("–");
      std::ostringstream o;
      o << std::fixed << std::setprecision(prec) << *v;
      return o.str();
    };
    std::cout << "\n| outcome | V_max (m/s) | V̄ RRT* (m/s) | RRT* rate (Hz) | D_trv (m) | time (s) | min clearance (m) |\n"
              << "|---|---|---|---|---|---|---|\n"
              << "| " << phases_.outcome() << " | " << f(m.v_max) << " | " << f(m.v_mean_rrt) << " | " << f(m.rrt_rate_hz, 1)
              << " | " << f(m.distance_m, 1) << " | " << f(m.mission_time_s, 1) << " | " << f(m.min_clearance_m) << " |\n\n";
  }

  std::string scenario_;
  config::Document doc_;
  SupervisorOptions opts_;
  uint64_t seed_ = 1;
  int64_t run_id_ = 1;
  fs::path dir_;
  Manifest manifest_;
  int64_t softnet_at_start_ = softnet_dropped();
  std::unique_ptr<Bus> bus_;
  SimClock clock_;
  TransportFactory open_transport_;  // the bus (LcmTransport, from the program's main)
  ChildProcess recorder_;
  std::map<std::string, Child> children_;
  std::vector<uint8_t> last_projected_;  // the last PROJECTED_MAP (encoded), for a respawned mapper
  Clock::time_point t0_;
  RunPhases phases_;  // spawning, awaiting ready, flying, ending, ended (run_phases.hpp)
  bool lockstep_ = false;
  int64_t stall_utime_ = -1;
  double stall_since_ = 0;
  int master_mode_ = master_status_t::MODE_IDLE;
  faults::FaultOptions fault_opts_;
  std::unique_ptr<faults::FaultSchedule> schedule_;
  faults::FaultStats stats_;
  std::vector<std::pair<faults::MessageFault, bool>> message_faults_;  // announced yet
  std::map<int, ChildProcess> loads_;                                  // busy loops, by event
  bool sim_holding_ = false;
  bool sim_paused_ = false;  // the last SIM_STATUS said paused
  int64_t clock_samples_ = 0;
  std::map<std::string, std::map<int32_t, std::map<std::string, double>>> counters_;  // component, pid
  std::map<std::string, std::vector<double>> hb_latency_ms_;
  std::vector<double> clock_latency_ms_;
};

}  // namespace

void check_scenario(const std::string& scenario, const std::vector<std::string>& sets) {
  (void)load_checked_scenario(scenario, sets);
}

int run_main(int argc, char** argv, const std::atomic<bool>& stop, const char* usage, const TransportFactory& open_transport) {
  std::string scenario, out;
  std::vector<std::string> sets;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw config::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--set") sets.push_back(next());
    else if (a.rfind("--set=", 0) == 0) sets.push_back(a.substr(6));
    else if (a == "--out") out = next();
    else if (a.rfind("--out=", 0) == 0) out = a.substr(6);
    else if (a == "--help" || a == "-h") {
      std::cout << usage;
      return 0;
    } else if (a.rfind("--", 0) == 0) throw config::Error("unknown argument '" + a + "'");
    else if (scenario.empty()) scenario = a;
    else throw config::Error("one scenario only (got '" + scenario + "' and '" + a + "')");
  }
  if (scenario.empty()) throw config::Error("run needs a SCENARIO file");
  Run run(scenario, sets, out, stop, open_transport);
  return run.execute();
}

}  // namespace detour::supervisor
