// The grid rule and the shared segment traversal, checked against brute force.
#include "planner/path_check.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <set>

namespace detour {
namespace {

Grid2D random_grid(std::mt19937& rng, int w, int h, double fill) {
  Grid2D g(-3.1, 2.7, 0.2, w, h, cell::kFree);
  std::uniform_real_distribution<double> u(0, 1);
  for (auto& c : g.cells) c = u(rng) < fill ? cell::kOccupied : (u(rng) < 0.1 ? cell::kUnknown : cell::kFree);
  return g;
}

TEST(GridLine, VisitsEveryCellADenseSampleTouches) {
  std::mt19937 rng(7);
  Grid2D g(-3.1, 2.7, 0.2, 60, 40, cell::kFree);
  std::uniform_real_distribution<double> ux(g.origin_x, g.max_x()), uy(g.origin_y, g.max_y());
  for (int t = 0; t < 2000; ++t) {
    double x0 = ux(rng), y0 = uy(rng), x1 = ux(rng), y1 = uy(rng);
    if (t % 4 == 1) y1 = y0;                              // axis-parallel
    if (t % 4 == 2) x1 = x0 + (y1 - y0);                  // exact diagonal
    if (t % 8 == 3) x0 = g.origin_x + 0.2 * (1 + t % 50), y0 = g.origin_y + 0.2 * (1 + t % 30);  // from a corner
    std::set<std::pair<int, int>> visited;
    int last_x = 0, last_y = 0;
    bool first = true, connected = true;
    for_each_cell_on_segment(g, x0, y0, x1, y1, [&](int ix, int iy) {
      if (!first && std::abs(ix - last_x) + std::abs(iy - last_y) > 2) connected = false;
      first = false;
      last_x = ix, last_y = iy;
      visited.insert({ix, iy});
      return true;
    });
    ASSERT_TRUE(connected) << "gap in traversal " << t;
    const int n = 4000;
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      const double x = x0 + s * (x1 - x0), y = y0 + s * (y1 - y0);
      ASSERT_TRUE(visited.count({g.cell_x(x), g.cell_y(y)}))
          << "segment " << t << " misses cell at s=" << s << " (" << x0 << "," << y0 << ")-(" << x1 << "," << y1 << ")";
    }
    // No wild cells: everything visited is within one cell of the segment's bounding box.
    for (auto [ix, iy] : visited) {
      ASSERT_GE(ix, std::min(g.cell_x(x0), g.cell_x(x1)) - 1);
      ASSERT_LE(ix, std::max(g.cell_x(x0), g.cell_x(x1)) + 1);
      ASSERT_GE(iy, std::min(g.cell_y(y0), g.cell_y(y1)) - 1);
      ASSERT_LE(iy, std::max(g.cell_y(y0), g.cell_y(y1)) + 1);
    }
  }
}

TEST(GridChecker, RuleBlocksRimAndUpAndOptionallyUnknown) {
  Grid2D g(0, 0, 1.0, 5, 1, cell::kFree);
  g.at(1, 0) = 29;
  g.at(2, 0) = cell::kOuterRim;
  g.at(3, 0) = cell::kUnknown;
  g.at(4, 0) = cell::kOccupied;
  GridChecker free_unknown(g, {});
  EXPECT_TRUE(free_unknown.cell_free(0, 0));
  EXPECT_TRUE(free_unknown.cell_free(1, 0));
  EXPECT_FALSE(free_unknown.cell_free(2, 0));
  EXPECT_TRUE(free_unknown.cell_free(3, 0));
  EXPECT_FALSE(free_unknown.cell_free(4, 0));
  EXPECT_FALSE(free_unknown.cell_free(-1, 0));
  EXPECT_FALSE(free_unknown.cell_free(5, 0));
  EXPECT_FALSE(free_unknown.point_free(0.5, -0.1));
  GridChecker blocked_unknown(g, {cell::kOuterRim, false});
  EXPECT_FALSE(blocked_unknown.cell_free(3, 0));
  EXPECT_TRUE(blocked_unknown.cell_free(1, 0));
}

TEST(GridChecker, SegmentFreeMatchesTheCellsTraversed) {
  std::mt19937 rng(3);
  Grid2D g = random_grid(rng, 50, 50, 0.02);
  GridChecker c(g, {});
  std::uniform_real_distribution<double> ux(g.origin_x, g.max_x()), uy(g.origin_y, g.max_y());
  int free_count = 0;
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector2d a(ux(rng), uy(rng)), b(a.x() + (ux(rng) - a.x()) * 0.2, a.y() + (uy(rng) - a.y()) * 0.2);
    bool any_blocked = false;
    for_each_cell_on_segment(g, a.x(), a.y(), b.x(), b.y(), [&](int ix, int iy) {
      any_blocked |= !c.cell_free(ix, iy);
      return true;
    });
    EXPECT_EQ(c.segment_free(a, b), !any_blocked);
    free_count += !any_blocked;
  }
  EXPECT_GT(free_count, 100);  // both outcomes occur
  EXPECT_LT(free_count, 2900);
}

TEST(GridChecker, BlockSkippingAgreesWithTheCellwiseWalk) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  int blocked = 0, total = 0;
  for (int t = 0; t < 40; ++t) {
    // Sparse obstacles of varied values, widths that are not multiples of the block size.
    Grid2D g(-1.3, 4.1, 0.2, 61 + t % 9, 45 + t % 7, cell::kFree);
    for (int k = 0; k < 6; ++k) {
      const int cx = static_cast<int>(u(rng) * g.width), cy = static_cast<int>(u(rng) * g.height);
      const int8_t v = std::array<int8_t, 5>{29, 30, 80, 100, cell::kUnknown}[k % 5];
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (g.inside(cx + dx, cy + dy)) g.at(cx + dx, cy + dy) = v;
    }
    for (const GridRule rule : {GridRule{}, GridRule{cell::kOuterRim, false}, GridRule{81, true}}) {
      GridChecker c(g, rule);
      std::uniform_real_distribution<double> ux(g.origin_x, g.max_x()), uy(g.origin_y, g.max_y());
      for (int k = 0; k < 400; ++k) {
        Eigen::Vector2d a(ux(rng), uy(rng)), b(ux(rng), uy(rng));
        if (k % 5 == 1) b.y() = a.y();
        if (k % 5 == 2) b.x() = a.x();
        if (k % 7 == 3) a = {g.origin_x + 1.6 * (1 + k % 4), g.origin_y + 1.6 * (1 + k % 3)};  // block corner
        const bool want = c.segment_free_cellwise(a, b);
        ASSERT_EQ(c.segment_free(a, b), want) << "grid " << t << " segment " << k;
        blocked += !want;
        ++total;
      }
    }
  }
  EXPECT_GT(blocked, total / 10);
  EXPECT_LT(blocked, total * 9 / 10);
}

TEST(GridChecker, NearestFreeIsTheClosestFreeCentre) {
  std::mt19937 rng(11);
  for (int t = 0; t < 50; ++t) {
    Grid2D g = random_grid(rng, 30, 20, 0.85);
    GridChecker c(g, {});
    std::uniform_real_distribution<double> ux(g.origin_x - 1, g.max_x() + 1), uy(g.origin_y - 1, g.max_y() + 1);
    const Eigen::Vector2d p(ux(rng), uy(rng));
    double best = 1e18;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix)
        if (c.cell_free(ix, iy)) best = std::min(best, (Eigen::Vector2d(g.center_x(ix), g.center_y(iy)) - p).norm());
    const auto q = c.nearest_free(p);
    ASSERT_TRUE(q.has_value());
    EXPECT_TRUE(c.point_free(*q));
    if (!c.point_free(p)) EXPECT_NEAR((*q - p).norm(), best, 1e-9) << t;
    else EXPECT_EQ(*q, p);
  }
  Grid2D full(0, 0, 0.2, 10, 10, cell::kOccupied);
  EXPECT_FALSE(GridChecker(full, {}).nearest_free({1, 1}).has_value());
}

}  // namespace
}  // namespace detour
