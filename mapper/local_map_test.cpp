// Local map crop and inflation on hand-made projected maps.
#include "mapper/local_map.hpp"

#include <gtest/gtest.h>

namespace detour::mapper {
namespace {

// A 20 × 20 m known-free projected map at 0.2 m with one occupied cell at (10.1, 10.1).
Grid2D one_obstacle() {
  Grid2D g(0.0, 0.0, 0.2, 100, 100, cell::kFree);
  g.at(50, 50) = cell::kOccupied;
  return g;
}

int8_t at_offset(const Grid2D& lm, int dx, int dy) { return lm.value_at(10.1 + 0.2 * dx, 10.1 + 0.2 * dy, 99); }

TEST(LocalMap, SquareInflationAndRim) {
  LocalMapParams p;  // d_safe 3 m = 15 cells, rim 1 m = 5 cells
  const Grid2D lm = make_local_map(one_obstacle(), {7.0, 10.0}, {13.0, 10.0}, 6.0, p);
  EXPECT_EQ(at_offset(lm, 0, 0), cell::kOccupied);
  EXPECT_EQ(at_offset(lm, 1, 0), cell::kSafety);
  EXPECT_EQ(at_offset(lm, 10, 0), cell::kSafety);   // 2.0 m
  EXPECT_EQ(at_offset(lm, 11, 0), cell::kOuterRim);  // 2.2 m
  EXPECT_EQ(at_offset(lm, 15, 0), cell::kOuterRim);  // 3.0 m
  EXPECT_EQ(at_offset(lm, 16, 0), cell::kFree);
  EXPECT_EQ(at_offset(lm, 15, 15), cell::kOuterRim);  // square: the corner is inside
  EXPECT_EQ(at_offset(lm, -10, 10), cell::kSafety);
  EXPECT_EQ(at_offset(lm, 16, 16), cell::kFree);
}

TEST(LocalMap, RimWidthIsConfigurable) {
  LocalMapParams p;
  p.rim_width_m = 0.0;  // no rim: the whole band is safety zone
  Grid2D lm = make_local_map(one_obstacle(), {7.0, 10.0}, {13.0, 10.0}, 6.0, p);
  EXPECT_EQ(at_offset(lm, 15, 0), cell::kSafety);
  EXPECT_EQ(at_offset(lm, 16, 0), cell::kFree);
  p.rim_width_m = 3.0;  // all rim
  lm = make_local_map(one_obstacle(), {7.0, 10.0}, {13.0, 10.0}, 6.0, p);
  EXPECT_EQ(at_offset(lm, 1, 0), cell::kOuterRim);
  EXPECT_EQ(at_offset(lm, 15, 0), cell::kOuterRim);
  p.d_safe_m = 1.0;
  p.rim_width_m = 0.4;  // 5 cells of inflation, the outer 2 rim
  lm = make_local_map(one_obstacle(), {7.0, 10.0}, {13.0, 10.0}, 6.0, p);
  EXPECT_EQ(at_offset(lm, 3, 0), cell::kSafety);
  EXPECT_EQ(at_offset(lm, 4, 0), cell::kOuterRim);
  EXPECT_EQ(at_offset(lm, 5, -5), cell::kOuterRim);
  EXPECT_EQ(at_offset(lm, 6, 0), cell::kFree);
}

TEST(LocalMap, RoundInflation) {
  LocalMapParams p;
  p.round = true;
  const Grid2D lm = make_local_map(one_obstacle(), {7.0, 10.0}, {13.0, 10.0}, 6.0, p);
  EXPECT_EQ(at_offset(lm, 10, 0), cell::kSafety);
  EXPECT_EQ(at_offset(lm, 0, -15), cell::kOuterRim);
  EXPECT_EQ(at_offset(lm, 0, 16), cell::kFree);
  EXPECT_EQ(at_offset(lm, 7, 7), cell::kSafety);     // 9.9 cells
  EXPECT_EQ(at_offset(lm, 8, 8), cell::kOuterRim);   // 11.3 cells
  EXPECT_EQ(at_offset(lm, 11, 11), cell::kFree);     // 15.6 cells
  EXPECT_EQ(at_offset(lm, 9, 12), cell::kOuterRim);  // exactly 15 cells
}

TEST(LocalMap, CropFollowsDroneTargetAndCorner) {
  LocalMapParams p;
  const Grid2D lm = make_local_map(one_obstacle(), {2.0, 3.0}, {8.0, 5.0}, 6.0, p);
  EXPECT_NEAR(lm.origin_x, -4.0, 1e-9);
  EXPECT_NEAR(lm.origin_y, -3.0, 1e-9);
  EXPECT_EQ(lm.width, 91);  // -4.0 .. 14.2
  EXPECT_EQ(lm.height, 71);  // -3.0 .. 11.2
  EXPECT_EQ(lm.value_at(-3.0, 0.0), cell::kFree);  // outside the projected map: unknown, shown free
}

TEST(LocalMap, ObstacleJustOutsideTheCropStillInflates) {
  LocalMapParams p;
  // Crop ends at x = 9.0 (cells up to 8.8–9.0); the obstacle at 10.1 is 1.2 m beyond.
  const Grid2D lm = make_local_map(one_obstacle(), {0.0, 10.0}, {3.0, 10.0}, 6.0, p);
  EXPECT_EQ(lm.value_at(8.9, 10.1), cell::kSafety);
  EXPECT_EQ(lm.value_at(7.3, 10.1), cell::kOuterRim);
}

TEST(LocalMap, UnknownCells) {
  Grid2D g(0.0, 0.0, 0.2, 100, 100, cell::kUnknown);
  for (int x = 0; x < 50; ++x)
    for (int y = 0; y < 100; ++y) g.at(x, y) = cell::kFree;  // left half seen
  LocalMapParams p;
  p.unknown = LocalMapParams::Unknown::kUnknown;
  Grid2D lm = make_local_map(g, {5.0, 10.0}, {6.0, 10.0}, 6.0, p);
  EXPECT_EQ(lm.value_at(5.0, 10.0), cell::kFree);
  EXPECT_EQ(lm.value_at(10.5, 10.0), cell::kUnknown);
  p.unknown = LocalMapParams::Unknown::kFree;
  lm = make_local_map(g, {5.0, 10.0}, {6.0, 10.0}, 6.0, p);
  EXPECT_EQ(lm.value_at(10.5, 10.0), cell::kFree);
  p.unknown = LocalMapParams::Unknown::kOccupied;
  lm = make_local_map(g, {5.0, 10.0}, {6.0, 10.0}, 6.0, p);
  EXPECT_EQ(lm.value_at(10.5, 10.0), cell::kOccupied);
  EXPECT_EQ(lm.value_at(8.5, 10.0), cell::kSafety);    // 1.6 m from the unknown edge at 10.0
  EXPECT_EQ(lm.value_at(7.3, 10.0), cell::kOuterRim);  // 2.8 m
  EXPECT_EQ(lm.value_at(6.5, 10.0), cell::kFree);
}

}  // namespace
}  // namespace detour::mapper
