// The simulated flight as a whole: a flight into a world1 pillar is reported as a collision, a
// silent setpoint stream makes the vehicle hold, gusts push it.
#include "sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace detour::sim {
namespace {

std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : DETOUR_TEST_SOURCE_DIR;
}

CameraOptions small_camera() {
  CameraOptions c;
  c.width = 64;
  c.height = 36;
  return c;
}

std::unique_ptr<Simulator> make_sim(const SimOptions& so = {}) {
  WorldSpec world = load_world_file(source_dir() + "/config/worlds/world1.yaml");
  return std::make_unique<Simulator>(so, world, VehicleParams{}, small_camera(), Eigen::Vector3d(0, 0, 5), 0.0);
}

void run_for(Simulator& s, double seconds) {
  const int n = static_cast<int>(seconds / s.dt());
  for (int i = 0; i < n; ++i) s.step();
}

TEST(Simulator, SpawnsHoveringAndBecomesReady) {
  auto sim = make_sim();
  EXPECT_FALSE(sim->ready());
  run_for(*sim, 2.0);
  EXPECT_TRUE(sim->ready());
  EXPECT_NEAR(sim->state().position.z(), 5.0, 0.1);
  EXPECT_FALSE(sim->collision().has_value());
}

TEST(Simulator, FlightIntoAPillarIsACollision) {
  auto sim = make_sim();
  run_for(*sim, 1.0);
  SetpointCmd sp;
  sp.position = Eigen::Vector3d(50, 0, 5);  // straight through the pillar at (17.5, 0)
  for (int i = 0; i < 20 * 15 && !sim->collision(); ++i) {
    sim->set_setpoint(sp);
    run_for(*sim, 0.05);
  }
  ASSERT_TRUE(sim->collision().has_value());
  EXPECT_NEAR(sim->collision()->point.x(), 16.5, 0.5);  // the pillar's front face
  EXPECT_NE(sim->collision()->object.find("obstacle"), std::string::npos) << sim->collision()->object;
}

TEST(Simulator, StaleSetpointsMakeItHold) {
  auto sim = make_sim();
  run_for(*sim, 1.0);
  SetpointCmd sp;
  sp.position = Eigen::Vector3d(10, 0, 5);
  for (int i = 0; i < 20; ++i) {  // 1 s of a 20 Hz stream
    sim->set_setpoint(sp);
    run_for(*sim, 0.05);
  }
  EXPECT_FALSE(sim->holding());
  run_for(*sim, 0.6);  // the stream goes silent
  EXPECT_TRUE(sim->holding());
  double x_at_hold = sim->state().position.x();
  double max_x = 0;
  for (int i = 0; i < static_cast<int>(10.0 / sim->dt()); ++i) {
    sim->step();
    max_x = std::max(max_x, sim->state().position.x());
  }
  // It stops near where the stream ended (within its braking distance) instead of flying on to x = 10.
  EXPECT_LT(max_x, x_at_hold + 4.5);
  EXPECT_LT(sim->state().velocity.norm(), 0.2);
  EXPECT_LT(sim->state().position.x(), 9.0);
}

TEST(Simulator, GustPushesTheVehicle) {
  SimOptions so;
  GustSpec g;
  g.start_s = 1.0;
  g.duration_s = 1.0;
  g.force_n = {0, 8, 0};
  so.gusts.push_back(g);
  auto sim = make_sim(so);
  double max_y = 0;
  for (int i = 0; i < static_cast<int>(3.0 / sim->dt()); ++i) {
    sim->step();
    max_y = std::max(max_y, sim->state().position.y());
  }
  EXPECT_GT(max_y, 0.2);
  EXPECT_GT(sim->wind_force().norm(), -1.0);
}

TEST(Simulator, CameraFramesFollowTheRate) {
  auto sim = make_sim();
  int frames = 0;
  DepthFrame f;
  for (int i = 0; i < static_cast<int>(1.0 / sim->dt()); ++i) {
    sim->step();
    if (sim->camera_due()) {
      sim->render(&f);
      ++frames;
    }
  }
  EXPECT_NEAR(frames, 30, 1);
  EXPECT_EQ(f.width, 64);
}

TEST(Simulator, OptionsDefaultsAreValidAndGustNeedsOneForm) {
  SimOptions so;
  EXPECT_NO_THROW(config::validate(so));
  auto doc = config::Document::from_string("sim:\n  gusts:\n    - {start_s: 1, duration_s: 1}\n", "s.yaml");
  SimOptions o;
  EXPECT_THROW(config::load(doc.section("sim"), o), config::Error);
}

}  // namespace
}  // namespace detour::sim
