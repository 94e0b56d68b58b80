// The visibility-graph start: the exact optimum's length on every benchmark world and flight map,
// valid segments, the corner cap and maps without a path.
#include "planner/visibility.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planner/optimum.hpp"
#include "planner/planner_problems.hpp"

namespace detour {
namespace {

std::vector<PlannerProblem> all_problems() {
  std::vector<PlannerProblem> v = benchmark_problems();
  for (PlannerProblem& p : load_problem_dir(std::string(DETOUR_SOURCE_DIR_DEFAULT) + "/planner/flight_maps"))
    v.push_back(std::move(p));
  return v;
}

TEST(Visibility, FindsTheOptimumOnEveryBenchmarkProblem) {
  const auto problems = all_problems();
  ASSERT_GT(problems.size(), 4u) << "no flight maps in planner/flight_maps";
  VisibilityPlanner vis;  // one object for all: buffers are reused
  for (const PlannerProblem& p : problems) {
    const GridChecker c(p.grid, p.rule);
    const Eigen::Vector2d s = *c.nearest_free(p.start), g = *c.nearest_free(p.goal);
    const OptimumResult opt = shortest_path(c, s, g);
    ASSERT_TRUE(opt.found) << p.name;
    std::vector<Eigen::Vector2d> path;
    const auto r = vis.solve(c, s, g, 100000, path);
    ASSERT_TRUE(r.found) << p.name;
    EXPECT_LE(r.corners, opt.corner_vertices) << p.name;  // 45° staircase corners left out
    EXPECT_NEAR(path_length(path), opt.length, 1e-3) << p.name;
    EXPECT_EQ(path.front(), s);
    EXPECT_EQ(path.back(), g);
    for (std::size_t k = 1; k < path.size(); ++k) EXPECT_TRUE(c.segment_free(path[k - 1], path[k])) << p.name << " " << k;
  }
}

TEST(Visibility, LeavesOutTheMiddleCornersOfA45DegreeStaircaseAndStillFindsTheOptimum) {
  Grid2D g(0, 0, 1.0, 12, 12, cell::kFree);
  for (int iy = 2; iy < 12; ++iy)
    for (int ix = 2; ix < 12; ++ix)
      if (ix + iy < 10) g.at(ix, iy) = cell::kOccupied;  // a triangle, its hypotenuse a staircase
  const GridChecker c(g, {});
  const Eigen::Vector2d s(1.0, 9.0), goal(9.0, 1.0);  // round the hypotenuse
  const OptimumResult opt = shortest_path(c, s, goal);
  ASSERT_TRUE(opt.found);
  VisibilityPlanner vis;
  std::vector<Eigen::Vector2d> path;
  const auto r = vis.solve(c, s, goal, 100, path);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(opt.corner_vertices, 9);  // three triangle corners, six on the staircase
  EXPECT_EQ(r.corners, 5);            // the staircase's two ends only
  EXPECT_NEAR(path_length(path), opt.length, 1e-3);
  for (std::size_t k = 1; k < path.size(); ++k) EXPECT_TRUE(c.segment_free(path[k - 1], path[k])) << k;
}

TEST(Visibility, BitmapSegmentChecksAnswerAsTheGridChecker) {
  // Random segments, segments between corner-like points (on cell corners, ±1e-4 m off them, as
  // the corner vertices lie) and along grid lines, on every problem, with unknown cells free and
  // blocked: the bitmap's answer is GridChecker::segment_free's, and a blocked segment's witness
  // rejects only segments that GridChecker finds blocked too.
  auto problems = all_problems();
  Grid2D small(0, 0, 1.0, 7, 5, cell::kFree);  // narrower than a word, blocked cells at the edges
  small.at(0, 0) = small.at(6, 4) = small.at(3, 2) = cell::kOccupied;
  small.at(5, 1) = cell::kUnknown;
  problems.push_back({"small", small, {0.5, 4.5}, {6.5, 0.5}});
  uint64_t rng = 12345;
  auto uni = [&] {
    rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(rng >> 11) * 0x1.0p-53;
  };
  VisibilityPlanner vis;
  int blocked = 0, free = 0, witnessed = 0;
  for (const PlannerProblem& p : problems)
    for (bool unknown_free : {true, false}) {
      const GridChecker c(p.grid, {p.rule.blocked_from, unknown_free});
      vis.build_bitmap(c);
      const Grid2D& g = p.grid;
      auto point = [&](int kind) -> Eigen::Vector2d {
        const double x = g.origin_x + uni() * g.width * g.resolution, y = g.origin_y + uni() * g.height * g.resolution;
        if (kind == 0) return {x, y};
        const double cx = g.origin_x + std::round((x - g.origin_x) / g.resolution) * g.resolution;
        const double cy = g.origin_y + std::round((y - g.origin_y) / g.resolution) * g.resolution;
        const double off = kind == 1 ? 0.0 : 1e-4;
        return {cx + (uni() < 0.5 ? -off : off), cy + (uni() < 0.5 ? -off : off)};
      };
      for (int k = 0; k < 4000; ++k) {
        const Eigen::Vector2d a = point(k % 3);
        Eigen::Vector2d b = point((k / 3) % 3);
        if (k % 7 == 0) b.y() = a.y();  // along a row
        if (k % 11 == 0) b.x() = a.x();  // along a column
        const bool want = c.segment_free(a, b);
        VisibilityPlanner::Witness w;
        ASSERT_EQ(vis.segment_free(c, a, b, &w), want) << p.name << " unknown free " << unknown_free << " ("
                                                       << a.x() << ", " << a.y() << ") - (" << b.x() << ", "
                                                       << b.y() << ")";
        (want ? free : blocked) += 1;
        if (w.iy < 0) continue;
        // The witness's walls block every segment into b that surely crosses them.
        auto cells = [&](const Eigen::Vector2d& q) {
          return Eigen::Vector2d((q.x() - g.origin_x) / g.resolution, (q.y() - g.origin_y) / g.resolution);
        };
        EXPECT_TRUE(VisibilityPlanner::surely_blocked(cells(a), cells(b), w)) << p.name;
        for (int m = 0; m < 5; ++m) {
          const Eigen::Vector2d a2 = point(m % 3);
          if (VisibilityPlanner::surely_blocked(cells(a2), cells(b), w)) {
            ++witnessed;
            ASSERT_FALSE(c.segment_free(a2, b)) << p.name;
          }
        }
      }
    }
  EXPECT_GT(free, 1000);
  EXPECT_GT(blocked, 1000);
  EXPECT_GT(witnessed, 1000);
}

TEST(Visibility, GivesUpAboveTheCornerCapAndFindsNoPathThroughAWall) {
  const PlannerProblem w1 = world1_problem();  // round inflation: 120 corners
  const GridChecker c(w1.grid, w1.rule);
  VisibilityPlanner vis;
  std::vector<Eigen::Vector2d> path;
  auto r = vis.solve(c, w1.start, w1.goal, 20, path);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.too_many_corners);
  EXPECT_TRUE(path.empty());

  Grid2D g(0, 0, 1.0, 10, 10, cell::kFree);
  for (int iy = 0; iy < 10; ++iy) g.at(5, iy) = cell::kOuterRim;
  g.at(2, 2) = cell::kOccupied;  // a corner or four on the near side, none leads through
  const GridChecker wall(g, {});
  r = vis.solve(wall, {1.5, 5.0}, {8.5, 5.0}, 100, path);
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.too_many_corners);
  EXPECT_EQ(r.corners, 4);
}

}  // namespace
}  // namespace detour
