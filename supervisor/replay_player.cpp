// The replay player (tools/replay): an LCM log player that skips the channels of the components it
// re-runs and keeps them on sim time. A lockstep run (sim.lockstep) is played in lockstep: after each
// recorded SIM_STATUS step the player waits, as detour-sim does, until every re-run lockstep component
// has acknowledged it, so the components see the same batches of messages as in the original run and
// a replay of unchanged code repeats it exactly. A free-running run is paced by the recorded receive
// times (as lcm-logplayer does, which cannot skip channels by name list nor wait for a component).
#include "supervisor/replay_player.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <detour/heartbeat_t.hpp>
#include <detour/lockstep_ack_t.hpp>
#include <detour/sim_status_t.hpp>

#include "supervisor/child_process.hpp"
#include "components/lockstep.hpp"
#include "components/loop.hpp"
#include "components/scenario.hpp"
#include "components/transport.hpp"
#include "mapper/mapper_options.hpp"
#include "components/core/mission.hpp"
#include "sim/simulator.hpp"
#include "supervisor/inspect.hpp"
#include "supervisor/replay.hpp"
#include "supervisor/report.hpp"
#include "supervisor/run_route.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {
namespace {

constexpr const char* kReplayUsage =
    "usage: detour-supervisor replay RUN_DIR [--rerun mapper,planner,master] [--out DIR] [--speed X]\n"
    "  Plays RUN_DIR/bus.lcmlog without the recorded outputs of the re-run components (default: mapper),\n"
    "  runs those components live on the recorded inputs, records DIR/bus.lcmlog (default\n"
    "  RUN_DIR/replay-<components>), writes DIR/metrics.json, summary.md and diff.json / diff.md against\n"
    "  the original. Lockstep runs replay in lockstep (as fast as the components go); free-running runs\n"
    "  at the recorded pace times --speed (default 1). Must run in a private network namespace\n"
    "  (tools/replay does that).\n";

struct Fail : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string self_dir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

// The bus of the replay: raw publishing of recorded bytes, acknowledgements and heartbeats, on the
// Transport interface (LcmTransport: the main bus and, for LOCKSTEP and SETPOINT, the side bus).
// It writes the new log itself: every played event as published, then what the re-run components
// answer, as it receives them. (lcm-logger, a process of its own, lost up to a third of the played
// messages here when the player outran it on a loaded machine; the player cannot lose its own.)
class PlayerBus {
 public:
  PlayerBus(const TransportFactory& open, const std::string& url, const std::string& log,
            const std::vector<std::string>& live)
      : transport_(open_transport(open, url)), log_(open_log(log)) {
    // The re-run components publish the lockstep-bus channels there in lockstep, on the main bus
    // when free-running: a subscription to them listens on both. The player itself publishes on
    // the main bus only (it never calls use_lockstep_bus).
    transport_->subscribe(channel::kLockstep, [this](const RawMessage& m, const std::string&) {
      lockstep_ack_t a{};
      if (decode_message(m.data, static_cast<int>(m.data_size), a)) acks_[a.component] = std::max(acked(a.component), a.utime);
    });
    for (const auto& ch : live)
      transport_->subscribe(ch, [this](const RawMessage& m, const std::string& channel) {
        record(channel, m.recv_utime, static_cast<const uint8_t*>(m.data), static_cast<int>(m.data_size));
      });
    transport_->subscribe(channel::kHeartbeat, [this](const RawMessage& m, const std::string&) {
      heartbeat_t h{};
      if (decode_message(m.data, static_cast<int>(m.data_size), h)) heard_.insert(h.component);
    });
  }
  void publish(const std::string& channel, const uint8_t* data, int size) {
    transport_->publish(channel, data, size);
    record(channel, wall_utime(), data, size);
  }
  void handle(int timeout_ms) { transport_->handle(timeout_ms); }
  void flush() { log_->flush(); }  // before the log is read back
  int64_t acked(const std::string& c) const {
    auto it = acks_.find(c);
    return it == acks_.end() ? -1 : it->second;
  }
  bool heard(const std::string& c) const { return heard_.count(c) > 0; }

 private:
  static std::unique_ptr<Transport> open_transport(const TransportFactory& open, const std::string& url) {
    try {
      return open(url);
    } catch (const std::runtime_error& e) {
      throw Fail("cannot open the LCM bus " + url + ": " + e.what());
    }
  }
  static std::unique_ptr<record::LogWriter> open_log(const std::string& log) {
    try {
      return std::make_unique<record::LogWriter>(log);
    } catch (const std::runtime_error& e) {
      throw Fail("cannot write " + log);
    }
  }
  void record(const std::string& channel, int64_t t, const uint8_t* data, int size) {
    try {
      log_->write(channel, t, data, static_cast<std::size_t>(size));
    } catch (const std::runtime_error&) {
      throw Fail("cannot write the replay log");
    }
  }
  std::unique_ptr<Transport> transport_;
  std::unique_ptr<record::LogWriter> log_;
  std::map<std::string, int64_t> acks_;
  std::set<std::string> heard_;
};

using WallClock = std::chrono::steady_clock;
double since(WallClock::time_point t0) { return std::chrono::duration<double>(WallClock::now() - t0).count(); }

struct Child {
  std::string name;
  ChildProcess proc;
};

void check_alive(std::vector<Child>& children, const fs::path& out) {
  for (auto& c : children)
    if (!c.proc.running())
      throw Fail("detour-" + c.name + " ended during the replay (" + c.proc.exit_status()->str() + "); see " +
                 (out / (c.name + ".log")).string());
}

int64_t manifest_run_id(const fs::path& dir) {
  std::ifstream in(dir / "manifest.json");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto k = s.find("\"run_id\"");
  if (k == std::string::npos) return 0;
  return std::atoll(s.c_str() + s.find(':', k) + 1);
}

}  // namespace

int replay_main(int argc, char** argv, const TransportFactory& open_transport) {
  fs::path run_dir, out;
  std::string rerun_list = "mapper";
  double speed = 1.0;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw config::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kReplayUsage;
      return 0;
    } else if (a == "--rerun") {
      rerun_list = value();
    } else if (a == "--out") {
      out = value();
    } else if (a == "--speed") {
      speed = std::atof(value().c_str());
      if (!(speed > 0 && speed <= 100)) throw config::Error("--speed must be in (0, 100]");
    } else if (!a.empty() && a[0] == '-') {
      throw config::Error("replay: unknown option '" + a + "'\n" + kReplayUsage);
    } else if (run_dir.empty()) {
      run_dir = a;
    } else {
      throw config::Error("replay: more than one RUN_DIR\n" + std::string(kReplayUsage));
    }
  }
  if (run_dir.empty()) throw config::Error(std::string("replay: RUN_DIR missing\n") + kReplayUsage);
  std::vector<std::string> rerun;
  try {
    rerun = parse_rerun(rerun_list);
  } catch (const std::invalid_argument& e) {
    throw config::Error(std::string("replay: ") + e.what());
  }
  const fs::path log = run_dir / "bus.lcmlog";
  if (!fs::exists(log)) throw Fail("replay: " + log.string() + " not found (is " + run_dir.string() + " a run folder?)");
  if (!fs::exists(run_dir / "scenario.yaml")) throw Fail("replay: " + (run_dir / "scenario.yaml").string() + " not found");

  // Refuse before anything starts: foreign fingerprints, missing depth frames.
  LogCheck check = check_log(log.string());
  // LOCKSTEP is never played (the re-run components' own acknowledgements are live): a log made
  // before lockstep_ack_t counted messages per channel still replays.
  std::erase_if(check.mismatches, [](const FingerprintMismatch& m) { return m.channel == channel::kLockstep; });
  if (!check.mismatches.empty()) {
    std::string msg = "replay: " + log.string() + " was recorded with other message types than this build (another revision?); refusing to replay:";
    for (const auto& m : check.mismatches) msg += "\n  " + m.message();
    throw Fail(msg);
  }
  const bool has_depth = check.counts.count(channel::kDepthImage) && check.counts.at(channel::kDepthImage) > 0;
  if (!has_depth && std::find(rerun.begin(), rerun.end(), "mapper") != rerun.end())
    throw Fail("replay: " + log.string() + " has no depth frames (DEPTH_IMAGE): the run was recorded with "
               "supervisor.record_depth_images: false (sweeps leave them out), so the mapper cannot be re-run; fly it "
               "again with --set supervisor.record_depth_images=true, or re-run only the planner or master");
  if (!check.problem.empty()) std::cerr << "replay: note: " << check.problem << " (playing what is readable)\n";
  if (check.sim_steps_missing > 0)
    std::cerr << "replay: note: the recording lacks " << check.sim_steps_missing << " of " << check.sim_steps + check.sim_steps_missing
              << " simulator steps (SIM_STATUS lost by the recorder); at those steps the re-run components see the"
                 " recorded messages one step late\n";
  if (!std::getenv("DETOUR_ISOLATED"))
    throw Fail("replay: refusing to publish outside a private network namespace; use tools/replay (tools/isolate)");

  std::string joined;
  for (const auto& r : rerun) joined += (joined.empty() ? "" : "-") + r;
  if (out.empty()) out = run_dir / ("replay-" + joined);
  fs::create_directories(out);
  for (const char* f : {"bus.lcmlog", "metrics.json", "diff.json", "diff.md"}) fs::remove(out / f);
  config::Document doc = config::Document::load_file((run_dir / "scenario.yaml").string());
  std::ofstream(out / "scenario.yaml") << "# replay of " << fs::absolute(run_dir).string() << " (re-run: " << rerun_list
                                       << ")\n" << doc.to_string() << "\n";
  const int64_t run_id = manifest_run_id(run_dir);
  const bool lockstep = scenario_lockstep(doc);
  std::vector<std::string> lockstep_members{"mapper", "planner", "master"};
  if (lockstep && doc.section("sim").has("lockstep_components"))
    lockstep_members = doc.section("sim").node()["lockstep_components"].as<std::vector<std::string>>();
  std::vector<std::string> waited;  // re-run components the player waits for at each step
  if (lockstep)
    for (const auto& r : rerun)
      if (std::find(lockstep_members.begin(), lockstep_members.end(), r) != lockstep_members.end()) waited.push_back(r);

  std::set<std::string> dropped{channel::kLockstep, channel::kHeartbeat};  // the live ones are recorded instead
  std::vector<std::string> compared;
  for (const auto& r : rerun)
    for (const auto& ch : outputs_of(r)) {
      dropped.insert(ch);
      compared.push_back(ch);
    }

  std::vector<std::string> live{channel::kLockstep, channel::kHeartbeat};
  live.insert(live.end(), compared.begin(), compared.end());
  PlayerBus bus(open_transport, kDefaultLcmUrl, (out / "bus.lcmlog").string(), live);
  std::vector<Child> children;
  for (const auto& r : rerun) {
    SpawnOptions so;
    so.log_file = (out / (r + ".log")).string();
    children.push_back({r, ChildProcess::spawn({self_dir() + "/detour-" + r, "--config", (out / "scenario.yaml").string(),
                                                "--lcm-url", kDefaultLcmUrl, "--run-id", std::to_string(run_id)},
                                               so)});
  }
  auto t0 = WallClock::now();
  for (const auto& c : children) {
    while (!bus.heard(c.name)) {
      check_alive(children, out);
      if (since(t0) > 30) throw Fail("replay: detour-" + c.name + " sent no heartbeat within 30 s");
      bus.handle(50);
    }
  }
  std::cout << "replay: " << log.string() << " -> " << (out / "bus.lcmlog").string() << " re-running " << rerun_list
            << (waited.empty() ? " (paced by the recorded times)" : " (in lockstep)") << std::endl;

  int64_t played = 0, skipped = 0, steps = 0, first_ts = -1;
  const auto play_t0 = WallClock::now();
  inspect::read_log(log.string(), [&](const inspect::LogEvent& ev) {
    if (dropped.count(ev.channel)) {
      ++skipped;
      return true;
    }
    if (waited.empty()) {  // free-running: the recorded pace
      if (first_ts < 0) first_ts = ev.timestamp;
      const double due = (ev.timestamp - first_ts) * 1e-6 / speed;
      while (since(play_t0) < due) bus.handle(std::max(1, static_cast<int>((due - since(play_t0)) * 1000)));
    }
    bus.publish(ev.channel, ev.data, ev.size);
    ++played;
    bus.handle(0);  // the components' answers, into the log as they come
    if (waited.empty() || ev.channel != channel::kSimStatus) return true;
    sim_status_t st;
    if (st.decode(ev.data, 0, ev.size) < 0) return true;
    // A new step: wait for every re-run lockstep component, resending as detour-sim does.
    auto ws = WallClock::now(), resent = ws;
    auto pending = [&] {
      for (const auto& w : waited)
        if (bus.acked(w) < st.utime) return true;
      return false;
    };
    while (pending()) {
      bus.handle(10);
      if (since(resent) > 0.2) {
        check_alive(children, out);
        bus.publish(ev.channel, ev.data, ev.size);
        resent = WallClock::now();
      }
      if (since(ws) > 30) {
        std::string who;
        for (const auto& w : waited)
          if (bus.acked(w) < st.utime) who += " " + w;
        throw Fail("replay: no acknowledgement of sim time " + std::to_string(st.utime * 1e-6) + " s within 30 s from" + who);
      }
    }
    ++steps;
    return true;
  });
  for (auto end = WallClock::now(); since(end) < 0.5;) bus.handle(50);  // the last answers
  for (auto it = children.rbegin(); it != children.rend(); ++it) {
    ExitStatus s = it->proc.stop(1.0, 1.0);
    if (!(s.exited && s.code == 0)) std::cerr << "replay: detour-" << it->name << " stopped with " << s.str() << "\n";
  }
  std::cout << "replay: played " << played << " messages (" << skipped << " left out: the re-run components' recorded outputs, LOCKSTEP, HEARTBEAT), " << steps
            << " lockstep steps, " << since(play_t0) << " s wall" << std::endl;

  bus.flush();
  // The new run's report, then the diff against the original.
  sim::World world(config::load<sim::WorldSpec>(doc, "world"));
  RunInfo info;
  info.title = "replay of " + run_dir.filename().string() + " (re-run: " + rerun_list + ")";
  info.shortest_safe = shortest_safe_length(world, config::load<mapper::MapperOptions>(doc, "mapper").d_safe_m);
  info.mission = build_mission(load_mission(doc));
  auto analysis = write_run_report(out.string(), world, load_metrics_options(doc), info);
  ReplayDiff diff = diff_logs(log.string(), (out / "bus.lcmlog").string(), compared);
  diff.original_steps_missing = check.sim_steps_missing;
  std::ofstream(out / "diff.json") << diff.json();
  std::ofstream(out / "diff.md") << diff.markdown();
  std::cout << "outcome: " << analysis.metrics.outcome << "\n" << diff.markdown() << "report: " << (out / "summary.md").string()
            << "\ndiff: " << (out / "diff.md").string() << std::endl;
  return 0;
}

}  // namespace detour::supervisor
