// The supervisor's files, in lockstep (beside other tests: load changes no outcome): a run writes every file, its
// MCAP read by an independent reader; a sweep writes its results and, restarted, skips the runs it has.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "components/runtime.hpp"
#include "test/flight_util.hpp"

namespace fs = std::filesystem;

namespace detour::test {
namespace {

TEST(Supervisor, RunWritesEveryFile) {
  const std::string out = fresh_dir("files");
  // The MCAP check without depth frames: with them it is ~100 MB and adds ~15 s to a serial test.
  ChildProcess run = start_run(scenario("short"), out, {"sim.lockstep=true", "supervisor.export_mcap=true", "supervisor.record_depth_images=false"});
  auto st = run.wait(200.0);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << read_file(out + ".log");
  for (const char* f : {"manifest.json", "scenario.yaml", "bus.lcmlog", "metrics.json", "summary.md", "trajectory.png",
                        "speed.png", "sim.log", "mapper.log", "planner.log", "master.log", "run.mcap"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  YAML::Node man = read_json(out + "/manifest.json");
  EXPECT_FALSE(man["partial"].as<bool>());
  EXPECT_EQ(man["outcome"].as<std::string>(), "completed");
  EXPECT_FALSE(man["git_revision"].as<std::string>().empty());
  EXPECT_TRUE(man["message_types"]["vehicle_state_t"].IsDefined());
  EXPECT_EQ(man["config"]["mission"]["waypoints"][1][0].as<double>(), 12.0);
  EXPECT_GT(fs::file_size(fs::path(out) / "trajectory.png"), 10000u);
  // supervisor.export_mcap: the run's MCAP reads with the independent reader (test/js/check_mcap.js),
  // with as many VEHICLE_STATEs as the log and the Foxglove topics a viewer draws.
  const std::string js = std::string(DETOUR_TEST_SOURCE_DIR) + "/test/js";
  ASSERT_EQ(std::system((js + "/setup").c_str()), 0) << "test/js/setup failed (node/npm or the npm registry missing)";
  const std::string report = out + "/run.mcap.report.json";
  ASSERT_EQ(std::system(("cd " + js + " && node check_mcap.js " + out + "/run.mcap > " + report).c_str()), 0);
  YAML::Node r = read_json(report);
  for (const char* t : {"/local_map", "/projected_map", "/scene/obstacles", "/scene/vehicle", "/scene/paths", "/tf", "/log"})
    EXPECT_TRUE(r["topics"][t].IsDefined()) << t;
  EXPECT_GT(r["topics"]["VEHICLE_STATE"]["count"].as<int>(), 100);
  EXPECT_EQ(r["topics"]["VEHICLE_STATE"]["count"].as<int>(), r["topics"]["/scene/vehicle"]["count"].as<int>());
}

TEST(Supervisor, SweepWritesResultsAndResumes) {
  const std::string dir = fresh_dir("sweep");
  fs::create_directories(dir);
  const std::string file = dir + "/two.yaml";
  std::ofstream(file) << "sweep:\n  name: two short runs\n  scenarios: [" << scenario("short")
                      << "]\n  speeds: [4]\n  seeds: 2\n";  // frames recorded, as in every sweep
  auto sweep = [&](const std::string& log) {
    SpawnOptions so;
    so.log_file = log;
    ChildProcess p = ChildProcess::spawn({bin_dir() + "/detour-supervisor", "sweep", file, "--out", dir + "/out", "--set", "sim.lockstep=true"}, so);
    auto st = p.wait(400.0);
    return st && st->exited ? st->code : -1;
  };
  ASSERT_EQ(sweep(dir + "/first.log"), 0) << read_file(dir + "/first.log");
  std::string csv = read_file(dir + "/out/results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  std::string table = read_file(dir + "/out/table.md");
  EXPECT_NE(table.find("short"), std::string::npos) << table;
  EXPECT_NE(table.find("Wall time"), std::string::npos) << table;
  // Depth frames are in the sweep's logs (zstd, small), so the reaction to the pillar is measured.
  int runs = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/out")) {
    if (e.path().filename() != "metrics.json") continue;
    ++runs;
    YAML::Node m = read_json(e.path().string());
    EXPECT_TRUE(m["reaction_latency_ms"]["seen_s"].IsScalar()) << e.path();
    EXPECT_GT(m["messages"]["DEPTH_IMAGE"].as<int>(), 0) << e.path();
  }
  EXPECT_EQ(runs, 2);
  ASSERT_EQ(sweep(dir + "/second.log"), 0);
  EXPECT_NE(read_file(dir + "/second.log").find("2 already done, 0 to run"), std::string::npos)
      << read_file(dir + "/second.log");
}

}  // namespace
}  // namespace detour::test
