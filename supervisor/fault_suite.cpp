// The fault suite (detour-supervisor faults) and the `load` fault's busy loop (detour-supervisor busy).
#include "supervisor/fault_suite.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "components/core/config.hpp"
#include "supervisor/faults.hpp"
#include "supervisor/report.hpp"
#include "supervisor/sweep.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {
namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

std::string flow_yaml(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

}  // namespace

std::vector<PoolStart> pool_starts(const PoolCounts& c, int jobs, int lockstep_jobs) {
  std::vector<PoolStart> out;
  const int active = c.alone_active + c.timed_active + c.lockstep_active;
  if (c.alone_left > 0 || c.alone_active > 0) {
    if (active == 0 && c.alone_left > 0) out.push_back({PoolStart::kAlone, 0});
    return out;
  }
  if (jobs <= 1) {
    if (active == 0 && c.timed_left > 0) out.push_back({PoolStart::kTimed, 0});
    else if (active == 0 && c.lockstep_left > 0) out.push_back({PoolStart::kLockstep, 0});
    return out;
  }
  int timed = c.timed_active;
  for (std::size_t left = c.timed_left; left > 0 && timed < jobs; --left, ++timed) out.push_back({PoolStart::kTimed, 0});
  const bool beside_timed = timed > 0;
  int lockstep = c.lockstep_active;
  for (std::size_t left = c.lockstep_left; left > 0 && lockstep < (beside_timed ? jobs : lockstep_jobs); --left, ++lockstep)
    out.push_back({PoolStart::kLockstep, beside_timed ? 19 : 0});
  return out;
}

// A busy loop pinned to one core: the `load` fault.
int busy_main(int argc, char** argv, const std::atomic<bool>& stop) {
  const int core = argc > 2 ? std::atoi(argv[2]) : 0;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) std::cerr << "busy: cannot pin to core " << core << std::endl;
  volatile uint64_t spins = 0;
  while (!stop.load(std::memory_order_relaxed)) spins = spins + 1;
  return 0;
}

// The fault suite: each config/faults/*.yaml becomes a sweep (worlds x seeds) in OUT/<name>/, whose
// runs are made (and resumed) from one pool (pool_starts); then each sweep's results, and one row per
// fault in OUT/faults.md and OUT/faults.csv.
int faults_main(int argc, char** argv, const std::atomic<bool>& stop) {
  std::string out = std::string(DETOUR_SOURCE_DIR) + "/build/faults";
  int seeds = 5, jobs = auto_jobs();
  double speed = 4.0;
  // World 1 by default: its pillars put every fault into detours, and the suite stays within 20
  // minutes at 5 seeds on two cores (16 min measured); --worlds world1,world2 adds the U-trap (about twice as long).
  std::vector<std::string> only, worlds{"world1"};
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw config::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--seeds") seeds = std::atoi(next().c_str());
    else if (a == "--jobs") {
      const std::string v = next();
      jobs = v == "auto" ? auto_jobs() : std::atoi(v.c_str());
    } else if (a == "--speed") {
      const std::string v = next();
      char* end = nullptr;
      speed = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(speed > 0.0 && speed <= 30.0))
        throw config::Error("--speed must be a number above 0 and at most 30 m/s, got '" + v + "'");
    }
    else if (a == "--only") only = split_list(next());
    else if (a == "--worlds") worlds = split_list(next());
    else throw config::Error("faults: unknown argument '" + a + "'");
  }
  if (seeds < 1 || seeds > 1000) throw config::Error("--seeds must be 1 to 1000");
  if (jobs < 1 || jobs > 64) throw config::Error("--jobs must be 1 to 64");
  const fs::path src(DETOUR_SOURCE_DIR);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(src / "config/faults"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const fs::path root = fs::absolute(out);
  fs::create_directories(root);

  struct Kind {
    std::string name, description, sweep_file;
    bool lockstep = false, alone = false;
    SweepSpec spec;
    std::vector<SweepRun> runs;
  };
  std::vector<Kind> kinds;
  std::vector<std::string> known;  // every fault's name, for --only's check
  for (const auto& f : files) {
    config::Document doc = config::Document::load_file(f.string());
    for (const auto& k : doc.root().keys())
      if (k != "fault" && k != "faults") doc.root().fail(k, "unknown section (a fault file has `fault` and `faults`)");
    auto entry = config::load<faults::SuiteEntry>(doc, "fault");
    (void)config::load<faults::FaultOptions>(doc, "faults");
    if (entry.name.empty()) entry.name = f.stem().string();
    known.push_back(entry.name);
    if (!only.empty() && std::find(only.begin(), only.end(), entry.name) == only.end()) continue;
    YAML::Emitter e;
    e << YAML::BeginMap << YAML::Key << "sweep" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << ("fault " + entry.name);
    e << YAML::Key << "scenarios" << YAML::Value << YAML::BeginSeq;
    for (const auto& w : worlds) e << (src / "config/scenarios" / (w + ".yaml")).string();
    e << YAML::EndSeq << YAML::Key << "speeds" << YAML::Value << YAML::Flow << std::vector<double>{speed};
    const int kind_jobs = entry.jobs > 0 ? std::min(entry.jobs, jobs) : jobs;
    e << YAML::Key << "seeds" << YAML::Value << seeds << YAML::Key << "jobs" << YAML::Value << kind_jobs;
    e << YAML::Key << "set" << YAML::Value << YAML::BeginSeq << "supervisor.plots=false";
    if (entry.lockstep) e << "sim.lockstep=true";
    if (doc.root().has("faults")) e << ("faults=" + flow_yaml(doc.root().node()["faults"]));
    for (const auto& kv : entry.set) e << kv;
    e << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
    fs::create_directories(root / entry.name);
    const std::string sweep_file = (root / entry.name / "sweep.yaml").string();
    std::ofstream(sweep_file) << "# generated by detour-supervisor faults from " << f.string() << "\n" << e.c_str() << "\n";
    Kind k{entry.name,
           entry.description + (entry.lockstep ? " (lockstep)" : "") + (kind_jobs == 1 ? " (one run at a time)" : ""),
           sweep_file, entry.lockstep, kind_jobs == 1};
    k.spec = load_sweep_spec(config::Document::load_file(sweep_file));
    k.runs = expand_sweep(k.spec, sweep_file, (root / k.name).string());
    kinds.push_back(std::move(k));
  }
  for (const auto& name : only)
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw config::Error("faults: --only names an unknown fault '" + name + "' (config/faults/ has: " + list + ")");
    }
  if (kinds.empty()) throw config::Error("faults: no fault selected (see config/faults/)");

  // One pool for the whole suite rather than one sweep after another, so that no fault waits for the
  // last run of the one before (pool_starts says which run starts when).
  struct Job {
    std::size_t kind, index;
  };
  std::vector<Job> queue[3];  // by PoolStart::Kind
  std::size_t kept = 0;
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    std::size_t pending = 0;
    for (std::size_t i = 0; i < kinds[k].runs.size(); ++i) {
      if (run_finished((root / kinds[k].name / kinds[k].runs[i].dir).string())) continue;
      ++pending;
      queue[kinds[k].alone ? PoolStart::kAlone : kinds[k].lockstep ? PoolStart::kLockstep : PoolStart::kTimed].push_back({k, i});
    }
    kept += kinds[k].runs.size() - pending;
    std::cout << "fault " << kinds[k].name << ": " << kinds[k].description << "; " << pending << " of "
              << kinds[k].runs.size() << " runs to make" << std::endl;
  }
  std::vector<std::string> kept_dirs;
  for (const auto& kind : kinds)
    for (const auto& r : kind.runs) kept_dirs.push_back((root / kind.name / r.dir).string());
  // A suite resumed after the code changed would mix two codes' figures in one table: said, not hidden.
  const std::string other_code = other_code_note(kept_dirs, source_git_revision());
  if (!other_code.empty())
    std::cout << "warning: " << root.string() << ": " << other_code
              << "; they are kept, not flown again: give another --out for a suite of this code alone" << std::endl;
  const std::size_t total = queue[0].size() + queue[1].size() + queue[2].size();
  std::cout << "fault suite: " << total << " runs to make (" << kept << " kept from before): " << queue[PoolStart::kAlone].size()
            << " alone, " << queue[PoolStart::kTimed].size() << " at wall-clock time " << jobs << " at a time, "
            << queue[PoolStart::kLockstep].size() << " in lockstep beside them; folder " << root.string() << std::endl;
  const std::string supervisor = fs::canonical("/proc/self/exe").string();
  struct Active {
    Job job;
    PoolStart::Kind kind;
    ChildProcess proc;
  };
  std::vector<Active> active;
  std::size_t next[3] = {0, 0, 0}, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (done < total && !stop.load()) {
    PoolCounts c;
    c.alone_left = queue[PoolStart::kAlone].size() - next[PoolStart::kAlone];
    c.timed_left = queue[PoolStart::kTimed].size() - next[PoolStart::kTimed];
    c.lockstep_left = queue[PoolStart::kLockstep].size() - next[PoolStart::kLockstep];
    for (const auto& a : active)
      ++(a.kind == PoolStart::kAlone ? c.alone_active : a.kind == PoolStart::kTimed ? c.timed_active : c.lockstep_active);
    for (const PoolStart& p : pool_starts(c, jobs, auto_jobs_lockstep())) {
      const Job j = queue[p.kind][next[p.kind]++];
      const Kind& k = kinds[j.kind];
      active.push_back({j, p.kind, spawn_run(k.runs[j.index], root / k.name, supervisor, p.nice)});
    }
    for (auto it = active.begin(); it != active.end();) {
      if (it->proc.running()) {
        ++it;
        continue;
      }
      ++done;
      const Kind& k = kinds[it->job.kind];
      const SweepRun& r = k.runs[it->job.index];
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "[" << done << "/" << total << "] " << k.name << " " << r.label << ": "
                << run_outcome(root / k.name / r.dir, it->proc) << "  (" << fmt_duration(elapsed) << ")" << std::endl;
      it = active.erase(it);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (stop.load()) {
    for (auto& a : active) a.proc.stop(3.0, 2.0);
    std::cout << "fault suite interrupted; finished runs are kept, run the same command again to resume" << std::endl;
    return 130;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& k : kinds) {
    std::cout << "\n=== fault " << k.name << ": " << k.description << std::endl;
    write_sweep_results(k.spec, k.runs, (root / k.name).string(),
                        "Runs: " + std::to_string(k.runs.size()) + ", made in the fault suite's pool (" +
                            std::to_string(total) + " runs of all faults in " + fmt_duration(wall) + ", up to " +
                            std::to_string(jobs) + " wall-clock runs at a time).");
  }

  std::vector<faults::FaultRun> runs;
  for (const auto& k : kinds) {
    for (const auto& r : k.runs) {
      faults::FaultRun fr;
      fr.fault = k.name;
      fr.world = r.world;
      fr.seed = r.seed;
      const fs::path d = root / k.name / r.dir;
      try {
        YAML::Node man = YAML::LoadFile((d / "manifest.json").string());
        fr.outcome = man["outcome"].as<std::string>();
        fr.completed = fr.outcome == "completed";
        fr.collided = fr.outcome == "collided";
        const YAML::Node f = man["faults"];
        auto opt = [](const YAML::Node& n) -> std::optional<double> {
          if (!n || n.IsNull()) return std::nullopt;
          return n.as<double>();
        };
        if (f && f.IsMap()) {
          fr.detection_s = opt(f["detection_s"]);
          fr.recovery_s = opt(f["recovery_s"]);
          fr.held_s = opt(f["held_s"]).value_or(0.0);
        }
        if (fs::exists(d / kMetricsFile)) {
          YAML::Node m = YAML::LoadFile((d / kMetricsFile).string());
          fr.collided = fr.collided || (m["collided"] && m["collided"].as<bool>());
        }
      } catch (const std::exception& e) {
        fr.outcome = "missing";
      }
      runs.push_back(fr);
    }
  }
  auto rows = faults::summarize(runs);
  std::ostringstream md;
  md << faults::faults_markdown(rows, "Fault suite");
  md << "\nCommand: `detour-supervisor";
  for (int i = 1; i < argc; ++i) md << " " << argv[i];
  md << "` (tools/faults runs it; the same command resumes).\n";
  if (!other_code.empty()) md << "\n**Mixed code:** " << other_code << ".\n";
  md << "\nWorlds " ;
  for (std::size_t i = 0; i < worlds.size(); ++i) md << (i ? ", " : "") << worlds[i];
  md << " at " << speed << " m/s, " << seeds << " seed(s) each. Detection: fault injected to the supervisor's "
     << "verdict (wall). Recovery: injection to the last return to health (every process ready, neither the master "
     << "nor the simulator holding; wall). Time held: sim seconds the master or the simulator held position.\n\n";
  for (const auto& k : kinds) md << "- **" << k.name << "**: " << k.description << "\n";
  md << "\nRuns not completed:\n\n";
  bool any = false;
  for (const auto& r : runs)
    if (!r.completed) {
      md << "- " << r.fault << " " << r.world << " seed " << r.seed << ": " << r.outcome << "\n";
      any = true;
    }
  if (!any) md << "- none\n";
  std::ofstream(root / "faults.md") << md.str();
  std::ofstream(root / "faults.csv") << faults::faults_csv(rows);
  std::cout << "\n" << md.str() << "\ntable: " << (root / "faults.md").string() << "\ncsv:   " << (root / "faults.csv").string()
            << std::endl;
  return 0;
}

}  // namespace detour::supervisor
