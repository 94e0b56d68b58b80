// Sweeps (see sweep.hpp).
#include "supervisor/sweep.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "supervisor/child_process.hpp"
#include "components/core/mission.hpp"
#include "sim/world.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/report.hpp"
#include "supervisor/world_gen.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {

std::string fmt_duration(double s) {
  int t = static_cast<int>(std::lround(s));
  std::ostringstream o;
  if (t >= 3600) o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60) o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else o << t << "s";
  return o.str();
}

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

// Flattens metrics.json into CSV columns: objects as a.b, lists as one flow-style cell.
void flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      flatten(it->second, prefix.empty() ? it->first.as<std::string>() : prefix + "." + it->first.as<std::string>(), out);
  } else if (n.IsScalar()) {
    (*out)[prefix] = n.Scalar();
  } else if (n.IsNull()) {
    (*out)[prefix] = "";
  } else if (n.IsSequence()) {  // e.g. skipped_segments, collision_point: one cell in flow style
    YAML::Emitter e;
    e << YAML::Flow << n;
    (*out)[prefix] = e.c_str();
  }
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

namespace {

// One scenario: what its runs share (scenario, world, kind, mission, altitude, sets) and its speeds;
// expand_sweep adds speed, grid values and seed.
struct Cell {
  SweepRun run;
  std::vector<double> speeds;
};

std::optional<double> mission_altitude(const MissionSpec& m) {
  if (m.type == "survey") return m.altitude;
  if (!m.waypoints.empty()) return m.waypoints.front().z();
  return std::nullopt;
}

std::string world_name(const std::string& kind, const std::string& mission, int seed, std::optional<double> altitude) {
  std::string n = kind + "-" + mission + "-w" + std::to_string(seed);
  if (altitude) n += "-a" + fmt_speed(*altitude);
  return n;
}

// Generates (deterministically) and writes every world of the spec's `generated` entries.
std::vector<Cell> generated_cells(const SweepSpec& spec, const std::string& sweep_file, const fs::path& worlds_dir) {
  std::vector<Cell> cells;
  const std::string config_dir = std::string(DETOUR_SOURCE_DIR) + "/config";
  for (std::size_t gi = 0; gi < spec.generated.size(); ++gi) {
    const GeneratedGroup& g = spec.generated[gi];
    const std::string where = sweep_file + ": sweep.generated[" + std::to_string(gi) + "]";
    std::vector<std::optional<double>> altitudes;
    for (double a : g.altitudes) altitudes.emplace_back(a);
    if (altitudes.empty()) altitudes.emplace_back(std::nullopt);
    for (const auto& kind : g.kinds) {
      const auto& known = world_kinds();
      if (std::find(known.begin(), known.end(), kind) == known.end())
        throw config::Error(where + ".kinds: unknown kind '" + kind + "'");
      for (double ws : g.world_seeds)
        for (const auto& alt : altitudes) {
          config::Document d = config::Document::from_string("{}", where);
          d.apply_set("gen.kind=" + kind);
          d.apply_set("gen.mission=" + g.mission);
          d.apply_set("gen.seed=" + std::to_string(static_cast<int>(ws)));
          if (alt) d.apply_set("gen.altitude_m=" + fmt_speed(*alt));
          for (const auto& kv : g.options) d.apply_set("gen." + kv);
          WorldGenOptions o = config::load<WorldGenOptions>(d, "gen");
          GeneratedWorld w = generate_world(o);
          w.name = world_name(kind, g.mission, o.seed, alt);
          Cell c;
          c.run.scenario = write_generated(w, worlds_dir.string(), config_dir);
          c.run.world = w.name;
          c.run.kind = kind;
          c.run.mission = g.mission;
          c.run.altitude = mission_altitude(w.mission);
          c.run.sets = spec.set;
          c.run.sets.insert(c.run.sets.end(), g.set.begin(), g.set.end());
          c.speeds = g.speeds.empty() ? spec.speeds : g.speeds;
          cells.push_back(c);
        }
    }
  }
  return cells;
}

}  // namespace

std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const std::string& sweep_file, const std::string& sweep_dir) {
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
  std::vector<Cell> cells;
  for (const auto& sc : spec.scenarios) {
    fs::path p = fs::path(sc).is_absolute() ? fs::path(sc) : base / sc;
    if (!fs::exists(p)) throw config::Error(sweep_file + ": sweep.scenarios: " + p.string() + ": file not found");
    Cell c;
    c.run.scenario = fs::canonical(p).string();
    c.run.world = c.run.kind = p.stem().string();
    MissionSpec m = load_mission(config::Document::load_file(c.run.scenario));
    c.run.mission = m.type;
    c.run.altitude = mission_altitude(m);
    c.run.sets = spec.set;
    c.speeds = spec.speeds;
    cells.push_back(c);
  }
  if (!spec.generated.empty()) {
    if (sweep_dir.empty()) throw config::Error(sweep_file + ": sweep.generated needs the sweep folder");
    auto g = generated_cells(spec, sweep_file, fs::absolute(sweep_dir) / "worlds");
    cells.insert(cells.end(), g.begin(), g.end());
  }
  std::vector<SweepRun> runs;
  for (const auto& c : cells)
    for (double v : c.speeds)
      for (const auto& combo : combos)
        for (int s = spec.first_seed; s < spec.first_seed + spec.seeds; ++s) {
          SweepRun r = c.run;
          r.speed = v;
          r.seed = s;
          r.sets.push_back("mission.cruise_speed=" + fmt_speed(v));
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
  return runs;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "";
}

namespace {

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

std::string scalar_or(const YAML::Node& n, const std::string& fallback = "") {
  return n && n.IsScalar() ? n.Scalar() : fallback;
}

}  // namespace

std::vector<RunRow> sweep_rows(const std::vector<SweepRun>& runs, const std::string& sweep_dir) {
  std::vector<RunRow> rows;
  for (const auto& r : runs) {
    const fs::path d = fs::path(sweep_dir) / r.dir;
    RunRow row;
    static_cast<RunIdentity&>(row) = r;
    row.cruise = r.speed;
    if (fs::exists(d / "manifest.json")) {
      try {
        YAML::Node man = YAML::LoadFile((d / "manifest.json").string());
        row.outcome = scalar_or(man["outcome"], "failed");
        row.detail = scalar_or(man["detail"]);
        row.host = scalar_or(man["host"]["name"]);
        row.cpu_model = scalar_or(man["host"]["cpu_model"]);
        if (const YAML::Node ls = man["lockstep"]; ls && ls.IsScalar()) row.lockstep = ls.as<bool>();
        else if (const YAML::Node c = man["config"]["sim"]["lockstep"]; c && c.IsScalar()) row.lockstep = c.as<bool>();
        if (row.outcome == "running") {
          row.outcome = "failed";
          row.detail = "the supervisor ended before the run did (manifest still partial)";
        }
      } catch (const std::exception& e) {
        row.outcome = "failed";
        row.detail = std::string("unreadable manifest.json: ") + e.what();
      }
    } else if (fs::exists(d)) {
      row.outcome = "failed";
      row.detail = "no manifest.json; supervisor.log ends: " + last_line(d / "supervisor.log");
    } else {
      row.detail = "not run";
    }
    bool have_metrics = false;
    if (fs::exists(d / kMetricsFile)) {
      try {
        row.metrics = read_metrics_json((d / kMetricsFile).string());
        have_metrics = true;
        if (row.metrics.lockstep && fs::exists(d / kMetricsWallFile)) {
          // What the wall clock decides is in metrics_wall.json in lockstep (CPU, memory, log duration).
          const RunMetrics w = read_metrics_json((d / kMetricsWallFile).string());
          row.metrics.cpu_s = w.cpu_s;
          row.metrics.peak_rss_mb = w.peak_rss_mb;
          row.metrics.sim_duration_s = w.sim_duration_s;
        }
      } catch (const std::exception& e) {
        row.detail += (row.detail.empty() ? "" : "; ") + std::string(e.what());
      }
    }
    if (!have_metrics && row.outcome.rfind("completed", 0) == 0) {
      row.detail = "outcome " + row.outcome + " but no readable metrics.json" + (row.detail.empty() ? "" : "; " + row.detail);
      row.outcome = "failed";
    }
    if (row.detail.empty() && row.metrics.last_reason) row.detail = "master: " + *row.metrics.last_reason;
    rows.push_back(row);
  }
  return rows;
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

const std::string& source_git_revision() {
  static const std::string revision = [] {
    std::string out;
    if (FILE* p = popen("git -C '" DETOUR_SOURCE_DIR "' rev-parse HEAD 2>/dev/null", "r")) {
      char buf[128];
      while (fgets(buf, sizeof buf, p)) out += buf;
      pclose(p);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out;
  }();
  return revision;
}

std::string other_code_note(const std::vector<std::string>& run_dirs, const std::string& revision) {
  if (revision.empty()) return "";
  std::map<std::string, int> other;  // revision -> runs
  int kept = 0, differ = 0;
  for (const auto& dir : run_dirs) {
    if (!run_finished(dir)) continue;
    ++kept;
    std::string rev;
    try {
      const YAML::Node m = YAML::LoadFile((fs::path(dir) / "manifest.json").string());
      if (m["git_revision"] && m["git_revision"].IsScalar()) rev = m["git_revision"].as<std::string>();
    } catch (const YAML::Exception&) {
    }
    if (rev.empty() || rev == revision) continue;
    ++other[rev];
    ++differ;
  }
  if (differ == 0) return "";
  std::string o = std::to_string(differ) + " of " + std::to_string(kept) + " runs kept from before were made by other code (";
  bool first = true;
  for (const auto& [rev, n] : other) {
    o += (first ? "commit " : ", commit ") + rev.substr(0, 7) + " x" + std::to_string(n);
    first = false;
  }
  return o + "; this source is at " + revision.substr(0, 7) + ")";
}

int auto_jobs() {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int n = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
  return std::clamp(n > 0 ? n : static_cast<int>(std::thread::hardware_concurrency()), 1, 64);
}

int auto_jobs_lockstep() { return std::min(auto_jobs() + 1, 64); }

bool all_lockstep(const std::vector<SweepRun>& runs) {
  for (const auto& r : runs) {
    config::Document d = config::Document::load_file(r.scenario);
    for (const auto& s : r.sets) d.apply_set(s);
    const config::Section sim = d.section("sim");
    if (!(sim.has("lockstep") && sim.node()["lockstep"].as<bool>())) return false;
  }
  return !runs.empty();
}

SweepSpec load_sweep_spec(config::Document doc) {
  if (const YAML::Node j = doc.root().node()["sweep"]["jobs"]; j && j.IsScalar() && j.Scalar() == "auto")
    doc.apply_set("sweep.jobs=" + std::to_string(auto_jobs()));
  return config::load<SweepSpec>(doc, "sweep");
}

namespace {

std::string shell_quote(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") ==
                        std::string::npos)
    return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// CPU-seconds of every process of the run per simulated second (nullopt without both figures).
std::optional<double> cpu_per_sim_s(const RunMetrics& m) {
  if (m.cpu_s.empty() || !m.sim_duration_s || *m.sim_duration_s <= 0) return std::nullopt;
  double total = 0;
  for (const auto& [p, s] : m.cpu_s) total += s;
  return total / *m.sim_duration_s;
}

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

}  // namespace

// Starts run R of the sweep into its folder: the supervisor's `run`, in its own network namespace.
ChildProcess spawn_run(const SweepRun& r, const fs::path& root, const std::string& supervisor, int nice) {
  const std::string isolate = std::string(DETOUR_SOURCE_DIR) + "/tools/isolate";
  fs::path dir = root / r.dir;
  fs::create_directories(dir);
  std::vector<std::string> argv{isolate, supervisor, "run", r.scenario, "--out", dir.string()};
  for (const auto& s : r.sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  SpawnOptions so;
  so.log_file = (dir / "supervisor.log").string();
  so.nice = nice;
  return ChildProcess::spawn(argv, so);
}

std::string run_outcome(const fs::path& dir, const ChildProcess& proc) {
  std::string outcome = "failed (" + proc.exit_status()->str() + ")";
  try {
    YAML::Node m = YAML::LoadFile((dir / "manifest.json").string());
    outcome = m["outcome"].as<std::string>();
  } catch (const std::exception&) {
  }
  return outcome;
}

std::string sweep_only_command(const std::string& supervisor, const std::string& sweep_file,
                               const std::string& sweep_dir, std::size_t index, const std::vector<std::string>& sets) {
  std::vector<std::string> args{supervisor, "sweep", sweep_file, "--out", sweep_dir};
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  args.insert(args.end(), {"--only", std::to_string(index)});
  std::string c;
  for (const std::string& a : args) c += (c.empty() ? "" : " ") + shell_quote(a);
  return c;
}

std::vector<std::size_t> parse_run_indices(const std::string& list) {
  const std::string what = "--only " + list + ": ";
  auto number = [&](const std::string& t) -> std::size_t {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
      throw config::Error(what + "must be run indices (0, 1, ... as `--list` prints), e.g. 4, 0,20 or 3-5");
    return std::stoul(t);
  };
  std::vector<std::size_t> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto dash = item.find('-');
    const std::size_t a = number(item.substr(0, dash));
    const std::size_t b = dash == std::string::npos ? a : number(item.substr(dash + 1));
    if (b < a) throw config::Error(what + "range " + item + " runs backwards");
    if (b - a > 100000) throw config::Error(what + "range " + item + " is too long");
    for (std::size_t i = a; i <= b; ++i) out.push_back(i);
  }
  if (list.empty() || list.back() == ',') number("");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string resources_table(const std::vector<RunRow>& rows) {
  struct Group {
    std::string name;
    int runs = 0, measured = 0;
    double ratio_sum = 0, sim_s = 0, cpu_s = 0;
    std::map<std::string, double> per_process_sum;  // of CPU-s per sim-s
    std::map<std::string, double> rss_max;
  };
  std::vector<Group> groups;
  Group total{"all"};
  auto add = [](Group& g, const RunRow& r) {
    ++g.runs;
    for (const auto& [p, mb] : r.metrics.peak_rss_mb) g.rss_max[p] = std::max(g.rss_max[p], mb);
    const auto ratio = cpu_per_sim_s(r.metrics);
    if (!ratio) return;
    ++g.measured;
    g.ratio_sum += *ratio;
    g.sim_s += *r.metrics.sim_duration_s;
    for (const auto& [p, s] : r.metrics.cpu_s) {
      g.cpu_s += s;
      g.per_process_sum[p] += s / *r.metrics.sim_duration_s;
    }
  };
  for (const auto& r : rows) {
    const std::string name = r.world + " " + fmt_speed(r.cruise) + " m/s";
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.name == name; });
    if (g == groups.end()) g = groups.insert(groups.end(), Group{name});
    add(*g, r);
    add(total, r);
  }
  if (groups.size() > 1) groups.push_back(total);
  std::ostringstream o;
  o << "| world, cruise: runs | with CPU figures | simulated [s] | CPU [s] | CPU-s per sim-s | per process (CPU-s per sim-s) | peak RSS per process "
       "[MiB] |\n|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) {
    std::string per, rss;
    for (const auto& [p, sum] : g.per_process_sum) per += (per.empty() ? "" : ", ") + p + " " + fixed(sum / g.measured, 2);
    for (const auto& [p, mb] : g.rss_max) rss += (rss.empty() ? "" : ", ") + p + " " + fixed(mb, 0);
    o << "| " << g.name << ": " << g.runs << " | " << g.measured << " | " << fixed(g.sim_s, 1) << " | " << fixed(g.cpu_s, 1)
      << " | " << (g.measured ? fixed(g.ratio_sum / g.measured, 2) : "–") << " | " << (per.empty() ? "–" : per) << " | "
      << (rss.empty() ? "–" : rss) << " |\n";
  }
  o << "\nCPU-s per sim-s: the CPU time of the run's components (each one's last heartbeat; the supervisor and the "
       "log recorder are not counted) over its simulated time (first to last VEHICLE_STATE), mean over the runs "
       "with both; one core makes about 1 / that many simulated seconds per second. Peak RSS: the largest over "
       "the runs.\n";
  return o.str();
}

void write_sweep_results(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& sweep_dir,
                         const std::string& note) {
  const fs::path root(sweep_dir);
  // results.csv: one row per run (every run of the grid, finished or not); table.md.
  const std::vector<RunRow> rows = sweep_rows(runs, root.string());
  std::vector<std::map<std::string, std::string>> flat;
  std::vector<std::string> columns{"world", "kind", "mission", "altitude", "speed", "seed", "label", "dir",
                                   "outcome", "detail", "host", "cpu_model", "lockstep", "cpu_s_per_sim_s"};
  for (const auto& row : rows) {
    const fs::path d = root / row.dir;
    const auto ratio = cpu_per_sim_s(row.metrics);
    std::map<std::string, std::string> f{{"world", row.world}, {"kind", row.kind}, {"mission", row.mission},
                                         {"altitude", row.altitude ? fmt_speed(*row.altitude) : ""},
                                         {"speed", fmt_speed(row.cruise)}, {"seed", std::to_string(row.seed)},
                                         {"label", row.label}, {"dir", row.dir}, {"outcome", row.outcome},
                                         {"detail", row.detail}, {"host", row.host}, {"cpu_model", row.cpu_model},
                                         {"lockstep", row.lockstep ? (*row.lockstep ? "true" : "false") : ""},
                                         {"cpu_s_per_sim_s", ratio ? fixed(*ratio, 4) : ""}};
    // metrics.json, then what only metrics_wall.json has (a lockstep run's CPU, memory, planner times).
    for (const char* file : {kMetricsFile, kMetricsWallFile}) {
      if (!fs::exists(d / file)) continue;
      try {
        std::map<std::string, std::string> m;
        flatten(YAML::LoadFile((d / file).string()), "", &m);
        for (const auto& [k, v] : m) {
          if (v.empty() && file == kMetricsWallFile) continue;
          if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
          if (!f.count(k) || f[k].empty()) f[k] = v;
        }
      } catch (const std::exception& e) {
        std::cerr << "sweep: cannot read " << (d / file).string() << ": " << e.what() << std::endl;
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
  table << "# " << spec.name << "\n\n";
  if (spec.generated.empty()) table << paper_table(rows) << "\n";
  else
    table << kind_table(rows) << "\nD_trv / shortest safe: the distance flown over the shortest path through the "
                                 "mission's waypoints that keeps mapper.d_safe_m from the true obstacles (completed "
                                 "runs only). Clearances are the minimum over the row's runs.\n\n";
  table << "## Photos and coverage\n\n" << photo_table(rows) << "\n";
  table << "## Runs that did not complete\n\n" << incomplete_runs(rows) << "\n"
        << "## CPU and memory\n\n" << resources_table(rows) << "\n" << note << "\n";
  for (const auto& f : figures) table << "\n![" << f << "](" << f << ")\n";
  std::ofstream(root / "table.md") << table.str();
  std::cout << "\n" << table.str() << "\nresults: " << (root / "results.csv").string() << "\ntable:   "
            << (root / "table.md").string() << std::endl;
}

namespace {

// The table's last line for --collect: where and how long the runs ran, from their manifests.
std::string collect_note(const std::vector<SweepRun>& runs, const std::vector<RunRow>& rows, const fs::path& root) {
  std::map<std::string, int> hosts;
  double wall = 0;
  int with_manifest = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    try {
      YAML::Node man = YAML::LoadFile((root / runs[i].dir / "manifest.json").string());
      ++with_manifest;
      wall += man["wall_time_s"] ? man["wall_time_s"].as<double>() : 0.0;
      ++hosts[rows[i].host.empty() ? "?" : rows[i].host];
    } catch (const std::exception&) {
    }
  }
  std::ostringstream o;
  o << "Runs: " << runs.size() << ", " << with_manifest << " with a manifest; collected from the run folders "
    << "(--collect). Their wall times add up to " << fmt_duration(wall) << "; hosts:";
  if (hosts.empty()) o << " none";
  for (const auto& [h, n] : hosts) o << " " << h << " (" << n << ")";
  o << ".";
  return o.str();
}

}  // namespace

namespace {

// The sweep command line's --set values recorded in the sweep folder, one a line (none: no file).
std::vector<std::string> recorded_cli_sets(const fs::path& root) {
  std::vector<std::string> sets;
  std::ifstream in(root / "sweep_set.txt");
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) sets.push_back(line);
  return sets;
}

// The overrides of the sweep in ROOT: the first command that gives --set values records them in the
// folder (sweep_set.txt), and every later command without --set takes them from there (an engine's
// `--only I`, `--collect`); so a resumed sweep cannot mix runs made with different overrides. An error
// when the command gives other ones, or gives some to a folder whose finished runs had none.
std::vector<std::string> sweep_cli_sets(const fs::path& root, const std::vector<SweepRun>& runs,
                                        const std::vector<std::string>& given) {
  const std::vector<std::string> recorded = recorded_cli_sets(root);
  if (given.empty() || given == recorded) return recorded;
  auto shown = [](const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += " --set " + x;
    return o;
  };
  if (!recorded.empty())
    throw config::Error(root.string() + " is a sweep with" + shown(recorded) + " (its sweep_set.txt); this command gives" +
                        shown(given) + ": give the same overrides or none, or another --out");
  for (const auto& r : runs)
    if (run_finished((root / r.dir).string()))
      throw config::Error(root.string() + " holds runs made without --set (" + r.dir + "); this command gives" +
                          shown(given) + ": use another --out");
  std::ofstream out(root / "sweep_set.txt");
  for (const auto& x : given) out << x << '\n';
  return given;
}

// The sentence of table.md's note that names the command line's overrides ("" without).
std::string cli_sets_note(const std::vector<std::string>& sets) {
  if (sets.empty()) return "";
  std::string o = " Overrides from the command line, after the sweep file's:";
  for (const auto& x : sets) o += " `--set " + x + "`";
  return o + ".";
}

}  // namespace

int sweep_main(int argc, char** argv, const std::atomic<bool>& stop, const RunCheck& check) {
  std::string file, out;
  int jobs_override = 0;
  bool jobs_auto_override = false;
  bool list = false, collect = false;
  std::optional<std::vector<std::size_t>> only;
  std::string only_arg;
  std::vector<std::string> cli_sets;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw config::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--jobs") {
      std::string v = next();
      jobs_auto_override = v == "auto";
      jobs_override = v == "auto" ? auto_jobs() : std::atoi(v.c_str());
      if (jobs_override < 1 || jobs_override > 64) throw config::Error("--jobs " + v + ": must be 1 to 64");
    } else if (a == "--out") out = next();
    else if (a == "--list") list = true;
    else if (a == "--collect") collect = true;
    else if (a == "--set" || a.rfind("--set=", 0) == 0) {
      const std::string kv = a == "--set" ? next() : a.substr(6);
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw config::Error("--set " + kv + ": must be key.path=value");
      cli_sets.push_back(kv);
    } else if (a == "--only") {
      only_arg = next();
      only = parse_run_indices(only_arg);
    } else if (a.rfind("--", 0) == 0) throw config::Error("unknown argument '" + a + "'");
    else if (file.empty()) file = a;
    else throw config::Error("one sweep file only");
  }
  if (file.empty()) throw config::Error("sweep needs a SWEEP.yaml file");
  if (int(list) + int(collect) + int(only.has_value()) > 1) throw config::Error("--list, --only and --collect exclude each other");
  config::Document doc = config::Document::load_file(file);
  for (const auto& k : doc.root().keys())
    if (k != "sweep") doc.root().fail(k, "unknown section (a sweep file has only `sweep`)");
  SweepSpec spec = load_sweep_spec(doc);
  if (jobs_override > 0) spec.jobs = jobs_override;
  if (out.empty()) out = (fs::path("runs") / ("sweep-" + fs::path(file).stem().string())).string();
  fs::path root = fs::absolute(out);
  if (collect && !fs::is_directory(root)) throw config::Error("--collect: no sweep folder " + root.string());
  fs::create_directories(root);
  std::vector<SweepRun> runs = expand_sweep(spec, file, root.string());
  cli_sets = sweep_cli_sets(root, runs, cli_sets);
  for (auto& r : runs) r.sets.insert(r.sets.end(), cli_sets.begin(), cli_sets.end());
  if (!cli_sets.empty() && check)
    for (const auto& r : runs) check(r.scenario, r.sets);
  const std::string supervisor = fs::canonical("/proc/self/exe").string();
  const YAML::Node jobs_node = doc.root().node()["sweep"]["jobs"];
  const bool jobs_auto = jobs_override > 0 ? jobs_auto_override
                                           : jobs_node && jobs_node.IsScalar() && jobs_node.Scalar() == "auto";
  const bool one_run = only && only->size() == 1;
  if (jobs_auto && !list && !collect && !one_run && all_lockstep(runs)) spec.jobs = auto_jobs_lockstep();

  if (list) {  // stdout is for engines: one line per pending run, nothing else
    std::size_t n = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (run_finished((root / runs[i].dir).string())) continue;
      std::cout << i << '\t' << runs[i].dir << '\t'
                << sweep_only_command(supervisor, fs::absolute(file).string(), root.string(), i, cli_sets) << '\n';
      ++n;
    }
    std::cout << std::flush;
    std::cerr << spec.name << ": " << n << " of " << runs.size() << " runs pending; folder " << root.string() << std::endl;
    return 0;
  }
  if (collect) {
    write_sweep_results(spec, runs, root.string(),
                        collect_note(runs, sweep_rows(runs, root.string()), root) + cli_sets_note(cli_sets));
    return 0;
  }
  if (only && only->back() >= runs.size())
    throw config::Error("--only " + only_arg + ": the sweep has runs 0 to " + std::to_string(runs.size() - 1));
  if (one_run) {
    const std::size_t index = only->front();
    const SweepRun& r = runs[index];
    const fs::path dir = root / r.dir;
    if (run_finished(dir.string())) {
      std::cout << "run " << index << " (" << r.label << "): already done in " << dir.string() << std::endl;
      return 0;
    }
    std::cout << "run " << index << " (" << r.label << ") in " << dir.string() << std::endl;
    ChildProcess proc = spawn_run(r, root, supervisor);
    while (proc.running() && !stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (stop.load()) {
      proc.stop(3.0, 2.0);
      std::cout << "run " << index << " interrupted" << std::endl;
      return 130;
    }
    std::cout << "run " << index << " (" << r.label << "): " << run_outcome(dir, proc) << std::endl;
    return run_finished(dir.string()) ? 0 : 1;  // a run that ended (any outcome) is a finished job
  }

  const bool tty = isatty(STDOUT_FILENO);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!run_finished((root / runs[i].dir).string()) &&
        (!only || std::binary_search(only->begin(), only->end(), i)))
      pending.push_back(i);
  std::vector<std::string> kept_dirs;
  for (const auto& r : runs) kept_dirs.push_back((root / r.dir).string());
  // A sweep resumed after the code changed would mix two codes' figures in one table: said, not hidden.
  const std::string other_code = only ? "" : other_code_note(kept_dirs, source_git_revision());
  if (!other_code.empty())
    std::cout << "warning: " << root.string() << ": " << other_code
              << "; they are kept, not flown again: give another --out for a sweep of this code alone" << std::endl;
  const std::size_t chosen = only ? only->size() : runs.size();
  std::cout << spec.name << ": " << runs.size() << " runs" << (only ? ", " + std::to_string(chosen) + " of them chosen by --only" : "")
            << ", " << chosen - pending.size() << (only ? " of those" : "") << " already done, " << pending.size()
            << " to run with " << spec.jobs << " at a time; folder " << root.string() << std::endl;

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
      const std::size_t index = pending[next++];
      active.push_back({index, spawn_run(runs[index], root, supervisor), std::chrono::steady_clock::now()});
    }
    for (auto it = active.begin(); it != active.end();) {
      if (it->proc.running()) {
        ++it;
        continue;
      }
      ++done;
      run_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
      const SweepRun& r = runs[it->index];
      progress(r.label + ": " + run_outcome(root / r.dir, it->proc));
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
  if (only) {  // some runs of the sweep: the table waits for the others (or for --collect)
    std::cout << pending.size() << " of the " << only->size() << " runs of --only " << only_arg << " run now in "
              << fmt_duration(wall) << "; `--collect` writes the table of the runs made so far" << std::endl;
    return 0;
  }

  std::ostringstream note;
  note << "Runs: " << runs.size() << " (" << pending.size() << " run now, " << runs.size() - pending.size()
       << " kept from before). Wall time of this sweep: " << fmt_duration(wall) << " with " << spec.jobs
       << " job(s) at a time.";
  note << cli_sets_note(cli_sets);
  if (!other_code.empty()) note << " **Mixed code:** " << other_code << ".";
  write_sweep_results(spec, runs, root.string(), note.str());
  return 0;
}

}  // namespace detour::supervisor
