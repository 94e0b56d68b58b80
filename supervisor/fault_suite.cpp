// The fault suite (detour-supervisor faults) and the `load` fault's busy loop (detour-supervisor busy).
#include "supervisor/fault_suite.hpp"

#include <sched.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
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

// The fault suite: each config/faults/*.yaml becomes a sweep (worlds x seeds) in OUT/<name>/, run
// (and resumed) by sweep_main; then one row per fault in OUT/faults.md and OUT/faults.csv.
int faults_main(int argc, char** argv, const std::atomic<bool>& stop) {
  std::string out = std::string(DETOUR_SOURCE_DIR) + "/build/faults";
  int seeds = 5, jobs = auto_jobs();
  double speed = 4.0;
  // World 1 by default: its pillars put every fault into detours, and the suite stays within 20
  // minutes at 5 seeds on two cores; --worlds world1,world2 adds the U-trap (about twice as long).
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
    } else if (a == "--speed") speed = std::atof(next().c_str());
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
  };
  std::vector<Kind> kinds;
  for (const auto& f : files) {
    config::Document doc = config::Document::load_file(f.string());
    for (const auto& k : doc.root().keys())
      if (k != "fault" && k != "faults") doc.root().fail(k, "unknown section (a fault file has `fault` and `faults`)");
    auto entry = config::load<faults::SuiteEntry>(doc, "fault");
    (void)config::load<faults::FaultOptions>(doc, "faults");
    if (entry.name.empty()) entry.name = f.stem().string();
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
    kinds.push_back({entry.name, entry.description + (entry.lockstep ? " (lockstep)" : "") +
                                     (kind_jobs == 1 ? " (one run at a time)" : ""),
                     sweep_file});
  }
  if (kinds.empty()) throw config::Error("faults: no fault selected (see config/faults/)");

  for (const auto& k : kinds) {
    std::cout << "\n=== fault " << k.name << ": " << k.description << std::endl;
    std::vector<std::string> args{"detour-supervisor", "sweep", k.sweep_file, "--out", (root / k.name).string()};
    std::vector<char*> av;
    for (auto& s : args) av.push_back(s.data());
    av.push_back(nullptr);
    int rc = sweep_main(static_cast<int>(args.size()), av.data(), stop);
    if (rc == 130 || stop.load()) {
      std::cout << "fault suite interrupted; run the same command again to resume" << std::endl;
      return 130;
    }
  }

  std::vector<faults::FaultRun> runs;
  for (const auto& k : kinds) {
    config::Document doc = config::Document::load_file(k.sweep_file);
    for (const auto& r : expand_sweep(config::load<SweepSpec>(doc, "sweep"), k.sweep_file)) {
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
