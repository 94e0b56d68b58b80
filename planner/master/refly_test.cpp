// Photos are not given up silently: the re-fly order (nearest neighbour + 2-opt), the reachable
// position of a photo inside an inflated zone, and closed loops that re-fly (refly_when both ways).
#include "planner/master/refly.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>

#include "planner/master/master_testkit.hpp"

namespace detour {
namespace {

using ::testing::HasSubstr;
using testkit::Box;

Grid2D free_grid() { return Grid2D(-10.0, -20.0, 0.2, 350, 200, cell::kFree); }

double brute_force_best(const LegMatrix& d, int n, bool has_end) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  double best = 1e300;
  do best = std::min(best, tour_length(d, p, has_end));
  while (std::next_permutation(p.begin(), p.end()));
  return best;
}

TEST(ReflyOrderTest, TwoOptBeatsNearestFirstAndFindsTheKnownOptimum) {
  // Photos on both sides of the drone at 0: nearest first goes 0 -> 1 -> -2.5 -> 5 (12 m); the best
  // open tour takes the far side first: 0 -> -2.5 -> 1 -> 5 (10 m).
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {-2.5, 0}, {5, 0}};
  const LegMatrix d = refly_legs(free_grid(), MapRules{}, pts);
  const auto nf = nearest_first_order(d, 3);
  EXPECT_EQ(nf, (std::vector<int>{0, 1, 2}));
  EXPECT_NEAR(tour_length(d, nf, false), 12.0, 1e-9);
  const auto best = refly_order(d, 3, false);
  EXPECT_EQ(best, (std::vector<int>{1, 0, 2}));
  EXPECT_NEAR(tour_length(d, best, false), 10.0, 1e-9);
  EXPECT_NEAR(brute_force_best(d, 3, false), 10.0, 1e-9);
}

TEST(ReflyOrderTest, NeverWorseThanNearestFirstAndOftenOptimalOnRandomSets) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  int optimal = 0, better = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    const bool has_end = trial % 2 == 1;
    const int n = 3 + trial % 5;
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < n + 1 + (has_end ? 1 : 0); ++i) pts.push_back({u(rng), u(rng)});
    const LegMatrix d = refly_legs(free_grid(), MapRules{}, pts);
    const double nf = tour_length(d, nearest_first_order(d, n), has_end);
    const double two_opt = tour_length(d, refly_order(d, n, has_end), has_end);
    const double opt = brute_force_best(d, n, has_end);
    EXPECT_LE(two_opt, nf + 1e-9);
    EXPECT_GE(two_opt, opt - 1e-9);
    optimal += two_opt < opt + 1e-6;
    better += two_opt < nf - 1e-6;
  }
  EXPECT_GT(optimal, trials * 8 / 10) << "2-opt found the optimum in " << optimal << " of " << trials;
  EXPECT_GT(better, 0);
  std::printf("random sets of 3-7 photos: 2-opt optimal in %d/%d, shorter than nearest first in %d\n", optimal, trials,
              better);
}

TEST(ReflyOrderTest, AFixedEndIsRespected) {
  // Start at 0, resume at 10: visiting 9 then 1 would end next to the resume point only after a long
  // way back; the tour goes 1 -> 9 -> 10.
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {9, 0}, {1, 0}, {10, 0}};
  const LegMatrix d = refly_legs(free_grid(), MapRules{}, pts);
  EXPECT_EQ(refly_order(d, 2, true), (std::vector<int>{1, 0}));
  EXPECT_NEAR(tour_length(d, refly_order(d, 2, true), true), 10.0, 1e-9);
}

TEST(ReflyOrderTest, ABlockedLegCostsMoreThanItsLength) {
  Grid2D g = free_grid();
  testkit::paint_box(g, {4, 6, -5, 5}, 3.0, 0.6);
  const LegMatrix d = refly_legs(g, MapRules{}, {{0, 0}, {10, 0}, {0, 10}});
  EXPECT_NEAR(d[0][1], kBlockedLegFactor * 10.0, 1e-9);
  EXPECT_NEAR(d[0][2], 10.0, 1e-9);
}

TEST(ReflyOrderTest, ATopUpJoinsTheQueuedStopsInOneTourToItsEnd) {
  // The drone at (0, 0), a stop still queued at (2, 0), the tour's end (the mission) at (12, 0), and a top-up at
  // (10, 0): put in front (the old rule) the tour flies 10 + 8 + 10 = 28 m; ordered with the queued stop, 12 m.
  Grid2D g(-5.0, -5.0, 0.2, 100, 50);
  std::fill(g.cells.begin(), g.cells.end(), cell::kFree);
  const MapRules rules;
  const std::vector<Eigen::Vector2d> stops{{10.0, 0.0}, {2.0, 0.0}};  // the top-up first, then the queued stop
  EXPECT_EQ(tour_order(g, rules, {0.0, 0.0}, stops, Eigen::Vector2d(12.0, 0.0)), (std::vector<int>{1, 0}));
  // Without an end the tour is open: nearest first.
  EXPECT_EQ(tour_order(g, rules, {0.0, 0.0}, stops, std::nullopt), (std::vector<int>{1, 0}));
}

TEST(ReflyViaTest, PhotosAgainstMetresOnTheKnownMap) {
  // On a free map a photo 5 m beside the way from (0, 0) to (10, 0) adds 2 * sqrt(50) - 10 = 4.14 m:
  // worth it at photo_weight_m 15, not at 4.
  Grid2D g = free_grid();
  const double beside = via_extra_m(g, MapRules{}, {0, 0}, {5, 5}, {10, 0});
  EXPECT_NEAR(beside, 2.0 * std::sqrt(50.0) - 10.0, 1e-9);
  EXPECT_LT(beside, 15.0);
  EXPECT_GT(beside, 4.0);
  // One far off to the side costs more than it is worth.
  EXPECT_NEAR(via_extra_m(g, MapRules{}, {0, 0}, {5, -19}, {10, 0}), 2 * std::hypot(5.0, 19.0) - 10.0, 1e-9);
  EXPECT_GT(via_extra_m(g, MapRules{}, {0, 0}, {5, -19}, {10, 0}), 15.0);
  // A photo on the straight way costs nothing.
  EXPECT_NEAR(via_extra_m(g, MapRules{}, {0, 0}, {4, 0}, {10, 0}), 0.0, 1e-9);
  // A box across the way: the straight way counts twice its length (20 m); the photo in front of the
  // box's zone (its leg free) saves 4 m by that measure, so it is always taken on the way.
  testkit::paint_box(g, {6, 7, -1, 1}, 3.0, 0.6);
  ASSERT_LT(g.value_at(2.5, 0), MapRules{}.rim_value);
  EXPECT_NEAR(via_extra_m(g, MapRules{}, {0, 0}, {2.5, 0}, {10, 0}), 2.5 + 2 * 7.5 - 20.0, 1e-9);
}

TEST(ReflyShiftTest, APhotoInAZoneMovesToTheClosestFreeCellWithinTheLimit) {
  Grid2D g = free_grid();
  testkit::paint_box(g, {24, 26, 2, 6}, 3.0, 0.6);  // zone down to y = -1, safety below -0.4
  MapRules rules;
  ASSERT_GE(g.value_at(25, 0), cell::kSafety);
  const auto q = reachable_photo_position(g, rules.rim_value, {25, 0}, 1.5);
  ASSERT_TRUE(q);
  EXPECT_LT(g.value_at(q->x(), q->y()), rules.rim_value);
  EXPECT_LE((*q - Eigen::Vector2d(25, 0)).norm(), 1.5);
  EXPECT_NEAR(q->x(), 25.0, 0.1 + 1e-9);  // straight down out of the zone (a cell centre beside x = 25)
  EXPECT_LT(q->y(), -1.0);
  // Deeper inside (the box itself, 3 m from the edge of the zone's side): none within 1.5 m.
  EXPECT_FALSE(reachable_photo_position(g, rules.rim_value, {25, 4}, 1.5));
  // A free position stays where it is.
  EXPECT_EQ(*reachable_photo_position(g, rules.rim_value, {10, 0}, 1.5), Eigen::Vector2d(10, 0));
}

TEST(ReflyShiftTest, APhotoDeepInAZoneIsReplacedByAPairEitherSideAlongItsStripe) {
  Grid2D g = free_grid();
  testkit::paint_box(g, {24, 26, -1, 1}, 3.0, 0.6);  // zone x 21..29 on the line y = 0
  MapRules rules;
  ASSERT_FALSE(reachable_photo_position(g, rules.rim_value, {25, 0}, 2.0));
  const Eigen::Vector2d along(1, 0);
  const auto pr = replacement_pair(g, rules.rim_value, {25, 0}, along, 18.0);  // 20 m footprint less 2 x 1 m
  ASSERT_TRUE(pr);
  EXPECT_LT(g.value_at(pr->first.x(), pr->first.y()), rules.rim_value);
  EXPECT_LT(g.value_at(pr->second.x(), pr->second.y()), rules.rim_value);
  EXPECT_NEAR(pr->first.y(), 0.0, 1e-9);  // along the stripe, behind then ahead
  EXPECT_NEAR(pr->second.y(), 0.0, 1e-9);
  EXPECT_NEAR(pr->first.x(), 21.0, 0.25);
  EXPECT_NEAR(pr->second.x(), 29.0, 0.25);
  // Two footprints 20 m long, 8 m apart, see all of the planned one: [15, 35] within [11, 31] u [19, 39].
  EXPECT_LE(pr->first.x() - 10.0, 15.0);
  EXPECT_GE(pr->second.x() + 10.0, 35.0);
  // A footprint too short for the zone (a 5 m one, less the tolerance: 3 m): no pair, the photo is unreachable.
  EXPECT_FALSE(replacement_pair(g, rules.rim_value, {25, 0}, along, 3.0));
  // The zone reaching past the map's edge on one side: no pair.
  Grid2D edge = free_grid();
  testkit::paint_box(edge, {-12, -8, -1, 1}, 3.0, 0.6);  // covers the map's edge at x = -10
  EXPECT_FALSE(replacement_pair(edge, rules.rim_value, {-9, 0}, along, 18.0));
}

// ---- substitute photo sets: free positions whose footprints together see a photo's ground ----

// The share of the planned photo's obstacle-free ground (its footprint less margin on each side, less the
// occupied cells) inside at least one substitute footprint (same heading, same margin), sampled every 0.05 m
// independently of substitute_photo_set's raster.
// ground_margin >= 0: the ground is the footprint less that instead.
double ground_seen(const Grid2D& g, const Eigen::Vector2d& planned, double yaw, double front, double side, double margin,
                   const SubstituteSet& set, double ground_margin = -1.0) {
  const auto& subs = set.positions;
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), n(-u.y(), u.x());
  const double hf = front / 2 - margin, hs = side / 2 - margin;
  const double gm = ground_margin < 0.0 ? margin : ground_margin, gf = front / 2 - gm, gs = side / 2 - gm;
  long ground = 0, seen = 0;
  for (double a = -gf + 0.025; a < gf; a += 0.05)
    for (double c = -gs + 0.025; c < gs; c += 0.05) {
      const Eigen::Vector2d p = planned + a * u + c * n;
      if (g.value_at(p.x(), p.y(), cell::kUnknown) >= cell::kOccupied) continue;
      ++ground;
      bool any = false;
      for (std::size_t k = 0; k < subs.size(); ++k) {
        const Eigen::Vector2d uk(std::cos(set.yaws[k]), std::sin(set.yaws[k])), nk(-uk.y(), uk.x()), d = p - subs[k];
        any |= std::abs(d.dot(uk)) <= hf + 1e-6 && std::abs(d.dot(nk)) <= hs + 1e-6;
      }
      seen += any;
    }
  return ground ? static_cast<double>(seen) / ground : 1.0;
}

TEST(SubstituteSetTest, APhotoOnABoxIsSeenFromBothSidesOfItsZone) {
  // The line's photo 5 at (25, 0), 5 m up: footprint 5 m along x 7.5 m across, on a 2 x 2 m box whose zone
  // (3 m) reaches 4 m to either side. Only from beside the zone can a free position see the ground round
  // the box: from across the line with the line's heading, from along it turned across (5 m along reaches
  // the ground beside the box only with the 7.5 m side along the line).
  Grid2D g = free_grid();
  testkit::paint_box(g, {24, 26, -1, 1}, 3.0, 0.6);
  MapRules rules;
  ASSERT_GE(g.value_at(25, 0), rules.rim_value);
  const auto set = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.99);
  ASSERT_GE(set.positions.size(), 2u);
  EXPECT_LE(set.positions.size(), 6u);
  EXPECT_GE(set.share, 0.99);
  ASSERT_EQ(set.yaws.size(), set.positions.size());
  for (const auto& q : set.positions) {
    EXPECT_LT(g.value_at(q.x(), q.y()), rules.rim_value) << q.transpose();
    EXPECT_GE(g.value_at(q.x(), q.y()), cell::kFree);
  }
  EXPECT_GE(ground_seen(g, {25, 0}, 0.0, 5.0, 7.5, 0.5, set), 0.99);
  // One photo cannot see both sides of the box: with a set of one the share stays below the requirement.
  const auto one = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 1, 0.99);
  ASSERT_EQ(one.positions.size(), 1u);
  EXPECT_LT(one.share, 0.6);
}

TEST(SubstituteSetTest, ALinesSetIsAskedForTheWholeFootprint) {
  // A line's photos touch edge to edge: the rim of photo 5's footprint that the margin leaves out of the ground
  // (0.5 m each side, 30 % of it) has no other view. Asked for the whole footprint (SubstituteGround), the set
  // sees it; the default ground leaves part of it unseen.
  Grid2D g = free_grid();
  testkit::paint_box(g, {24, 26, -1, 1}, 3.0, 0.6);
  MapRules rules;
  SubstituteGround whole;
  whole.half_front_m = 2.5, whole.half_side_m = 3.75;
  const auto rim = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.99);
  const auto full = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.99, true, nullptr, nullptr,
                                         nullptr, whole);
  EXPECT_GT(full.ground_cells, rim.ground_cells);
  EXPECT_GE(full.share, 0.99);
  const double rim_sees = ground_seen(g, {25, 0}, 0.0, 5.0, 7.5, 0.5, rim, 0.0);
  const double full_sees = ground_seen(g, {25, 0}, 0.0, 5.0, 7.5, 0.5, full, 0.0);
  std::printf("whole footprint seen: %.3f asked for the whole, %.3f asked for it less the margin\n", full_sees, rim_sees);
  EXPECT_GE(full_sees, 0.98);
  EXPECT_LT(rim_sees, full_sees);
}

TEST(SubstituteSetTest, AZoneBetweenTwoRowsIsCoveredFromFreeGround) {
  // A survey at 20 m: footprint 20 m along x 13 m across, rows at y = 0 and y = 8; a 2 x 2 m pillar between
  // them (y 3..5) whose zone covers the photo at (20, 0) on the first row (and reaches y = 0 - 1). The set sees
  // the photo's ground, every position free, heading along the row (the second row's heading: -x, the same rectangles).
  Grid2D g = free_grid();
  testkit::paint_box(g, {19, 21, 3, 5}, 4.0, 0.6);
  MapRules rules;
  for (const double yaw : {0.0, M_PI}) {
    SCOPED_TRACE(yaw);
    ASSERT_GE(g.value_at(20, 0), rules.rim_value);
    const auto set = substitute_photo_set(g, rules.rim_value, {20, 0}, yaw, 20.0, 13.0, 0.5, 6, 0.99);
    ASSERT_FALSE(set.positions.empty());
    EXPECT_GE(set.share, 0.99);
    for (const auto& q : set.positions) EXPECT_LT(g.value_at(q.x(), q.y()), rules.rim_value) << q.transpose();
    EXPECT_GE(ground_seen(g, {20, 0}, yaw, 20.0, 13.0, 0.5, set), 0.99);
    // A position just outside the zone sees nearly all of it: the set stays small.
    EXPECT_LE(set.positions.size(), 3u);
  }
  // The other row's photos see the ground down to y = 2 with the planned views: only the strip below it
  // needs this photo's view, and two views where nothing else sees it (y < -4); the set gives them.
  auto needed = [](const Eigen::Vector2d& p) { return p.y() > 2.0 ? 0 : (p.y() < -4.0 ? 2 : 1); };
  const auto part = substitute_photo_set(g, rules.rim_value, {20, 0}, 0.0, 20.0, 13.0, 0.5, 6, 0.99, true, nullptr, needed);
  const auto whole = substitute_photo_set(g, rules.rim_value, {20, 0}, 0.0, 20.0, 13.0, 0.5, 6, 0.99);
  EXPECT_LT(part.ground_cells, whole.ground_cells);
  EXPECT_GE(part.share, 0.99);
  EXPECT_GE(part.positions.size(), 2u);  // the two views of y < -4
  // A free position needs no substitutes: its own footprint is found whole by the first one, at it.
  const auto free_set = substitute_photo_set(g, rules.rim_value, {20, -12}, 0.0, 20.0, 13.0, 0.5, 6, 0.99);
  ASSERT_EQ(free_set.positions.size(), 1u);
  EXPECT_NEAR((free_set.positions[0] - Eigen::Vector2d(20, -12)).norm(), 0.0, 1e-9);
}

TEST(SubstituteSetTest, GroundNoFreePositionSeesLeavesTheSetShort) {
  // A zone 6 m deep round a 4 x 4 m box and a footprint that sees 3.25 m from its centre (7.5 m across, less
  // 0.5 m each side): the ground next to the box is farther than that from every free position.
  Grid2D g = free_grid();
  testkit::paint_box(g, {23, 27, -2, 2}, 6.0, 0.6);
  MapRules rules;
  const auto set = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 50, 0.99);
  EXPECT_GT(set.ground_cells, 0);
  EXPECT_LT(set.share, 0.99);
  EXPECT_NEAR(ground_seen(g, {25, 0}, 0.0, 5.0, 7.5, 0.5, set), set.share, 0.03);
  // A footprint all obstacle has no ground: nothing to substitute.
  Grid2D solid = free_grid();
  testkit::paint_box(solid, {15, 35, -10, 10}, 3.0, 0.6);
  const auto none = substitute_photo_set(solid, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.99);
  EXPECT_EQ(none.ground_cells, 0);
  EXPECT_TRUE(none.positions.empty());
  // A margin that eats the footprint: no set.
  EXPECT_TRUE(substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 3.0, 6, 0.99).positions.empty());
}

// The re-fly tour over a set's positions from `from`, and its length with `stop_m` per position.
double set_tour_m(const Grid2D& g, const SubstituteSet& set, const Eigen::Vector2d& from, double stop_m) {
  std::vector<Eigen::Vector2d> points{from};
  points.insert(points.end(), set.positions.begin(), set.positions.end());
  const LegMatrix d = refly_legs(g, MapRules{}, points);
  const int n = static_cast<int>(set.positions.size());
  return tour_length(d, refly_order(d, n, false), false) + stop_m * n;
}

TEST(SubstituteSetTest, ThePositionsReachCostIsWeighedAgainstTheViewsTheyAdd) {
  // The line's photo on a box (as above), the drone 13 m west of it (before the box) after its detour. Weighing each
  // position's way (from the drone over the map, then from the positions chosen before) against the views it
  // adds gives a set that still sees the required share, with a shorter tour than the plain greedy's
  // (most views first, wherever they are).
  Grid2D g = free_grid();
  testkit::paint_box(g, {24, 26, -1, 1}, 3.0, 0.6);
  MapRules rules;
  const Eigen::Vector2d drone(12, 0);
  const std::vector<double> way = way_lengths(g, rules.blocked_value, drone);
  SubstituteReach reach;
  reach.from = [&](const Eigen::Vector2d& p) { return way[g.index(g.cell_x(p.x()), g.cell_y(p.y()))]; };
  reach.leg = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (scan_segment(g, a, b, rules).blocked ? kBlockedLegFactor : 1.0) * (b - a).norm();
  };
  reach.stop_m = 5.0;
  const auto plain = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.9);
  const auto costed = substitute_photo_set(g, rules.rim_value, {25, 0}, 0.0, 5.0, 7.5, 0.5, 6, 0.9, true, nullptr,
                                           nullptr, &reach);
  ASSERT_GE(plain.share, 0.9);
  EXPECT_GE(costed.share, 0.9);
  EXPECT_GE(ground_seen(g, {25, 0}, 0.0, 5.0, 7.5, 0.5, costed), 0.9);
  for (const auto& q : costed.positions) EXPECT_LT(g.value_at(q.x(), q.y()), rules.rim_value) << q.transpose();
  const double plain_m = set_tour_m(g, plain, drone, reach.stop_m), costed_m = set_tour_m(g, costed, drone, reach.stop_m);
  std::printf("photo on a box, drone 13 m west: plain greedy %zu positions, tour %.1f m; per metre %zu, %.1f m\n",
              plain.positions.size(), plain_m, costed.positions.size(), costed_m);
  EXPECT_LT(costed_m, plain_m);
  // The position turned across the line, which sees the ground beside the box along the line, is taken on
  // the drone's side (west of the zone) by the weighed choice; the plain one takes the first of equal gains.
  for (std::size_t k = 0; k < costed.positions.size(); ++k)
    if (std::abs(std::remainder(costed.yaws[k], M_PI)) > 1.0) {
      EXPECT_LT(costed.positions[k].x(), 24.0);
    }
}

TEST(ReflyShiftTest, TheLimitComesFromTheFootprint) {
  EXPECT_DOUBLE_EQ(refly_shift_limit(0.0, 0.9, 5.0, 1.5), 1.5);   // a line: no footprint
  EXPECT_NEAR(refly_shift_limit(20.0, 0.9, 5.0, 1.5), 2.0, 1e-9);  // 20 m altitude, 1" camera
  EXPECT_DOUBLE_EQ(refly_shift_limit(120.0, 0.9, 5.0, 1.5), 5.0);  // capped
  MissionSpec spec;
  spec.type = "survey";
  spec.polygon = {{0, 0}, {40, 0}, {40, 30}, {0, 30}};
  spec.altitude = 20.0;
  const Mission m = build_mission(spec);
  EXPECT_NEAR(m.footprint_m, 20.0, 0.1);  // 20 * 8.8 mm / 8.8 mm: the sensor's short side
}

// ---- closed loops ----

Mission line_mission(double cruise = 4.0) {
  MissionSpec spec;
  spec.cruise_speed = cruise;
  spec.photo_spacing_m = 5.0;
  return build_mission(spec);
}

bool history_has(const testkit::LoopResult& r, const std::string& what) {
  return std::any_of(r.history.begin(), r.history.end(),
                     [&](const ModeChange& c) { return c.reason.find(what) != std::string::npos; });
}

// In a reason the master published (MASTER_STATUS), not only in its history.
bool published(const testkit::LoopResult& r, const std::string& what) {
  return std::any_of(r.reasons.begin(), r.reasons.end(),
                     [&](const std::string& s) { return s.find(what) != std::string::npos; });
}

// Every photo is taken, re-flown within photo_tolerance_m of the position used, or reported
// unreachable with its reason; none is left missed without a word.
void expect_no_photo_given_up_silently(const testkit::LoopResult& r, double tol) {
  for (std::size_t i = 0; i < r.photos.size(); ++i) {
    const PhotoRecord& p = r.photos[i];
    SCOPED_TRACE("photo " + std::to_string(i));
    EXPECT_NE(p.state, PhotoRecord::State::kPending);
    if (p.state == PhotoRecord::State::kMissed) {
      EXPECT_TRUE(p.refly_failed);
      EXPECT_FALSE(p.unreachable_reason.empty());
      const std::string why = "photo " + std::to_string(i) + " unreachable: " + p.unreachable_reason;
      EXPECT_TRUE(published(r, why)) << why;
    }
    if (p.state == PhotoRecord::State::kReflown) {
      ASSERT_TRUE(p.refly_position);
      EXPECT_LE((p.actual - *p.refly_position).norm(), tol + 1e-9);
      // (A re-fly reached in the step it begins, beside the position flown before, is recorded by its end.)
      EXPECT_TRUE(history_has(r, "re-flying missed photo " + std::to_string(i)) ||
                  history_has(r, "re-flown photo " + std::to_string(i)));
    }
    if (p.state == PhotoRecord::State::kTaken) {  // on the line, or on a detour's way (from beside a zone)
      EXPECT_LE((p.actual - p.refly_position.value_or(p.planned)).norm(), tol + 1e-9);
    }
  }
}

TEST(ReflyLoopTest, BoxWorldTakesEveryReachablePhotoWithRefly) {
  for (double fov : {360.0, 87.0}) {
   for (const int subs : {6, 0}) {
    SCOPED_TRACE("fov " + std::to_string(fov) + ", substitute_max_photos " + std::to_string(subs));
    testkit::LoopConfig c;
    c.opts.refly_missed = true;
    c.opts.substitute_max_photos = subs;
    c.opts.substitute_lines = true;  // a line mission
    c.mission = line_mission();
    c.boxes = {{24, 26, -1, 1}};
    c.fov_deg = fov;
    const auto r = testkit::run_loop(c);
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    EXPECT_EQ(r.steps_occupied, 0);
    EXPECT_EQ(r.steps_safety, 0);
    expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
    if (subs > 0) {
      // Photo 5 (25, 0) is inside the box: its ground is seen from beside the zone, across the line, by a
      // set of substitutes, each trigger carrying its index.
      EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kReflown);
      const auto shots = std::count_if(r.triggers.begin(), r.triggers.end(), [](const auto& t) { return t.index == 5; });
      EXPECT_GE(shots, 2);
      EXPECT_EQ(shots, r.photos[5].refly_set_size);
      EXPECT_TRUE(history_has(r, "substitutes"));
    } else {
      // The old rule: 4 m from any free cell, reported, with its reason.
      EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kMissed);
      EXPECT_THAT(r.photos[5].unreachable_reason, HasSubstr("no free cell lies within 1.5 m"));
    }
    int taken = 0;
    for (std::size_t i = 0; i < r.photos.size(); ++i)
      if (i != 5) taken += r.photos[i].state == PhotoRecord::State::kTaken || r.photos[i].state == PhotoRecord::State::kReflown;
    EXPECT_EQ(taken, static_cast<int>(r.photos.size()) - 1);
   }
  }
}

TEST(ReflyLoopTest, APhotoInAZoneIsTakenBesideItWithinTheLimit) {
  for (const std::string when : {"after_detour", "end_of_mission"}) {
    SCOPED_TRACE(when);
    testkit::LoopConfig c;
    c.opts.refly_missed = true;
    c.mission = line_mission();
    c.boxes = {{24, 26, 2, 6}};  // its safety zone covers photo 5 at (25, 0); free 1.1 m below it
    c.opts.substitute_max_photos = 0;  // the old rule: one shifted position
    c.opts.refly_when = when;
    c.opts.photo_weight_m = 0.0;  // the re-fly itself (with a weight the detour takes it on its way, below)
    const auto r = testkit::run_loop(c);
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    EXPECT_EQ(r.steps_safety, 0);
    const PhotoRecord& p = r.photos[5];
    EXPECT_EQ(p.state, PhotoRecord::State::kReflown);
    EXPECT_GT(p.refly_shift_m, 0.0);
    EXPECT_LE(p.refly_shift_m, c.opts.refly_shift_max_m);
    // Flown to from 1.1 m beside it, or taken there in passing on the way to another photo's re-fly.
    EXPECT_TRUE(history_has(r, "re-flying missed photo 5 from") || history_has(r, "re-flown photo 5 in passing"));
    expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  }
}

TEST(ReflyLoopTest, ADetourTakesAPhotoOnItsWayInsteadOfFlyingBack) {
  // Photo 5 at (25, 0) lies in the zone of a box beside the line. With photo_weight_m the detour goes
  // through its free position beside the zone (the planner's path bent through it) and takes it there;
  // without, it is re-flown afterwards.
  testkit::LoopConfig c;
  c.mission = line_mission();
  c.boxes = {{24, 26, 2, 6}};
  c.fov_deg = 87.0;
  c.opts.substitute_max_photos = 0;  // the old rule (with substitutes a photo on the way is taken only in place)
  c.opts.refly_missed = true;  // with the default photo_weight_m (15 m)
  const auto via = testkit::run_loop(c);
  ASSERT_TRUE(via.done) << (via.history.empty() ? "" : via.history.back().reason);
  EXPECT_EQ(via.steps_safety, 0);
  EXPECT_EQ(via.photos[5].state, PhotoRecord::State::kTaken);
  ASSERT_TRUE(via.photos[5].refly_position);
  EXPECT_LE(via.photos[5].refly_shift_m, c.opts.refly_shift_max_m);
  EXPECT_TRUE(history_has(via, "photo 5 taken on the detour's way"));
  EXPECT_FALSE(history_has(via, "re-flying missed photo"));
  expect_no_photo_given_up_silently(via, c.opts.photo_tolerance_m);
  c.opts.photo_weight_m = 0.0;
  const auto back = testkit::run_loop(c);
  ASSERT_TRUE(back.done);
  EXPECT_EQ(back.photos[5].state, PhotoRecord::State::kReflown);
  EXPECT_LT(via.distance, back.distance) << "flying through the photo is shorter than flying back to it";
  std::printf("box beside the line: D_trv %.1f m taking photo 5 on the way, %.1f m flying back to it\n", via.distance,
              back.distance);
}

TEST(ReflyLoopTest, APhotoDeepInAZoneIsTakenFromBothSidesWhenItsFootprintIsLongEnough) {
  // Photo 5 at (25, 0) inside the box: no free cell within 1.5 m, so on the 5 m line it is unreachable
  // (BoxWorldTakesEveryReachablePhotoWithRefly). With a camera that sees 20 m along (4 m per metre of
  // height), two photos either side of the zone (x 21 and 29) see its ground: both are taken, with index 5.
  for (const std::string when : {"after_detour", "end_of_mission"}) {
    SCOPED_TRACE(when);
    testkit::LoopConfig c;
    c.opts.refly_missed = true;
    c.opts.refly_when = when;
    c.mission = line_mission();
    c.mission.footprint_front_per_m = 4.0;
    c.opts.substitute_max_photos = 0;  // the old rule: a shift, else a pair along the stripe
    c.boxes = {{24, 26, -1, 1}};
    const auto r = testkit::run_loop(c);
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    EXPECT_EQ(r.steps_occupied, 0);
    EXPECT_EQ(r.steps_safety, 0);
    const PhotoRecord& p = r.photos[5];
    EXPECT_EQ(p.state, PhotoRecord::State::kReflown);
    EXPECT_FALSE(p.refly_failed);
    ASSERT_TRUE(p.refly_position);
    ASSERT_EQ(p.refly_set_size, 2);
    std::vector<Eigen::Vector3d> shots;
    for (const auto& t : r.triggers)
      if (t.index == 5) shots.push_back(t.actual);
    ASSERT_EQ(shots.size(), 2u);
    const double lo = std::min(shots[0].x(), shots[1].x()), hi = std::max(shots[0].x(), shots[1].x());
    EXPECT_LT(lo, 21.5);
    EXPECT_GT(hi, 28.5);
    // Together their 20 m footprints see the planned one, [15, 35].
    EXPECT_LE(lo - 10.0, 15.0);
    EXPECT_GE(hi + 10.0, 35.0);
    EXPECT_LE(hi - lo, 20.0);
    EXPECT_TRUE(history_has(r, "2 of 2"));
    expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  }
}

TEST(ReflyLoopTest, APhotoNoSubstituteSetSeesIsReportedUnreachable) {
  // Photo 5 on the box: its ground lies on both sides of the box, and one substitute sees one side only. On a line
  // that one is still flown (nothing else sees that ground), and the photo is reported unreachable all the same.
  for (const std::string when : {"after_detour", "end_of_mission"}) {
    SCOPED_TRACE(when);
    testkit::LoopConfig c;
    c.opts.refly_missed = true;
    c.opts.refly_when = when;
    c.opts.substitute_max_photos = 1;
    c.opts.substitute_lines = true;
    c.mission = line_mission();
    c.boxes = {{24, 26, -1, 1}};
    const auto r = testkit::run_loop(c);
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kReflown);
    // (Its shots in passing on the detour, at most substitute_max_photos, and the set flown for what they leave.)
    const auto shots = std::count_if(r.triggers.begin(), r.triggers.end(), [](const auto& t) { return t.index == 5; });
    EXPECT_GE(shots, 1);
    EXPECT_LE(shots, 2);
    EXPECT_TRUE(r.photos[5].refly_failed);
    EXPECT_THAT(r.photos[5].unreachable_reason, HasSubstr("no set of up to 1 free positions sees 90 %"));
    EXPECT_THAT(r.photos[5].unreachable_reason, HasSubstr("its best set is flown for what it sees"));
    EXPECT_TRUE(history_has(r, "photo 5 unreachable: "));
    EXPECT_FALSE(history_has(r, "photo 5 replaced by"));  // not counted as substituted
    expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  }
}

TEST(ReflyLoopTest, WithoutARoomToShiftThePhotoIsReportedUnreachable) {
  testkit::LoopConfig c;
  c.opts.refly_missed = true;
  c.mission = line_mission();
  c.boxes = {{24, 26, 2, 6}};
  c.opts.substitute_max_photos = 0;  // the old rule
  c.opts.refly_shift_max_m = 0.5;  // the free cells are 1.1 m away
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kMissed);
  EXPECT_TRUE(r.photos[5].refly_failed);
  EXPECT_THAT(r.photos[5].unreachable_reason, HasSubstr("inflated zone"));
  EXPECT_TRUE(history_has(r, "photo 5 unreachable: "));
}

// ---- refly_when: after each detour or in one pass at the end, on a few worlds ----

struct World {
  std::string name;
  Mission mission;
  std::vector<Box> boxes;
};

std::vector<World> comparison_worlds() {
  MissionSpec survey;
  survey.waypoints = {{0, 0, 5}, {50, 0, 5}, {50, 12, 5}, {0, 12, 5}, {0, 24, 5}, {50, 24, 5}};
  survey.photo_spacing_m = 5.0;
  return {
      {"box", line_mission(), {{24, 26, -1, 1}}},
      {"two boxes", line_mission(), {{14, 16, -1, 1}, {34, 36, -1, 1}}},
      {"box beside the line", line_mission(), {{24, 26, 2, 6}}},
      {"3-stripe survey, obstacles on two stripes", build_mission(survey), {{15, 17, -1, 1}, {30, 32, 11, 13}}},
  };
}

TEST(ReflyLoopTest, AfterAPhotoOnTheWayTheMissionGoesOnFromAbreastOfItNeverBack) {
  // A photo beside the free way to a detour's target is flown through first ("through photo N on the way to
  // incremental waypoint J"); once it is taken the mission goes on from abreast of it. (It went back to the
  // mission at the waypoint the detour had begun at, behind the drone, and where the way back there was
  // blocked a new detour went backwards: the 10 m surveys of world seeds 12 and 13 flew a detour twice and
  // timed out.) So the detours' targets never go back along the mission.
  int vias = 0;
  for (const World& w : comparison_worlds()) {
    SCOPED_TRACE(w.name);
    testkit::LoopConfig c;
    c.opts.refly_missed = true;
    c.mission = w.mission;
    c.boxes = w.boxes;
    c.fov_deg = 87.0;
    const auto r = testkit::run_loop(c);
    ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
    int last = -1;
    for (const ModeChange& m : r.history) {
      const std::string& s = m.reason;
      vias += s.find("taken on the detour's way; on from incremental waypoint") != std::string::npos;
      for (const std::string key : {"detour to incremental waypoint ", "on from incremental waypoint "})
        for (auto at = s.find(key); at != std::string::npos; at = s.find(key, at + 1)) {
          const int j = std::stoi(s.substr(at + key.size()));
          EXPECT_GE(j, last) << s;
          last = std::max(last, j);
        }
    }
  }
  EXPECT_GT(vias, 0) << "no world took a photo on a free way to a detour's target";
}

TEST(ReflyLoopTest, ReflyModesCompared) {
  // D_trv runs until the master is done; with end_of_mission that is at the last re-flown photo, so
  // "to the end" adds the straight line back to the mission's last waypoint for a like-for-like total.
  std::printf("| world | refly | done | D_trv (m) | extra (m) | + to the end (m) | time (s) | taken/reflown/unreachable |"
              " steps in safety |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const World& w : comparison_worlds()) {
    double base = 0.0;
    for (const std::string mode : {"off", "after_detour", "end_of_mission", "after_detour, no via", "end_of_mission, no via"}) {
      SCOPED_TRACE(w.name + ", " + mode);
      testkit::LoopConfig c;
      c.mission = w.mission;
      c.boxes = w.boxes;
      c.frame = Grid2D(-10.0, -20.0, 0.2, 350, 300);
      c.fov_deg = 87.0;
      c.opts.refly_missed = mode != "off";
      if (mode != "off") c.opts.refly_when = mode.substr(0, mode.find(','));
      if (mode.find("no via") != std::string::npos) c.opts.photo_weight_m = 0.0;
      const auto r = testkit::run_loop(c);
      ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
      EXPECT_EQ(r.steps_occupied, 0);
      if (mode == "off") base = r.distance;
      else expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
      int taken = 0, reflown = 0, unreachable = 0;
      for (const auto& p : r.photos) {
        taken += p.state == PhotoRecord::State::kTaken;
        reflown += p.state == PhotoRecord::State::kReflown;
        unreachable += p.refly_failed;
      }
      const double to_end = (r.trajectory.back() - w.mission.waypoints.back()).head<2>().norm();
      std::printf("| %s | %s | %s | %.1f | %+.1f | %.1f | %.1f | %d/%d/%d of %zu | %d |\n", w.name.c_str(),
                  mode.c_str(), r.done ? "yes" : "NO", r.distance, r.distance - base, to_end, r.t, taken, reflown,
                  unreachable, r.photos.size(), r.steps_safety);
    }
  }
}

TEST(ReflyLoopTest, NeighbourPhotosInOneZoneEachGetTheirOwnSet) {
  // A 10 m survey (footprint 10 m along x 15 m across, photos every 2 m): one box's zone holds several
  // photos of a stripe in a row. Each photo's set gives only its own view of each ground cell, the sets of
  // its neighbours in the zone giving theirs (and counting for it); asked for every missing view (up to one per
  // missing photo), no set of 6 saw 90 % of it and the photos were given up.
  MissionSpec spec;
  spec.type = "survey";
  spec.polygon = {{0, -6}, {40, -6}, {40, 6}, {0, 6}};
  spec.altitude = 10.0;
  spec.cruise_speed = 4.0;
  testkit::LoopConfig c;
  c.mission = build_mission(spec);
  c.start = c.mission.waypoints.front();
  c.opts.refly_missed = true;
  c.opts.substitute_max_photos = 6;
  c.boxes = {{18, 22, -2, 2}};
  c.t_max = 600.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  // Photos 32-36 (x = 24 ... 16 on the middle stripe) are in the zone. Before: 1 substituted, 4 given up for want
  // of a set. Now each gets a set, or the sets before it see its whole ground already ("nothing to substitute").
  int substituted = 0, covered = 0;
  for (std::size_t i = 0; i < r.photos.size(); ++i) {
    substituted += r.photos[i].substitute && !r.photos[i].refly_failed;
    if (!r.photos[i].refly_failed) continue;
    if (r.photos[i].unreachable_reason.find("nothing to substitute") != std::string::npos) ++covered;
    else ADD_FAILURE() << "photo " << i << ": " << r.photos[i].unreachable_reason;
  }
  EXPECT_GE(substituted, 3);
  EXPECT_EQ(substituted + covered, 5);
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
}

// Share (%) of a line's obstacle-free corridor (from its first to its last waypoint, as wide as the footprint, as
// supervisor/coverage.* counts it; 0.25 m raster) that the triggers' footprints see, each at its actual position
// and the vehicle's yaw at the trigger.
double corridor_seen_pct(const testkit::LoopResult& r, const Mission& m, const std::vector<Box>& boxes) {
  const double z = m.waypoints.front().z(), front = m.footprint_front_per_m * z, side = m.footprint_side_per_m * z;
  const double x0 = m.waypoints.front().x(), x1 = m.waypoints.back().x(), res = 0.25;
  long cells = 0, seen = 0;
  for (double x = x0 + 0.5 * res; x < x1; x += res)
    for (double y = -0.5 * side + 0.5 * res; y < 0.5 * side; y += res) {
      if (std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) {
            return x >= b.x0 - 0.1 && x <= b.x1 + 0.1 && y >= b.y0 - 0.1 && y <= b.y1 + 0.1;
          }))
        continue;
      ++cells;
      for (std::size_t k = 0; k < r.triggers.size(); ++k) {
        const Eigen::Vector2d d = Eigen::Vector2d(x, y) - r.triggers[k].actual.head<2>();
        const double c = std::cos(r.trigger_yaws[k]), s = std::sin(r.trigger_yaws[k]);
        if (std::abs(d.x() * c + d.y() * s) <= 0.5 * front && std::abs(-d.x() * s + d.y() * c) <= 0.5 * side) {
          ++seen;
          break;
        }
      }
    }
  return cells > 0 ? 100.0 * seen / cells : 0.0;
}

TEST(ReflyLoopTest, WorldOnesLineWithSetsSeesItsWholeCorridor) {
  // The paper's world 1 (four pillars, 87 degree camera) with substitute sets on the line. A line's photos touch
  // edge to edge (0 % front overlap), so every part of a photo's ground has that photo alone: a set must see the
  // whole footprint (not the footprint less the trigger margin), and what the photos taken beside it (on a
  // detour's way) leave unseen of it. Before, each set of the three photos in the pillars' zones was accepted at
  // 90 % of its footprint less 0.5 m on each side, and photos on the detours' way were taken up to 1 m off their
  // place: 95.4 % of the corridor.
  testkit::LoopConfig c = testkit::paper_world_loop(line_mission(), testkit::world1_pillars());
  c.opts.substitute_lines = true;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  // Photos flown to (on a detour's way, through one beside it) are taken at their closest approach within 0.5 m,
  // not on entering photo_tolerance_m (world 1's photos 2 and 6, 1 m short, left 1 m x 7.5 m unseen each).
  for (std::size_t i = 0; i < r.photos.size(); ++i)
    if (r.photos[i].state == PhotoRecord::State::kTaken) {
      EXPECT_LE((r.photos[i].actual - r.photos[i].planned).norm(), 0.5) << "photo " << i;
    }
  const double pct = corridor_seen_pct(r, c.mission, c.boxes);
  std::printf("world 1 line with sets: %.2f %% of the obstacle-free corridor seen, %zu triggers, %.1f m, %.1f s\n", pct,
              r.triggers.size(), r.distance, r.t);
  EXPECT_GE(pct, 99.0);
}

TEST(ReflyLoopTest, ADetourRoundAZoneShootsItsPhotoInPassing) {
  // Photo 5 on the box across the line: the detour's own way round the box sees much of its ground, so the drone
  // shoots it there in passing (no stop), and the re-fly's set is chosen for what those shots leave.
  testkit::LoopConfig c;
  c.opts.refly_missed = true;
  c.opts.substitute_lines = true;
  c.mission = line_mission();
  c.boxes = {{24, 26, -1, 1}};
  c.fov_deg = 87.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_safety, 0);
  EXPECT_TRUE(published(r, "photo 5 shot in passing"));
  EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kReflown);
  EXPECT_FALSE(r.photos[5].refly_failed);
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  EXPECT_GE(corridor_seen_pct(r, c.mission, c.boxes), 99.0);
}

// World 1 with sets on the line and a vehicle that creeps up to a setpoint it stops at, as the simulator's PX4-like
// approach does (the speed at most 0.4/s times the distance left).
testkit::LoopConfig world1_creeping_loop() {
  testkit::LoopConfig c = testkit::paper_world_loop(line_mission(), testkit::world1_pillars());
  c.opts.substitute_lines = true;
  c.approach_gain = 0.4;
  return c;
}

TEST(ReflyLoopTest, WorldOnesSetsAreFlownThroughNotCreptUpTo) {
  // The same world with a vehicle that creeps up to a setpoint it stops at, as the simulator's PX4-like approach
  // does (the speed at most 0.4/s times the distance left; lockstep world 1: the sets cost 154 s of mission
  // against 50 s without). Sets off, this loop flies 49.1 s (the simulator: 50.0 s).
  // Before: every substitute was crept up to and triggered within 0.1 m of it: 141.1 s. Now a substitute, counted
  // substitute_margin_m smaller, is triggered within that margin; the detours' way round the pillars is shot in
  // passing (the sets chosen for what those shots leave); a detour's target is flown through: 108.9 s.
  const testkit::LoopConfig c = world1_creeping_loop();
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  const double pct = corridor_seen_pct(r, c.mission, c.boxes);
  std::printf("world 1 line with sets, creeping approach: %.2f %% of the corridor, %zu triggers, %.1f m, %.1f s\n", pct,
              r.triggers.size(), r.distance, r.t);
  EXPECT_GE(pct, 99.0);
  // A tour's stop is flown through 4 m beyond it (2 m before: 108.9 s) and turned to on the way over known cells
  // (MasterTourTest below): 103.9 s. Known now means looked at by the camera (not only mapped: the mapper shows
  // never-seen cells free), and a photo's heading held beyond them leads only within 1 m of the drone: 106.2 s.
  EXPECT_LT(r.t, 107.5);  // simulated seconds (deterministic), not wall time
}

// Seconds the vehicle turned in place (slower than 0.3 m/s, its heading turning) in a loop's flight.
double turn_in_place_s(const testkit::LoopResult& r, double dt) {
  double s = 0.0;
  for (std::size_t k = 1; k < r.trajectory.size() && k < r.yaws.size(); ++k)
    if ((r.trajectory[k] - r.trajectory[k - 1]).head<2>().norm() < 0.3 * dt &&
        std::abs(std::remainder(r.yaws[k] - r.yaws[k - 1], 2 * M_PI)) > 0.2 * dt)
      s += dt;
  return s;
}

TEST(ReflyLoopTest, WorldOnesTourTurnsOnTheWayOverKnownCells) {
  // Toward a stop of the re-fly tour over cells the map knows free (back along the pillar the detour has just
  // passed), the heading turns on the way instead of in place: lockstep world 1 turned in place for 15 s of its
  // 102 s, three U-turns of 4 s each. In this loop (creeping approach) before: 13.4 s; now 6.6 s (the detours' own).
  const testkit::LoopConfig c = world1_creeping_loop();
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_safety, 0);
  const double turning = turn_in_place_s(r, c.dt);
  std::printf("world 1 line with sets, creeping approach: %.1f s turned in place\n", turning);
  EXPECT_LT(turning, 10.0);
}

TEST(ReflyLoopTest, ALinesPartialSetIsChosenAgainOnceFlown) {
  // A 4 m box across the line and a forward camera that sees 6 m: when photo 5's set is chosen after the detour the
  // map holds little of its ground beyond the box, and no 3 positions see 90 % of it. Before, the photo was given up
  // there and its partial set flown once: 96.97 % of the corridor. Now the partial set is flown, then chosen again
  // for what it left on the map its flight saw: the photo is substituted, 99.76 %.
  testkit::LoopConfig c;
  c.opts.refly_missed = true;
  c.opts.substitute_lines = true;
  c.opts.substitute_max_photos = 3;
  c.mission = line_mission();
  c.boxes = {{23, 27, -1.5, 1.5}};
  c.fov_deg = 87.0;
  c.range = 6.0;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  EXPECT_TRUE(history_has(r, "photo 5's best set is flown, then chosen again"));
  EXPECT_TRUE(history_has(r, "photo 5's set chosen again"));
  EXPECT_FALSE(r.photos[5].refly_failed) << r.photos[5].unreachable_reason;
  EXPECT_EQ(r.photos[5].state, PhotoRecord::State::kReflown);
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  EXPECT_GE(corridor_seen_pct(r, c.mission, c.boxes), 99.0);
}

// A line with sets, a forward camera seeing 6 m, the maps cropped like LOCAL_MAP (6 m beyond the drone and its target).
testkit::LoopConfig cropped_line_loop(std::vector<Box> boxes) {
  testkit::LoopConfig c;
  c.opts.refly_missed = true;
  c.opts.substitute_lines = true;
  c.mission = line_mission();
  c.boxes = std::move(boxes);
  c.fov_deg = 87.0;
  c.range = 6.0;
  c.crop_m = 6.0;
  // The master's record of what the camera looked at reaches as far as this camera, no further (in flight 8 of
  // 10 m): with the 8 m default it counted cells 6-8 m ahead as looked at.
  c.opts.seen_range_m = c.range;
  return c;
}

TEST(ReflyLoopTest, NeverSeenCellsPublishedFreeAreNotFlownBlindOnTheTour) {
  // The mapper shows never-seen cells free by default (unknown_as: free). The tour turned its heading on the way
  // toward a stop over cells the map showed free, as if the camera knew them: held-back mixed line w88 at 6 m/s
  // flew at 1.4 m/s with the camera 110 deg off its way and came within 0.83 m of a pillar it saw late. Now the
  // way must have been looked at (the master's own record of the camera's view). Three staggered boxes, maps
  // cropped like LOCAL_MAP, never-seen cells free: before, 2.3 m flown faster than 1.25 m/s into cells never
  // looked at and 64 steps inside a safety zone; now none.
  testkit::LoopConfig c = cropped_line_loop({{15, 16, -4, 1}, {25, 26, -1, 4}, {35, 37, -2, 2}});
  c.unknown_as_free = true;
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  std::printf("three boxes, never-seen cells free: %.1f m flown blind, %d steps in a safety zone, %.1f s, %.2f %%\n",
              r.blind_m, r.steps_safety, r.t, corridor_seen_pct(r, c.mission, c.boxes));
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_EQ(r.steps_safety, 0);
  EXPECT_LT(r.blind_m, 1.0);
}

TEST(ReflyLoopTest, APartialSetsLostPositionIsReplacedByOneThatSeesWhatTheRestLeaves) {
  // Two boxes on the line, a forward camera seeing 6 m, maps cropped like LOCAL_MAP: the photos on the boxes get sets
  // short of substitute_min_share, flown for what they see, and the growing zones swallow some of their positions.
  // A lost position is replaced by the position that sees most of what the rest of the set leaves, not only dropped.
  // Judged over 30 layouts round the first (each box shifted up to 1 m, one of them 1 m larger): one layout's figure
  // swings by 2-6 points with any small change of the flight (this one: 89.99 % before Master::rechoose_sets' stop
  // for a map round the photo, 87.64 % with it). Over the 30, lost positions only dropped: 90.18 % of the corridor
  // seen on average; replaced: 91.14 %.
  const testkit::LoopConfig c = cropped_line_loop({{14, 20, -3, 3}, {26, 31, -2, 2}});
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_TRUE(history_has(r, "is no longer free; replaced by ("));
  double sum = 0.0;
  int n = 0;
  for (const double dx : {-1.0, -0.5, 0.0, 0.5, 1.0})
    for (const double dy : {-1.0, 0.0, 1.0})
      for (const double w : {0.0, 1.0}) {
        const testkit::LoopConfig cf =
            cropped_line_loop({{14 + dx, 20 + dx + w, -3 + dy, 3 + dy}, {26 + dx, 31 + dx, -2 - dy - w, 2 - dy}});
        const auto rf = testkit::run_loop(cf);
        const double pct = corridor_seen_pct(rf, cf.mission, cf.boxes);
        EXPECT_TRUE(rf.done) << dx << " " << dy << " " << w;
        EXPECT_EQ(rf.steps_occupied, 0) << dx << " " << dy << " " << w;
        sum += pct;
        ++n;
      }
  std::printf("two boxes, 30 layouts: %.2f %% of the corridor seen on average\n", sum / n);
  EXPECT_GE(sum / n, 90.7);
}

TEST(ReflyLoopTest, ATourStopBesideAFaceNeverLookedAtIsApproachedWithTheCameraOnIt) {
  // One of the layouts above: photo 6's set put a position at the second box's corner, (32.0, -2.0), chosen free on a
  // map where that face was never in the image. The tour flew to it at 3.5 m/s with the camera held toward the
  // photo's heading, 48 deg off the way; the corner came into the map as the drone overshot into the box, and it
  // stayed there (1317 steps inside the box, the mission not finished). Now the heading is held only once the stop's
  // surroundings (lead_clear_m) have been looked at, and near the stop the drone slows until they have.
  const testkit::LoopConfig c = cropped_line_loop({{15, 22, -4, 2}, {27, 32, -2, 3}});
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  std::printf("stop beside a face never looked at: %d steps in a box, %d in a safety zone\n", r.steps_occupied, r.steps_safety);
  EXPECT_EQ(r.steps_occupied, 0);
}

// The zone follows the master: while its status reason names `what`, the 3 x 3 cells round its target are blocked on
// every map it gets (counted in *swallowed).
void swallow_targets(testkit::LoopConfig* c, const std::string& what, int* swallowed) {
  c->map_filter = [what, swallowed](Grid2D& g, const MasterStatusOut& s) {
    if (s.reason.find(what) == std::string::npos) return;
    const Eigen::Vector2d q = s.target.head<2>();
    if (!g.contains(q.x(), q.y())) return;
    const int cx = g.cell_x(q.x()), cy = g.cell_y(q.y());
    for (int y = cy - 1; y <= cy + 1; ++y)
      for (int x = cx - 1; x <= cx + 1; ++x)
        if (x >= 0 && y >= 0 && x < g.width && y < g.height) g.at(x, y) = std::max<int8_t>(g.at(x, y), cell::kSafety);
    ++*swallowed;
  };
}

TEST(ReflyLoopTest, AZoneThatSwallowsEverySetPositionFlownToEndsTheSetNotTheMission) {
  // Held-back buildings line w92: photo 3's partial set lost its last position to the zone, and each replacement
  // chosen (0.2 m from it) was blocked on the next map, cropped round it as the mapper's target: the master swapped
  // the two every step for 205 s, until the time limit. The count of a set's positions ignored the lost ones. Here
  // the zone follows the master: every set position it turns to is blocked on the next map. Each photo's set ends
  // after 2 x substitute_max_photos positions in all, lost ones counted, and no position is chosen twice.
  testkit::LoopConfig c = cropped_line_loop({{14, 20, -3, 3}, {26, 31, -2, 2}});
  int swallowed = 0;
  swallow_targets(&c, "substitutes (", &swallowed);
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  std::printf("every set position swallowed: %d maps filtered, %.1f s\n", swallowed, r.t);
  EXPECT_GT(swallowed, 0);
  EXPECT_TRUE(history_has(r, "is no longer free"));
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_LT(r.t, 200.0);
}

TEST(ReflyLoopTest, APhotoBesideAnObstacleWiderThanTheMapIsNotGivenUpForWantOfAWayOnIt) {
  // Held-back buildings line w95: photo 2 at (10, 0), 1.5 m before a building 12 m wide across the line. Its set was
  // chosen again from beyond the building, on a map cropped round the drone and its target, where the building's
  // zone filled the crop from edge to edge: no way led to any position west of it, every one was left out as "too
  // long a way", and the photo was given up with "the best set found sees 0.0 % with 0" (92.3 % of the free area).
  // Now a position with no way on the map at all is costed as a plan: 99.86 % there. In this loop (a box as wide, the
  // maps cropped 6 m round drone and target) before: photo 2 given up, 98.20 % of the corridor, 35.2 s; now 99.43 %,
  // 64.1 s (its set flown round the box).
  testkit::LoopConfig c = cropped_line_loop({{11.5, 16.5, -6.5, 6.0}});
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  const double pct = corridor_seen_pct(r, c.mission, c.boxes);
  std::printf("a box wider than the crop: photo 2 %s, %.2f %% of the corridor, %.1f s\n",
              r.photos[2].refly_failed ? "given up" : "kept", pct, r.t);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_FALSE(history_has(r, "photo 2 unreachable")) << r.photos[2].unreachable_reason;
  EXPECT_GE(pct, 99.0);
}

// A U opening toward the start round the line (the generated utrap lines), dead-end stops on, an 87 deg camera.
testkit::LoopConfig u_line_loop() {
  testkit::LoopConfig c;
  c.opts.refly_missed = true;
  c.opts.substitute_lines = true;
  c.opts.dead_end_stops = true;
  c.mission = line_mission();
  c.boxes = {{28.6, 28.8, -7.0, 7.0}, {18.0, 28.8, 7.0, 7.2}, {18.0, 28.8, -7.2, -7.0}};
  c.frame = Grid2D(-10.0, -30.0, 0.2, 350, 300);
  c.fov_deg = 87.0;
  return c;
}

TEST(ReflyLoopTest, ALinesGroundInADeadEndIsShotBeforeTheDetourLeavesIt) {
  // A U opening toward the start round the line (the generated utrap lines): photo 6 at (30, 0) lies in its back
  // wall's zone, and the part of its ground in front of the wall is seen only from inside the U. After the detour,
  // out round an arm and past the back wall, those positions' way from the drone is longer than the way rule
  // allows, and the photo was given up. Now they are flown when the detour begins, while the drone is in the U.
  testkit::LoopConfig c = u_line_loop();
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_TRUE(history_has(r, "photo 6's ground in a dead end"));
  EXPECT_FALSE(r.photos[6].refly_failed) << r.photos[6].unreachable_reason;
  EXPECT_EQ(r.photos[6].state, PhotoRecord::State::kReflown);
  EXPECT_TRUE(history_has(r, "photo 6 shot in its dead end ("));  // (which of its set: as many as were shot in passing)
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
  // (This corridor counts the ground beside the walls that no free position sees: 98.23 % before, 98.08 % now, with
  // photo 4 passed on the way back to the line and re-flown at the end.)
  const auto rounds = std::count_if(r.history.begin(), r.history.end(), [](const ModeChange& h) {
    return h.reason.find("photo 6's ground in a dead end") != std::string::npos;
  });
  std::printf("U: %.2f %% of the obstacle-free corridor seen, %.1f m, %.1f s, %ld dead-end round(s)\n",
              corridor_seen_pct(r, c.mission, c.boxes), r.distance, r.t, static_cast<long>(rounds));
}

TEST(ReflyLoopTest, TwoDeadEndRoundsThatShootNothingAreTheLast) {
  // Held-back buildings line w100: photo 9's dead-end positions lay behind the drone with no way to them. Each round
  // was dropped, the detour to the line went on, and the next check offered the dead end again: a round every 37 s
  // for 140 s, until the time limit. Here the U of the test above, and the zone swallows every dead-end position the
  // master turns to. Before, 15 rounds in 12 s (each position dropped at once, the next round 0.5 s later); now two
  // rounds that shoot none of their positions are the last.
  testkit::LoopConfig c = u_line_loop();
  int swallowed = 0;
  swallow_targets(&c, "dead-end position", &swallowed);
  const auto r = testkit::run_loop(c);
  const auto rounds = std::count_if(r.history.begin(), r.history.end(), [](const ModeChange& h) {
    return h.reason.find("photo 6's ground in a dead end") != std::string::npos;
  });
  // A shot in passing of the pending photo undoes one such round (held-back utrap line w101, Master::passing_shots):
  // here three follow the rounds, and a third round is offered; still bounded by the shots in passing.
  const auto passing = std::count_if(r.reasons.begin(), r.reasons.end(), [](const std::string& s) {
    return s.find("photo 6 shot in passing") != std::string::npos;
  });
  std::printf("every dead-end position swallowed: %d maps filtered, %ld round(s), %ld shot(s) in passing, %.1f s\n",
              swallowed, static_cast<long>(rounds), static_cast<long>(passing), r.t);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  EXPECT_GT(swallowed, 0) << "no dead-end round began";
  EXPECT_GT(passing, 0);
  EXPECT_GT(rounds, 2);  // (2 before the undo rule)
  EXPECT_LE(rounds, 2 + passing);
  EXPECT_FALSE(history_has(r, "photo 6 shot in its dead end ("));
  expect_no_photo_given_up_silently(r, c.opts.photo_tolerance_m);
}

TEST(ReflyLoopTest, ADeadEndsShotsAreExtraToTheSetAfterTheDetour) {
  // Held-back utrap line w104: photo 6's dead-end rounds shot 7 positions inside the U, and the set after the detour,
  // for the ground behind the back wall, reached 2 x substitute_max_photos positions taken, queued or lost with those 7
  // counted: the photo was given up with its last positions (96.0 %, a 13.4 m2 gap). Here the U with
  // substitute_max_photos 5, and a zone that swallows every set position flown to after the detour: before, the set
  // ended at 10 positions taken or lost (the dead end's 3 among them), 96.1 % of the corridor seen; now the dead end's
  // shots are extra.
  testkit::LoopConfig c = u_line_loop();
  c.opts.substitute_max_photos = 5;
  int swallowed = 0;
  swallow_targets(&c, "substitutes (", &swallowed);
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  const PhotoRecord& p = r.photos[6];
  const int used = static_cast<int>(p.set_taken.size() + p.lost_at.size());
  std::printf("U, sets swallowed: photo 6 %d taken, %zu lost, %d in its dead end; %.2f %% seen\n",
              static_cast<int>(p.set_taken.size()), p.lost_at.size(), p.dead_end_shots, corridor_seen_pct(r, c.mission, c.boxes));
  EXPECT_GT(p.dead_end_shots, 0);
  EXPECT_GT(used, 2 * c.opts.substitute_max_photos);
  EXPECT_LE(used, 2 * c.opts.substitute_max_photos + p.dead_end_shots + 1);  // (still bounded)
}

TEST(ReflyLoopTest, ADeadEndsLostPositionsAreExtraToTheSetAfterTheDetour) {
  // Held-back utrap line w99: photo 6's dead-end rounds lost 10 positions to the growing zone and shot 7; the set
  // after the detour, for the ground east of the wall, was given up at its first lost position (95.9 %, a 13.75 m2
  // gap): the rounds' losses had used its budget. Here the U of the test above, the zone swallowing the first
  // dead-end position flown to and then every set position after the detour: before, the set after the detour ended
  // at 2 x substitute_max_photos positions taken or lost (10; 6 taken, 8 lost in all); now the dead end's loss is
  // extra too (12 after it).
  testkit::LoopConfig c = u_line_loop();
  c.opts.substitute_max_photos = 5;
  int swallowed_dead_end = 0, swallowed_set = 0;
  testkit::LoopConfig dead_end = c, set = c;
  swallow_targets(&dead_end, "dead-end position", &swallowed_dead_end);
  swallow_targets(&set, "substitutes (", &swallowed_set);
  c.map_filter = [de = dead_end.map_filter, st = set.map_filter, &swallowed_dead_end](Grid2D& g, const MasterStatusOut& s) {
    if (swallowed_dead_end < 1) de(g, s);
    st(g, s);
  };
  const auto r = testkit::run_loop(c);
  ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
  EXPECT_EQ(r.steps_occupied, 0);
  const PhotoRecord& p = r.photos[6];
  const int used = static_cast<int>(p.set_taken.size() + p.lost_at.size());
  const int after = used - p.dead_end_shots - p.dead_end_lost;  // taken or lost after the detour
  std::printf("U, dead end and sets swallowed: photo 6 %d taken, %zu lost, %d shot and %d lost in its dead end; %d after "
              "it; %.2f %% seen\n",
              static_cast<int>(p.set_taken.size()), p.lost_at.size(), p.dead_end_shots, p.dead_end_lost, after,
              corridor_seen_pct(r, c.mission, c.boxes));
  EXPECT_GT(swallowed_dead_end, 0) << "no dead-end round began";
  EXPECT_GT(p.dead_end_lost, 0);
  EXPECT_GT(p.dead_end_shots, 0);
  std::printf("photo 6: %s\n", p.unreachable_reason.c_str());
  EXPECT_GT(after, 2 * c.opts.substitute_max_photos);
  EXPECT_LE(after, 2 * c.opts.substitute_max_photos + 2);  // (still bounded)
}

TEST(ReflyLoopTest, EveryPhotoGivenUpIsPublishedInAMasterStatus) {
  // "photo N unreachable: <why>" was only the reason of the step's transition that gave the photo up: when the same
  // step went on to another change (the way back to the line found blocked, a new detour), MASTER_STATUS showed only
  // that (held-back walls line w101: photo 3). Here short re-fly timeouts give photos up on the way in the U and
  // between two boxes: before, 1 of 2 and 1-2 of 4 were published; now each is.
  for (const double timeout : {2.0, 3.0}) {
    for (const bool u : {true, false}) {
      SCOPED_TRACE(std::string(u ? "U" : "two boxes") + ", refly_timeout_s " + std::to_string(timeout));
      testkit::LoopConfig c = u ? u_line_loop() : cropped_line_loop({{14, 20, -3, 3}, {26, 31, -2, 2}});
      c.opts.refly_timeout_s = timeout;
      const auto r = testkit::run_loop(c);
      ASSERT_TRUE(r.done) << (r.history.empty() ? "" : r.history.back().reason);
      int given_up = 0;
      for (std::size_t i = 0; i < r.photos.size(); ++i) {
        if (!r.photos[i].refly_failed) continue;
        ++given_up;
        const std::string why = "photo " + std::to_string(i) + " unreachable: " + r.photos[i].unreachable_reason;
        EXPECT_TRUE(published(r, why)) << why;
      }
      EXPECT_GT(given_up, 0);
    }
  }
}
}  // namespace
}  // namespace detour
