// detour-supervisor: starts a scenario's processes, waits until each is ready, starts the mission,
// watches heartbeats and faults, records the bus, computes the metrics and stops everything cleanly.
//   detour-supervisor run SCENARIO [--set k=v]... [--out DIR]
//   detour-supervisor sweep SWEEP.yaml [--jobs N] [--out DIR]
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

#include <detour/camera_trigger_t.hpp>
#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/map_request_t.hpp>
#include <detour/mapper_config_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_command_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/child_process.hpp"
#include "components/runtime.hpp"
#include "mapper/mapper_options.hpp"
#include "planner/master.hpp"
#include "planner/mission.hpp"
#include "planner/rrt_star.hpp"
#include "sim/simulator.hpp"
#include "supervisor/inspect.hpp"
#include "supervisor/report.hpp"
#include "supervisor/supervisor_options.hpp"
#include "supervisor/sweep.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string self_dir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

std::string shell_line(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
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
  (void)config::load<MetricsOptions>(doc, "metrics");
}

std::string type_hashes_json() {
  std::ostringstream o;
  o << "{";
  auto add = [&](const char* name, int64_t h, bool last = false) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    o << "\"" << name << "\": \"" << buf << "\"" << (last ? "" : ", ");
  };
  add("camera_trigger_t", camera_trigger_t::getHash());
  add("depth_image_t", depth_image_t::getHash());
  add("heartbeat_t", heartbeat_t::getHash());
  add("map_request_t", map_request_t::getHash());
  add("mapper_config_t", mapper_config_t::getHash());
  add("master_status_t", master_status_t::getHash());
  add("mission_t", mission_t::getHash());
  add("occupancy_grid_t", occupancy_grid_t::getHash());
  add("path_t", path_t::getHash());
  add("plan_request_t", plan_request_t::getHash());
  add("run_event_t", run_event_t::getHash());
  add("setpoint_t", setpoint_t::getHash());
  add("sim_command_t", sim_command_t::getHash());
  add("sim_status_t", sim_status_t::getHash());
  add("vehicle_state_t", vehicle_state_t::getHash(), true);
  o << "}";
  return o.str();
}

std::string yaml_to_json(const YAML::Node& n) {
  std::ostringstream o;
  if (n.IsMap()) {
    o << "{";
    bool first = true;
    for (auto it = n.begin(); it != n.end(); ++it) {
      o << (first ? "" : ", ") << inspect::json_escape(it->first.as<std::string>()) << ": " << yaml_to_json(it->second);
      first = false;
    }
    o << "}";
  } else if (n.IsSequence()) {
    o << "[";
    for (std::size_t i = 0; i < n.size(); ++i) o << (i ? ", " : "") << yaml_to_json(n[i]);
    o << "]";
  } else if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    char* end = nullptr;
    std::strtod(s.c_str(), &end);
    bool number = !s.empty() && end && *end == '\0' && s != "nan" && s != ".nan" && s.find_first_of("xX") == std::string::npos;
    if (number) o << s;
    else if (s == "true" || s == "false") o << s;
    else o << inspect::json_escape(s);
  } else {
    o << "null";
  }
  return o.str();
}

struct Manifest {
  std::string scenario_file, outcome = "running", detail, lcm_url, started_at;
  int64_t run_id = 0;
  uint64_t seed = 1;
  bool partial = true;
  std::string config_json;
  double wall_s = 0;
  struct Event {
    double wall_s;  // wall clock, seconds since the epoch
    double run_s;   // seconds since the run started
    std::string kind, component, detail;  // kind: fault | respawn
  };
  std::vector<Event> events;

  void write(const fs::path& dir) const {
    utsname u{};
    uname(&u);
    std::ostringstream o;
    o << "{\n  \"tool\": \"detour-supervisor\",\n"
      << "  \"git_revision\": " << inspect::json_escape(shell_line("git -C '" DETOUR_SOURCE_DIR "' rev-parse HEAD 2>/dev/null")) << ",\n"
      << "  \"git_dirty\": " << (shell_line("git -C '" DETOUR_SOURCE_DIR "' status --porcelain 2>/dev/null | head -1").empty() ? "false" : "true") << ",\n"
      << "  \"scenario\": " << inspect::json_escape(scenario_file) << ",\n"
      << "  \"run_id\": " << run_id << ",\n  \"seed\": " << seed << ",\n"
      << "  \"started_at\": " << inspect::json_escape(started_at) << ",\n"
      << "  \"host\": {\"name\": " << inspect::json_escape(u.nodename) << ", \"system\": " << inspect::json_escape(std::string(u.sysname) + " " + u.release)
      << ", \"machine\": " << inspect::json_escape(u.machine) << ", \"cores\": " << std::thread::hardware_concurrency() << "},\n"
      << "  \"lcm_url\": " << inspect::json_escape(lcm_url) << ",\n"
      << "  \"message_types\": " << type_hashes_json() << ",\n"
      << "  \"partial\": " << (partial ? "true" : "false") << ",\n"
      << "  \"outcome\": " << inspect::json_escape(outcome) << ",\n"
      << "  \"detail\": " << inspect::json_escape(detail) << ",\n"
      << "  \"wall_time_s\": " << wall_s << ",\n"
      << "  \"events\": [";
    for (std::size_t i = 0; i < events.size(); ++i) {
      const Event& e = events[i];
      o << (i ? ",\n    " : "\n    ") << std::fixed << std::setprecision(3) << "{\"wall_s\": " << e.wall_s
        << ", \"run_s\": " << e.run_s << ", \"kind\": " << inspect::json_escape(e.kind)
        << ", \"component\": " << inspect::json_escape(e.component) << ", \"detail\": " << inspect::json_escape(e.detail)
        << "}";
    }
    o << "],\n  \"config\": " << config_json << "\n}\n";
    fs::path tmp = dir / "manifest.json.tmp";
    std::ofstream(tmp) << o.str();
    fs::rename(tmp, dir / "manifest.json");  // atomic: a killed run never leaves half a manifest
  }
};

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Child {
  std::string name;
  ChildProcess proc;
  int respawns = 0;
  double last_heartbeat_wall = -1;  // seconds since run start
  bool ready = false;
  std::optional<double> respawn_at;  // pending respawn (run seconds)
  double backoff_s = 0.5;
};

class Run {
 public:
  Run(std::string scenario, std::vector<std::string> sets, std::string out) : scenario_(std::move(scenario)) {
    ProcessArgs args;
    args.config_file = scenario_;
    args.sets = std::move(sets);
    doc_ = load_scenario(args);
    validate_scenario(doc_);
    opts_ = config::load<SupervisorOptions>(doc_, "supervisor");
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
    {
      std::ofstream(dir_ / "scenario.yaml") << "# resolved scenario (includes and --set applied)\n" << doc_.to_string() << "\n";
    }
    manifest_.scenario_file = fs::absolute(scenario_).string();
    manifest_.run_id = run_id_;
    manifest_.seed = seed_;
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
    bus_ = std::make_unique<Bus>(kDefaultLcmUrl, run_id_);
    subscribe();
    if (opts_.record) start_recorder();
    for (const auto& name : opts_.components) spawn(name);
    say("run " + std::to_string(run_id_) + " in " + dir_.string());
    bool all_ready = wait_ready();
    if (all_ready && !finished()) start_mission();
    if (all_ready) monitor();
    finish();
    return outcome_ == "completed" ? 0 : (outcome_ == "interrupted" ? 130 : 3);
  }

 private:
  double now_s() const { return seconds_since(t0_); }
  void say(const std::string& s) { std::cout << "[" << std::fixed << std::setprecision(1) << now_s() << " s] " << s << std::endl; }
  bool finished() const { return !outcome_.empty(); }
  void end(const std::string& outcome, const std::string& detail) {
    if (finished()) return;
    outcome_ = outcome;
    detail_ = detail;
    say("outcome: " + outcome + (detail.empty() ? "" : " (" + detail + ")"));
  }

  void subscribe() {
    bus_->subscribe<heartbeat_t>("HEARTBEAT", std::function<void(const heartbeat_t&)>([this](const heartbeat_t& h) {
      auto it = children_.find(h.component);
      if (it == children_.end()) return;
      Child& c = it->second;
      if (h.pid != c.proc.pid()) return;  // a previous incarnation
      c.last_heartbeat_wall = now_s();
      if (h.state == heartbeat_t::STATE_READY && !c.ready) {
        c.ready = true;
        say(h.component + " ready");
      }
      if (h.state == heartbeat_t::STATE_ERROR) end("fault", h.component + ": " + h.detail);
    }));
    bus_->subscribe<sim_status_t>("SIM_STATUS", std::function<void(const sim_status_t&)>([this](const sim_status_t& s) {
      clock_.update(s.utime);
      if (s.collided && mission_started_)
        end("collided", s.collision_object + " at t = " + std::to_string(s.collision_utime * 1e-6) + " s");
    }));
    bus_->subscribe<master_status_t>("MASTER_STATUS", std::function<void(const master_status_t&)>(
                                                          [this](const master_status_t& m) {
                                                            master_mode_ = m.mode;
                                                            if (m.mode == master_status_t::MODE_DONE && mission_started_)
                                                              end("completed", "");
                                                          }));
  }

  void start_recorder() {
    std::vector<std::string> argv{"lcm-logger", "--lcm-url=" + std::string(kDefaultLcmUrl), "-f", "-q"};
    if (!opts_.record_depth_images) {
      argv.push_back("-v");
      argv.push_back("--channel=DEPTH_IMAGE");
    }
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
    c.proc = ChildProcess::spawn(argv, so);
    c.ready = false;
    c.last_heartbeat_wall = now_s();  // grace until the first heartbeat
    c.respawn_at.reset();
  }

  bool wait_ready() {
    while (!g_stop.load() && !finished()) {
      bus_->handle(20);
      check_children(false);
      bool all = true;
      for (auto& [n, c] : children_) all = all && c.ready;
      if (all) return true;
      if (now_s() > opts_.ready_timeout_s) {
        std::string missing;
        for (auto& [n, c] : children_)
          if (!c.ready) missing += (missing.empty() ? "" : ", ") + n;
        end("fault", "not ready within " + std::to_string(static_cast<int>(opts_.ready_timeout_s)) + " s: " + missing);
        return false;
      }
    }
    if (g_stop.load()) end("interrupted", "signal before the mission started");
    return false;
  }

  void start_mission() {
    mission_started_ = true;
    mission_start_sim_s_ = clock_.now_s();
    publish_event(run_event_t::EVENT_START_MISSION, "", "");
    last_start_sent_ = now_s();
    say("mission started");
  }

  void publish_event(int8_t event, const std::string& component, const std::string& detail) {
    run_event_t e{};
    e.utime = clock_.now_us();
    e.event = event;
    e.component = component;
    e.detail = detail;
    bus_->publish("RUN_EVENT", e);
  }

  // Dead or silent children: respawn per policy, or end the run.
  void check_children(bool running) {
    for (auto& [name, c] : children_) {
      if (c.respawn_at) {
        if (now_s() >= *c.respawn_at) {
          spawn(name);
          ++c.respawns;
          say("respawned " + name + " (" + std::to_string(c.respawns) + "/" + std::to_string(opts_.max_respawns) + ")");
          manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "respawn", name, ""});
          publish_event(run_event_t::EVENT_FAULT, name, "respawned");
        }
        continue;
      }
      std::string why;
      if (!c.proc.running()) why = "exited (" + (c.proc.exit_status() ? c.proc.exit_status()->str() : "?") + ")";
      else if (now_s() - c.last_heartbeat_wall > opts_.heartbeat_timeout_s)
        why = "silent for " + std::to_string(now_s() - c.last_heartbeat_wall).substr(0, 4) + " s";
      if (why.empty()) continue;
      std::string detail = name + " " + why;
      say("fault: " + detail);
      manifest_.events.push_back({wall_utime() * 1e-6, now_s(), "fault", name, why});
      publish_event(run_event_t::EVENT_FAULT, name, detail);
      bool may_respawn = running && std::find(opts_.respawn.begin(), opts_.respawn.end(), name) != opts_.respawn.end() &&
                         c.respawns < opts_.max_respawns;
      if (!may_respawn) {
        end("fault", detail);
        return;
      }
      c.proc.signal(SIGKILL);  // a frozen process must not come back to life beside its successor
      c.proc.wait(1.0);
      c.backoff_s = opts_.respawn_backoff_s * (1 << std::min(c.respawns, 10));
      c.respawn_at = now_s() + c.backoff_s;
    }
  }

  void monitor() {
    while (!finished()) {
      if (g_stop.load()) {
        end("interrupted", "signal");
        break;
      }
      bus_->handle(10);
      check_children(true);
      // The start event may be lost (or the master respawned): repeat it while the master idles.
      if (master_mode_ == master_status_t::MODE_IDLE && now_s() - last_start_sent_ > 0.5) {
        publish_event(run_event_t::EVENT_START_MISSION, "", "resume");
        last_start_sent_ = now_s();
      }
      if (clock_.valid() && clock_.now_s() - mission_start_sim_s_ > opts_.timeout_s)
        end("timed_out", "mission not done after " + std::to_string(static_cast<int>(opts_.timeout_s)) + " s sim time");
    }
  }

  void finish() {
    if (bus_) {
      int8_t ev = outcome_ == "completed"   ? run_event_t::EVENT_COMPLETED
                  : outcome_ == "collided"  ? run_event_t::EVENT_COLLIDED
                  : outcome_ == "timed_out" ? run_event_t::EVENT_TIMED_OUT
                  : outcome_ == "fault"     ? run_event_t::EVENT_FAULT
                                            : run_event_t::EVENT_STOPPED;
      publish_event(ev, "supervisor", detail_);
      auto until = Clock::now() + std::chrono::duration<double>(opts_.end_grace_s);
      while (Clock::now() < until) bus_->handle(10);
    }
    // Reverse start order; the recorder last so it sees everything.
    for (auto it = opts_.components.rbegin(); it != opts_.components.rend(); ++it) {
      auto c = children_.find(*it);
      if (c == children_.end()) continue;
      ExitStatus st = c->second.proc.stop(1.0, 1.0);
      if (!(st.exited && st.code == 0)) say(*it + " stopped with " + st.str());
    }
    if (recorder_.pid() > 0) recorder_.stop(2.0, 1.0);
    manifest_.outcome = outcome_;
    manifest_.detail = detail_;
    manifest_.wall_s = now_s();
    manifest_.write(dir_);  // still partial until the report is written
    if (opts_.record && fs::exists(dir_ / kLogFile)) {
      try {
        sim::World world(config::load<sim::WorldSpec>(doc_, "world"));
        RunInfo info;
        info.title = fs::path(scenario_).stem().string() + ", seed " + std::to_string(seed_) + ", outcome " + outcome_;
        auto analysis = write_run_report(dir_.string(), world, config::load<MetricsOptions>(doc_, "metrics"), info);
        print_summary(analysis.metrics);
      } catch (const std::exception& e) {
        std::cerr << "detour-supervisor: report failed: " << e.what() << std::endl;
        manifest_.detail += (manifest_.detail.empty() ? "" : "; ") + std::string("report failed: ") + e.what();
      }
    }
    manifest_.partial = outcome_ == "interrupted";
    manifest_.write(dir_);
    std::cout << "report: " << (dir_ / kSummaryFile).string() << std::endl;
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
              << "| " << outcome_ << " | " << f(m.v_max) << " | " << f(m.v_mean_rrt) << " | " << f(m.rrt_rate_hz, 1)
              << " | " << f(m.distance_m, 1) << " | " << f(m.mission_time_s, 1) << " | " << f(m.min_clearance_m) << " |\n\n";
  }

  std::string scenario_;
  config::Document doc_;
  SupervisorOptions opts_;
  uint64_t seed_ = 1;
  int64_t run_id_ = 1;
  fs::path dir_;
  Manifest manifest_;
  std::unique_ptr<Bus> bus_;
  SimClock clock_;
  ChildProcess recorder_;
  std::map<std::string, Child> children_;
  Clock::time_point t0_;
  bool mission_started_ = false;
  double mission_start_sim_s_ = 0, last_start_sent_ = 0;
  int master_mode_ = master_status_t::MODE_IDLE;
  std::string outcome_, detail_;
};

const char* kUsage =
    "usage: detour-supervisor run SCENARIO [--set key.path=value]... [--out DIR]\n"
    "       detour-supervisor sweep SWEEP.yaml [--jobs N] [--out DIR]\n"
    "Runs must happen inside a private network namespace (tools/run and tools/sweep do that).\n";

int run_main(int argc, char** argv) {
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
      std::cout << kUsage;
      return 0;
    } else if (a.rfind("--", 0) == 0) throw config::Error("unknown argument '" + a + "'");
    else if (scenario.empty()) scenario = a;
    else throw config::Error("one scenario only (got '" + scenario + "' and '" + a + "')");
  }
  if (scenario.empty()) throw config::Error("run needs a SCENARIO file");
  Run run(scenario, sets, out);
  return run.execute();
}

}  // namespace
}  // namespace detour::supervisor

int main(int argc, char** argv) {
  using namespace detour::supervisor;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  try {
    std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "run") return run_main(argc, argv);
    if (cmd == "sweep") return sweep_main(argc, argv, g_stop);
    std::cout << kUsage;
    return cmd == "--help" || cmd == "-h" ? 0 : 2;
  } catch (const detour::config::Error& e) {
    std::cerr << "detour-supervisor: configuration error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "detour-supervisor: error: " << e.what() << std::endl;
    return 1;
  }
}
