// The exact optimum: known answers, validity of its path, and the benchmark worlds' figures.
#include "planner/optimum.hpp"

#include <gtest/gtest.h>

#include "planner/planner_problems.hpp"

namespace detour {
namespace {

TEST(Optimum, StraightLineOnAnEmptyGrid) {
  Grid2D g(0, 0, 0.2, 100, 50, cell::kFree);
  GridChecker c(g, {});
  const auto r = shortest_path(c, {1, 1}, {19, 9});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.length, std::hypot(18.0, 8.0), 1e-9);
  EXPECT_EQ(r.path.size(), 2u);
}

TEST(Optimum, GoesAroundASquareThroughItsCorners) {
  // Square of blocked cells x, y in [4, 6] on a 1 m grid, from (1,5) to (9,5): around one side
  // via corners (4,6) and (6,6): 2·√(3² + 1²) + 2.
  Grid2D g(0, 0, 1.0, 10, 10, cell::kFree);
  for (int iy = 4; iy < 6; ++iy)
    for (int ix = 4; ix < 6; ++ix) g.at(ix, iy) = cell::kOccupied;
  GridChecker c(g, {});
  const auto r = shortest_path(c, {1.5, 5.0}, {8.5, 5.0});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.length, 2 * std::hypot(2.5, 1.0) + 2.0, 1e-3);
  for (std::size_t i = 1; i < r.path.size(); ++i) EXPECT_TRUE(c.segment_free(r.path[i - 1], r.path[i]));
}

TEST(Optimum, NoPathThroughAClosedWall) {
  Grid2D g(0, 0, 1.0, 10, 10, cell::kFree);
  for (int iy = 0; iy < 10; ++iy) g.at(5, iy) = cell::kOuterRim;
  GridChecker c(g, {});
  EXPECT_FALSE(shortest_path(c, {1.5, 5.0}, {8.5, 5.0}).found);
}

TEST(Optimum, BenchmarkWorldsMatchTheReferenceFigures) {
  // This grid's exact optima (they converge to the continuous 50.99 / 78.00 / 71.97 / 19.95 m
  // as the resolution is refined). The issue quotes 51.02 / 78.23 / 72.63 / 19.89 m from another
  // implementation; those agree to within 1 %.
  const std::vector<double> want{51.076, 78.173, 72.221, 20.048};
  const std::vector<double> issue{51.02, 78.23, 72.63, 19.89};
  const auto problems = benchmark_problems();
  ASSERT_EQ(problems.size(), want.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    GridChecker c(problems[i].grid, {});
    const auto r = shortest_path(c, problems[i].start, problems[i].goal);
    ASSERT_TRUE(r.found) << problems[i].name;
    EXPECT_NEAR(r.length, want[i], 0.002) << problems[i].name;
    EXPECT_NEAR(r.length, issue[i], 0.01 * issue[i]) << problems[i].name;
    for (std::size_t k = 1; k < r.path.size(); ++k) EXPECT_TRUE(c.segment_free(r.path[k - 1], r.path[k]));
  }
}

}  // namespace
}  // namespace detour
