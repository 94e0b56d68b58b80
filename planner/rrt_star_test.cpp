// RRT*: valid paths on random maps (checked independently of the planner), the tree invariant,
// budgets, determinism, moved endpoints, warm start and the options.
#include "planner/rrt_star.hpp"

#include <gtest/gtest.h>

#include <random>

#include "planner/optimum.hpp"
#include "planner/planner_problems.hpp"

namespace detour {
namespace {

using Vec = Eigen::Vector2d;

// Independent of GridChecker and grid_line: samples the segment densely, every sample's cell
// must hold a value below 30 (unknown counts as free).
bool dense_free(const Grid2D& g, const Vec& a, const Vec& b) {
  const int n = std::max(2, static_cast<int>((b - a).norm() / g.resolution * 50));
  for (int k = 0; k <= n; ++k) {
    const Vec p = a + (b - a) * (static_cast<double>(k) / n);
    const int ix = static_cast<int>(std::floor((p.x() - g.origin_x) / g.resolution));
    const int iy = static_cast<int>(std::floor((p.y() - g.origin_y) / g.resolution));
    if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) return false;
    if (g.cells[static_cast<std::size_t>(iy) * g.width + ix] >= 30) return false;
  }
  return true;
}

struct RandomWorld {
  Grid2D grid;
  Vec start, goal;
};

RandomWorld random_world(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, 40), uy(0, 30), us(0.3, 4.0);
  std::vector<Box2> boxes;
  for (int i = 0; i < 12; ++i) {
    const double x = ux(rng), y = uy(rng);
    boxes.push_back({x, y, x + us(rng), y + us(rng)});
  }
  RandomWorld w{make_box_grid({0, 0, 40, 30}, boxes, 0.2, 1.0), {}, {}};
  // A rim of 30 around every obstacle, like the mapper's.
  Grid2D rim = w.grid;
  for (int iy = 1; iy + 1 < rim.height; ++iy)
    for (int ix = 1; ix + 1 < rim.width; ++ix)
      if (w.grid.at(ix, iy) == cell::kFree &&
          (w.grid.at(ix + 1, iy) > 0 || w.grid.at(ix - 1, iy) > 0 || w.grid.at(ix, iy + 1) > 0 || w.grid.at(ix, iy - 1) > 0))
        rim.at(ix, iy) = cell::kOuterRim;
  w.grid = rim;
  GridChecker c(w.grid, {});
  do w.start = {ux(rng), uy(rng)}; while (!c.point_free(w.start));
  do w.goal = {ux(rng), uy(rng)}; while (!c.point_free(w.goal) || (w.goal - w.start).norm() < 15);
  return w;
}

RrtOptions test_options() {
  RrtOptions o;
  o.time_budget_ms = 0;
  o.max_iterations = 1500;
  return o;
}

TEST(RrtOptions, DefaultsAndAuthorsPresetAreValid) {
  RrtOptions o;
  EXPECT_NO_THROW(config::validate(o, "planner"));
  RrtOptions a = authors_rrt_options();
  EXPECT_NO_THROW(config::validate(a, "planner"));
}

TEST(RrtOptions, PresetAuthorsFromYamlAndExplicitKeysWin) {
  auto doc = config::Document::from_string("planner:\n  preset: authors\n  goal_bias: 0.3\n");
  RrtOptions o = load_rrt_options(doc.section("planner"));
  EXPECT_EQ(o.preset, "authors");
  EXPECT_DOUBLE_EQ(o.step_m, 6.0);
  EXPECT_DOUBLE_EQ(o.path_resolution_m, 1.5);
  EXPECT_EQ(o.max_iterations, 500);
  EXPECT_EQ(o.near_radius, "fixed");
  EXPECT_DOUBLE_EQ(o.near_radius_m, 7.0);
  EXPECT_DOUBLE_EQ(o.goal_bias, 0.3);
  RrtOptions d = load_rrt_options(config::Document::from_string("planner: {}\n").section("planner"));
  EXPECT_DOUBLE_EQ(d.step_m, RrtOptions{}.step_m);
}

TEST(RrtOptions, BadValuesAreErrors) {
  auto load = [](const std::string& y) { return load_rrt_options(config::Document::from_string(y).section("planner")); };
  EXPECT_THROW(load("planner:\n  preset: fast\n"), config::Error);
  EXPECT_THROW(load("planner:\n  goal_bias: 1.5\n"), config::Error);
  EXPECT_THROW(load("planner:\n  stepsize: 2\n"), config::Error);
  EXPECT_THROW(load("planner:\n  max_iterations: 0\n  time_budget_ms: 0\n"), config::Error);
}

TEST(RrtOptions, ShippedConfigLoads) {
  const char* src = std::getenv("DETOUR_SOURCE_DIR");
  if (src == nullptr) src = DETOUR_SOURCE_DIR_DEFAULT;  // run outside ctest
  auto doc = config::Document::load_file(std::string(src) + "/config/planner.yaml");
  RrtOptions o = load_rrt_options(doc.section("planner"));
  EXPECT_NO_THROW(config::validate(o, "planner"));
  // The file documents the defaults, and every key.
  RrtOptions defaults;
  EXPECT_EQ(YAML::Dump(config::dump(o)), YAML::Dump(config::dump(defaults)));
  EXPECT_EQ(doc.section("planner").keys().size(), config::describe(defaults).size());
}

TEST(RrtStar, PathsOnRandomMapsAreCollisionFreeAndCostIsLength) {
  int solved = 0;
  for (uint32_t s = 0; s < 25; ++s) {
    const RandomWorld w = random_world(100 + s);
    for (const RrtOptions& o : {test_options(), authors_rrt_options()}) {
      const PlanResult r = plan(w.grid, w.start, w.goal, o, s);
      if (!r.solved()) continue;
      ++solved;
      ASSERT_GE(r.path.size(), 2u);
      EXPECT_EQ(r.path.front(), w.start);
      EXPECT_EQ(r.path.back(), w.goal);
      for (std::size_t i = 1; i < r.path.size(); ++i)
        ASSERT_TRUE(dense_free(w.grid, r.path[i - 1], r.path[i])) << "world " << s << " segment " << i;
      EXPECT_NEAR(r.cost, r.length, 1e-6 * r.length);
      EXPECT_NEAR(r.length, path_length(r.path), 1e-9);
      // Never shorter than the exact optimum.
      const auto opt = shortest_path(GridChecker(w.grid, {}), w.start, w.goal);
      ASSERT_TRUE(opt.found);
      EXPECT_GE(r.length, opt.length - 1e-3);
    }
  }
  EXPECT_GT(solved, 40);
}

TEST(RrtStar, RewiringNeverRaisesACostAndTheTreeStaysConsistent) {
  for (uint32_t s = 0; s < 3; ++s) {
    const RandomWorld w = random_world(200 + s);
    for (const char* mode : {"fixed", "shrinking"}) {
      RrtOptions o = test_options();
      o.near_radius = mode;
      RrtStar p(o);
      ASSERT_TRUE(p.begin(w.grid, w.start, w.goal, s));
      std::vector<double> before;
      for (int it = 0; it < 600; ++it) {
        before.resize(p.node_count());
        for (int i = 0; i < p.node_count(); ++i) before[i] = p.node_cost(i);
        p.run(1, 0);
        for (std::size_t i = 0; i < before.size(); ++i)
          ASSERT_LE(p.node_cost(static_cast<int>(i)), before[i] + 1e-9) << "node " << i << " iteration " << it;
        if (it % 50 == 0) {
          ASSERT_EQ(p.check_tree(), "") << "iteration " << it;
        }
      }
      ASSERT_EQ(p.check_tree(), "");
      // Every tree edge is collision-free.
      for (int i = 2; i < p.node_count(); ++i)
        ASSERT_TRUE(dense_free(w.grid, p.node_point(p.node_parent(i)), p.node_point(i)));
    }
  }
}

TEST(RrtStar, LongRunsStayConsistentAndConvergeToTheOptimum) {
  // Enough iterations for the shrinking radius to rebuild the buckets several times.
  const PlannerProblem p = local_problem();
  RrtOptions o = test_options();
  o.max_iterations = 20000;
  RrtStar planner(o);
  const PlanResult r = planner.plan(p.grid, p.start, p.goal, 8);
  ASSERT_TRUE(r.solved());
  ASSERT_EQ(planner.check_tree(), "");
  EXPECT_GT(planner.node_count(), 10000);
  for (int i = 2; i < planner.node_count(); ++i)
    ASSERT_TRUE(dense_free(p.grid, planner.node_point(planner.node_parent(i)), planner.node_point(i))) << i;
  const auto opt = shortest_path(GridChecker(p.grid, {}), p.start, p.goal);
  EXPECT_LT(r.cost, opt.length * 1.01);
  // Without shortcutting, plain RRT* gets close too, only slower.
  o.shortcut = false;
  o.informed = false;
  const PlanResult plain = plan(p.grid, p.start, p.goal, o, 8);
  ASSERT_TRUE(plain.solved());
  EXPECT_LT(plain.cost, opt.length * 1.10);
}

TEST(RrtStar, NoSolutionIsAStatusWithinTheBudget) {
  Grid2D g(0, 0, 0.2, 100, 100, cell::kFree);
  for (int iy = 0; iy < 100; ++iy) g.at(50, iy) = cell::kOccupied;  // a wall across the map
  RrtOptions o = test_options();
  o.max_iterations = 300;
  const PlanResult r = plan(g, {2, 10}, {18, 10}, o, 1);
  EXPECT_EQ(r.status, PlanResult::Status::kNoSolution);
  EXPECT_EQ(r.iterations, 300);
  EXPECT_TRUE(r.path.empty());
  o.max_iterations = 0;
  o.time_budget_ms = 3;
  const PlanResult t = plan(g, {2, 10}, {18, 10}, o, 1);
  EXPECT_EQ(t.status, PlanResult::Status::kNoSolution);
  EXPECT_GE(t.time_us, 3000);
  EXPECT_GT(t.iterations, 0);
  // Unknown as blocked closes the only gap.
  g.at(50, 50) = cell::kUnknown;
  o = test_options();
  EXPECT_TRUE(plan(g, {2, 10}, {18, 10}, o, 1).solved());
  o.unknown_is_free = false;
  EXPECT_EQ(plan(g, {2, 10}, {18, 10}, o, 1).status, PlanResult::Status::kNoSolution);
}

TEST(RrtStar, SameSeedSamePath) {
  const PlannerProblem w = world1_problem();  // no straight line: paths depend on the samples
  RrtOptions o = test_options();
  o.max_iterations = 300;
  o.visibility_max_corners = 0;  // the visibility path is the same for every seed
  RrtStar reused(o);
  const PlanResult a = plan(w.grid, w.start, w.goal, o, 42);
  const PlanResult b = reused.plan(w.grid, w.start, w.goal, 42);
  reused.plan(w.grid, w.start, w.goal, 7);
  const PlanResult c = reused.plan(w.grid, w.start, w.goal, 42);
  ASSERT_TRUE(a.solved());
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.path, c.path);
  EXPECT_EQ(a.iterations, c.iterations);
  bool any_different = false;
  for (uint64_t s = 1; s < 6 && !any_different; ++s) any_different = plan(w.grid, w.start, w.goal, o, s).path != a.path;
  EXPECT_TRUE(any_different);
}

TEST(RrtStar, EndpointsInTheRimAreMovedToTheNearestFreeCell) {
  PlannerProblem p = local_problem();
  const Vec start(14.3, 0.1), goal(26.0, 2.7);  // inside pillar (17.5,0)'s inflation / (26,6)'s
  GridChecker c(p.grid, {});
  ASSERT_FALSE(c.point_free(start));
  ASSERT_FALSE(c.point_free(goal));
  const PlanResult r = plan(p.grid, start, goal, test_options(), 3);
  ASSERT_TRUE(r.solved());
  EXPECT_TRUE(r.start_moved);
  EXPECT_TRUE(r.target_moved);
  EXPECT_EQ(r.path.front(), *c.nearest_free(start));
  EXPECT_EQ(r.path.back(), *c.nearest_free(goal));
  EXPECT_LE((r.path.front() - start).norm(), 1.0 + 1e-9);
  const PlanResult free = plan(p.grid, p.start, p.goal, test_options(), 3);
  EXPECT_FALSE(free.start_moved);
  EXPECT_FALSE(free.target_moved);
  Grid2D blocked(0, 0, 0.2, 20, 20, cell::kOccupied);
  EXPECT_EQ(plan(blocked, {1, 1}, {3, 3}, test_options(), 1).status, PlanResult::Status::kNoFreeCell);
}

TEST(RrtStar, BenchmarkWorldsAreSolved) {
  for (const PlannerProblem& p : benchmark_problems()) {
    const PlanResult r = plan(p.grid, p.start, p.goal, test_options(), 5);
    ASSERT_TRUE(r.solved()) << p.name;
    for (std::size_t i = 1; i < r.path.size(); ++i) ASSERT_TRUE(dense_free(p.grid, r.path[i - 1], r.path[i])) << p.name;
  }
}

TEST(RrtStar, WarmStartReusesTheLastPathAndDropsItWhenBlocked) {
  PlannerProblem p = world1_problem();
  RrtOptions o = test_options();
  o.max_iterations = 800;
  o.visibility_max_corners = 0;  // the warm start is what is tested
  RrtStar planner(o);
  const PlanResult first = planner.plan(p.grid, p.start, p.goal, 1);
  ASSERT_TRUE(first.solved());
  // Moved a little along the path: the warm tree has a path before the first iteration.
  const Vec moved = p.start + (first.path[1] - p.start).normalized() * 1.0;
  o.max_iterations = 1;
  planner.set_options(o);
  const PlanResult again = planner.replan(p.grid, moved, p.goal, 2);
  ASSERT_TRUE(again.solved());
  EXPECT_NE(again.variant.find("warm start"), std::string::npos);
  EXPECT_LE(again.cost, first.cost);
  // A new obstacle across the old path: whatever is returned is still collision-free.
  Grid2D changed = p.grid;
  const Vec mid = 0.5 * (first.path[1] + first.path[2]);
  for (int dy = -15; dy <= 15; ++dy)
    for (int dx = -15; dx <= 15; ++dx) {
      const int ix = changed.cell_x(mid.x()) + dx, iy = changed.cell_y(mid.y()) + dy;
      if (changed.inside(ix, iy)) changed.at(ix, iy) = cell::kOccupied;
    }
  o.max_iterations = 2000;
  planner.set_options(o);
  const PlanResult blocked = planner.replan(changed, moved, p.goal, 3);
  for (std::size_t i = 1; i < blocked.path.size(); ++i) ASSERT_TRUE(dense_free(changed, blocked.path[i - 1], blocked.path[i]));
}

TEST(RrtStar, TheVisibilityStartGivesTheOptimumBeforeTheFirstIteration) {
  for (const PlannerProblem& p : benchmark_problems()) {
    RrtOptions o = test_options();
    o.max_iterations = 1;
    o.visibility_max_corners = 1000;  // these round-inflated worlds have 54-120 corners (82-160 before the 45° staircase rule)
    RrtStar planner(o);
    const PlanResult r = planner.plan(p.grid, p.start, p.goal, 3);
    ASSERT_TRUE(r.solved()) << p.name;
    EXPECT_EQ(planner.check_tree(), "");
    EXPECT_NE(r.variant.find("visibility path"), std::string::npos) << r.variant;
    const GridChecker c(p.grid, o.rule());
    EXPECT_NEAR(r.cost, shortest_path(c, p.start, p.goal).length, 1e-3) << p.name;
    for (std::size_t i = 1; i < r.path.size(); ++i) ASSERT_TRUE(dense_free(p.grid, r.path[i - 1], r.path[i])) << p.name;
    // Above the corner cap the planner is RRT* alone.
    o.visibility_max_corners = 10;
    EXPECT_EQ(plan(p.grid, p.start, p.goal, o, 3).variant.find("visibility path"), std::string::npos) << p.name;
  }
}

TEST(RrtStar, AGridChangedInPlaceIsSeenByTheNextPlan) {
  // The process keeps one Grid2D and overwrites it with every map: no stale block summaries.
  PlannerProblem p = local_problem();
  RrtStar planner(test_options());
  const PlanResult before = planner.plan(p.grid, p.start, p.goal, 4);
  ASSERT_TRUE(before.solved());
  for (std::size_t i = 1; i < before.path.size(); ++i) {
    const Vec mid = 0.5 * (before.path[i - 1] + before.path[i]);
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        if (p.grid.inside(p.grid.cell_x(mid.x()) + dx, p.grid.cell_y(mid.y()) + dy))
          p.grid.at(p.grid.cell_x(mid.x()) + dx, p.grid.cell_y(mid.y()) + dy) = cell::kOccupied;
  }
  for (const PlanResult& r : {planner.plan(p.grid, p.start, p.goal, 5), planner.replan(p.grid, p.start, p.goal, 6)}) {
    ASSERT_TRUE(r.solved());
    for (std::size_t i = 1; i < r.path.size(); ++i) ASSERT_TRUE(dense_free(p.grid, r.path[i - 1], r.path[i]));
  }
}

TEST(RrtStar, GoalEdgesAreBoundedByGoalConnect) {
  const PlannerProblem p = world1_problem();
  for (double gc : {0.0, 6.0}) {
    RrtOptions o = test_options();
    o.step_m = 3.0;
    o.goal_connect_m = gc;
    o.shortcut = false;  // shortcutting may replace the last edge by a longer, straight one
    o.visibility_max_corners = 0;  // so may the visibility path (its edges join corners, of any length)
    o.max_iterations = 3000;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      RrtStar planner(o);
      const PlanResult r = planner.plan(p.grid, p.start, p.goal, seed);
      ASSERT_TRUE(r.solved());
      // The goal is reached by a connection (<= goal_connect_m) or by steering to it (<= step_m).
      const double limit = std::max(gc, o.step_m);
      EXPECT_LE((r.path.back() - r.path[r.path.size() - 2]).norm(), limit + 1e-9);
    }
  }
}

TEST(RrtStar, TightenPathNeverLengthensAndStaysFree) {
  for (uint32_t s = 0; s < 10; ++s) {
    const RandomWorld w = random_world(400 + s);
    RrtOptions o = test_options();
    o.shortcut = false;
    o.max_iterations = 400;
    const PlanResult r = plan(w.grid, w.start, w.goal, o, s);
    if (!r.solved()) continue;
    std::vector<Vec> path = r.path;
    GridChecker c(w.grid, {});
    tighten_path(c, path);
    EXPECT_LE(path_length(path), r.length + 1e-9);
    EXPECT_EQ(path.front(), r.path.front());
    EXPECT_EQ(path.back(), r.path.back());
    for (std::size_t i = 1; i < path.size(); ++i) ASSERT_TRUE(dense_free(w.grid, path[i - 1], path[i]));
  }
}

TEST(RrtStar, PathResolutionResamplesTheReturnedPath) {
  PlannerProblem p = local_problem();
  RrtOptions o = authors_rrt_options();
  const PlanResult r = plan(p.grid, p.start, p.goal, o, 9);
  ASSERT_TRUE(r.solved());
  for (std::size_t i = 1; i < r.path.size(); ++i) EXPECT_LE((r.path[i] - r.path[i - 1]).norm(), 1.5 + 1e-9);
  EXPECT_NEAR(r.length, r.cost, 1e-6 * r.cost);
}

}  // namespace
}  // namespace detour
