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
  m.v_mean_rrt = v_rrt;
  m.rrt_rate_hz = rate;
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
  // world1 @ 4: V_max 3.9 ± 0.1; V̄ over the two runs that avoided; rate 500 ± 100; D 88 ± 2; 2/3.
  EXPECT_EQ(lines[2],
            "| world1 | 4 m/s | 3 | 3.90 ± 0.10 | 3.81 ± 0.025 | 1.50 ± 0.71 (2/3) | 0.94 ± 0.53 | 500 ± 100 | "
            "459 ± 79.9 | 88.0 ± 2.0 | 86.6 ± 5.4 | 2/3 | 10/10 |");
  EXPECT_EQ(lines[3],
            "| world2 | 6 m/s | 1 | 5.60 | 5.68 ± 0.004 | 1.50 | 1.93 ± 1.45 | 150 | 144 ± 61.4 | 120.0 | "
            "122.4 ± 10.5 | 1/1 | 9/10 |");
}

TEST(PaperTable, WorldsWithoutAPaperRowShowADash) {
  std::string t = paper_table({{"world1_full", 4, 1, run(3.8, 1.0, 400, 86, true)}});
  EXPECT_NE(t.find("| world1_full | 4 m/s | 1 | 3.80 | – |"), std::string::npos) << t;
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
  EXPECT_NE(s.find("| mean speed during RRT* (AVOIDING) | – | m/s |"), std::string::npos);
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
  std::ifstream in(dir / kSummaryFile);
  std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("![speed.png](speed.png)"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace detour::supervisor
