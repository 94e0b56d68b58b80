// The supervisor as users run it, at real time and alone (SERIAL): a killed planner is detected within 1 s
// and respawned without a collision; SIGINT leaves no child alive. (A run's files and a sweep's results and
// resume: supervisor_files_test, in lockstep beside other tests.)
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "components/runtime.hpp"
#include "test/flight_util.hpp"

namespace fs = std::filesystem;

namespace detour::test {
namespace {

TEST(Supervisor, KilledPlannerIsDetectedWithinOneSecondAndRespawned) {
  const std::string out = fresh_dir("kill");
  // World 1's first 24 m (past the first pillar at x = 17.5), not the whole mission: the kill and
  // the respawn are what is tested.
  ChildProcess run = start_run(scenario("short"), out,
                               {"supervisor.record_depth_images=false", "mission.waypoints=[[0, 0, 5], [24, 0, 5]]",
                                // Re-flying the photos missed in the detour would double the flight (it runs alone).
                                "master.refly_missed=false"});
  ASSERT_TRUE(wait_for_text(out + ".log", "mission started", 60.0)) << read_file(out + ".log");
  // Kill it in the middle of the first detour.
  std::this_thread::sleep_for(std::chrono::seconds(5));
  auto planners = pids_with("detour-planner --config " + out);
  ASSERT_EQ(planners.size(), 1u);
  const double t_kill = wall_utime() * 1e-6;
  ::kill(planners[0], SIGKILL);
  auto st = run.wait(400.0);
  ASSERT_TRUE(st.has_value());
  YAML::Node man = read_json(out + "/manifest.json");
  bool fault = false, respawn = false;
  for (const auto& e : man["events"]) {
    if (e["component"].as<std::string>() != "planner") continue;
    if (e["kind"].as<std::string>() == "fault") {
      fault = true;
      EXPECT_LT(e["wall_s"].as<double>() - t_kill, 1.0) << "detection took too long";
    }
    if (e["kind"].as<std::string>() == "respawn") respawn = true;
  }
  EXPECT_TRUE(fault);
  EXPECT_TRUE(respawn);
  YAML::Node m = read_json(out + "/metrics.json");
  EXPECT_FALSE(m["collided"].as<bool>());
  EXPECT_TRUE(m["completed"].as<bool>()) << read_file(out + ".log");
}

TEST(Supervisor, SigintLeavesNoChildAlive) {
  const std::string out = fresh_dir("sigint");
  ChildProcess run = start_run(scenario("world1"), out);
  ASSERT_TRUE(wait_for_text(out + ".log", "mission started", 60.0)) << read_file(out + ".log");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(pids_with("--config " + out).size(), 4u);  // sim, mapper, planner, master
  ::kill(run.pid(), SIGINT);
  auto st = run.wait(60.0);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 130);
  EXPECT_TRUE(pids_with("--config " + out).empty());
  EXPECT_TRUE(pids_with(out + "/bus.lcmlog").empty());  // the recorder
  YAML::Node man = read_json(out + "/manifest.json");
  EXPECT_EQ(man["outcome"].as<std::string>(), "interrupted");
  EXPECT_TRUE(man["partial"].as<bool>());
}

}  // namespace
}  // namespace detour::test
