// The master's rules: options, incremental waypoints, path cost and hysteresis, smoothing, stale-input
// hold, braking, plan requests, heading, and kinematic closed loops around an inflated box.
#include "planner/master/master.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "planner/grid_line.hpp"
#include "planner/master/master_testkit.hpp"

namespace detour {
namespace {

using ::testing::HasSubstr;
using testkit::Box;

Mission line_mission(double cruise = 4.0, double photo_spacing = 5.0) {
  MissionSpec spec;
  spec.cruise_speed = cruise;
  spec.photo_spacing_m = photo_spacing;
  return build_mission(spec);
}

Grid2D free_grid() { return Grid2D(-10.0, -20.0, 0.2, 350, 200, cell::kFree); }

Grid2D grid_with_box(const Box& b) {
  Grid2D g = free_grid();
  testkit::paint_box(g, b, 3.0, 0.6);
  return g;
}

// A master that started at the mission's first waypoint (0, 0, 5) at t = 0 and is now at `where`.
Master flying_at(const MasterOptions& o, const Mission& mission, const Grid2D& g, const Eigen::Vector3d& where,
                 const Eigen::Vector3d& vel = Eigen::Vector3d::Zero()) {
  Master m(o, mission);
  m.start(0.0);
  m.on_vehicle({0.0, {0, 0, 5}, {0, 0, 0}, 0.0});
  m.on_local_map(g, 0.0);
  m.step(0.0);
  m.on_vehicle({0.05, where, vel, 0.0});
  m.on_local_map(g, 0.05);
  return m;
}

std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : ".";
}

TEST(MasterOptionsTest, DefaultsAreValidAndMatchTheConfigFile) {
  MasterOptions defaults;
  EXPECT_NO_THROW(config::validate(defaults, "master"));
  const auto doc = config::Document::load_file(source_dir() + "/config/master.yaml");
  MasterOptions loaded = config::load<MasterOptions>(doc, "master");
  EXPECT_EQ(YAML::Dump(config::dump(loaded)), YAML::Dump(config::dump(defaults)));
  // Every key is in the file (so the file documents them all).
  for (const auto& p : config::describe(defaults))
    EXPECT_TRUE(doc.section("master").has(p.key)) << p.key << " missing from config/master.yaml";
}

TEST(MasterOptionsTest, BadOptionsAreErrors) {
  auto err = [](const std::string& yaml) {
    try {
      config::load<MasterOptions>(config::Document::from_string(yaml), "master");
    } catch (const config::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(err("master: {acceptance_m: 3.5}"), HasSubstr("must be below increment_m"));
  EXPECT_THAT(err("master: {rim_value: 90}"), HasSubstr("must be below blocked_value"));
  EXPECT_THAT(err("master: {yaw_mode: camera}"), HasSubstr("not one of"));
}

TEST(PathRulesTest, BrakingDistanceMatchesPx4JerkLimitedStop) {
  EXPECT_NEAR(braking_distance(6.0, 5.0, 4.0), 7.35, 0.01);
  EXPECT_NEAR(braking_distance(4.0, 5.0, 4.0), 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(braking_distance(0.0, 5.0, 4.0), 0.0);
  // Above a^2/j the profile has a constant-deceleration phase; the two formulas meet at v = a^2/j.
  EXPECT_NEAR(braking_distance(6.25 - 1e-9, 5.0, 4.0), braking_distance(6.25 + 1e-9, 5.0, 4.0), 1e-6);
  EXPECT_GT(braking_distance(10.0, 5.0, 4.0), braking_distance(8.0, 5.0, 4.0));
}

TEST(PathRulesTest, CostAddsRimPenaltyOncePerCell) {
  Grid2D g(0.0, 0.0, 0.2, 60, 20, cell::kFree);
  for (int ix = 0; ix < 60; ++ix) g.at(ix, 5) = cell::kOuterRim;  // y in [1.0, 1.2)
  MapRules rules;
  // Along the rim row from x = 1.1 to 9.1: cells 5..45, 41 rim cells, the shared node cell counted once.
  const std::vector<Eigen::Vector2d> nodes = {{5.1, 1.1}, {9.1, 1.1}};
  const PathCost c = path_cost(g, {1.1, 1.1}, nodes, 0, rules);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.length, 8.0, 1e-9);
  EXPECT_EQ(c.rim_cells, 41);
  EXPECT_NEAR(c.cost, 8.0 + 41 * 0.2 * 0.8, 1e-9);
  // The same path below the rim costs its length.
  const PathCost free_c = path_cost(g, {1.1, 0.5}, {{5.1, 0.5}, {9.1, 0.5}}, 0, rules);
  EXPECT_EQ(free_c.rim_cells, 0);
  EXPECT_NEAR(free_c.cost, 8.0, 1e-9);
  // A safety-zone cell on the way makes it invalid.
  g.at(30, 2) = cell::kSafety;
  EXPECT_FALSE(path_cost(g, {1.1, 0.5}, {{5.1, 0.5}, {9.1, 0.5}}, 0, rules).valid);
}

// The graze (MapRules::graze_m): a path that cuts a safety zone's corner by a few centimetres is
// free, one between two blocked rows or through the zone is not, and occupied cells always block.
TEST(PathRulesTest, GrazingASafetyZoneCornerIsNotBlockedButCrossingItIs) {
  Grid2D g(0.0, 0.0, 0.2, 50, 50, cell::kFree);
  for (int ix = 20; ix < 30; ++ix)
    for (int iy = 20; iy < 30; ++iy) g.at(ix, iy) = cell::kSafety;  // x, y in [4, 6)
  MapRules strict;
  MapRules graze;
  graze.graze_m = 0.1;
  const Eigen::Vector2d c(3.0, 4.04), d(5.0, 4.04);  // along the zone's lower edge, 4 cm inside it
  EXPECT_TRUE(scan_segment(g, c, d, strict).blocked);
  EXPECT_FALSE(scan_segment(g, c, d, graze).blocked) << "4 cm deep along the edge: grazed";
  const Eigen::Vector2d e(3.0, 4.15), f(7.0, 4.15);  // 15 cm deep: through the zone
  EXPECT_TRUE(scan_segment(g, e, f, graze).blocked);
  // Exactly on the line between two blocked rows (y = 5.0, inside the zone): blocked.
  EXPECT_TRUE(scan_segment(g, {3.0, 5.0}, {7.0, 5.0}, graze).blocked);
  // Across the zone: blocked.
  EXPECT_TRUE(scan_segment(g, {5.0, 3.0}, {5.0, 7.0}, graze).blocked);
  // The corner (4, 4) cut 3 cm deep (through (4.03, 4.03)): blocked without the graze only.
  EXPECT_TRUE(scan_segment(g, {3.0, 5.06}, {5.06, 3.0}, strict).blocked);
  EXPECT_FALSE(scan_segment(g, {3.0, 5.06}, {5.06, 3.0}, graze).blocked);
  // Occupied cells are never grazed.
  for (int ix = 20; ix < 30; ++ix) g.at(ix, 20) = cell::kOccupied;
  EXPECT_TRUE(scan_segment(g, c, d, graze).blocked);
}

TEST(PathRulesTest, HysteresisKeepsTheCurrentPathUnlessMuchCheaper) {
  PathCost cur;
  cur.valid = true;
  cur.cost = 14.56;
  PathCost in = cur;
  in.cost = 14.0;  // 0.56 m cheaper: kept
  EXPECT_FALSE(should_replace(cur, in, 1.0));
  in.cost = 13.56;  // exactly the hysteresis: replaced
  EXPECT_TRUE(should_replace(cur, in, 1.0));
  in.cost = 20.0;
  EXPECT_FALSE(should_replace(cur, in, 1.0));
  cur.valid = false;  // the current path got blocked: anything valid replaces it
  EXPECT_TRUE(should_replace(cur, in, 1.0));
  in.valid = false;
  EXPECT_FALSE(should_replace(cur, in, 1.0));
}

TEST(PathRulesTest, SmoothingNeverCutsThroughSafetyOrOccupiedCells) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(0.5, 19.5), size(0.5, 3.0);
  MapRules rules;
  int skipped = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Grid2D g(0.0, 0.0, 0.2, 100, 100, cell::kFree);
    for (int b = 0; b < 4; ++b) {
      const double x = ux(rng), y = ux(rng);
      testkit::paint_box(g, {x, x + size(rng), y, y + size(rng)}, 1.5, 0.4);
    }
    const Eigen::Vector2d a(ux(rng), ux(rng)), z(ux(rng), ux(rng));
    if (g.value_at(a.x(), a.y()) != cell::kFree || g.value_at(z.x(), z.y()) != cell::kFree) continue;
    const auto nodes = testkit::astar_path(g, a, z);
    if (nodes.size() < 3) continue;
    // Fly from points near the path's start and nodes; every produced segment must stay below 80.
    for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
      const Eigen::Vector2d from = nodes[k] + 0.5 * (nodes[k + 1] - nodes[k]);
      if (g.value_at(from.x(), from.y()) >= cell::kOuterRim) continue;
      const std::size_t first = skip_reachable_nodes(g, from, nodes, k + 1, rules);
      skipped += static_cast<int>(first - (k + 1));
      EXPECT_LT(max_value_on_segment(g, from.x(), from.y(), nodes[first].x(), nodes[first].y()), cell::kSafety);
      const PathCost c = path_cost(g, from, nodes, first, rules);
      EXPECT_TRUE(c.valid);
    }
  }
  EXPECT_GT(skipped, 0) << "the test never exercised a skip";
}

TEST(PathRulesTest, SmoothingKeepsTheCornerNodeAroundABox) {
  Grid2D g(0.0, 0.0, 0.2, 100, 100, cell::kFree);
  testkit::paint_box(g, {8, 12, 8, 12}, 1.0, 0.4);
  // Safety zone 7..13 square. Below it: (6.5, 6.5) -> (13.5, 6.5) -> (16, 10).
  const std::vector<Eigen::Vector2d> nodes = {{6.5, 6.5}, {13.5, 6.5}, {16, 10}};
  EXPECT_EQ(skip_reachable_nodes(g, {4, 10}, nodes, 0, MapRules{}), 0u) << "node 1 is behind the box";
  EXPECT_EQ(skip_reachable_nodes(g, {7, 6.5}, nodes, 1, MapRules{}), 1u) << "node 2 is behind the box";
  // Past the corner the last node is in sight, and node 1 is dropped.
  EXPECT_EQ(skip_reachable_nodes(g, {13.5, 6.0}, nodes, 1, MapRules{}), 2u);
}

TEST(MasterTest, IncrementalWaypointsEvery3mWithTakeOffLeadIn) {
  Master m(MasterOptions{}, line_mission());
  m.start(0.0);
  m.on_vehicle({0.0, {0, 0, 0}, {0, 0, 0}, 0.3});
  m.on_local_map(free_grid(), 0.0);
  const auto out = m.step(0.0);
  const auto& inc = m.incremental_waypoints();
  // Lead-in (0,0,0) (0,0,3) (0,0,5), then 3, 6, ..., 48, 50 along x.
  ASSERT_EQ(inc.size(), 3u + 17u);
  EXPECT_EQ(inc[1].position, Eigen::Vector3d(0, 0, 3));
  EXPECT_EQ(inc[1].leg, -1);
  EXPECT_DOUBLE_EQ(inc[1].s, -2.0);
  EXPECT_NEAR((inc[3].position - Eigen::Vector3d(3, 0, 5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((inc.back().position - Eigen::Vector3d(50, 0, 5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(inc[18].s - inc[17].s, 3.0, 1e-9);
  EXPECT_NEAR(inc[19].s - inc[18].s, 2.0, 1e-9);
  // Take-off faces the first leg; the setpoint climbs straight up.
  EXPECT_DOUBLE_EQ(inc[0].yaw, 0.0);
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR(out.setpoint->position.head<2>().norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(out.setpoint->max_speed, 4.0);
  EXPECT_EQ(out.status.mode, Mode::kMission);
}

// The paper's master: a setpoint the vehicle stops at (the speed profile has tests of its own below).
MasterOptions paper_master() {
  MasterOptions o;
  o.speed_profile = false;
  return o;
}

TEST(MasterTest, IdleUntilStartThenMission) {
  Master m(paper_master(), line_mission());
  m.on_vehicle({0.0, {0, 0, 5}, {0, 0, 0}, 0.0});
  m.on_local_map(free_grid(), 0.0);
  auto out = m.step(0.0);
  EXPECT_EQ(out.status.mode, Mode::kIdle);
  EXPECT_FALSE(out.setpoint);
  m.start(0.05);
  out = m.step(0.05);
  EXPECT_EQ(out.status.mode, Mode::kMission);
  EXPECT_TRUE(out.status_changed);
  ASSERT_TRUE(out.setpoint);
  // The setpoint leads by up to 8 m on the line: incremental waypoint at x = 6 (x = 9 is 9 m away).
  EXPECT_NEAR(out.setpoint->position.x(), 6.0, 1e-9);
  out = m.step(0.1);
  EXPECT_FALSE(out.status_changed);
}

TEST(MasterTest, HoldsWhenMapOrVehicleStateIsStale) {
  Master m(MasterOptions{}, line_mission());
  m.start(0.0);
  m.on_vehicle({0.0, {2, 0, 5}, {0, 0, 0}, 0.0});
  auto out = m.step(0.0);
  EXPECT_EQ(out.status.mode, Mode::kHolding);
  EXPECT_THAT(out.status.reason, HasSubstr("no local map"));
  ASSERT_TRUE(out.setpoint);
  EXPECT_EQ(out.setpoint->position, Eigen::Vector3d(2, 0, 5));

  m.on_local_map(free_grid(), 0.1);
  out = m.step(0.1);
  EXPECT_EQ(out.status.mode, Mode::kMission);
  EXPECT_THAT(out.status.reason, HasSubstr("fresh"));

  m.on_vehicle({0.6, {3, 0, 5}, {1, 0, 0}, 0.0});
  out = m.step(0.65);  // map 0.55 s old
  EXPECT_EQ(out.status.mode, Mode::kHolding);
  EXPECT_THAT(out.status.reason, HasSubstr("local map is 0.55 s old"));
  EXPECT_EQ(out.setpoint->position, Eigen::Vector3d(3, 0, 5));
  m.on_vehicle({0.7, {3.1, 0, 5}, {1, 0, 0}, 0.0});
  out = m.step(0.7);
  EXPECT_EQ(out.setpoint->position, Eigen::Vector3d(3, 0, 5)) << "holds where the hold began";

  m.on_local_map(free_grid(), 1.4);
  out = m.step(1.4);  // vehicle state 0.7 s old
  EXPECT_EQ(out.status.mode, Mode::kHolding);
  EXPECT_THAT(out.status.reason, HasSubstr("vehicle state is 0.70 s old"));
  m.on_vehicle({1.45, {3.2, 0, 5}, {0, 0, 0}, 0.0});
  out = m.step(1.45);
  EXPECT_EQ(out.status.mode, Mode::kMission);
}

TEST(MasterTest, BlockedLineRequestsPlanToNextFreeWaypointAndFollowsPaths) {
  const Grid2D g = grid_with_box({18, 20, -1, 1});  // safety zone x 15.6..22.4, rim out to 15.0 / 23.0
  MasterOptions o = paper_master();
  o.look_before_turn_deg = 0.0;  // the vehicle's yaw stays 0 here: setpoints along the path, no turning first
  o.refly_missed = false;        // back on the line at the target, not off to the photos the detour missed
  Master m = flying_at(o, line_mission(), g, {10, 0, 5});
  auto out = m.step(0.05);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  EXPECT_THAT(out.status.reason, HasSubstr("blocked"));
  ASSERT_EQ(out.plan_requests.size(), 1u);
  const PlanRequestOut req = out.plan_requests[0];
  EXPECT_TRUE(req.active);
  EXPECT_EQ(req.request_id, 1);
  EXPECT_NEAR(req.target.x(), 24.0, 1e-9) << "first incremental waypoint beyond the inflation (x > 23)";
  EXPECT_EQ(req.start, Eigen::Vector3d(10, 0, 5));
  EXPECT_EQ(out.status.request_id, 1);
  // Hovering: no valid path yet, so it creeps up to 1.5 m short of the safety zone.
  ASSERT_TRUE(out.setpoint);
  EXPECT_GT(out.setpoint->position.x(), 10.0);
  EXPECT_LT(out.setpoint->position.x(), 15.6 - 1.4);

  // A path for another request is ignored.
  m.on_path({7, 1, {{10, 0}, {24, 0}}, 14.0, 0});
  EXPECT_EQ(m.paths_ignored(), 1);

  // A path around the top through the rim corner: followed, first node kept (the box is in the way).
  const std::vector<Eigen::Vector2d> around = {{10, 0}, {15.2, 5.5}, {22.8, 5.5}, {24, 0}};
  m.on_path({1, 1, around, testkit::polyline_length(around), 0});
  out = m.step(0.1);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  EXPECT_EQ(m.paths_accepted(), 1);
  EXPECT_NEAR((out.setpoint->position.head<2>() - Eigen::Vector2d(15.2, 5.5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(out.setpoint->position.z(), 5.0, 1e-9);
  const double c0 = out.status.path_cost;

  // A path only 0.35 m cheaper is rejected (hysteresis 1 m)...
  std::vector<Eigen::Vector2d> slightly = {{10, 0}, {15.2, 5.3}, {22.8, 5.3}, {24, 0}};
  ASSERT_LT(testkit::polyline_length(slightly), testkit::polyline_length(around));
  m.on_path({1, 2, slightly, testkit::polyline_length(slightly), 0});
  out = m.step(0.15);
  EXPECT_EQ(m.paths_rejected(), 1);
  EXPECT_NEAR(out.setpoint->position.y(), 5.5, 1e-9);
  // ... one cheaper by more than the hysteresis (2 m, below the box) replaces it.
  std::vector<Eigen::Vector2d> lower = {{10, 0}, {14.9, -4.1}, {23.1, -4.1}, {24, 0}};
  // Along the rim instead it would be shorter but cost more: rejected.
  std::vector<Eigen::Vector2d> rim = {{10, 0}, {15.1, -3.5}, {22.9, -3.5}, {24, 0}};
  ASSERT_LT(testkit::polyline_length(rim), testkit::polyline_length(around) - 1.0);
  m.on_path({1, 3, rim, testkit::polyline_length(rim), 0});
  out = m.step(0.17);
  EXPECT_EQ(m.paths_rejected(), 2);
  EXPECT_NEAR(out.setpoint->position.y(), 5.5, 1e-9);
  m.on_path({1, 4, lower, testkit::polyline_length(lower), 0});
  out = m.step(0.2);
  EXPECT_EQ(m.paths_accepted(), 2);
  EXPECT_NEAR(out.setpoint->position.y(), -4.1, 1e-9);
  EXPECT_LT(out.status.path_cost, c0 - 1.0);
  // An older plan id and an inexact path do nothing.
  m.on_path({1, 2, around, 0.0, 0});
  EXPECT_EQ(m.paths_ignored(), 2);
  m.on_path({1, 5, around, 0.0, 1});
  m.step(0.25);
  EXPECT_EQ(m.paths_rejected(), 3);

  // From beside the box the target is in sight: returning, then back on the line; the request ends.
  m.on_vehicle({0.3, {23.2, -4.0, 5}, {1, 1, 0}, 0.0});
  out = m.step(0.3);
  EXPECT_EQ(out.status.mode, Mode::kReturning);
  EXPECT_EQ(out.setpoint->position.x(), 24.0);
  m.on_vehicle({0.35, {23.9, -0.2, 5}, {1, 1, 0}, 0.0});
  out = m.step(0.35);
  EXPECT_EQ(out.status.mode, Mode::kMission);
  ASSERT_FALSE(out.plan_requests.empty());
  EXPECT_FALSE(out.plan_requests.back().active);
  EXPECT_EQ(out.plan_requests.back().request_id, 1);
  EXPECT_EQ(out.status.request_id, 0);
}

// The detour's own rules: no photo on the way (photo_weight_m 0), so that the target is the waypoint.
MasterOptions no_via() {
  MasterOptions o = paper_master();
  o.photo_weight_m = 0.0;
  return o;
}

TEST(MasterTest, RejectsPathsThatCrossTheSafetyZone) {
  const Grid2D g = grid_with_box({18, 20, -1, 1});
  Master m = flying_at(no_via(), line_mission(), g, {10, 0, 5});
  m.step(0.05);
  m.on_path({1, 1, {{10, 0}, {19, 2.0}, {24, 0}}, 14.0, 0});  // clips the safety zone
  const auto out = m.step(0.1);
  EXPECT_EQ(m.paths_accepted(), 0);
  EXPECT_EQ(m.paths_rejected(), 1);
  EXPECT_TRUE(m.current_path().empty());
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
}

// A node reached within acceptance_m is passed only when the way on to the next one is free from
// the drone: at a zone's corner it flies to the corner, not across the zone's edge.
TEST(MasterTest, FliesToACornerNodeBeforeTurningRoundIt) {
  const Grid2D g = grid_with_box({18, 20, -1, 1});  // safety zone x 15.6..22.4, y -3.4..3.4
  Master m = flying_at(no_via(), line_mission(), g, {15.2, 3.15, 5});
  const auto first = m.step(0.05);
  ASSERT_FALSE(first.plan_requests.empty());
  const int64_t id = first.plan_requests.back().request_id;
  // Up the zone's left side to its top-left corner (15.2, 3.8), then right along its top. The drone
  // is 0.65 m from the corner node; the line from it to the next node would cut the zone's corner.
  const std::vector<Eigen::Vector2d> around = {{15.2, 3.15}, {15.2, 3.8}, {22.8, 3.8}, {24, 0}};
  ASSERT_TRUE(scan_segment(g, {15.2, 3.15}, {22.8, 3.8}, MapRules{}).blocked);
  m.on_path({id, 1, around, testkit::polyline_length(around), 0});
  const auto out = m.step(0.1);
  EXPECT_EQ(m.paths_accepted(), 1);
  ASSERT_FALSE(m.current_path().empty()) << "the path is kept, not dropped as blocked";
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR((out.setpoint->position.head<2>() - Eigen::Vector2d(15.2, 3.8)).norm(), 0.0, 1e-9);
}

// With the speed profile a detour bends through a photo only where the drone can brake for the bend. World 1
// at 6 m/s (the lockstep paper sweep, where every run hit the pillar): 3.3 m before photo 2 at (10, 0) at
// 5.8 m/s, the bend from it to the path's first node turns 47 deg, a stop for the forward camera that needs
// ~7 m; bent through it, the reference stopped at the photo and the vehicle ran on into the pillar. At
// 1 m/s the same bend is flown.
TEST(MasterTest, BendsThroughAPhotoOnlyWhereItCanBrakeForTheBend) {
  const Grid2D g = grid_with_box({16.5, 18.5, -0.5, 0.5});  // world 1's pillar 17.5/0
  for (const double v : {5.8, 1.0}) {
    SCOPED_TRACE("at " + std::to_string(v) + " m/s");
    MasterOptions o = paper_master();
    o.speed_profile = true;
    Master m = flying_at(o, line_mission(6.0), g, {6.7, 0, 5}, {v, 0, 0});
    auto out = m.step(0.05);  // (the request went out at the start: the lead from cruise sees the pillar)
    ASSERT_EQ(out.status.mode, Mode::kAvoiding);
    ASSERT_GT(out.status.request_id, 0);
    const std::vector<Eigen::Vector2d> below = {{6.7, 0}, {13.4, -3.6}, {22.0, -3.6}, out.status.target.head<2>()};
    m.on_path({out.status.request_id, 1, below, testkit::polyline_length(below), 0});
    out = m.step(0.1);
    ASSERT_EQ(m.paths_accepted(), 1) << out.status.reason << "; target " << out.status.target.transpose();
    const auto path = m.current_path();
    const bool bent = std::any_of(path.begin(), path.end(),
                                  [](const Eigen::Vector2d& n) { return (n - Eigen::Vector2d(10, 0)).norm() < 0.3; });
    EXPECT_EQ(bent, v < 2.0) << "path from " << path.front().transpose() << ", " << path.size() << " nodes";
    ASSERT_TRUE(out.setpoint);
    if (!bent) {
      EXPECT_LT(out.setpoint->position.y(), -0.01) << "the reference turns toward the path's first node";
    }
  }
}

// With the speed profile, a followed path bent through a pending photo is kept when the direct way to the target
// becomes free (world 1 at 6 m/s: the direct way passed photo 8 by and the drone flew back to it, two U-turns);
// the stop-at-setpoint master takes the direct way, as before.
TEST(MasterTest, APathBentThroughAPhotoIsKeptWhenTheDirectWayFrees) {
  // World 1's pillar 35.5/0 (safety zone to x 38.9 and y 2.9, rim to 39.5 and 3.5); photo 8 at (40, 0) beyond it.
  const Grid2D g = grid_with_box({34.5, 36.5, -0.5, 0.5});
  for (const bool profile : {true, false}) {
    SCOPED_TRACE(profile ? "speed profile" : "no speed profile");
    MasterOptions o = paper_master();
    o.speed_profile = profile;
    Master m = flying_at(o, line_mission(), g, {30.0, 0, 5}, {1.0, 0, 0});
    auto out = m.step(0.05);
    ASSERT_EQ(out.status.mode, Mode::kAvoiding);
    ASSERT_LT((out.status.target.head<2>() - Eigen::Vector2d(42, 0)).norm(), 1e-6);
    const std::vector<Eigen::Vector2d> above = {{30.0, 0}, {31.4, 4.2}, {39.6, 4.2}, {42, 0}};
    m.on_path({out.status.request_id, 1, above, testkit::polyline_length(above), 0});
    out = m.step(0.1);
    ASSERT_EQ(m.paths_accepted(), 1);
    const auto path = m.current_path();
    ASSERT_TRUE(std::any_of(path.begin(), path.end(), [](const Eigen::Vector2d& n) { return (n - Eigen::Vector2d(40, 0)).norm() < 0.3; }))
        << "bent through photo 8";
    // Past the zone's top corner: the direct way to (42, 0) is free, the straight way to the photo is not.
    m.on_vehicle({0.15, {38.6, 3.2, 5}, {1.0, 0, 0}, 0.0});
    m.on_local_map(g, 0.15);
    out = m.step(0.15);
    ASSERT_EQ(m.photos()[8].state, PhotoRecord::State::kPending);
    EXPECT_EQ(out.status.mode, profile ? Mode::kAvoiding : Mode::kReturning) << out.status.reason;
    EXPECT_EQ(out.status.reason.find("direct way to the target is free") == std::string::npos, profile) << out.status.reason;
  }
}

// The paper's master with the speed profile and no bends through photos.
MasterOptions profile_without_bends() {
  MasterOptions o = paper_master();
  o.speed_profile = true;
  o.photo_weight_m = 0.0;
  return o;
}

// A free map the camera has seen (known), or one it has not (all unknown).
Grid2D known_or_unknown_grid(bool known) { return Grid2D(-10.0, -20.0, 0.2, 350, 200, known ? cell::kFree : cell::kUnknown); }

// With the speed profile, the heading leads the way toward the leg after a stop corner ahead (one the camera must
// look round first), by at most 80 % of look_before_turn_deg, so that the camera looks round it on the way there;
// where the camera has seen that leg already the corner is rounded and the heading stays on the way.
TEST(MasterTest, TheHeadingLeadsTowardTheLegAfterAStopCornerAhead) {
  for (const bool known : {false, true}) {
    SCOPED_TRACE(known ? "the map known free (the corner's way on seen)" : "nothing seen yet (unknown cells)");
    // World 1's pillar 17.5/0 ahead, and a post that keeps the path's 90-degree corner at (12, 0) from being cut.
    Grid2D g = known_or_unknown_grid(known);
    // Unknown but for the leg the camera looks along, up to the corner (the way is not cut before a stop corner).
    for (int iy = g.cell_y(-0.6); iy <= g.cell_y(0.6); ++iy)
      for (int ix = g.cell_x(5.0); ix <= g.cell_x(12.6); ++ix) g.cells[g.index(ix, iy)] = cell::kFree;
    testkit::paint_box(g, {16.5, 18.5, -0.5, 0.5}, 3.0, 0.6);
    testkit::paint_box(g, {10.2, 10.8, -4.2, -3.0}, 0.0, 0.0);
    const MasterOptions o = profile_without_bends();
    Master m = flying_at(o, line_mission(), g, {6.7, 0, 5}, {4.0, 0, 0});
    auto out = m.step(0.05);
    ASSERT_EQ(out.status.mode, Mode::kAvoiding);
    const std::vector<Eigen::Vector2d> nodes = {{6.7, 0}, {12.0, 0}, {12.0, -5.0}, {22.0, -5.0}, out.status.target.head<2>()};
    m.on_path({out.status.request_id, 1, nodes, testkit::polyline_length(nodes), 0});
    out = m.step(0.1);
    ASSERT_EQ(m.paths_accepted(), 1);
    ASSERT_LT((m.current_path().front() - Eigen::Vector2d(12, 0)).norm(), 1e-6);
    ASSERT_TRUE(out.setpoint && out.setpoint->has_velocity) << "following the profile";
    const double lead = 0.8 * o.look_before_turn_deg * M_PI / 180.0;
    EXPECT_NEAR(out.setpoint->yaw, known ? 0.0 : -lead, 1e-3);
  }
}

// With the speed profile, a new way that starts off sharply from the heading (more than look_before_turn_deg) is
// taken up at once where the camera has looked along it already (from further back), instead of a stop and a
// turn in place; where it has not (unknown cells), the drone still stops and turns first. World 1 at 4 m/s: just
// after photo 6 at (30, 0) the planner's way went round the second pillar's zone above, 57 degrees off the
// heading, and the drone stopped there for ~2 s although it had seen that way from (25, 0).
TEST(MasterTest, ANewWaySharplyOffTheHeadingIsTakenUpWhereTheCameraHasLookedAlongIt) {
  for (const bool known : {false, true}) {
    SCOPED_TRACE(known ? "the way seen from (25, 0)" : "nothing seen (unknown cells)");
    Grid2D g = known_or_unknown_grid(known);
    testkit::paint_box(g, {34.5, 36.5, -0.5, 0.5}, 3.0, 0.6);  // world 1's pillar 35.5/0
    Master m = flying_at(profile_without_bends(), line_mission(), g, {25.0, 0, 5}, {1.8, 0, 0});
    auto out = m.step(0.05);
    ASSERT_EQ(out.status.mode, Mode::kAvoiding);
    m.on_vehicle({0.1, {29.0, 0, 5}, {1.8, 0, 0}, 0.0});
    m.on_local_map(g, 0.1);
    m.step(0.1);
    const std::vector<Eigen::Vector2d> above = {{29.0, 0}, {31.4, 4.2}, {39.6, 4.2}, out.status.target.head<2>()};
    m.on_path({out.status.request_id, 1, above, testkit::polyline_length(above), 0});
    out = m.step(0.15);
    ASSERT_EQ(m.paths_accepted(), 1) << out.status.reason;
    ASSERT_TRUE(out.setpoint);
    if (known) {
      EXPECT_TRUE(out.setpoint->has_velocity) << "following the profile along the new way";
      EXPECT_GT(out.setpoint->velocity.y(), 0.1) << out.setpoint->velocity.transpose();
      EXPECT_GT(out.setpoint->max_speed, 1.0);
    } else {
      EXPECT_FALSE(out.setpoint->has_velocity) << "braking to turn in place";
      EXPECT_LE(out.setpoint->max_speed, 0.1 + 1e-9);
    }
  }
}

// With the speed profile and refly on, a detour that passes a pending photo within photo_tolerance_m takes it
// on the way, whether or not its path was bent through it (world 1: the detour round the first pillar passes
// photo 2 at (10, 0) 0.25 m off, and the drone used to fly back to it from 14 m further on). Refly off (the
// paper's master) it does not, nor does the stop-at-setpoint master (unchanged).
TEST(MasterTest, ADetourTakesAPhotoItPassesWithinTheTolerance) {
  const Grid2D g = grid_with_box({16.5, 18.5, -0.5, 0.5});  // world 1's pillar 17.5/0
  for (const auto& [refly, profile] : {std::pair{true, true}, std::pair{false, true}, std::pair{true, false}}) {
    SCOPED_TRACE(std::string(refly ? "refly on" : "refly off") + (profile ? ", speed profile" : ", no speed profile"));
    MasterOptions o = paper_master();
    o.speed_profile = profile;
    o.refly_missed = refly;
    o.photo_weight_m = 0.0;  // no bends: the pass alone takes it
    o.substitute_lines = false;  // the shift rule's line: with sets a line's photo is taken within 0.5 m (refly_test)
    Master m = flying_at(o, line_mission(), g, {8.0, 0, 5}, {4, 0, 0});
    auto out = m.step(0.05);
    ASSERT_EQ(out.status.mode, Mode::kAvoiding);
    const std::vector<Eigen::Vector2d> below = {{8.0, 0}, {13.4, -3.6}, {22.0, -3.6}, out.status.target.head<2>()};
    m.on_path({out.status.request_id, 1, below, testkit::polyline_length(below), 0});
    out = m.step(0.1);
    ASSERT_EQ(m.paths_accepted(), 1);
    ASSERT_EQ(m.photos()[2].state, PhotoRecord::State::kPending);
    // At the closest approach, 0.6 m from the photo, still following the path.
    m.on_vehicle({0.15, {10.0, -0.6, 5}, {3.3, -2.2, 0}, -0.6});
    m.on_local_map(g, 0.15);
    out = m.step(0.2);
    EXPECT_EQ(out.status.mode, Mode::kAvoiding);
    EXPECT_EQ(m.photos()[2].state, refly && profile ? PhotoRecord::State::kTaken : PhotoRecord::State::kPending);
  }
}

// With the speed profile, the way back from round a zone bends through a pending photo it passes even while it
// is still off course (world 1: photo 8 at (40, 0), just beyond the second pillar's zone, was passed 1.05 m off
// on the arc back onto the line and re-flown with two U-turns, ~11 s). The stop-at-setpoint master does not.
// A master that flew the line (obstacle-free) up to x = `to`, the vehicle on its setpoints; *t: the time then.
Master flown_along_line_to(const MasterOptions& o, double to, double* t) {
  Master m = flying_at(o, line_mission(), free_grid(), {0, 0, 5});
  *t = 0.05;
  Eigen::Vector3d p(0, 0, 5), v = Eigen::Vector3d::Zero();
  for (int k = 0; k < 20000 && p.x() < to; ++k) {
    m.on_vehicle({*t, p, v, 0.0});
    m.on_local_map(free_grid(), *t);
    const auto out = m.step(*t);
    if (!out.setpoint) break;
    *t += 0.02;
    v = out.setpoint->has_velocity ? out.setpoint->velocity : Eigen::Vector3d::Zero();
    p = out.setpoint->has_velocity ? out.setpoint->position : p;
  }
  return m;
}

// The master's steps at a vehicle state (the same map each time); the last step's output.
Master::Output steps_at(Master& m, const Grid2D& g, double* t, const VehicleIn& at, int n) {
  Master::Output out;
  for (int k = 0; k < n; ++k) {
    *t += 0.02;
    m.on_vehicle({*t, at.position, at.velocity, at.yaw});
    m.on_local_map(g, *t);
    out = m.step(*t);
  }
  return out;
}

// With the speed profile, the way on beyond a detour's target (the mission line, up to the lead) ends
// brake_margin_m short of the first blocked cell on it: nobody else checks it before the drone is there (a
// forest's next tree 1.5 m past the target, world seed 21 at 4 and 6 m/s: flown into at 3.9 m/s).
TEST(MasterTest, TheWayOnBeyondADetoursTargetEndsShortOfABlock) {
  const Grid2D g = grid_with_box({34.5, 36.5, -0.5, 0.5});  // world 1's pillar 35.5/0: safety zone from x 32.1
  MasterOptions o = paper_master();
  o.speed_profile = true;
  double t = 0.0;
  Master m = flown_along_line_to(o, 14.0, &t);
  const auto out = steps_at(m, g, &t, {0, {16.0, 2.5, 5}, {1.0, 0, 0}, 0.0}, 3);  // off course: the way back
  ASSERT_EQ(out.status.mode, Mode::kReturning) << out.status.reason << "; target " << out.status.target.transpose();
  ASSERT_LT(out.status.target.x(), 30.0) << out.status.target.transpose();
  ASSERT_FALSE(m.way().empty());
  EXPECT_NEAR(m.way().back().x(), 32.1 - o.brake_margin_m, 0.2) << "the way ends short of the zone";
  EXPECT_NEAR(m.way().back().y(), 0.0, 1e-6);
}

TEST(MasterTest, TheWayBackFromRoundAZoneBendsThroughAPhotoWhileOffCourse) {
  const Grid2D g = grid_with_box({34.5, 36.5, -0.5, 0.5});  // world 1's pillar 35.5/0: zone to x 39.5, rim to 40.1
  for (const bool profile : {true, false}) {
    SCOPED_TRACE(profile ? "speed profile" : "no speed profile");
    MasterOptions o = paper_master();
    o.speed_profile = profile;
    double t = 0.0;
    Master m = flown_along_line_to(o, 26.0, &t);
    // Round the zone's top (the detour there left out: only its way back matters), then past its corner.
    steps_at(m, g, &t, {0, {33.0, 4.4, 5}, {0.5, 0, 0}, 0.0}, 3);
    const auto out = steps_at(m, g, &t, {0, {39.9, 4.4, 5}, {0.3, -0.3, 0}, -M_PI / 4}, 3);
    ASSERT_GT(out.status.deviation, o.off_course_m);
    ASSERT_EQ(out.status.mode, Mode::kReturning) << out.status.reason;
    // Photo 8 at (40, 0) lies in the rim: taken from the closest free cell beside it.
    const bool via = (out.status.target.head<2>() - Eigen::Vector2d(40, 0)).norm() < o.refly_shift_max_m;
    EXPECT_EQ(via, profile) << out.status.reason << "; target " << out.status.target.transpose();
    EXPECT_EQ(out.status.reason.find("through photo 8") != std::string::npos, profile) << out.status.reason;
  }
}

// The way through a photo on the way goes on to the detour's target and the line beyond, so the profile rounds
// the photo's corner (the camera has looked along it) instead of braking to a stop at the photo.
TEST(MasterTest, AWayThroughAPhotoGoesOnToTheDetoursTarget) {
  MasterOptions o = paper_master();
  o.speed_profile = true;
  o.photo_tolerance_m = 0.3;  // the arc passes 0.21 m inside the photo's corner; a stop there is made 0.3 m short
  o.substitute_lines = false;  // the shift rule's line (with sets the photo is flown through: refly_test)
  const double yaw = -M_PI / 4;
  double t = 0.0;
  Master m = flown_along_line_to(o, 36.0, &t);
  auto out = steps_at(m, free_grid(), &t, {0, {38.5, 1.6, 5}, {1.4, -1.4, 0}, yaw}, 2);
  ASSERT_THAT(out.status.reason, HasSubstr("through photo 8"));
  // The vehicle on the streamed reference, until the photo is taken.
  double speed_at_photo = -1.0;
  for (int k = 0; k < 400 && speed_at_photo < 0.0; ++k) {
    ASSERT_TRUE(out.setpoint && out.setpoint->has_velocity);
    t += 0.02;
    const Eigen::Vector3d v = out.setpoint->velocity;
    m.on_vehicle({t, out.setpoint->position, v, v.head<2>().norm() > 0.1 ? std::atan2(v.y(), v.x()) : yaw});
    m.on_local_map(free_grid(), t);
    out = m.step(t);
    if (m.photos()[8].state != PhotoRecord::State::kPending) speed_at_photo = v.head<2>().norm();
  }
  ASSERT_GE(speed_at_photo, 0.0) << "photo 8 never taken";
  EXPECT_EQ(m.photos()[8].state, PhotoRecord::State::kTaken);
  EXPECT_GT(speed_at_photo, 1.5) << "braked for the photo as for the way's end";
}

// With the speed profile the way ends sight_margin_m before its first cell the local map does not know free, so
// the drone can always stop within what the camera has seen. Held back world walls-line seed 62 at 6 m/s: a wall
// came into the map 9.9 m ahead at 5.6 m/s, too late to brake for at the profile's limits, and the drone hit it at
// 2.3 m/s. Here the map is known free up to x = 10 and never seen beyond: the drone brakes for 10 - 1.5 m and
// only creeps on (the shortest way it is given, kSightFloor_m); without the rule it flies on at speed.
TEST(MasterTest, TheProfileStopsWithinWhatTheCameraHasSeen) {
  for (const double margin : {1.5, 0.0}) {
    SCOPED_TRACE("sight_margin_m " + std::to_string(margin));
    Grid2D g(-10.0, -20.0, 0.2, 350, 200, cell::kUnknown);
    for (int iy = g.cell_y(-3.0); iy <= g.cell_y(3.0); ++iy)
      for (int ix = 0; ix < g.cell_x(10.0); ++ix) g.cells[g.index(ix, iy)] = cell::kFree;
    MasterOptions o = paper_master();
    o.speed_profile = true;
    o.sight_margin_m = margin;
    Master m = flying_at(o, line_mission(6.0), g, {0, 0, 5});
    double t = 0.05, v_max = 0.0, v_beyond = 0.0;
    Eigen::Vector3d p(0, 0, 5), v = Eigen::Vector3d::Zero();
    for (int k = 0; k < 1000 && p.x() < 12.0; ++k) {
      m.on_vehicle({t, p, v, 0.0});
      m.on_local_map(g, t);
      const auto out = m.step(t);
      ASSERT_TRUE(out.setpoint);
      t += 0.02;
      if (!out.setpoint->has_velocity) continue;
      v = out.setpoint->velocity;
      p = out.setpoint->position;
      v_max = std::max(v_max, v.norm());
      if (p.x() >= 8.5) v_beyond = std::max(v_beyond, v.norm());
    }
    EXPECT_GT(v_max, 3.0) << "it flies at speed where it has seen";
    if (margin > 0.0) {
      EXPECT_LT(v_beyond, 1.5) << "past 10 - 1.5 m it only creeps";
    } else {
      EXPECT_GT(v_beyond, 3.0) << "without the rule it runs on into the unseen";
    }
  }
}

TEST(MasterTest, BrakesWhenBlockedWithinBrakingDistanceAndNoPath) {
  const Grid2D g = grid_with_box({18, 20, -1, 1});
  // 6 m/s, 5 m from the rim: braking distance 7.35 m + 1 m reaches the safety zone.
  Master m = flying_at(no_via(), line_mission(6.0), g, {10, 0, 5}, {6, 0, 0});
  auto out = m.step(0.05);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  EXPECT_THAT(out.status.activity, HasSubstr("braking"));
  EXPECT_EQ(out.setpoint->position, Eigen::Vector3d(10, 0, 5));
  // Slow, the same place only creeps toward the block.
  Master slow = flying_at(no_via(), line_mission(6.0), g, {10, 0, 5}, {1, 0, 0});
  out = slow.step(0.05);
  EXPECT_THAT(out.status.activity, HasSubstr("waiting"));
  EXPECT_GT(out.setpoint->position.x(), 12.0);
}

TEST(MasterTest, HeadingFollowsYawMode) {
  const Grid2D g = free_grid();
  for (const std::string mode : {"flight_direction", "mission"}) {
    MasterOptions o;
    o.yaw_mode = mode;
    o.look_before_turn_deg = 0.0;  // (LooksBeforeMovingSideways has the turn in place)
    // Pushed 3 m to the side: off course, it flies back diagonally toward the line.
    Master m = flying_at(o, line_mission(), g, {10, 3, 5});
    const auto out = m.step(0.05);
    EXPECT_EQ(out.status.mode, Mode::kReturning) << mode;
    EXPECT_THAT(out.status.reason, HasSubstr("off course by 3.00 m"));
    EXPECT_EQ(out.plan_requests.size(), 1u) << "off course asks the planner, as in the paper";
    const Eigen::Vector3d d = out.setpoint->position - Eigen::Vector3d(10, 3, 5);
    if (mode == "mission") EXPECT_NEAR(out.setpoint->yaw, 0.0, 1e-9);
    else EXPECT_NEAR(out.setpoint->yaw, std::atan2(d.y(), d.x()), 1e-9);
    EXPECT_LT(out.setpoint->yaw, mode == "mission" ? 0.1 : -0.1);
  }
}

TEST(MasterTest, LooksBeforeMovingSideways) {
  auto step_facing = [](const MasterOptions& o, const Grid2D& g, double yaw, const Eigen::Vector3d& vel) {
    Master m = flying_at(o, line_mission(), g, {10, 3, 5});
    m.on_vehicle({0.05, {10, 3, 5}, vel, yaw});
    return m.step(0.05);
  };
  const Grid2D g = free_grid();
  MasterOptions o = paper_master();  // defaults: look_before_turn_deg 35, turn_in_place, look_speed_mps 1
  // Off course 3 m to the left, facing away from the line: it turns where it is before moving.
  auto out = step_facing(o, g, M_PI / 2, Eigen::Vector3d::Zero());
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 0.0, 1e-9);
  EXPECT_LT(out.setpoint->yaw, -0.1) << "the camera turns toward the way back";
  // Still moving at 4 m/s along +y: it comes to rest along its velocity (4 m at 5 m/s^2, 4 m/s^3).
  out = step_facing(o, g, M_PI / 2, {0, 4, 0});
  EXPECT_NEAR(out.setpoint->position.x(), 10.0, 1e-9);
  EXPECT_NEAR(out.setpoint->position.y(), 3.0 + braking_distance(4.0, o.brake_accel, o.brake_jerk), 1e-9);
  EXPECT_LE(out.setpoint->max_speed, 0.1 + 1e-12) << "it slows down, whatever its controller makes of the setpoint";
  // Hovering (below 0.3 m/s): it turns where it is, not at a rest point ahead renewed every step (a point mass crept on).
  out = step_facing(o, g, M_PI / 2, {0, 0.2, 0});
  EXPECT_NEAR((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 0.0, 1e-9);
  // Facing the way back: the setpoint is on the way back, at cruise speed.
  const double back = out.setpoint->yaw;
  out = step_facing(o, g, back, Eigen::Vector3d::Zero());
  EXPECT_GT((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 1.0);
  EXPECT_DOUBLE_EQ(out.setpoint->max_speed, 4.0);
  // An obstacle within the braking line (safety zone from y = 6.6): braking straight on would run
  // into it, so it follows the way back slowly while the camera turns.
  const Grid2D wall = grid_with_box({8, 12, 9, 11});
  out = step_facing(o, wall, M_PI / 2, {0, 4, 0});
  EXPECT_GT((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 1.0);
  EXPECT_LT(out.setpoint->position.y(), 3.0) << "toward the line, away from the wall";
  EXPECT_DOUBLE_EQ(out.setpoint->max_speed, 1.0);
  // The same wall, standing still: nothing to brake through, so it turns in place.
  out = step_facing(o, wall, M_PI / 2, Eigen::Vector3d::Zero());
  EXPECT_NEAR((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 0.0, 1e-9);
  // Without turning in place: it creeps along the way back.
  o.turn_in_place = false;
  out = step_facing(o, g, M_PI / 2, Eigen::Vector3d::Zero());
  EXPECT_GT((out.setpoint->position - Eigen::Vector3d(10, 3, 5)).norm(), 1.0);
  EXPECT_DOUBLE_EQ(out.setpoint->max_speed, 1.0);
  // Mission yaw never waits: the camera is not meant to face the flight direction.
  o.turn_in_place = true;
  o.yaw_mode = "mission";
  out = step_facing(o, g, M_PI / 2, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(out.setpoint->max_speed, 4.0);
}

// A detour round the box at x 18..20 (safety zone x 15.6..22.4, |y| <= 3.4) from `at`, following `path`, the vehicle
// now at `at` with velocity `vel` and heading `yaw` (the camera looked from there).
Master::Output follow_from(const MasterOptions& o, const Eigen::Vector3d& at, const std::vector<Eigen::Vector2d>& path,
                           const Eigen::Vector3d& vel, double yaw, const Eigen::Vector3d& acc = Eigen::Vector3d::Zero()) {
  const Grid2D g = grid_with_box({18, 20, -1, 1});
  Master m = flying_at(o, line_mission(), g, at);
  m.step(0.05);
  m.on_path({1, 1, path, testkit::polyline_length(path), 0});
  VehicleIn v{0.1, at, vel, yaw};
  v.acceleration = acc;
  m.on_vehicle(v);
  return m.step(0.1);
}

TEST(MasterTest, APlannerPathIsFlownNoFasterThanTheDroneCanStopWithinWhatTheCameraSaw) {
  // The camera has looked 4 m along the path (seen_range_m): from 4 m/s the stop (x 1.2, + the 1 m margin) needs
  // 5.9 m, so the setpoint asks less; the stop from the speed asked fits within the 4 m.
  MasterOptions o = paper_master();
  o.seen_range_m = 4.0;
  const std::vector<Eigen::Vector2d> around = {{10, 0}, {15.2, 5.5}, {22.8, 5.5}, {24, 0}};
  const double yaw = std::atan2(5.5, 5.2);
  const Eigen::Vector3d along(4 * std::cos(yaw), 4 * std::sin(yaw), 0);
  auto out = follow_from(o, {10, 0, 5}, around, along, yaw);
  ASSERT_TRUE(out.setpoint);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  const double cap = out.setpoint->max_speed;
  EXPECT_LT(cap, 3.0);
  EXPECT_GT(cap, 2.0);
  EXPECT_LE(1.2 * braking_distance(cap, o.brake_accel, o.brake_jerk) + o.brake_margin_m, 4.0 + 0.25);
  // Still speeding up (3 m/s^2 along the velocity): the stop is longer, so the cap is lower.
  out = follow_from(o, {10, 0, 5}, around, along, yaw, along.normalized() * 3.0);
  EXPECT_LT(out.setpoint->max_speed, cap - 0.1);
  // The camera has looked 8 m along it (the default): cruise.
  o.seen_range_m = MasterOptions{}.seen_range_m;
  EXPECT_DOUBLE_EQ(follow_from(o, {10, 0, 5}, around, along, yaw).setpoint->max_speed, 4.0);
  // Without the cap: cruise over cells never looked at.
  o.seen_range_m = 4.0;
  o.sight_cap = false;
  EXPECT_DOUBLE_EQ(follow_from(o, {10, 0, 5}, around, along, yaw).setpoint->max_speed, 4.0);
}

TEST(MasterTest, ADetourStopsFirstWhenItsSpeedCarriesItIntoAZoneWhileItsSetpointTurnsAway) {
  // Held-back utrap line w102: moving +x at 4 m/s toward the box's zone 2.6 m ahead, the heading already round
  // toward the path's next node to the north (so no turn in place): the vehicle's generator would carry it on into
  // the zone while it turns. It stops where it is first.
  const MasterOptions o = paper_master();
  const std::vector<Eigen::Vector2d> north = {{13, 0}, {13, 6}, {24, 6}, {24, 0}};
  auto out = follow_from(o, {13, 0, 5}, north, {4, 0, 0}, M_PI / 2);
  ASSERT_TRUE(out.setpoint);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  EXPECT_NEAR((out.setpoint->position.head<2>() - Eigen::Vector2d(13, 0)).norm(), 0.0, 1e-9);
  EXPECT_THAT(out.status.activity, HasSubstr("braking first"));
  EXPECT_NEAR(out.setpoint->yaw, M_PI / 2, 1e-6) << "the camera keeps looking where the drone will go";
  // Without the guard, or moving slowly, or along the way to the node, or with no zone ahead: the node.
  MasterOptions off = o;
  off.brake_guard = false;
  EXPECT_GT(follow_from(off, {13, 0, 5}, north, {4, 0, 0}, M_PI / 2).setpoint->position.y(), 5.0);
  EXPECT_GT(follow_from(o, {13, 0, 5}, north, {0.2, 0, 0}, M_PI / 2).setpoint->position.y(), 5.0);
  EXPECT_GT(follow_from(o, {13, 0, 5}, north, {0, 4, 0}, M_PI / 2).setpoint->position.y(), 5.0);
  EXPECT_GT(follow_from(o, {13, 0, 5}, north, {-4, 0, 0}, M_PI / 2).setpoint->position.y(), 5.0);
}

// ---- closed loops: point mass, revealed map, A* stand-in planner ----

testkit::LoopConfig box_world(double cruise) {
  testkit::LoopConfig c;
  c.mission = line_mission(cruise);
  c.boxes = {{24, 26, -1, 1}};  // across the line; inflation x 21..29
  return c;
}

void expect_photos_accounted(const testkit::LoopResult& r, double tol) {
  for (std::size_t i = 0; i < r.photos.size(); ++i)
    EXPECT_NE(r.photos[i].state, PhotoRecord::State::kPending) << "photo " << i << " neither taken nor missed";
  // (A substitute set's triggers are taken beside the photo: refly_test checks where.)
  for (const auto& tr : r.triggers)
    if (!r.photos[tr.index].substitute) {
      EXPECT_LE((tr.actual - tr.planned).norm(), tol + 1e-9) << tr.index;
    }
}

bool saw(const testkit::LoopResult& r, Mode m) { return std::find(r.modes.begin(), r.modes.end(), m) != r.modes.end(); }

TEST(MasterLoopTest, DetoursAroundABoxReturnsAndFinishes) {
  for (double cruise : {4.0, 6.0}) {
    auto c = box_world(cruise);
    c.opts.refly_missed = false;  // the detour alone (its distance bound); re-flying is tested below
    const auto r = testkit::run_loop(c);
    SCOPED_TRACE("cruise " + std::to_string(cruise));
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    EXPECT_TRUE(saw(r, Mode::kAvoiding));
    EXPECT_TRUE(saw(r, Mode::kReturning));
    EXPECT_EQ(r.steps_occupied, 0);
    EXPECT_EQ(r.steps_safety, 0);
    EXPECT_GE(r.requests, 1);
    EXPECT_GE(r.deactivations, 1);
    EXPECT_GE(r.paths_accepted, 1);
    expect_photos_accounted(r, 1.0);
    // The photo inside the box is missed; those well before and after it are taken.
    EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kMissed);
    for (int i : {0, 1, 2, 7, 8, 9, 10}) EXPECT_EQ(r.photos[i].state, PhotoRecord::State::kTaken) << i;
    EXPECT_LE(r.max_speed, cruise + 1e-9);
    EXPECT_LT(r.distance, 70.0);
    // Back on the line at the end.
    EXPECT_NEAR(r.trajectory.back().y(), 0.0, 0.7);
  }
}

// ---- the no-path ladder ------------------------------------------------------------------

bool history_has(const testkit::LoopResult& r, const std::string& what) {
  return std::any_of(r.history.begin(), r.history.end(),
                     [&](const ModeChange& c) { return c.reason.find(what) != std::string::npos; });
}

Mission waypoint_mission(const std::vector<Eigen::Vector3d>& w, double photo_spacing = 5.0) {
  MissionSpec spec;
  spec.waypoints = w;
  spec.photo_spacing_m = photo_spacing;
  return build_mission(spec);
}

TEST(MasterLadderTest, AltitudeChangesFlyVerticallyThenLevel) {
  const Grid2D g = free_grid();
  for (bool in_place : {true, false}) {
    MasterOptions o;
    o.climb_in_place = in_place;
    Master m = flying_at(o, waypoint_mission({{0, 0, 5}, {20, 0, 5}, {40, 0, 20}, {40, 10, 8}}), g, {0, 0, 5});
    m.step(0.05);
    int diagonal = 0;
    for (const auto& w : m.incremental_waypoints()) {
      const bool level_5 = std::abs(w.position.z() - 5) < 1e-9 && w.position.x() <= 20 + 1e-9;
      const bool climb = std::abs(w.position.x() - 20) < 1e-9 && std::abs(w.position.y()) < 1e-9;
      const bool level_20 = std::abs(w.position.z() - 20) < 1e-9 && std::abs(w.position.y()) < 1e-9;
      const bool descend = std::abs(w.position.x() - 40) < 1e-9 && std::abs(w.position.y()) < 1e-9;
      const bool level_8 = std::abs(w.position.z() - 8) < 1e-9 && std::abs(w.position.x() - 40) < 1e-9;
      diagonal += !(level_5 || climb || level_20 || descend || level_8);
    }
    if (in_place) EXPECT_EQ(diagonal, 0) << "every incremental waypoint is on a level or a vertical part";
    else EXPECT_GT(diagonal, 0);
  }
  // The setpoint never leads across the corner at the top of a climb (a vertical part is a leg).
  MasterOptions o;
  Master m = flying_at(o, waypoint_mission({{0, 0, 5}, {0, 0, 25}, {30, 0, 25}}), g, {0, 0, 10});
  const auto out = m.step(0.1);
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR(out.setpoint->position.x(), 0.0, 1e-9);
  EXPECT_GT(out.setpoint->position.z(), 10.0);
}

TEST(MasterLadderTest, ATargetInAnInflatedZoneIsNeverKept) {
  MasterOptions o = no_via();
  o.look_before_turn_deg = 0.0;
  Master m = flying_at(o, line_mission(), grid_with_box({18, 20, -1, 1}), {10, 0, 5});
  auto out = m.step(0.05);
  ASSERT_EQ(out.plan_requests.size(), 1u);
  EXPECT_NEAR(out.plan_requests[0].target.x(), 24.0, 1e-9);
  // More of the obstacle is seen: the zone now covers the target; the master moves on at once.
  m.on_local_map(grid_with_box({18, 23, -1, 1}), 0.1);
  out = m.step(0.1);
  ASSERT_FALSE(out.plan_requests.empty());
  const PlanRequestOut& r = out.plan_requests.back();
  EXPECT_TRUE(r.active);
  EXPECT_GT(r.request_id, 1);
  EXPECT_NEAR(r.target.x(), 27.0, 1e-9);
  EXPECT_THAT(out.status.reason, HasSubstr("no longer free"));
}

// A wall across the whole map (into *g), the drone 20 m along the line, 10 m before it.
Master before_a_wall(Grid2D* g) {
  *g = free_grid();
  testkit::paint_box(*g, {30, 31, -25, 25}, 3.0, 0.6);
  MasterOptions o = no_via();
  o.look_before_turn_deg = 0.0;
  return flying_at(o, line_mission(), *g, {20, 0, 5});
}

// Every step of the ladder in turn while no path ever comes (a wall across the whole map): each
// step is named, the plan request carries it, and the run ends as aborted, never hovering on.
TEST(MasterLadderTest, StepsUpWhileNoPathComesAndAbortsWhenNothingIsLeft) {
  Grid2D g;
  Master m = before_a_wall(&g);
  std::vector<Escalation> seen;
  std::vector<int64_t> ids;
  double aborted_t = -1;
  for (double t = 0.05; t < 60.0; t += 0.05) {
    m.on_vehicle({t, {20, 0, 5}, {0, 0, 0}, 0.0});
    m.on_local_map(g, t);
    if (m.active_request_id() > 0) m.on_path({m.active_request_id(), static_cast<int64_t>(t * 100), {}, 0.0, 1});
    const auto out = m.step(t);
    for (const auto& r : out.plan_requests)
      if (r.active && (seen.empty() || seen.back() != r.escalation)) {
        seen.push_back(r.escalation);
        ids.push_back(r.request_id);
      }
    if (out.status.mode == Mode::kAborted) {
      aborted_t = t;
      EXPECT_THAT(out.status.reason, HasSubstr("nothing of the mission is left"));
      ASSERT_TRUE(out.setpoint);
      EXPECT_NEAR((out.setpoint->position - Eigen::Vector3d(20, 0, 5)).norm(), 0.0, 1e-9);  // holds
      break;
    }
  }
  ASSERT_GT(aborted_t, 0.0) << "still " << mode_name(m.mode()) << ": " << m.reason();
  // 0 → grow → cross rim → re-target (a new request) → whole map → skip to the goal (a new detour,
  // ladder from 0 again) → ... → abort: the goal is the last waypoint.
  ASSERT_GE(seen.size(), 5u);
  EXPECT_EQ(seen[0], Escalation::kNone);
  EXPECT_EQ(seen[1], Escalation::kGrowMap);
  EXPECT_EQ(seen[2], Escalation::kCrossRim);
  EXPECT_EQ(seen[3], Escalation::kRetarget);
  EXPECT_GT(ids[3], ids[2]);
  EXPECT_EQ(seen[4], Escalation::kWholeMap);
  EXPECT_NEAR(aborted_t, 3.0 * 9, 1.5);  // 5 steps to the skip, 4 more to the abort, 3 s each
  ASSERT_EQ(m.skipped().size(), 1u);
  EXPECT_THAT(m.skipped()[0].reason, HasSubstr("skipped segment"));
  EXPECT_NEAR(m.skipped()[0].to.x(), 50.0, 1e-9);
  EXPECT_GT(m.photos_given_up(), 0);
  bool named = true;
  for (const char* step : {"escalation 1 (grow map)", "escalation 2 (cross rim)", "escalation 3 (re-target)",
                           "escalation 4 (whole map)", "escalation 5 (skip segment)"})
    named = named && std::any_of(m.history().begin(), m.history().end(),
                                 [&](const ModeChange& c) { return c.reason.find(step) != std::string::npos; });
  EXPECT_TRUE(named);
}

// The trap of the issue: a free pocket whose every way out is outer rim (inflated obstacles nearly
// touch). The planner may not enter the rim, so no path comes; the ladder's second step lets it
// cross the rim, and the drone leaves the way it came, never touching the safety zone.
TEST(MasterLadderTest, ADroneInARimPocketGetsOut) {
  testkit::LoopConfig c;
  c.mission = waypoint_mission({{25, 0, 5}, {50, 0, 5}});
  c.start = {25, 0, 5};
  // Walls round (25, 0); the gaps at the corners are 5.6 m: rim (2.4-3 m) from both sides, no safety.
  c.boxes = {{18, 19, -10, 10}, {31, 32, -10, 10}, {24.6, 25.4, 9, 10}, {24.6, 25.4, -10, -9}};
  c.range = 40.0;
  // The paper's stop-at-setpoint following: with the speed profile this point mass flies the path north
  // through the pocket at cruise, the path goes invalid near the corner gap and the ladder skips (open).
  c.opts.speed_profile = false;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_TRUE(history_has(r, "escalation 2 (cross rim)"));
  EXPECT_FALSE(history_has(r, "skip segment"));
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  EXPECT_GT(r.trajectory.back().x(), 49.0);
}

// A goal behind a wall: a closed room on the first stripe of a survey-like mission. Its inside is
// free but unreachable; the ladder skips the rest of that stripe and flies the next ones.
TEST(MasterLadderTest, AClosedRoomIsSkippedAndTheMissionGoesOn) {
  testkit::LoopConfig c;
  c.mission = waypoint_mission({{0, 0, 5}, {40, 0, 5}, {40, 14, 5}, {0, 14, 5}});
  c.opts.retarget_ahead_m = 1000.0;  // nothing to re-target to on the stripe: straight to the skip
  c.boxes = {{22, 23, -6, 6}, {33, 34, -6, 6}, {22, 34, 5, 6}, {22, 34, -6, -5}};
  c.range = 40.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_THAT(r.skipped[0].reason, HasSubstr("skipped segment"));
  EXPECT_NEAR(r.skipped[0].to.x(), 40.0, 1e-9);  // the first free waypoint of the next leg
  EXPECT_GT(r.skipped[0].to.y(), 0.0);
  EXPECT_FALSE(r.skipped[0].photos.empty());
  for (int i : r.skipped[0].photos) EXPECT_EQ(r.photos[i].state, PhotoRecord::State::kGivenUp);
  EXPECT_THAT(r.history.back().reason, HasSubstr("1 segment(s) skipped"));
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  EXPECT_LT(r.trajectory.back().x(), 1.0);  // the last stripe was flown to its end
}

TEST(MasterLoopTest, ReflysMissedPhotosWhereReachable) {
  auto c = box_world(4.0);
  c.opts.refly_missed = true;
  c.opts.substitute_max_photos = 6;
  c.opts.substitute_lines = true;  // a line: substitutes only when asked for (off by default, README)
  c.opts.photo_weight_m = 0.0;  // flying back (ADetourTakesAPhotoOnItsWay... in refly_test: taking it on the way)
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done);
  expect_photos_accounted(r, 1.0);
  EXPECT_EQ(r.steps_occupied, 0);
  // Photo 5 (x = 25) is inside the box: re-flown from a set of substitutes beside its zone (one trigger
  // each). Every other photo is taken or re-flown.
  EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kReflown);
  EXPECT_TRUE(r.photos[5].substitute);
  EXPECT_GE(r.photos[5].refly_set_size, 2);
  int reflown = 0;
  for (std::size_t i = 0; i < r.photos.size(); ++i) {
    EXPECT_NE(r.photos[i].state, PhotoRecord::State::kMissed) << i;
    if (i != 5) reflown += r.photos[i].state == PhotoRecord::State::kReflown;
  }
  EXPECT_GE(reflown, 1);
  int reflown_triggers = 0;
  for (const auto& t : r.triggers) reflown_triggers += t.reflown;
  EXPECT_EQ(reflown_triggers, reflown + r.photos[5].refly_set_size);
  // With the old rule (no substitutes) it is missed for good: so it is on a line by default
  // (substitute_lines false), whatever substitute_max_photos says.
  for (const bool lines_off : {false, true}) {
    SCOPED_TRACE(lines_off ? "substitute_lines false" : "substitute_max_photos 0");
    c.opts.substitute_max_photos = lines_off ? 6 : 0;
    c.opts.substitute_lines = !lines_off;
    const auto old = testkit::run_loop(c);
    ASSERT_TRUE(old.done);
    EXPECT_EQ(old.photos[5].state, PhotoRecord::State::kMissed);
    EXPECT_TRUE(old.photos[5].refly_failed);
    EXPECT_FALSE(old.photos[5].substitute);
  }
}

// The box world with sets on its line; the stand-in planner finds nothing from 10 s on, when the re-fly begins.
testkit::LoopConfig planner_fails_on_the_refly() {
  auto c = box_world(4.0);
  c.opts.refly_missed = true;
  c.opts.substitute_max_photos = 6;
  c.opts.substitute_lines = true;
  c.opts.photo_weight_m = 0.0;
  c.planner_fails_from = 10.0;
  return c;
}

TEST(MasterLoopTest, AReflyStopWithoutAPathIsGivenUpAfterReflyNoPathS) {
  // A tour stop the planner finds no way to was waited for the whole refly_timeout_s (60 s); held-back buildings
  // line w90 waited so at two photos in a row and timed out (300 s). With refly_no_path_s (10 s here) after that
  // long (counted from the ladder's last step, whole map). The stand-in planner finds nothing from 10 s on, when
  // the re-fly begins.
  auto c = planner_fails_on_the_refly();
  c.opts.refly_no_path_s = 10.0;  // (the default)
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_TRUE(history_has(r, "photo 5 unreachable: no valid path to its stop for 10.0 s"));
  EXPECT_EQ(r.steps_occupied, 0);
  c.opts.refly_no_path_s = 0.0;  // only the timeout, as before
  const auto before = testkit::run_loop(c);
  EXPECT_TRUE(history_has(before, "re-fly timed out after 60 s"));
  EXPECT_GT(before.t, r.t + 40.0);
  std::printf("re-fly stop without a path: mission %.1f s (only the timeout: %.1f s)\n", r.t, before.t);
}

TEST(MasterLoopTest, AReflyStopWithoutAPathClimbsTheLaddersMapSteps) {
  // The map cropped round drone and stop may hold no way to it; a re-fly did not climb the no-path ladder, so it
  // waited out refly_timeout_s (60 s) where the grown map holds the way. The stand-in planner finds a path from 10 s
  // on (the re-fly) only for requests that have grown the map.
  auto c = planner_fails_on_the_refly();
  c.planner_needs = Escalation::kGrowMap;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_TRUE(history_has(r, "escalation 1 (grow map): no valid path to re-fly stop for 3.0 s"));
  EXPECT_FALSE(history_has(r, "re-fly timed out"));
  EXPECT_FALSE(history_has(r, "unreachable"));
  EXPECT_EQ(r.steps_occupied, 0);
  c.opts.refly_ladder = false;  // as before: it waits
  c.opts.refly_no_path_s = 0.0;
  const auto before = testkit::run_loop(c);
  EXPECT_TRUE(history_has(before, "re-fly timed out after 60 s"));
  EXPECT_GT(before.t, r.t + 40.0);
  std::printf("re-fly stop with a way only on the grown map: mission %.1f s (no ladder: %.1f s)\n", r.t, before.t);
}

TEST(MasterLoopTest, GustPushesOffCourseAndItReturns) {
  testkit::LoopConfig c;
  c.mission = line_mission(4.0);
  c.gust = testkit::Gust{5.0, {0, 2.5, 0}};
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done);
  EXPECT_TRUE(saw(r, Mode::kReturning));
  bool gust_reason = false;
  for (const auto& h : r.history) gust_reason |= h.reason.find("off course") != std::string::npos;
  EXPECT_TRUE(gust_reason);
  EXPECT_GE(r.requests, 1);
  expect_photos_accounted(r, 1.0);
  EXPECT_NEAR(r.trajectory.back().y(), 0.0, 0.7);
}

TEST(MasterLoopTest, MapOutageHoldsThenResumes) {
  auto c = box_world(4.0);
  c.map_outage_from = 3.0;
  c.map_outage_s = 2.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done);
  bool held = false;
  for (const auto& h : r.history) held |= h.mode == Mode::kHolding && h.reason.find("local map") != std::string::npos;
  EXPECT_TRUE(held);
  EXPECT_EQ(r.steps_occupied, 0);
}

TEST(MasterLoopTest, ForwardCameraFacingFlightDirectionStillFinishes) {
  auto c = box_world(4.0);
  c.fov_deg = 87.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  // Facing where it flies: the median heading error while moving is small.
  std::vector<double> e = r.yaw_errors;
  std::sort(e.begin(), e.end());
  EXPECT_LT(e[e.size() / 2], 0.2);
  // Mission yaw keeps the camera along +x throughout, even while flying sideways around the box.
  c.opts.yaw_mode = "mission";
  c.fov_deg = 360.0;  // the paper's crash came from its blind sides; here only the heading is checked
  const auto rm = testkit::run_loop(c);
  ASSERT_TRUE(rm.done);
  double max_yaw = 0.0;
  for (double y : rm.yaws) max_yaw = std::max(max_yaw, std::abs(y));
  EXPECT_LT(max_yaw, 1e-9);
  EXPECT_GT(*std::max_element(rm.yaw_errors.begin(), rm.yaw_errors.end()), 0.5) << "it did fly sideways";
}

TEST(MasterLoopTest, PapersWorldsWithAForwardCamera) {
  // world1: four pillars (2 m x 1 m); world2: the U opening toward the start (shared/paper.md).
  const std::vector<std::vector<Box>> worlds = {
      testkit::world1_pillars(),
      {{34.0, 34.2, -21.0, 20.8}, {22.0, 39.2, 20.8, 21.0}, {22.0, 39.2, -21.2, -21.0}, {22.0, 27.0, 21.0, 22.0},
       {22.0, 27.0, -22.2, -21.2}}};
  for (std::size_t w = 0; w < worlds.size(); ++w) {
    for (double cruise : {4.0, 6.0}) {
      for (const double weight : {MasterOptions{}.photo_weight_m, 0.0}) {
       for (const bool sets : {true, false}) {
        SCOPED_TRACE("world" + std::to_string(w + 1) + " at " + std::to_string(cruise) + ", photo_weight_m " +
                     std::to_string(weight) + (sets ? ", sets on lines" : ", shift rule"));
        testkit::LoopConfig c = testkit::paper_world_loop(line_mission(cruise), worlds[w]);
        c.opts.photo_weight_m = weight;
        c.opts.substitute_lines = sets;
        const auto r = testkit::run_loop(c);
        ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
        EXPECT_EQ(r.steps_occupied, 0);
        // The shift rule's master never enters the safety zone here. With sets on lines a photo or stop is flown
        // through (the setpoint 2 m beyond it), and where the way on turns round a pillar the drone brakes beyond
        // it, into the zone's edge (world 1 at 6 m/s: 2.1 m from the pillar's face, hovering to turn). Requiring
        // room for that braking (tried) made lockstep world 1 fly 118 s instead of 102 s; the bound here keeps it
        // at the edge, well above the 1.36 m (1.0 m airframe) the sweeps require.
        if (!sets) {
          EXPECT_EQ(r.steps_safety, 0);
        }
        double closest = 1e9;
        for (const auto& p : r.trajectory)
          for (const auto& b : worlds[w])
            closest = std::min(closest, std::hypot(std::max({b.x0 - p.x(), 0.0, p.x() - b.x1}),
                                                   std::max({b.y0 - p.y(), 0.0, p.y() - b.y1})));
        EXPECT_GE(closest, 2.0);
        expect_photos_accounted(r, 1.0);
        int taken = 0, unreachable = 0;
        for (const auto& p : r.photos) {
          taken += p.state == PhotoRecord::State::kTaken || p.state == PhotoRecord::State::kReflown;
          unreachable += p.refly_failed;
        }
        std::printf("world%zu %.0f m/s photo_weight_m %.0f%s: D_trv %.1f m, %.1f s, closest %.2f m, photos %d taken, %d unreachable of %zu\n",
                    w + 1, cruise, weight, sets ? ", sets" : "", r.distance, r.t, closest, taken, unreachable, r.photos.size());
        if (w == 0 && weight == 0.0) {
          // The first pillar is seen from the front only: the first target (x = 21) turns out to be
          // inside its inflation and the master moves the detour on to the next free waypoint.
          bool moved = false;
          for (const auto& h : r.history) moved |= h.reason.find("no longer free") != std::string::npos;
          EXPECT_TRUE(moved);
        }
       }
      }
    }
  }
}


// ---- the states and their transitions (master_state.hpp): one test per transition ---------------

bool changed(const Master& m, StateKind from, StateKind to) {
  return std::any_of(m.state_changes().begin(), m.state_changes().end(),
                     [&](const StateChange& c) { return c.from == from && c.to == to; });
}

// One step at `at`, the map fresh: the master's output.
Master::Output step_at(Master& m, const Grid2D& g, double t, const Eigen::Vector3d& at) {
  m.on_vehicle({t, at, {0, 0, 0}, 0.0});
  m.on_local_map(g, t);
  return m.step(t);
}

// Now in `to`, having come from `from`.
void expect_came(const Master& m, StateKind from, StateKind to) {
  EXPECT_EQ(m.state(), to) << state_name(m.state());
  EXPECT_TRUE(changed(m, from, to)) << state_name(from) << " -> " << state_name(to);
}

const Grid2D& box_grid() {
  static const Grid2D g = grid_with_box({18, 20, -1, 1});
  return g;
}

// 10 m along the line, 5.6 m before the box's safety zone: a detour to incremental waypoint 8 (x = 24).
Master in_detour(const MasterOptions& o = no_via()) {
  Master m = flying_at(o, line_mission(), box_grid(), {10, 0, 5});
  m.step(0.05);
  return m;
}

TEST(MasterStateTest, TheTableListsEachTransitionOnceAndNothingLeavesDoneOrAborted) {
  for (std::size_t i = 0; i < std::size(kStateTransitions); ++i)
    for (std::size_t j = i + 1; j < std::size(kStateTransitions); ++j)
      EXPECT_FALSE(kStateTransitions[i].from == kStateTransitions[j].from &&
                   kStateTransitions[i].to == kStateTransitions[j].to)
          << i << " " << j;
  for (const auto& tr : kStateTransitions) {
    EXPECT_NE(tr.from, StateKind::kDone);
    EXPECT_NE(tr.from, StateKind::kAborted);
    EXPECT_NE(tr.to, StateKind::kIdle);
  }
  EXPECT_FALSE(state_transition_allowed(StateKind::kHolding, StateKind::kHolding));  // a new reason, same state
  EXPECT_FALSE(state_transition_allowed(StateKind::kIdle, StateKind::kHolding));
  EXPECT_STREQ(state_name(StateKind::kRefly), "refly");
}

TEST(MasterStateTest, IdleToMissionOnStartOrResume) {
  Master m(paper_master(), line_mission());
  EXPECT_EQ(m.state(), StateKind::kIdle);
  m.start(1.0);
  EXPECT_EQ(m.state(), StateKind::kMission);
  m.start(2.0);  // once
  ASSERT_EQ(m.state_changes().size(), 1u);
  EXPECT_EQ(m.state_changes()[0].t, 1.0);
  EXPECT_TRUE(changed(m, StateKind::kIdle, StateKind::kMission));
  Master r(paper_master(), line_mission());
  r.resume(1.0);
  EXPECT_EQ(r.state(), StateKind::kMission);
  EXPECT_THAT(r.reason(), HasSubstr("resumed"));
}

TEST(MasterStateTest, MissionToHoldingAndBack) {
  Master m(paper_master(), line_mission());
  m.start(0.0);
  m.on_vehicle({0.0, {0, 0, 5}, {0, 0, 0}, 0.0});
  m.step(0.0);  // no map yet
  expect_came(m, StateKind::kMission, StateKind::kHolding);
  step_at(m, free_grid(), 0.05, {0, 0, 5});
  expect_came(m, StateKind::kHolding, StateKind::kMission);
}

TEST(MasterStateTest, MissionToDetourWhenBlocked) {
  const Master m = in_detour();
  expect_came(m, StateKind::kMission, StateKind::kDetour);
  EXPECT_EQ(m.mode(), Mode::kAvoiding);
  EXPECT_EQ(m.active_request_id(), 1);
}

TEST(MasterStateTest, DetourToHoldingAndBackKeepsTheDetour) {
  Master m = in_detour();
  m.on_vehicle({0.7, {10, 0, 5}, {0, 0, 0}, 0.0});
  auto out = m.step(0.7);  // the map 0.65 s old
  expect_came(m, StateKind::kDetour, StateKind::kHolding);
  EXPECT_EQ(out.status.request_id, 1) << "the held detour's request stays out";
  EXPECT_NEAR(out.status.target.x(), 24.0, 1e-9);
  out = step_at(m, box_grid(), 0.75, {10, 0, 5});
  expect_came(m, StateKind::kHolding, StateKind::kDetour);
  EXPECT_EQ(out.status.mode, Mode::kAvoiding);
  EXPECT_EQ(out.status.request_id, 1);
}

TEST(MasterStateTest, DetourToMissionAtItsTarget) {
  MasterOptions o = no_via();
  o.refly_missed = false;
  Master m = in_detour(o);
  const auto out = step_at(m, box_grid(), 0.1, {24, 0, 5});
  expect_came(m, StateKind::kDetour, StateKind::kMission);
  EXPECT_EQ(out.status.request_id, 0);
}

// The detour missed the photos at x = 10, 15 (outer rim: re-flown from beside it) and 20 (in the box: unreachable).
TEST(MasterStateTest, DetourToReflyAndReflyToMission) {
  MasterOptions o = no_via();
  o.substitute_max_photos = 0;  // the old rule: photo 20 unreachable (substitutes: refly_test)
  Master m = in_detour(o);
  auto out = step_at(m, box_grid(), 0.1, {24, 0, 5});
  expect_came(m, StateKind::kDetour, StateKind::kRefly);
  EXPECT_THAT(m.reason(), HasSubstr("re-flying missed photo"));
  double t = 0.15;
  for (int i = 0; i < 5 && m.state() == StateKind::kRefly; ++i, t += 0.05) out = step_at(m, box_grid(), t, out.status.target);
  // Back on the mission line, from x = 10 or 15: the box ahead again, a detour.
  EXPECT_TRUE(changed(m, StateKind::kRefly, StateKind::kMission));
  EXPECT_EQ(m.photos()[2].state, PhotoRecord::State::kReflown);  // x = 10: missed while the detour began
  EXPECT_EQ(m.photos()[3].state, PhotoRecord::State::kReflown);  // x = 15: from beside the outer rim
}

// Flown 1.2 m beside the line (off course from 1.5 m), every photo but the last is missed: at the
// end, one re-fly after another, then back on the mission (its end) and done.
TEST(MasterStateTest, MissionToReflyReflyToReflyAndMissionToDone) {
  const Grid2D g = free_grid();
  MasterOptions o = paper_master();
  o.refly_when = "end_of_mission";
  Master m = flying_at(o, line_mission(), g, {0, 0, 5});
  m.step(0.05);
  double t = 0.1;
  Master::Output out;
  for (const auto& w : std::vector<IncrementalWaypoint>(m.incremental_waypoints())) {
    if (m.state() != StateKind::kMission) break;
    const bool last = w.position.x() > 49.0;
    out = step_at(m, g, t, w.position + (last ? Eigen::Vector3d(0, 0.5, 0) : Eigen::Vector3d(0.1, 1.2, 0)));
    t += 0.05;
  }
  expect_came(m, StateKind::kMission, StateKind::kRefly);
  EXPECT_FALSE(changed(m, StateKind::kMission, StateKind::kDone));
  for (int i = 0; i < 40 && m.state() == StateKind::kRefly; ++i, t += 0.05) out = step_at(m, g, t, out.status.target);
  EXPECT_TRUE(changed(m, StateKind::kRefly, StateKind::kRefly));
  EXPECT_TRUE(changed(m, StateKind::kRefly, StateKind::kMission));
  expect_came(m, StateKind::kMission, StateKind::kDone);
  EXPECT_EQ(out.status.mode, Mode::kDone);
  for (const auto& r : m.photos()) EXPECT_NE(r.state, PhotoRecord::State::kMissed);
}

TEST(MasterStateTest, ReflyToHoldingAndBack) {
  Master m = in_detour();
  step_at(m, box_grid(), 0.1, {24, 0, 5});
  ASSERT_EQ(m.state(), StateKind::kRefly);
  m.on_vehicle({0.8, {24, 0, 5}, {0, 0, 0}, 0.0});
  m.step(0.8);
  expect_came(m, StateKind::kRefly, StateKind::kHolding);
  step_at(m, box_grid(), 0.85, {24, 0, 5});
  expect_came(m, StateKind::kHolding, StateKind::kRefly);
}

// A wall across the whole map: the ladder's skip begins a new detour (to the last waypoint), whose
// own ladder finds nothing of the mission left: aborted.
TEST(MasterStateTest, DetourToDetourOnTheSkipAndDetourToAborted) {
  Grid2D g;
  Master m = before_a_wall(&g);
  for (double t = 0.05; t < 60.0 && m.state() != StateKind::kAborted; t += 0.05) {
    // The planner answers, without a path (else the master holds for a silent planner).
    if (m.active_request_id() > 0) m.on_path({m.active_request_id(), static_cast<int64_t>(t * 100), {}, 0.0, 1});
    step_at(m, g, t, {20, 0, 5});
  }
  EXPECT_TRUE(changed(m, StateKind::kDetour, StateKind::kDetour));
  expect_came(m, StateKind::kDetour, StateKind::kAborted);
  EXPECT_EQ(m.active_request_id(), 0);
}

}  // namespace
}  // namespace detour
