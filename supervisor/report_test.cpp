// summary.md and the paper table: units, outcome, mean ± σ over runs, the paper's numbers beside.
#include "supervisor/report.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "supervisor/synthetic_run.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;

RunMetrics run(double v_max, std::optional<double> v_rrt, double rate, double dist, bool completed) {
  RunMetrics m;
  m.v_max = v_max;
  m.long_leg_m = 7.6;  // one straight leg long enough to reach 90 % of cruise, flown at V_max
  m.long_legs = 1;
  m.v_max_long_legs = v_max;
  m.v_mean_rrt = v_rrt;
  m.rrt_rate_hz = rate;
  m.safe_path_rate_hz = rate + 10;      // every published answer, failures too
  m.plan_failure_pct = 100.0 * 10 / (rate + 10);
  m.min_clearance_m = 2.0 + dist / 100;  // per run, so that the least is visible
  m.min_clearance_airframe_m = *m.min_clearance_m - 0.36;
  m.distance_m = dist;
  m.completed = completed;
  return m;
}

TEST(PaperTable, MeanAndSampleDeviationBesideThePaper) {
  std::vector<RunRow> rows{
      {"world1", 4, 1, run(3.8, 1.0, 400, 86, true)},
      {"world1", 4, 2, run(3.9, 2.0, 500, 88, true)},
      {"world1", 4, 3, run(4.0, std::nullopt, 600, 90, false)},
      {"world2", 6, 1, run(5.6, 1.5, 150, 120, true)},
  };
  std::string t = paper_table(rows);
  std::istringstream in(t);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u);  // header, rule, two groups
  // world1 @ 4: V_max 3.9 ± 0.1; V̄ over the two runs that avoided; rate 500 ± 100; SAFE_PATH rate
  // 510 ± 100; failures 2.0 ± 0.4 %; D 88 ± 2; 2/3; least clearances of the three runs.
  EXPECT_EQ(lines[2],
            "| world1 | 4 m/s | 3 | 3.90 ± 0.10 | 3.81 ± 0.025 | 1.50 ± 0.71 (2/3) | 0.94 ± 0.53 | 500 ± 100 | "
            "459 ± 79.9 | 510 ± 100 | 2.0 ± 0.4 | 88.0 ± 2.0 | 86.6 ± 5.4 | 2/3 | 10/10 | 2.86 / 2.50 | 3 (L 7.6), 3.80 |");
  EXPECT_EQ(lines[3],
            "| world2 | 6 m/s | 1 | 5.60 | 5.68 ± 0.004 | 1.50 | 1.93 ± 1.45 | 150 | 144 ± 61.4 | 160 | 6.2 | 120.0 | "
            "122.4 ± 10.5 | 1/1 | 9/10 | 3.20 / 2.84 | 1 (L 7.6), 5.60 |");
}

TEST(PaperTable, WorldsWithoutAPaperRowShowADash) {
  std::string t = paper_table({{"world1_full", 4, 1, run(3.8, 1.0, 400, 86, true)}});
  EXPECT_NE(t.find("| world1_full | 4 m/s | 1 | 3.80 | – |"), std::string::npos) << t;
}

RunRow kind_row(const std::string& kind, double cruise, const std::string& outcome, std::optional<double> ratio,
              double clearance, std::optional<double> time) {
  RunRow r;
  static_cast<RunIdentity&>(r) = testing::line_world_run(kind);
  r.cruise = cruise;
  r.outcome = outcome;
  r.metrics.completed = outcome == "completed";
  r.metrics.dtrv_ratio = ratio;
  r.metrics.min_clearance_m = clearance;
  r.metrics.min_clearance_airframe_m = clearance - 0.36;
  r.metrics.mission_time_s = time;
  r.dir = r.world + "-v" + std::to_string(static_cast<int>(cruise));
  return r;
}

std::vector<std::string> lines_of(const std::string& t) {
  std::istringstream in(t);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(KindTable, CountsEveryOutcomeAndTakesMinimaAndMedians) {
  std::vector<RunRow> rows{
      kind_row("forest", 4, "completed", 1.10, 2.5, 40),
      kind_row("forest", 4, "completed", 1.30, 2.1, 44),
      kind_row("forest", 4, "collided", std::nullopt, 0.2, std::nullopt),
      kind_row("walls", 6, "completed_with_skips", std::nullopt, 1.9, 50),
      kind_row("walls", 6, "failed", std::nullopt, 9, std::nullopt),
  };
  rows.back().metrics = RunMetrics{};  // a run without metrics.json
  auto lines = lines_of(kind_table(rows));
  ASSERT_EQ(lines.size(), 5u) << kind_table(rows);  // header, rule, two kinds, total
  EXPECT_EQ(lines[0],
            "| kind | mission | altitude | cruise | runs | completed | completed_with_skips | aborted | collided | "
            "timed_out | failed | min clearance centre (m) | min clearance airframe (m) | D_trv / shortest safe, "
            "median | max | mission time median (s) |");
  EXPECT_EQ(std::count(lines[1].begin(), lines[1].end(), '|'), 17);
  EXPECT_EQ(lines[2], "| forest | line | 5 m | 4 m/s | 3 | 2 | 0 | 0 | 1 | 0 | 0 | 0.20 | -0.16 | 1.20 (2/3) | 1.30 | 42.0 (2/3) |");
  EXPECT_EQ(lines[3], "| walls | line | 5 m | 6 m/s | 2 | 0 | 1 | 0 | 0 | 0 | 1 | 1.90 | 1.54 | – | – | 50.0 (1/2) |");
  EXPECT_EQ(lines[4], "| **total** | | | | 5 | 2 | 1 | 0 | 1 | 0 | 1 | 0.20 | -0.16 | 1.20 (2/5) | 1.30 | 44.0 (3/5) |");
}

TEST(KindTable, ListsTheRunsThatDidNotComplete) {
  std::vector<RunRow> rows{kind_row("forest", 4, "completed", 1.1, 2.5, 40), kind_row("walls", 4, "failed", {}, 1, {})};
  rows[1].detail = "no manifest.json";
  EXPECT_EQ(incomplete_runs(rows), "- `walls-line-w1-v4` (walls-line-w1): **failed** — no manifest.json\n");
  EXPECT_EQ(incomplete_runs({rows[0]}), "Every run completed.\n");
}

TEST(PhotoTable, SumsPhotosAndAveragesCoverage) {
  // Two runs of world1: 11 planned each, 8 taken of which 7 within 1 m (one from beside a zone), 3 unreachable.
  auto photos = [](double cov, double vs_plan, double extra, double free_ok) {
    RunMetrics m = run(3.3, 1.8, 50, 60, true);
    m.photos_planned = 11, m.photos_taken = 8, m.photos_within_1m = 7;
    m.photos_unreachable = 3, m.photos_reflown = 1;
    m.coverage_pct = m.overlap_ok_pct = cov;
    m.overlap_vs_plan_pct = vs_plan;
    m.obstacle_free_overlap_ok_pct = free_ok;
    m.obstacle_free_overlap_ok_plan_pct = 100.0;
    m.obstacle_free_overlap_ok_taken_as_planned_pct = 80.0;
    m.refly_extra_m = extra;
    return m;
  };
  RunRow a{"world1", 4, 1, photos(80.0, 78.0, 10.0, 70.0)}, b{"world1", 4, 2, photos(82.0, 80.0, 12.0, 72.0)};
  a.kind = b.kind = "world1";
  a.mission = b.mission = "waypoints";
  std::istringstream in(photo_table({a, b}));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u);  // header, rule, one group
  // Taken 16 / 22; within 1 m 14 of 22 - 6 unreachable - 2 shifted = 14; mean ± σ and the minimum.
  EXPECT_EQ(lines[2].rfind("| world1 waypoints | 4 m/s | 2 | 16 / 22 | 14 / 14 | 2 | 6 | 2 | 81.0 ± 1.4 | 81.0 ± 1.4 "
                           "| 79.0 ± 1.4 | 78.0 | 71.0 ± 1.4 | 70.0 | 100.0 ± 0.0 | 80.0 ± 0.0 | 11.0 ± 1.4 | – |", 0),
            0u)
      << lines[2];
}

// The photo table's lines for one world-1 line run.
std::vector<std::string> one_world1_photo_table(const RunMetrics& m) {
  RunRow a{"world1", 4, 1, m};
  a.kind = "world1";
  a.mission = "waypoints";
  std::istringstream in(photo_table({a}));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(PhotoTable, APhotoReplacedByItsWholeSubstituteSetCountsAsTakenInPlace) {
  // 11 planned, 9 taken: 7 within 1 m, 1 replaced by its substitute set (its triggers all off its
  // position), 1 shifted; 2 unreachable. Reachable: 11 - 2 - 1 shifted = 8, of which 8 taken (7 + 1).
  RunMetrics m = run(3.3, 1.8, 50, 60, true);
  m.photos_planned = 11, m.photos_taken = 9, m.photos_within_1m = 7;
  m.photos_substituted = 1, m.photos_unreachable = 2, m.photos_reflown = 3;
  const auto lines = one_world1_photo_table(m);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("within 1 m or substituted / reachable"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[2].rfind("| world1 waypoints | 4 m/s | 1 | 9 / 11 | 8 / 8 | 1 | 2 | 3 |", 0), 0u) << lines[2];
}

TEST(PhotoTable, AnUnreachablePhotoWhosePartialSetWasFlownIsNotAlsoShifted) {
  // 11 planned, 10 taken: 8 within 1 m, 1 shifted, 1 reported unreachable whose partial set was flown (a line's
  // best set short of substitute_min_share), 1 unreachable untouched. Reachable: 11 - 2 - 1 shifted = 8.
  RunMetrics m = run(3.3, 1.8, 50, 60, true);
  m.photos_planned = 11, m.photos_taken = 10, m.photos_within_1m = 8;
  m.photos_substituted = 0, m.photos_unreachable = 2, m.photos_unreachable_flown = 1, m.photos_reflown = 4;
  const auto lines = one_world1_photo_table(m);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[2].rfind("| world1 waypoints | 4 m/s | 1 | 10 / 11 | 8 / 8 | 1 | 2 | 4 |", 0), 0u) << lines[2];
}

TEST(Summary, TableWithUnitsOutcomeAndPlots) {
  RunMetrics m = run(3.81, std::nullopt, 0, 86.6, true);
  m.mission_time_s = 20.25;
  m.messages["VEHICLE_STATE"] = 10;
  m.cpu_s["planner"] = 1.5;
  std::string s = summary_markdown(m, {"world1, 4 m/s, seed 1", {"trajectory.png"}});
  EXPECT_NE(s.find("# world1, 4 m/s, seed 1"), std::string::npos);
  EXPECT_NE(s.find("**Outcome:** completed in 20.2 s"), std::string::npos) << s;
  EXPECT_NE(s.find("| V_max (horizontal) | 3.810 | m/s |"), std::string::npos);
  EXPECT_NE(s.find("| mean speed during RRT* (AVOIDING + RETURNING) | – | m/s |"), std::string::npos);
  EXPECT_NE(s.find("| CPU planner | 1.50 | s |"), std::string::npos);
  EXPECT_NE(s.find("| VEHICLE_STATE | 10 | 0 |"), std::string::npos);
  EXPECT_NE(s.find("![trajectory.png](trajectory.png)"), std::string::npos);

  RunMetrics crash;
  crash.collided = true;
  crash.collision_object = "pillar 17.5/0";
  crash.collision_point = Eigen::Vector3d(16.5, 0.2, 5);
  crash.partial = true;
  EXPECT_NE(summary_markdown(crash, {}).find(
                "**Outcome:** collided with pillar 17.5/0 at (16.50, 0.20, 5.00) — log cut short (partial)"),
            std::string::npos);
}

TEST(RunReport, WritesEveryOutputIntoTheRunFolder) {
  fs::path dir = fs::temp_directory_path() / ("detour_report_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  testing::write_synthetic_log((dir / kLogFile).string());
  sim::World world(testing::synthetic_world());
  RunAnalysis a = write_run_report(dir.string(), world, MetricsOptions{}, {"synthetic", {}});
  EXPECT_TRUE(a.metrics.completed);
  for (const char* f : {kMetricsFile, kSummaryFile, kTrajectoryPlot, kSpeedPlot})
    EXPECT_GT(fs::file_size(dir / f), 100u) << f;
  EXPECT_TRUE(YAML::LoadFile((dir / kMetricsFile).string())["completed"].as<bool>());
  EXPECT_TRUE(YAML::LoadFile((dir / kMetricsFile).string())["dtrv_ratio"].IsNull());  // no route computed
  std::ifstream in(dir / kSummaryFile);
  std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("![speed.png](speed.png)"), std::string::npos);
  fs::remove_all(dir);
}

TEST(RunReport, DtrvRatioIsTheDistanceOverTheShortestSafeRoute) {
  fs::path dir = fs::temp_directory_path() / ("detour_report_dtrv_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  testing::write_synthetic_log((dir / kLogFile).string());
  sim::World world(testing::synthetic_world());
  RunInfo info{"synthetic", {}, {}};
  std::vector<Eigen::Vector3d> seen;
  info.shortest_safe = [&](const std::vector<Eigen::Vector3d>& w) {
    seen = w;
    return std::optional<double>(40.0);
  };
  RunAnalysis a = write_run_report(dir.string(), world, MetricsOptions{}, info);
  EXPECT_FALSE(seen.empty());  // the MISSION's waypoints
  ASSERT_TRUE(a.metrics.dtrv_ratio);
  EXPECT_NEAR(*a.metrics.dtrv_ratio, testing::Expected::kDistance / 40.0, 1e-6);
  YAML::Node j = YAML::LoadFile((dir / kMetricsFile).string());
  EXPECT_DOUBLE_EQ(j["shortest_safe_m"].as<double>(), 40.0);
  EXPECT_NEAR(j["dtrv_ratio"].as<double>(), testing::Expected::kDistance / 40.0, 1e-6);
  EXPECT_EQ(j["last_reason"].as<std::string>(), "synthetic");

  // No route, or a run that did not complete: no ratio.
  info.shortest_safe = [](const std::vector<Eigen::Vector3d>&) { return std::optional<double>(); };
  EXPECT_FALSE(write_run_report(dir.string(), world, MetricsOptions{}, info).metrics.dtrv_ratio);
  RunMetrics crashed = a.metrics;
  crashed.completed = false;
  set_shortest_safe(crashed, 40.0);
  EXPECT_FALSE(crashed.dtrv_ratio);
  EXPECT_EQ(*crashed.shortest_safe_m, 40.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace detour::supervisor
