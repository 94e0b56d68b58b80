// End-to-end flights: sim, mapper, planner and master fly the paper's worlds under the supervisor,
// judged from the recorded bus: mission completed, no collision, at least 1.5 m (half of d_safe)
// from the true obstacle surfaces (the simulator's clearance function, computed by the metrics).
// Built twice: e2e_test flies world 1 at 4 m/s at real time, as `tools/run` does (alone: it needs the
// cores to keep real time); e2e_lockstep_test (DETOUR_E2E_LOCKSTEP) flies the other three cells in
// lockstep (sim.lockstep), as fast as the components allow and beside other tests.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>

#include "test/flight_util.hpp"

namespace detour::test {
namespace {

struct Flight {
  std::string world;
  double speed;
};

void PrintTo(const Flight& f, std::ostream* os) { *os << f.world << " at " << f.speed << " m/s"; }

class E2E : public ::testing::TestWithParam<Flight> {};

#ifdef DETOUR_E2E_LOCKSTEP
#define DETOUR_E2E_SUITE PaperWorldsLockstep
constexpr bool kLockstep = true;
const auto kFlights = ::testing::Values(Flight{"world1", 6.0}, Flight{"world2", 4.0}, Flight{"world2", 6.0});
#else
#define DETOUR_E2E_SUITE PaperWorlds
constexpr bool kLockstep = false;
const auto kFlights = ::testing::Values(Flight{"world1", 4.0});
#endif

TEST_P(E2E, CompletesWithoutCollisionKeepingHalfTheSafetyDistance) {
  const Flight f = GetParam();
  const std::string out = fresh_dir(f.world + "-" + std::to_string(static_cast<int>(f.speed)));
  const std::string v = std::to_string(f.speed);
  std::vector<std::string> sets{"mission.cruise_speed=" + v, "vehicle.MPC_XY_CRUISE=" + v,
                                "supervisor.record_depth_images=false"};
  if (kLockstep) sets.push_back("sim.lockstep=true");
  ChildProcess run = start_run(scenario(f.world), out, sets);
  auto st = run.wait(400.0);
  ASSERT_TRUE(st.has_value()) << "supervisor still running after 400 s\n" << read_file(out + ".log");
  YAML::Node m = read_json(out + "/metrics.json");
  std::cout << f.world << " at " << f.speed << " m/s: min clearance " << m["min_clearance_m"].as<double>()
            << " m, travelled " << m["distance_m"].as<double>() << " m, mission time "
            << (m["mission_time_s"].IsNull() ? -1.0 : m["mission_time_s"].as<double>()) << " s, V_max "
            << m["v_max"].as<double>() << " m/s" << std::endl;
  EXPECT_TRUE(m["completed"].as<bool>()) << read_file(out + ".log");
  EXPECT_FALSE(m["collided"].as<bool>());
  EXPECT_GE(m["min_clearance_m"].as<double>(), 1.5);
  EXPECT_EQ(st->code, 0);
}

INSTANTIATE_TEST_SUITE_P(DETOUR_E2E_SUITE, E2E, kFlights, [](const auto& info) {
  return info.param.world + "_" + std::to_string(static_cast<int>(info.param.speed)) + "ms";
});

#ifdef DETOUR_E2E_LOCKSTEP
// The photogrammetry outcome end to end (lockstep: in e2e_lockstep_test): a survey read from a QGroundControl .plan
// (config/missions/qgc_survey_pillars.plan: two 40 m pillars on its stripes) flown in lockstep writes
// photos.csv with every photo taken and reaches the coverage target on the ground the plan covers.
TEST(E2EPhotogrammetry, SurveyFromAPlanOverObstaclesWritesPhotosAndReachesTheCoverageTarget) {
  const std::string out = fresh_dir("qgc-survey");
  ChildProcess run = start_run(scenario("qgc_survey"), out, {"sim.lockstep=true", "supervisor.record_depth_images=false"});
  auto st = run.wait(400.0);
  ASSERT_TRUE(st.has_value()) << "supervisor still running after 400 s\n" << read_file(out + ".log");
  YAML::Node m = read_json(out + "/metrics.json");
  ASSERT_TRUE(m["completed"].as<bool>()) << read_file(out + ".log");
  EXPECT_FALSE(m["collided"].as<bool>());
  const int planned = m["photos_planned"].as<int>(), taken = m["photos_taken"].as<int>();
  const int unreachable = m["photos_unreachable"].as<int>(), within = m["photos_within_1m"].as<int>();
  std::cout << "qgc_survey: photos " << taken << "/" << planned << " (" << within << " within 1 m, " << unreachable
            << " unreachable, " << m["photos_reflown"].as<int>() << " re-flown), coverage "
            << m["coverage_pct"].as<double>() << " %, overlap ok " << m["overlap_ok_pct"].as<double>()
            << " %, overlap vs plan " << m["overlap_vs_plan_pct"].as<double>() << " %, obstacle-free overlap ok "
            << m["obstacle_free_overlap_ok_pct"].as<double>() << " % (plan "
            << m["obstacle_free_overlap_ok_plan_pct"].as<double>() << " %), mission time "
            << m["mission_time_s"].as<double>() << " s" << std::endl;
  EXPECT_GT(planned, 0);
  EXPECT_EQ(taken + unreachable, planned) << "every photo taken or reported unreachable";
  EXPECT_GE(m["overlap_vs_plan_pct"].as<double>(), 99.0);
  // photos.csv: the header and one row per photo taken.
  std::ifstream csv(out + "/photos.csv");
  ASSERT_TRUE(csv) << "no photos.csv";
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "image_name,lat,lon,alt,yaw,pitch,roll,time_s,planned_index,reflown");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) rows += !line.empty();
  EXPECT_EQ(rows, m["camera_triggers"].as<int>());
  EXPECT_GE(rows, taken);
  EXPECT_EQ(st->code, 0);
}
#endif

}  // namespace
}  // namespace detour::test
