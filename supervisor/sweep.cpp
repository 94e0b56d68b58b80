// Sweeps (see sweep.hpp).
#include "supervisor/sweep.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "components/child_process.hpp"
#include "sim/world.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/report.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(part);
  return out;
}

std::string fmt_speed(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string fmt_duration(double s) {
  int t = static_cast<int>(std::lround(s));
  std::ostringstream o;
  if (t >= 3600) o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60) o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else o << t << "s";
  return o.str();
}

// Flattens the scalar keys of metrics.json (objects as a.b) into CSV columns.
void flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      flatten(it->second, prefix.empty() ? it->first.as<std::string>() : prefix + "." + it->first.as<std::string>(), out);
  } else if (n.IsScalar()) {
    (*out)[prefix] = n.Scalar();
  } else if (n.IsNull()) {
    (*out)[prefix] = "";
  }
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const std::string& sweep_file) {
  fs::path base = fs::absolute(sweep_file).parent_path();
  // Extra grid axes: the cartesian product of every key's values.
  std::vector<std::vector<std::string>> combos{{}};
  for (const auto& axis : spec.grid) {
    auto eq = axis.find('=');
    if (eq == std::string::npos) throw config::Error("sweep.grid: '" + axis + "' is not key=v1,v2,...");
    std::string key = axis.substr(0, eq);
    std::vector<std::vector<std::string>> next;
    for (const auto& c : combos)
      for (const auto& v : split(axis.substr(eq + 1), ',')) {
        auto n = c;
        n.push_back(key + "=" + v);
        next.push_back(n);
      }
    combos = next;
  }
  std::vector<SweepRun> runs;
  for (const auto& sc : spec.scenarios) {
    fs::path p = fs::path(sc).is_absolute() ? fs::path(sc) : base / sc;
    if (!fs::exists(p)) throw config::Error(sweep_file + ": sweep.scenarios: " + p.string() + ": file not found");
    for (double v : spec.speeds)
      for (const auto& combo : combos)
        for (int s = spec.first_seed; s < spec.first_seed + spec.seeds; ++s) {
          SweepRun r;
          r.scenario = fs::canonical(p).string();
          r.world = p.stem().string();
          r.speed = v;
          r.seed = s;
          r.sets = spec.set;
          r.sets.push_back("mission.cruise_speed=" + fmt_speed(v));
          r.sets.push_back("vehicle.MPC_XY_CRUISE=" + fmt_speed(v));
          r.sets.push_back("seed=" + std::to_string(s));
          std::string cell = r.world + "-v" + fmt_speed(v);
          r.label = r.world + " " + fmt_speed(v) + " m/s seed " + std::to_string(s);
          for (const auto& kv : combo) {
            r.sets.push_back(kv);
            cell += "-" + kv;
            r.label += " " + kv;
          }
          for (char& ch : cell)
            if (ch == '/' || ch == ' ' || ch == '=') ch = '_';
          std::ostringstream d;
          d << cell << "/seed-" << std::setw(3) << std::setfill('0') << s;
          r.dir = d.str();
          runs.push_back(r);
        }
  }
  return runs;
}

bool run_finished(const std::string& run_dir) {
  fs::path d(run_dir);
  if (!fs::exists(d / "manifest.json") || !fs::exists(d / kMetricsFile)) return false;
  try {
    YAML::Node m = YAML::LoadFile((d / "manifest.json").string());
    return m["partial"] && !m["partial"].as<bool>() && m["outcome"] && m["outcome"].as<std::string>() != "running" &&
           m["outcome"].as<std::string>() != "interrupted";
  } catch (const YAML::Exception&) {
    return false;
  }
}

int sweep_main(int argc, char** argv, const std::atomic<bool>& stop) {
  std::string file, out;
  int jobs_override = 0;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw config::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--jobs") {
      std::string v = next();
      jobs_override = std::atoi(v.c_str());
      if (jobs_override < 1 || jobs_override > 64) throw config::Error("--jobs " + v + ": must be 1 to 64");
    } else if (a == "--out") out = next();
    else if (a.rfind("--", 0) == 0) throw config::Error("unknown argument '" + a + "'");
    else if (file.empty()) file = a;
    else throw config::Error("one sweep file only");
  }
  if (file.empty()) throw config::Error("sweep needs a SWEEP.yaml file");
  config::Document doc = config::Document::load_file(file);
  for (const auto& k : doc.root().keys())
    if (k != "sweep") doc.root().fail(k, "unknown section (a sweep file has only `sweep`)");
  SweepSpec spec = config::load<SweepSpec>(doc, "sweep");
  if (jobs_override > 0) spec.jobs = jobs_override;
  std::vector<SweepRun> runs = expand_sweep(spec, file);
  if (out.empty()) out = (fs::path("runs") / ("sweep-" + fs::path(file).stem().string())).string();
  fs::path root = fs::absolute(out);
  fs::create_directories(root);

  const std::string isolate = std::string(DETOUR_SOURCE_DIR) + "/tools/isolate";
  const std::string supervisor = fs::canonical("/proc/self/exe").string();
  const bool tty = isatty(STDOUT_FILENO);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!run_finished((root / runs[i].dir).string())) pending.push_back(i);
  std::cout << spec.name << ": " << runs.size() << " runs, " << runs.size() - pending.size() << " already done, "
            << pending.size() << " to run with " << spec.jobs << " at a time; folder " << root.string() << std::endl;

  struct Active {
    std::size_t index;
    ChildProcess proc;
    std::chrono::steady_clock::time_point started;
  };
  std::vector<Active> active;
  std::size_t next = 0, done = 0;
  double run_seconds = 0;
  auto progress = [&](const std::string& line) {
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double per_run = done > 0 ? run_seconds / done : 0;
    double eta = per_run * static_cast<double>(pending.size() - done) / spec.jobs;
    if (tty) {
      const int width = 30;
      int filled = pending.empty() ? width : static_cast<int>(width * done / pending.size());
      std::cout << "\r\033[K" << line << "\n[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
                << done << "/" << pending.size() << "  elapsed " << fmt_duration(elapsed)
                << (done > 0 ? "  ETA " + fmt_duration(eta) : "") << std::flush;
    } else {
      std::cout << "[" << done << "/" << pending.size() << "] " << line << (done > 0 ? "  (ETA " + fmt_duration(eta) + ")" : "")
                << std::endl;
    }
  };
  while ((next < pending.size() || !active.empty()) && !stop.load()) {
    while (next < pending.size() && static_cast<int>(active.size()) < spec.jobs) {
      const SweepRun& r = runs[pending[next++]];
      fs::path dir = root / r.dir;
      fs::create_directories(dir);
      std::vector<std::string> argv{isolate, supervisor, "run", r.scenario, "--out", dir.string()};
      for (const auto& s : r.sets) {
        argv.push_back("--set");
        argv.push_back(s);
      }
      SpawnOptions so;
      so.log_file = (dir / "supervisor.log").string();
      active.push_back({pending[next - 1], ChildProcess::spawn(argv, so), std::chrono::steady_clock::now()});
    }
    for (auto it = active.begin(); it != active.end();) {
      if (it->proc.running()) {
        ++it;
        continue;
      }
      ++done;
      run_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
      const SweepRun& r = runs[it->index];
      std::string outcome = "failed (" + it->proc.exit_status()->str() + ")";
      try {
        YAML::Node m = YAML::LoadFile((root / r.dir / "manifest.json").string());
        outcome = m["outcome"].as<std::string>();
      } catch (const std::exception&) {
      }
      progress(r.label + ": " + outcome);
      it = active.erase(it);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (tty) std::cout << std::endl;
  if (stop.load()) {
    for (auto& a : active) a.proc.stop(3.0, 2.0);
    std::cout << "sweep interrupted; finished runs are kept, run the same command again to resume" << std::endl;
    return 130;
  }
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // results.csv: one row per run; table.md: the paper's table.
  std::vector<RunRow> rows;
  std::vector<std::map<std::string, std::string>> flat;
  std::vector<std::string> columns{"world", "speed", "seed", "label", "dir", "outcome"};
  for (const auto& r : runs) {
    fs::path d = root / r.dir;
    std::map<std::string, std::string> f{{"world", r.world}, {"speed", fmt_speed(r.speed)},
                                         {"seed", std::to_string(r.seed)}, {"label", r.label}, {"dir", r.dir}};
    try {
      f["outcome"] = YAML::LoadFile((d / "manifest.json").string())["outcome"].as<std::string>();
    } catch (const std::exception&) {
      f["outcome"] = "missing";
    }
    if (fs::exists(d / kMetricsFile)) {
      try {
        YAML::Node j = YAML::LoadFile((d / kMetricsFile).string());
        std::map<std::string, std::string> m;
        flatten(j, "", &m);
        for (const auto& [k, v] : m) {
          if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
          f[k] = v;
        }
        rows.push_back({r.world, r.speed, r.seed, read_metrics_json((d / kMetricsFile).string())});
      } catch (const std::exception& e) {
        std::cerr << "sweep: cannot read " << (d / kMetricsFile).string() << ": " << e.what() << std::endl;
      }
    }
    flat.push_back(f);
  }
  {
    std::ofstream csv(root / "results.csv");
    for (std::size_t i = 0; i < columns.size(); ++i) csv << (i ? "," : "") << csv_cell(columns[i]);
    csv << "\n";
    for (const auto& f : flat) {
      for (std::size_t i = 0; i < columns.size(); ++i) {
        auto it = f.find(columns[i]);
        csv << (i ? "," : "") << (it == f.end() ? "" : csv_cell(it->second));
      }
      csv << "\n";
    }
  }
  // The paper's trajectory figure: per world, every run of every speed over each other.
  std::vector<std::string> figures;
  std::map<std::string, std::string> scenario_of;
  for (const auto& r : runs) scenario_of[r.world] = r.scenario;
  for (const auto& [world_name, scenario_file] : scenario_of) {
    try {
      config::Document sd = config::Document::load_file(scenario_file);
      sim::World world(config::load<sim::WorldSpec>(sd, "world"));
      std::map<std::string, std::vector<Trajectory>> by_speed;
      for (const auto& r : runs) {
        fs::path log = root / r.dir / kLogFile;
        if (r.world != world_name || !fs::exists(log)) continue;
        by_speed[fmt_speed(r.speed) + " m/s"].push_back(analyse_log(log.string(), world, {}).trace.mission_positions());
      }
      if (by_speed.empty()) continue;
      std::string png = "trajectories-" + world_name + ".png";
      plot_sweep(by_speed, world, (root / png).string(), spec.name + ": " + world_name);
      figures.push_back(png);
    } catch (const std::exception& e) {
      std::cerr << "sweep: no trajectory figure for " << world_name << ": " << e.what() << std::endl;
    }
  }
  std::ostringstream table;
  table << "# " << spec.name << "\n\n" << paper_table(rows) << "\n"
        << "Runs: " << runs.size() << " (" << pending.size() << " run now, " << runs.size() - pending.size()
        << " kept from before). Wall time of this sweep: " << fmt_duration(wall) << " with " << spec.jobs
        << " job(s) at a time.\n";
  for (const auto& f : figures) table << "\n![" << f << "](" << f << ")\n";
  std::ofstream(root / "table.md") << table.str();
  std::cout << "\n" << table.str() << "\nresults: " << (root / "results.csv").string() << "\ntable:   "
            << (root / "table.md").string() << std::endl;
  return 0;
}

}  // namespace detour::supervisor
