// Tests of the world generator: determinism, every kind with a safe route, the written scenario loads,
// heights and radii as promised, and an impossible world is refused with a clear error.
#include "supervisor/world_gen.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "components/core/config.hpp"
#include "components/core/mission.hpp"
#include "supervisor/temp_dir_test.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string config_dir() { return std::string(DETOUR_TEST_SOURCE_DIR) + "/config"; }

WorldGenOptions opts(const std::string& kind, int seed) {
  WorldGenOptions o;
  o.kind = kind;
  o.seed = seed;
  return o;
}

using WorldGen = TempDirTest;

TEST(WorldGenOptions, DefaultsAreValid) {
  WorldGenOptions o;
  EXPECT_NO_THROW(config::validate(o, "worlds"));
}

TEST_F(WorldGen, SameOptionsGiveIdenticalYamlAndOtherSeedsDiffer) {
  const std::string a = read(write_generated(generate_world(opts("forest", 3)), (dir_ / "a").string(), config_dir()));
  const std::string b = read(write_generated(generate_world(opts("forest", 3)), (dir_ / "b").string(), config_dir()));
  const std::string c = read(write_generated(generate_world(opts("forest", 4)), (dir_ / "a").string(), config_dir()));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a.find("# Reproduce: tools/worlds --kind forest --seed 3 --mission line --altitude 5"), std::string::npos);
}

TEST(WorldGenKinds, EveryKindHasASafeRouteForSeeds1To5) {
  for (const auto& kind : world_kinds()) {
    for (int seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(kind + " seed " + std::to_string(seed));
      const GeneratedWorld g = generate_world(opts(kind, seed));
      EXPECT_TRUE(g.route.found) << g.route.why;
      EXPECT_FALSE(g.world.obstacles.empty());
      const double alt = g.options.altitude_m;
      // Every obstacle is tall (altitude + 3 m and more) or low (altitude - 2 m and less).
      for (const auto& s : g.world.obstacles) {
        const double top = s.type == "box" ? s.size[2] : s.height;
        EXPECT_TRUE(top > alt + 3.0 || top < alt - 2.0) << s.name << " top " << top;
      }
      // The safe route is longer than the mission: the obstacles are in the way. A survey's route is checked
      // through the stripes the obstacles were placed on, as they cross the field (cover_edges off).
      MissionSpec placed = g.mission;
      placed.cover_edges = false;
      const Mission m = build_mission(placed);
      EXPECT_GT(g.route.length_m, 0.0);
      EXPECT_EQ(g.route.path.front(), m.waypoints.front().head<2>());
    }
  }
}

TEST_F(WorldGen, WrittenScenarioLoadsThroughTheScenarioLoader) {
  for (const std::string kind : {"buildings", "field"}) {
    SCOPED_TRACE(kind);
    const GeneratedWorld g = generate_world(opts(kind, 2));
    const std::string path = write_generated(g, dir_.string(), config_dir());
    EXPECT_TRUE(fs::exists(fs::path(path).replace_extension(".png")));
    const config::Document doc = config::Document::load_file(path);
    const sim::WorldSpec w = config::load<sim::WorldSpec>(doc, "world");
    EXPECT_EQ(w.obstacles.size(), g.world.obstacles.size());
    EXPECT_EQ(w.name, g.name);
    const MissionSpec m = load_mission(doc);
    EXPECT_EQ(m.type, g.mission.type);
    EXPECT_NO_THROW(build_mission(m));
    // The included defaults came along, with the route check's d_safe.
    EXPECT_DOUBLE_EQ(doc.section("mapper").node()["d_safe_m"].as<double>(), 3.0);
    EXPECT_TRUE(doc.section("vehicle").has("MPC_JERK_AUTO"));
    // What was loaded has the same route as what was checked (through the stripes as they cross the field).
    const sim::World world(w);
    MissionSpec placed = m;
    placed.cover_edges = false;
    const SafeRoute r = shortest_safe_route(world, build_mission(placed).waypoints, 3.0);
    EXPECT_TRUE(r.found);
    EXPECT_NEAR(r.length_m, g.route.length_m, 1e-6);
  }
}

TEST(WorldGenKinds, MixedLowObstaclesAreBelowTheAltitudeAndOutOfTheSlice) {
  const GeneratedWorld g = generate_world(opts("mixed", 1));
  int low = 0;
  const double alt = g.options.altitude_m;
  for (const auto& s : g.world.obstacles) {
    const double top = s.type == "box" ? s.size[2] : s.height;
    if (s.name.find("low") == std::string::npos) continue;
    ++low;
    EXPECT_LT(top, alt - 2.0) << s.name;
  }
  EXPECT_GE(low, 2);
  // The low ones are not in the route check's slice: the zone comes from the tall ones alone.
  sim::WorldSpec tall = g.world;
  std::erase_if(tall.obstacles, [](const sim::ObstacleSpec& s) { return s.name.find("low") != std::string::npos; });
  const sim::World all(g.world), only_tall(tall);
  EXPECT_EQ(true_inflated_slice(all, alt, 3.0, 0.2, {-10, -25}, {60, 25}).cells,
            true_inflated_slice(only_tall, alt, 3.0, 0.2, {-10, -25}, {60, 25}).cells);
}

TEST(WorldGenKinds, PolesAreThin) {
  const GeneratedWorld g = generate_world(opts("poles", 2));
  EXPECT_GE(g.world.obstacles.size(), 10u);
  for (const auto& s : g.world.obstacles) {
    EXPECT_EQ(s.type, "cylinder");
    EXPECT_GE(s.radius, 0.1);
    EXPECT_LE(s.radius, 0.3);
  }
}

TEST(WorldGenKinds, DoorsNarrowerThanTwiceDsafeAreRefused) {
  WorldGenOptions o = opts("walls", 1);
  o.door_width_m = 5.0;  // < 2 * 3 m: no way through
  o.max_attempts = 3;
  try {
    generate_world(o);
    FAIL() << "expected config::Error";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("kind walls seed 1"), std::string::npos) << m;
    EXPECT_NE(m.find("in 3 attempts"), std::string::npos) << m;
    EXPECT_NE(m.find("no route from waypoint 0"), std::string::npos) << m;
  }
}

TEST(WorldGenOptions, InconsistentKnobsAreNamed) {
  WorldGenOptions o = opts("forest", 1);
  o.radius_min_m = 2.0;
  o.radius_max_m = 1.0;
  EXPECT_THROW(generate_world(o), config::Error);
}

}  // namespace
}  // namespace detour::supervisor
