// Tests of the shortest safe route on the true inflated geometry.
#include "supervisor/safe_route.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace detour::supervisor {
namespace {

sim::ObstacleSpec box(double x, double y, double sx, double sy, double sz) {
  sim::ObstacleSpec o;
  o.type = "box";
  o.center = {x, y};
  o.size = {sx, sy, sz};
  return o;
}

TEST(TrueInflatedSlice, MarksInsideZoneAndFreeAndLeavesOutLowObstacles) {
  sim::WorldSpec spec;
  spec.obstacles = {box(10, 0, 2, 2, 25), box(30, 0, 2, 2, 2)};  // the second is 2 m tall: below 5 - 1.5
  const sim::World world(spec);
  const Grid2D g = true_inflated_slice(world, 5.0, 3.0, 0.2, {0, -10}, {40, 10});
  EXPECT_EQ(g.width, 200);
  EXPECT_EQ(g.height, 100);
  EXPECT_EQ(g.value_at(10.1, 0.1), cell::kOccupied);
  EXPECT_EQ(g.value_at(12.5, 0.1), cell::kSafety);   // 1.5 m from the face
  EXPECT_EQ(g.value_at(14.5, 0.1), cell::kFree);     // 3.5 m from the face
  EXPECT_EQ(g.value_at(13.3, 3.3), cell::kFree);     // 3.25 m from the corner diagonally: Euclidean, not square
  EXPECT_EQ(g.value_at(30.1, 0.1), cell::kFree);     // the low box is not in the 5 m slice
  EXPECT_EQ(true_inflated_slice(world, 2.5, 3.0, 0.2, {0, -10}, {40, 10}).value_at(30.1, 0.1), cell::kOccupied);
}

TEST(ShortestSafeRoute, World1LineIsLongerThanTheLineAndFast) {
  const sim::World world(sim::load_world_file(std::string(DETOUR_TEST_SOURCE_DIR) + "/config/worlds/world1.yaml"));
  const auto t0 = std::chrono::steady_clock::now();
  const SafeRoute r = shortest_safe_route(world, {{0, 0, 5}, {50, 0, 5}}, 3.0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_GT(r.length_m, 50.0);
  EXPECT_LT(r.length_m, 70.0);
  EXPECT_TRUE(r.skipped.empty());
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_TRUE(r.path.front().isApprox(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(r.path.back().isApprox(Eigen::Vector2d(50, 0)));
  // Every vertex of the route keeps d_safe (less half a cell's diagonal) from the true geometry.
  for (const auto& p : r.path) EXPECT_GT(world.clearance_2d(p.x(), p.y(), 5.0), 3.0 - 0.15);
  EXPECT_LT(s, 1.0);
}

TEST(ShortestSafeRoute, WallAcrossTheSliceHasNoRoute) {
  sim::WorldSpec spec;
  spec.obstacles = {box(25, 0, 0.5, 500, 25)};
  const sim::World world(spec);
  const SafeRoute r = shortest_safe_route(world, {{0, 0, 5}, {50, 0, 5}}, 3.0);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.why.find("no route from waypoint 0"), std::string::npos) << r.why;
  EXPECT_TRUE(r.path.empty());
}

TEST(ShortestSafeRoute, SkipsAWaypointInsideAPillarsZone) {
  sim::WorldSpec spec;
  spec.obstacles = {box(25, 0, 2, 1, 25)};
  const sim::World world(spec);
  const SafeRoute r = shortest_safe_route(world, {{0, 0, 5}, {25, 2, 5}, {50, 0, 5}}, 3.0);
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_EQ(r.skipped, std::vector<int>{1});
  EXPECT_GT(r.length_m, 50.0);
}

TEST(ShortestSafeRoute, LegBetweenAltitudesUsesBothSlices) {
  sim::WorldSpec spec;
  spec.obstacles = {box(25, 0, 2, 30, 8)};  // 8 m tall: in the 5 m slice, not in the 15 m slice
  const sim::World world(spec);
  const SafeRoute high = shortest_safe_route(world, {{0, 0, 15}, {50, 0, 15}}, 3.0);
  ASSERT_TRUE(high.found);
  EXPECT_NEAR(high.length_m, 50.0, 1e-6);
  const SafeRoute mixed = shortest_safe_route(world, {{0, 0, 15}, {50, 0, 5}}, 3.0);
  ASSERT_TRUE(mixed.found);
  EXPECT_GT(mixed.length_m, 55.0);
}

}  // namespace
}  // namespace detour::supervisor
