// Mapper behaviour: projection of the band, frame validation, run-time band, growth, clearing.
#include "mapper/mapper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "components/core/config.hpp"
#include "mapper/synthetic_scene.hpp"

namespace detour::mapper {
namespace {

using synthetic::Box;
using synthetic::Camera;
using synthetic::Scene;

DepthFrame look_ahead(const Scene& s, const Eigen::Vector3d& p = {0.0, 0.0, 5.0}, double yaw = 0.0) {
  Camera cam;
  cam.width = 160;
  cam.height = 90;
  return synthetic::render(s, cam, p, forward_camera_orientation(yaw));
}

// Every cell of `a` reads the same in `b` at its centre (where b has no cell: unknown).
::testing::AssertionResult same_cells(const Grid2D& a, const Grid2D& b) {
  for (int iy = 0; iy < a.height; ++iy)
    for (int ix = 0; ix < a.width; ++ix) {
      const double x = a.center_x(ix), y = a.center_y(iy);
      const int va = a.at(ix, iy), vb = b.value_at(x, y, cell::kUnknown);
      if (va != vb) return ::testing::AssertionFailure() << "cell at " << x << ", " << y << ": " << va << " vs " << vb;
    }
  return ::testing::AssertionSuccess();
}

Scene wall_at_8m() {
  Scene s;
  s.boxes.push_back({{8.0, -3.0, 0.0}, {8.2, 3.0, 25.0}});
  return s;
}

TEST(MapperOptions, DefaultsAreValid) {
  MapperOptions o;
  EXPECT_NO_THROW(config::validate(o));
}

TEST(MapperOptions, ConfigFileHoldsTheDefaults) {
  const char* src = std::getenv("DETOUR_SOURCE_DIR");
  const std::string path = std::string(src ? src : ".") + "/config/mapper.yaml";
  auto doc = config::Document::load_file(path);
  MapperOptions from_file = config::load<MapperOptions>(doc, "mapper"), defaults;
  EXPECT_EQ(YAML::Dump(config::dump(from_file)), YAML::Dump(config::dump(defaults)));
}

TEST(MapperOptions, RejectsBadValues) {
  auto load = [](const std::string& yaml) {
    return config::load<MapperOptions>(config::Document::from_string(yaml), "mapper");
  };
  EXPECT_THROW(load("mapper: {d_corner_m: 2.0}"), config::Error);  // below d_safe
  EXPECT_THROW(load("mapper: {inflation: hexagon}"), config::Error);
  EXPECT_THROW(load("mapper: {band_min_z: 7.0}"), config::Error);  // above band_max_z
  EXPECT_THROW(load("mapper: {resolution: 0.1}"), config::Error);  // unknown key
  EXPECT_EQ(load("mapper: {unknown_as: occupied}").unknown_as, "occupied");
  MapperOptions bad;
  bad.rim_width_m = 5.0;
  EXPECT_THROW(Mapper m(bad), std::invalid_argument);
}

TEST(Mapper, WallAt8mLandsInTheProjectedMap) {
  Mapper m;
  ASSERT_TRUE(m.integrate(look_ahead(wall_at_8m())).accepted);
  const Grid2D& g = m.projected();
  for (double y = -2.5; y <= 2.5; y += 0.2) {
    EXPECT_EQ(g.value_at(8.1, y), cell::kOccupied) << "y " << y;
    EXPECT_EQ(g.value_at(7.9, y), cell::kFree) << "y " << y;    // in front of the wall: seen through
    EXPECT_EQ(g.value_at(8.3, y, cell::kUnknown), cell::kUnknown) << "y " << y;  // behind it: never seen
  }
  EXPECT_EQ(g.value_at(4.0, 0.0), cell::kFree);
  EXPECT_EQ(g.value_at(3.0, 8.0, cell::kUnknown), cell::kUnknown);  // outside the field of view
  EXPECT_EQ(g.value_at(-2.0, 0.0, cell::kUnknown), cell::kUnknown);  // behind the camera
  // Occupied cells are exactly the wall's column of cells.
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (g.at(ix, iy) == cell::kOccupied) {
        EXPECT_NEAR(g.center_x(ix), 8.1, 1e-9);
        EXPECT_LT(std::abs(g.center_y(iy)), 3.0);
      }
}

TEST(Mapper, ObstaclesOutsideTheBandAreIgnored) {
  Scene s;
  s.boxes.push_back({{5.0, -1.0, 0.0}, {6.0, 1.0, 2.5}});   // low wall below the band
  s.boxes.push_back({{5.0, 2.0, 7.0}, {6.0, 3.0, 9.0}});    // hanging block above it
  Mapper m;
  const IntegrateResult r = m.integrate(look_ahead(s));
  ASSERT_TRUE(r.accepted);
  EXPECT_GT(r.counts.out_of_band, 0);
  EXPECT_EQ(r.counts.in_band, 0);
  EXPECT_EQ(m.projected().value_at(5.5, 0.0), cell::kFree);  // rays over it cleared the band
  EXPECT_EQ(m.projected().value_at(5.5, 2.5), cell::kFree);
  for (int8_t c : m.projected().cells) EXPECT_NE(c, cell::kOccupied);
}

TEST(Mapper, RejectsMalformedFrames) {
  Mapper m;
  const DepthFrame good = look_ahead(wall_at_8m());
  auto rejected = [&](DepthFrame f, const std::string& expect) {
    const IntegrateResult r = m.integrate(f);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find(expect), std::string::npos) << r.reason;
  };
  DepthFrame f = good;
  f.depth_m.pop_back();  // truncated
  rejected(f, "values");
  f = good;
  f.width += 1;  // mis-sized
  rejected(f, "values");
  f = good;
  f.fx = 0;
  rejected(f, "focal");
  f = good;
  f.position.x() = std::nan("");
  rejected(f, "position");
  f = good;
  f.orientation.coeffs().setZero();
  rejected(f, "orientation");
  f = good;
  f.max_range = 0.1;
  rejected(f, "max_range");
  f = good;
  f.position.z() = 1e9;
  rejected(f, "position");
  EXPECT_EQ(m.projected().width, 0);  // nothing went in
  f = good;
  f.depth_m[5] = std::nanf("");
  f.depth_m[6] = -1.0f;
  const IntegrateResult r = m.integrate(f);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.counts.invalid, 2);
}

TEST(Mapper, MovedObstacleClearsWhenRaysPassItsOldCells) {
  Scene with;
  with.boxes.push_back(synthetic::pillar(7.0, 0.0));
  Scene without;
  Mapper m;
  for (int i = 0; i < 5; ++i) m.integrate(look_ahead(with));
  EXPECT_EQ(m.projected().value_at(6.1, 0.0), cell::kOccupied);
  int frames = 0;
  while (m.projected().value_at(6.1, 0.0) == cell::kOccupied && frames < 30) {
    m.integrate(look_ahead(without));
    ++frames;
  }
  // From the clamped maximum (0.97) one miss at a time (0.4) needs 9 frames to drop below 0.5.
  EXPECT_EQ(frames, 9);
  EXPECT_EQ(m.projected().value_at(6.1, 0.0), cell::kFree);
  EXPECT_EQ(m.projected().value_at(6.1, 0.4), cell::kFree);
}

TEST(Mapper, NoReturnClearsOnlyWhenAskedTo) {
  MapperOptions o;
  o.clear_no_return = false;
  Mapper m(o);
  m.integrate(look_ahead(Scene{{}, false}));
  EXPECT_EQ(m.projected().value_at(4.0, 0.0, cell::kUnknown), cell::kUnknown);
  Mapper m2;
  m2.integrate(look_ahead(Scene{{}, false}));
  EXPECT_EQ(m2.projected().value_at(4.0, 0.0), cell::kFree);
  EXPECT_EQ(m2.projected().value_at(9.5, 0.0), cell::kFree);
  EXPECT_EQ(m2.projected().value_at(10.5, 0.0, cell::kUnknown), cell::kUnknown);  // beyond max range
}

TEST(Mapper, BandChangesAtRunTime) {
  Scene s;
  s.boxes.push_back({{6.0, -1.0, 0.0}, {7.0, 1.0, 4.5}});  // top at 4.5 m
  Mapper m;
  m.integrate(look_ahead(s));
  EXPECT_EQ(m.projected().value_at(6.1, 0.0), cell::kOccupied);
  EXPECT_EQ(m.set_band(4.7, 7.0), "");
  EXPECT_NE(m.projected().value_at(6.1, 0.0), cell::kOccupied);
  EXPECT_EQ(m.band_min_z(), 4.7);
  EXPECT_EQ(m.set_band(3.5, 6.5), "");
  EXPECT_EQ(m.projected().value_at(6.1, 0.0), cell::kOccupied);
  EXPECT_NE(m.set_band(5.0, 4.0), "");
  EXPECT_NE(m.set_band(std::nan(""), 4.0), "");
  EXPECT_NE(m.set_band(0.0, 1e7), "");
  EXPECT_EQ(m.band_min_z(), 3.5);
}

// A survey at 20 m: the band follows the drone up, so a 40 m pillar is mapped there, and a 12 m
// block (lower than the band) is not an obstacle; a fixed band at 5 m sees neither at 20 m.
TEST(Mapper, BandFollowsTheAltitude) {
  Scene s;
  s.ground = false;
  s.boxes.push_back({{6.0, -1.0, 0.0}, {7.0, 1.0, 40.0}});   // tall pillar ahead
  s.boxes.push_back({{6.0, 2.0, 0.0}, {7.0, 3.5, 12.0}});    // low block beside it
  const Eigen::Vector3d at20(0.0, 0.0, 20.0);

  Mapper fixed([] {
    MapperOptions o;
    o.band_follow = "fixed";
    return o;
  }());
  EXPECT_FALSE(fixed.follow_altitude(20.0));
  ASSERT_TRUE(fixed.integrate(look_ahead(s, at20)).accepted);
  for (int8_t c : fixed.projected().cells) EXPECT_NE(c, cell::kOccupied);  // the paper's fixed band: blind

  Mapper m;  // band_follow: altitude (the default)
  EXPECT_TRUE(m.follow_altitude(20.0));
  EXPECT_DOUBLE_EQ(m.band_min_z(), 18.5);
  EXPECT_DOUBLE_EQ(m.band_max_z(), 21.5);
  EXPECT_FALSE(m.follow_altitude(20.3));  // within band_follow_step_m: no re-projection
  ASSERT_TRUE(m.integrate(look_ahead(s, at20)).accepted);
  EXPECT_EQ(m.projected().value_at(6.1, 0.0), cell::kOccupied);
  EXPECT_NE(m.projected().value_at(6.1, 2.8, cell::kUnknown), cell::kOccupied);  // 8 m below the band
  const Grid2D lm = m.local_map({0.0, 0.0}, {12.0, 0.0});
  EXPECT_EQ(lm.value_at(6.1, 0.0), cell::kOccupied);  // the face seen
  EXPECT_EQ(lm.value_at(4.0, 0.0), cell::kSafety);
  EXPECT_EQ(lm.value_at(2.0, 0.0), cell::kFree);  // the way ahead is free up to the pillar's zone

  // Climbing to 40 m: the 40 m pillar's top is inside the new band only partly; at 45 m it is below.
  EXPECT_TRUE(m.follow_altitude(45.0));
  EXPECT_DOUBLE_EQ(m.band_min_z(), 43.5);
  ASSERT_TRUE(m.integrate(look_ahead(s, {0.0, 0.0, 45.0})).accepted);
  for (int8_t c : m.projected().cells) EXPECT_NE(c, cell::kOccupied);  // lower than the band: no block

  // A band set from outside (MAPPER_CONFIG) stays.
  EXPECT_EQ(m.fix_band(3.5, 6.5), "");
  EXPECT_FALSE(m.follow_altitude(20.0));
  EXPECT_DOUBLE_EQ(m.band_min_z(), 3.5);
}

TEST(Mapper, WholeMapCoversEverythingSeen) {
  Mapper m;
  m.follow_altitude(5.0);
  ASSERT_TRUE(m.integrate(look_ahead(wall_at_8m())).accepted);
  const Grid2D& p = m.projected();
  const Grid2D crop = m.local_map({0.0, 0.0}, {1.0, 0.0});
  const Grid2D all = m.whole_map({0.0, 0.0}, {1.0, 0.0});
  EXPECT_LT(crop.max_x(), 8.0);  // the wall lies outside the crop ...
  EXPECT_GE(all.max_x(), p.max_x());
  EXPECT_LE(all.origin_x, p.origin_x);
  EXPECT_EQ(all.value_at(8.1, 0.0), cell::kOccupied);  // ... and inside the whole map, inflated
  EXPECT_EQ(all.value_at(7.0, 0.0), cell::kSafety);
}

TEST(Mapper, IncrementalProjectionEqualsARewalk) {
  Mapper m;
  const Scene s = synthetic::pillars_and_wall();
  for (int i = 0; i < 6; ++i) m.integrate(look_ahead(s, {0.4 * i, 0.3 * std::sin(i), 5.0 + 0.1 * i}, 0.2 * std::sin(i)));
  const Grid2D incremental = m.projected();
  m.rebuild_projection();
  const Grid2D& rewalk = m.projected();
  ASSERT_TRUE(same_cells(incremental, rewalk));
  EXPECT_GT(std::count_if(incremental.cells.begin(), incremental.cells.end(), [](int8_t v) { return v != cell::kUnknown; }),
            1000);
}

TEST(Mapper, RestoredFromItsProjectionARespawnedMapperHasTheSameMapAndLocalMap) {
  Mapper first;
  const Scene s = synthetic::pillars_and_wall();
  for (int i = 0; i < 6; ++i) first.integrate(look_ahead(s, {0.4 * i, 0.3 * std::sin(i), 5.0}, 0.2 * std::sin(i)));
  const Grid2D before = first.projected();
  Mapper successor;
  ASSERT_EQ(successor.restore(before), "");
  const Grid2D& after = successor.projected();
  ASSERT_TRUE(same_cells(before, after));
  EXPECT_GT(std::count(before.cells.begin(), before.cells.end(), cell::kOccupied), 50);
  const Eigen::Vector2d drone(2.0, 0.0), target(14.0, 0.0);
  EXPECT_EQ(first.local_map(drone, target).cells, successor.local_map(drone, target).cells);
  // Seen once: frames that see the space free clear a restored obstacle that is gone (the pillar
  // at 8 m straight ahead, within the camera's view at every band height).
  Mapper gone;
  ASSERT_EQ(gone.restore(before), "");
  auto pillar_cells = [](const Grid2D& g) {
    int n = 0;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix)
        n += g.at(ix, iy) == cell::kOccupied && std::abs(g.center_x(ix) - 8.0) < 1.0 && std::abs(g.center_y(iy)) < 1.0;
    return n;
  };
  EXPECT_GT(pillar_cells(gone.projected()), 5);
  for (int i = 0; i < 3; ++i) gone.integrate(look_ahead(Scene{}));
  EXPECT_EQ(pillar_cells(gone.projected()), 0);
  // A grid of another resolution or off the voxel grid is refused, the map unchanged.
  Grid2D coarse(0.0, 0.0, 0.5, 10, 10, cell::kOccupied);
  EXPECT_NE(successor.restore(coarse).find("resolution"), std::string::npos);
  Grid2D shifted(0.05, 0.0, 0.2, 10, 10, cell::kOccupied);
  EXPECT_NE(successor.restore(shifted).find("voxel grid"), std::string::npos);
  EXPECT_EQ(successor.projected().cells, after.cells);
}

TEST(Mapper, MemoryGrowsWithTheMapAndClearForgets) {
  Mapper m;
  const std::size_t empty = m.memory_bytes();
  m.integrate(look_ahead(synthetic::pillars_and_wall()));
  const std::size_t one = m.memory_bytes();
  EXPECT_GT(one, empty);
  m.integrate(look_ahead(synthetic::pillars_and_wall(), {0, 0, 5}, 1.5));
  EXPECT_GT(m.memory_bytes(), one);
  m.clear();
  EXPECT_EQ(m.projected().width, 0);
  EXPECT_EQ(m.tree().size(), 0u);
}

TEST(Mapper, MaximizeMapGrowsUntilTheCapAndResets) {
  Mapper m;
  EXPECT_DOUBLE_EQ(m.d_corner(), 6.0);
  const Eigen::Vector2d drone(0, 0), target(10, 0);
  const Grid2D base = m.local_map(drone, target);
  for (int i = 1; i <= 4; ++i) {
    EXPECT_TRUE(m.maximize_map());
    EXPECT_DOUBLE_EQ(m.d_corner(), 6.0 + 6.0 * i);
  }
  EXPECT_FALSE(m.maximize_map());
  EXPECT_DOUBLE_EQ(m.d_corner(), 30.0);
  const Grid2D grown = m.local_map(drone, target + Eigen::Vector2d(0.3, 0.0));  // within tolerance
  EXPECT_DOUBLE_EQ(m.d_corner(), 30.0);
  EXPECT_NEAR(grown.width * grown.resolution, base.width * base.resolution + 2 * 24.0 + 0.3, 0.41);
  m.local_map(drone, target + Eigen::Vector2d(5.0, 0.0));  // a new target
  EXPECT_DOUBLE_EQ(m.d_corner(), 6.0);
  m.maximize_map();
  m.reset_growth();
  EXPECT_DOUBLE_EQ(m.d_corner(), 6.0);
}

TEST(Mapper, LocalMapInflatesTheWall) {
  Mapper m;
  m.integrate(look_ahead(wall_at_8m()));
  const Grid2D lm = m.local_map({0.0, 0.0}, {4.0, 0.0});
  // Box x from -6 to 10, y from -6 to 6 (cells aligned with the projected map).
  EXPECT_NEAR(lm.origin_x, -6.0, 1e-9);
  EXPECT_NEAR(lm.max_x(), 10.2, 1e-9);
  EXPECT_EQ(lm.value_at(8.1, 0.0), cell::kOccupied);
  EXPECT_EQ(lm.value_at(6.1, 0.0), cell::kSafety);    // 2.0 m in front
  EXPECT_EQ(lm.value_at(5.9, 0.0), cell::kOuterRim);  // 2.2 m
  EXPECT_EQ(lm.value_at(5.1, 0.0), cell::kOuterRim);  // 3.0 m
  EXPECT_EQ(lm.value_at(4.9, 0.0), cell::kFree);      // 3.2 m
  EXPECT_EQ(lm.value_at(-3.0, 0.0), cell::kFree);     // unknown shown as free by default
}

}  // namespace
}  // namespace detour::mapper
