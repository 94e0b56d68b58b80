// Sweeps: a generated-world spec expands into deterministic folders and written scenarios; every run
// of the grid is a row (a folder without metrics.json is a failed row); the per-kind table from
// hand-made run folders.
#include "supervisor/sweep.hpp"

#include "supervisor/run_route.hpp"
#include "supervisor/synthetic_run.hpp"
#include "supervisor/temp_dir_test.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;

class SweepTest : public TempDirTest {
 protected:
  SweepSpec load(const std::string& yaml) {
    const std::string file = (dir_ / "spec.yaml").string();
    std::ofstream(file) << yaml;
    return load_sweep_spec(config::Document::load_file(file));
  }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  // A run folder as a finished run leaves it: manifest.json and (optionally) metrics.json.
  void write_run(const std::string& rel, const std::string& outcome, const RunMetrics* m, const std::string& detail = "",
                 const std::string& host = "testhost", const std::string& cpu = "Test CPU", bool lockstep = false) {
    fs::create_directories(dir_ / rel);
    std::ofstream(dir_ / rel / "manifest.json")
        << "{\"outcome\": \"" << outcome << "\", \"detail\": \"" << detail << "\", \"partial\": false, \"wall_time_s\": 20"
        << ", \"lockstep\": " << (lockstep ? "true" : "false") << ", \"host\": {\"name\": \"" << host
        << "\", \"cpu_model\": \"" << cpu << "\"}}\n";
    if (m) write_metrics_json(*m, (dir_ / rel / kMetricsFile).string());
  }
  // `detour-supervisor sweep ARGS...` in this process; returns its stdout.
  std::string sweep(std::vector<std::string> args) {
    args.insert(args.begin(), {"detour-supervisor", "sweep"});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::atomic<bool> stop{false};
    ::testing::internal::CaptureStdout();
    try {
      EXPECT_EQ(sweep_main(static_cast<int>(argv.size()), argv.data(), stop), 0);
    } catch (...) {
      ::testing::internal::GetCapturedStdout();
      throw;
    }
    return ::testing::internal::GetCapturedStdout();
  }
  SweepRun run(const std::string& kind, double speed, int seed) {
    SweepRun r;
    static_cast<RunIdentity&>(r) = testing::line_world_run(kind);
    r.speed = speed;
    r.seed = seed;
    r.label = r.world + " seed " + std::to_string(seed);
    r.dir = r.world + "-v" + std::to_string(static_cast<int>(speed)) + "/seed-00" + std::to_string(seed);
    return r;
  }
};

// Hand-made metrics: completed with D_trv / shortest safe `ratio` and `time`, or not (both null).
RunMetrics metrics(double clearance, std::optional<double> ratio = {}, std::optional<double> time = {}) {
  RunMetrics m;
  m.completed = ratio.has_value();
  m.dtrv_ratio = ratio;
  m.min_clearance_m = clearance;
  m.min_clearance_airframe_m = clearance - 0.36;
  m.mission_time_s = time;
  return m;
}

constexpr const char* kGeneratedSpec = R"(sweep:
  name: generated
  generated:
    - {kinds: [forest, walls], mission: line, world_seeds: [1, 2]}
    - {kinds: [field], mission: survey, altitudes: [10, 20], world_seeds: [3], speeds: [4], set: [supervisor.timeout_s=240]}
  speeds: [4, 6]
  seeds: 1
)";

TEST_F(SweepTest, GeneratedWorldsExpandIntoDeterministicRunsAndWrittenScenarios) {
  SweepSpec spec = load(kGeneratedSpec);
  ASSERT_EQ(spec.generated.size(), 2u);
  const std::string out = (dir_ / "out").string();
  std::vector<SweepRun> runs = expand_sweep(spec, (dir_ / "spec.yaml").string(), out);
  ASSERT_EQ(runs.size(), 2u * 2 * 2 + 2);  // kinds × world seeds × speeds, + field × altitudes
  std::set<std::string> dirs;
  for (const auto& r : runs) {
    dirs.insert(r.dir);
    EXPECT_TRUE(fs::exists(r.scenario)) << r.scenario;
    EXPECT_EQ(fs::path(r.scenario).parent_path(), fs::path(out) / "worlds");
    EXPECT_NO_THROW(config::Document::load_file(r.scenario).section("world")) << r.scenario;
  }
  EXPECT_EQ(dirs.size(), runs.size());
  EXPECT_EQ(runs.front().kind, "forest");
  EXPECT_EQ(runs.front().mission, "line");
  EXPECT_EQ(runs.front().world, "forest-line-w1");
  EXPECT_EQ(runs.front().dir, "forest-line-w1-v4/seed-001");
  EXPECT_EQ(runs[1].dir, "forest-line-w1-v6/seed-001");
  const SweepRun& survey = runs.back();
  EXPECT_EQ(survey.kind, "field");
  EXPECT_EQ(survey.mission, "survey");
  ASSERT_TRUE(survey.altitude);
  EXPECT_DOUBLE_EQ(*survey.altitude, 20.0);
  EXPECT_EQ(survey.dir, "field-survey-w3-a20-v4/seed-001");
  EXPECT_NE(std::find(survey.sets.begin(), survey.sets.end(), "supervisor.timeout_s=240"), survey.sets.end());

  // A resumed sweep regenerates the same files.
  std::map<std::string, std::string> before;
  for (const auto& r : runs) before[r.scenario] = read(r.scenario);
  std::vector<SweepRun> again = expand_sweep(spec, (dir_ / "spec.yaml").string(), out);
  ASSERT_EQ(again.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(again[i].dir, runs[i].dir);
    EXPECT_EQ(read(again[i].scenario), before[runs[i].scenario]) << again[i].scenario;
  }
}

// The shipped sweep files expand: the paper's plain scenarios (waypoint missions) and the
// generalization sweep's 60 runs.
TEST_F(SweepTest, ShippedSweepFilesExpand) {
  const std::string src = DETOUR_TEST_SOURCE_DIR;
  for (const auto& [file, count] : std::vector<std::pair<std::string, std::size_t>>{
           {"/config/sweeps/paper.yaml", 40},
           {"/config/sweeps/paper_lockstep.yaml", 40},
           {"/config/sweeps/paper_lockstep_norefly.yaml", 40},
           {"/config/sweeps/refly_end_lockstep.yaml", 6},
           {"/config/sweeps/generalization.yaml", 60}}) {
    const config::Document doc = config::Document::load_file(src + file);
    const SweepSpec spec = load_sweep_spec(doc);
    const auto runs = expand_sweep(spec, src + file, (dir_ / "out").string());
    EXPECT_EQ(runs.size(), count) << file;
    for (const auto& r : runs) EXPECT_FALSE(r.mission.empty()) << r.label;
  }
}

TEST_F(SweepTest, JobsAutoIsOnePerCore) {
  const SweepSpec spec = load("sweep:\n  scenarios: [a.yaml]\n  jobs: auto\n");
  EXPECT_EQ(spec.jobs, auto_jobs());
  EXPECT_GE(auto_jobs(), 1);
  EXPECT_THROW(load("sweep:\n  scenarios: [a.yaml]\n  jobs: many\n"), config::Error);
}

// Lockstep sweeps run one more at a time than there are cores: only when every run is in lockstep.
TEST_F(SweepTest, JobsAutoAddsARunOnlyWhenEveryRunIsLockstep) {
  EXPECT_EQ(auto_jobs_lockstep(), auto_jobs() + 1);
  std::ofstream(dir_ / "free.yaml") << "sim: {real_time_factor: 1}\n";
  std::ofstream(dir_ / "lock.yaml") << "sim: {lockstep: true}\n";
  auto runs_of = [&](const std::string& scenario, const std::vector<std::string>& sets) {
    SweepRun r;
    r.scenario = (dir_ / scenario).string();
    r.sets = sets;
    return r;
  };
  EXPECT_TRUE(all_lockstep({runs_of("lock.yaml", {}), runs_of("free.yaml", {"sim.lockstep=true"})}));
  EXPECT_FALSE(all_lockstep({runs_of("lock.yaml", {}), runs_of("free.yaml", {})}));
  EXPECT_FALSE(all_lockstep({runs_of("lock.yaml", {"sim.lockstep=false"})}));
  EXPECT_FALSE(all_lockstep({}));
}

TEST_F(SweepTest, GeneratedEntriesAreCheckedLikeEveryConfig) {
  EXPECT_THROW(load("sweep:\n  generated:\n    - {kinds: [forest], colour: red}\n"), config::Error);
  EXPECT_THROW(load("sweep:\n  generated:\n    - {kinds: [forest], mission: spiral}\n"), config::Error);
  EXPECT_THROW(load("sweep:\n  generated:\n    - {kinds: [forest], world_seeds: [1.5]}\n"), config::Error);
  EXPECT_THROW(load("sweep:\n  generated:\n    - {mission: line}\n"), config::Error);
  EXPECT_THROW(load("sweep:\n  name: nothing\n"), config::Error);  // neither scenarios nor generated
  SweepSpec bad_kind = load("sweep:\n  generated:\n    - {kinds: [lava]}\n");
  EXPECT_THROW(expand_sweep(bad_kind, (dir_ / "spec.yaml").string(), (dir_ / "out").string()), config::Error);
  SweepSpec ok = load("sweep:\n  generated:\n    - {kinds: [forest]}\n");
  EXPECT_THROW(expand_sweep(ok, (dir_ / "spec.yaml").string()), config::Error);  // no folder for the worlds
}

TEST_F(SweepTest, EveryRunIsARowAndAFolderWithoutMetricsIsAFailedRun) {
  RunMetrics done = metrics(2.4, 1.1, 41);
  RunMetrics hit = metrics(0.0);
  hit.collided = true;
  hit.last_reason = "blocked";
  std::vector<SweepRun> runs{run("forest", 4, 1), run("forest", 4, 2), run("forest", 4, 3), run("forest", 4, 4),
                             run("forest", 4, 5)};
  write_run(runs[0].dir, "completed", &done);
  write_run(runs[1].dir, "collided", &hit);
  write_run(runs[2].dir, "fault", nullptr, "planner exited (signal 11)");  // crashed: no metrics.json
  fs::create_directories(dir_ / runs[3].dir);                                // died before its manifest
  std::ofstream(dir_ / runs[3].dir / "supervisor.log") << "starting\nsim: configuration error: x\n";
  // runs[4] never ran.

  std::vector<RunRow> rows = sweep_rows(runs, dir_.string());
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].outcome, "completed");
  EXPECT_EQ(rows[0].host, "testhost");
  EXPECT_EQ(rows[0].cpu_model, "Test CPU");
  EXPECT_EQ(rows[1].outcome, "collided");
  EXPECT_EQ(rows[1].detail, "master: blocked");
  EXPECT_EQ(rows[2].outcome, "fault");
  EXPECT_EQ(rows[2].detail, "planner exited (signal 11)");
  EXPECT_FALSE(rows[2].metrics.completed);
  EXPECT_EQ(rows[3].outcome, "failed");
  EXPECT_NE(rows[3].detail.find("sim: configuration error: x"), std::string::npos) << rows[3].detail;
  EXPECT_EQ(rows[4].outcome, "missing");

  // The paper table counts them too: 1 of 5 completed.
  EXPECT_NE(paper_table(rows).find("| forest-line-w1 | 4 m/s | 5 |"), std::string::npos) << paper_table(rows);
  EXPECT_NE(paper_table(rows).find("| 1/5 |"), std::string::npos) << paper_table(rows);

  // A manifest that says completed without metrics.json is a failed run.
  write_run(runs[4].dir, "completed", nullptr);
  EXPECT_EQ(sweep_rows(runs, dir_.string())[4].outcome, "failed");
}

TEST_F(SweepTest, KindTableFromRunFolders) {
  RunMetrics a = metrics(2.0, 1.2, 40), b = metrics(1.8, 1.6, 50), c = metrics(3.0);
  std::vector<SweepRun> runs{run("forest", 4, 1), run("forest", 4, 2), run("poles", 6, 1), run("poles", 6, 2)};
  write_run(runs[0].dir, "completed", &a);
  write_run(runs[1].dir, "completed", &b);
  write_run(runs[2].dir, "aborted", &c, "no safe way to waypoint 3");
  write_run(runs[3].dir, "timed_out", &c);
  std::istringstream in(kind_table(sweep_rows(runs, dir_.string())));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[2], "| forest | line | 5 m | 4 m/s | 2 | 2 | 0 | 0 | 0 | 0 | 1.80 | 1.44 | 1.40 | 1.60 | 45.0 |");
  EXPECT_EQ(lines[3], "| poles | line | 5 m | 6 m/s | 2 | 0 | 0 | 1 | 0 | 1 | 3.00 | 2.64 | – | – | – |");
  EXPECT_EQ(lines[4], "| **total** | | | | 4 | 2 | 0 | 1 | 0 | 1 | 1.80 | 1.44 | 1.40 (2/4) | 1.60 | 45.0 (2/4) |");
  std::string list = incomplete_runs(sweep_rows(runs, dir_.string()));
  EXPECT_NE(list.find("`poles-line-w1-v6/seed-001` (poles-line-w1 seed 1): **aborted** — no safe way to waypoint 3"),
            std::string::npos)
      << list;
  EXPECT_NE(list.find("**timed_out**"), std::string::npos);
  EXPECT_EQ(list.find("forest"), std::string::npos);
}

TEST_F(SweepTest, DtrvRatioOnASyntheticRunAgainstTheRealShortestSafeRoute) {
  testing::write_synthetic_log((dir_ / kLogFile).string());
  sim::World world(testing::synthetic_world());
  RunInfo info;
  info.shortest_safe = shortest_safe_length(world, 3.0);
  RunAnalysis a = write_run_report(dir_.string(), world, MetricsOptions{}, info);
  ASSERT_TRUE(a.metrics.shortest_safe_m);
  // (0,0) → (50,0) round the 2 × 1 m box at (20,0) with 3 m: a little longer than 50 m.
  EXPECT_GT(*a.metrics.shortest_safe_m, 50.0);
  EXPECT_LT(*a.metrics.shortest_safe_m, 52.0);
  ASSERT_TRUE(a.metrics.dtrv_ratio);
  EXPECT_NEAR(*a.metrics.dtrv_ratio, testing::Expected::kDistance / *a.metrics.shortest_safe_m, 1e-9);
  EXPECT_GT(*a.metrics.dtrv_ratio, 1.0);
  RunMetrics back = read_metrics_json((dir_ / kMetricsFile).string());
  EXPECT_NEAR(*back.dtrv_ratio, *a.metrics.dtrv_ratio, 1e-6);
}

// Hand-made resources of a run: CPU-s per process over `sim_s` simulated seconds, and peak RSS.
RunMetrics costs(double sim_s, std::map<std::string, double> cpu, std::map<std::string, double> rss, bool lockstep) {
  RunMetrics m = metrics(2.0, 1.1, 40);
  m.sim_duration_s = sim_s;
  m.cpu_s = std::move(cpu);
  m.peak_rss_mb = std::move(rss);
  m.lockstep = lockstep;
  return m;
}

TEST_F(SweepTest, ListOnlyCollectRoundTripWithoutFlights) {
  const std::string spec = (dir_ / "three.yaml").string(), out = (dir_ / "out").string();
  std::ofstream(spec) << "sweep:\n  name: three\n  scenarios: [" << DETOUR_TEST_SOURCE_DIR
                      << "/config/scenarios/short.yaml]\n  speeds: [4]\n  seeds: 3\n";
  // --list: every run pending, one `INDEX<TAB>FOLDER<TAB>COMMAND` line each.
  std::istringstream listed(sweep({spec, "--out", out, "--list"}));
  std::vector<std::string> lines;
  for (std::string l; std::getline(listed, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].substr(0, lines[1].find('\t', 2)), "1\tshort-v4/seed-002");
  EXPECT_NE(lines[1].find(" sweep " + spec + " --out " + out + " --only 1"), std::string::npos) << lines[1];

  // Runs made "elsewhere": run 1 in lockstep on host b, run 2 free-running on host c; run 0 not yet.
  const RunMetrics b = costs(10, {{"sim", 2}, {"mapper", 4}}, {{"mapper", 120}}, true);
  RunMetrics c = costs(20, {{"sim", 4}, {"mapper", 4}}, {{"mapper", 100}, {"sim", 50}}, false);
  c.completed = false;
  c.collided = true;
  write_run("out/short-v4/seed-002", "completed", &b, "", "host-b", "CPU B", true);
  write_run("out/short-v4/seed-003", "collided", &c, "", "host-c", "CPU C", false);
  EXPECT_EQ(sweep({spec, "--out", out, "--list"}).rfind("0\tshort-v4/seed-001\t", 0), 0u);
  {
    std::string again = sweep({spec, "--out", out, "--list"});
    EXPECT_EQ(std::count(again.begin(), again.end(), '\n'), 1) << again;
  }

  // --collect: the table and results.csv from the folders, with where each run ran.
  sweep({spec, "--out", out, "--collect"});
  const std::string csv = read(dir_ / "out" / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  EXPECT_EQ(csv.rfind("world,kind,mission,altitude,speed,seed,label,dir,outcome,detail,host,cpu_model,lockstep,cpu_s_per_sim_s,", 0), 0u)
      << csv;
  EXPECT_NE(csv.find(",completed,,host-b,CPU B,true,0.6000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",collided,,host-c,CPU C,false,0.4000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",missing,not run,,,,,"), std::string::npos) << csv;
  const std::string table = read(dir_ / "out" / "table.md");
  EXPECT_NE(table.find("| short 4 m/s: 3 | 2 | 30.0 | 14.0 | 0.50 | mapper 0.30, sim 0.20 | mapper 120, sim 50 |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("hosts: host-b (1) host-c (1)"), std::string::npos) << table;
  EXPECT_NE(table.find("| 1/3 |"), std::string::npos) << table;

  // Bad uses say what is wrong.
  std::atomic<bool> stop{false};
  auto fails = [&](std::vector<std::string> args, const std::string& what) {
    args.insert(args.begin(), {"detour-supervisor", "sweep", spec, "--out", out});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    try {
      sweep_main(static_cast<int>(argv.size()), argv.data(), stop);
      ADD_FAILURE() << "no error for " << what;
    } catch (const config::Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails({"--only", "3"}, "the sweep has runs 0 to 2");
  fails({"--only", "0,3"}, "the sweep has runs 0 to 2");
  fails({"--only", "-1"}, "must be run indices");
  fails({"--list", "--collect"}, "exclude each other");
  fails({"--set", "master.speed_profile"}, "must be key.path=value");
  // Runs 1 and 2 are done without overrides: resuming with one would mix them.
  fails({"--set", "master.speed_profile=true", "--list"}, "holds runs made without --set (short-v4/seed-002)");

  // --set in a fresh folder: recorded, carried into --list's commands, named in the table.
  const std::string out2 = (dir_ / "out2").string();
  auto in_out2 = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {spec, "--out", out2, "--set", "master.speed_profile=true"});
    return sweep(args);
  };
  std::istringstream listed2(in_out2({"--list"}));
  std::string first;
  std::getline(listed2, first);
  EXPECT_NE(first.find(" --set master.speed_profile=true --only 0"), std::string::npos) << first;
  write_run("out2/short-v4/seed-001", "completed", &b, "", "host-b", "CPU B", true);
  in_out2({"--collect"});
  EXPECT_EQ(read(dir_ / "out2" / "sweep_set.txt"), "master.speed_profile=true\n");
  EXPECT_NE(read(dir_ / "out2" / "table.md").find("`--set master.speed_profile=true`"), std::string::npos);
  // Later commands without --set (an engine's --only, --collect) take the recorded ones.
  sweep({spec, "--out", out2, "--collect"});
  EXPECT_NE(read(dir_ / "out2" / "table.md").find("`--set master.speed_profile=true`"), std::string::npos);
  std::istringstream again(sweep({spec, "--out", out2, "--list"}));
  std::getline(again, first);
  EXPECT_NE(first.find(" --set master.speed_profile=true --only 1"), std::string::npos) << first;
  try {
    sweep({spec, "--out", out2, "--set", "master.speed_profile=false", "--list"});
    ADD_FAILURE() << "resumed with other overrides";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a sweep with --set master.speed_profile=true (its sweep_set.txt); this command "
                                         "gives --set master.speed_profile=false"),
              std::string::npos)
        << e.what();
  }
}

// A sweep (or fault suite) resumed after the code changed keeps the runs made before: it says how many came from
// which other commit, so that one table does not silently mix two codes' figures.
TEST_F(SweepTest, RunsKeptFromOtherCodeAreNamed) {
  const std::string here(40, 'a'), other(40, 'b');
  auto run = [&](const std::string& rel, const std::string& rev, bool finished) {
    fs::create_directories(dir_ / rel);
    std::ofstream(dir_ / rel / "manifest.json")
        << "{\"outcome\": \"completed\", \"partial\": false" << (rev.empty() ? "" : ", \"git_revision\": \"" + rev + "\"")
        << "}\n";
    if (finished) write_metrics_json(RunMetrics{}, (dir_ / rel / kMetricsFile).string());
    return (dir_ / rel).string();
  };
  const std::vector<std::string> dirs = {run("a", here, true), run("b1", other, true), run("b2", other, true),
                                         run("c", other, false), run("d", "", true), (dir_ / "none").string()};
  EXPECT_EQ(other_code_note(dirs, here),
            "2 of 4 runs kept from before were made by other code (commit bbbbbbb x2; this source is at aaaaaaa)");
  EXPECT_EQ(other_code_note(dirs, other), "1 of 4 runs kept from before were made by other code (commit aaaaaaa x1; "
                                          "this source is at bbbbbbb)");
  EXPECT_EQ(other_code_note({dirs[0], dirs[3], dirs[4]}, here), "");  // same code, unfinished, or no revision
  EXPECT_EQ(other_code_note(dirs, ""), "");                             // this source is not a git checkout
}

TEST(RunIndices, ListsAndRangesInOrderWithoutRepeats) {
  EXPECT_EQ(parse_run_indices("4"), (std::vector<std::size_t>{4}));
  EXPECT_EQ(parse_run_indices("20,0"), (std::vector<std::size_t>{0, 20}));
  EXPECT_EQ(parse_run_indices("3-5,4,9"), (std::vector<std::size_t>{3, 4, 5, 9}));
  for (const char* bad : {"", ",", "1,", "a", "5-3", "1-", "-1", "1,,2", "0-9999999"}) {
    try {
      parse_run_indices(bad);
      ADD_FAILURE() << "no error for '" << bad << "'";
    } catch (const config::Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string("--only ") + bad + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(SweepOnlyCommand, QuotesWhatTheShellWouldSplit) {
  EXPECT_EQ(sweep_only_command("/r/build/bin/detour-supervisor", "/r/my sweeps/a.yaml", "/out/it's", 7),
            "/r/build/bin/detour-supervisor sweep '/r/my sweeps/a.yaml' --out '/out/it'\\''s' --only 7");
  EXPECT_EQ(sweep_only_command("/b/s", "/a.yaml", "/o", 2, {"master.speed_profile=true", "mission.name=a b"}),
            "/b/s sweep /a.yaml --out /o --set master.speed_profile=true --set 'mission.name=a b' --only 2");
}

TEST(CpuModel, ReadsProcCpuinfo) {
  std::ifstream in("/proc/cpuinfo");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (all.find("model name") == std::string::npos) GTEST_SKIP() << "no model name in /proc/cpuinfo";
  EXPECT_FALSE(cpu_model().empty());
  EXPECT_NE(all.find(cpu_model()), std::string::npos);
}

}  // namespace
}  // namespace detour::supervisor
