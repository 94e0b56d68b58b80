// Seeded, reproducible world generator (detour-worlds, tools/worlds): forests, walls with doors, rotated
// buildings, U-traps, thin poles, mixed heights and survey fields, each written as a complete scenario YAML
// plus a PNG, and each checked to have a collision-free route with d_safe (shortest_safe_route).
#pragma once

#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/core/mission.hpp"
#include "sim/world.hpp"
#include "supervisor/safe_route.hpp"

namespace detour::supervisor {

struct WorldGenOptions {
  std::string kind = "forest";   // forest | walls | buildings | utrap | poles | mixed | field
  int seed = 1;
  std::string mission = "";      // line | survey; "" = the kind's default (field: survey, others: line)
  double altitude_m = 0.0;       // flight altitude; 0 = the kind's default (line 5 m, survey 20 m)
  double speed_mps = 4.0;        // cruise speed written into the mission
  double d_safe_m = 3.0;         // the route check's safety distance (mapper.d_safe_m)
  double length_m = 50.0;        // line missions: start (0,0) -> goal (length_m, 0)
  int max_attempts = 20;         // sub-seeds tried before giving up
  double spread_m = 12.0;        // obstacles lie within this of the line (|y|), or inside the survey field
  double extra_height_min_m = 3.0;   // tall obstacles: altitude + [min, max]
  double extra_height_max_m = 15.0;
  // forest, mixed
  double density = 1.0;          // pillars per 100 m² of the obstacle area
  double radius_min_m = 0.5;     // pillar radius range
  double radius_max_m = 1.2;
  double min_gap_m = 7.0;        // least surface gap between pillars or poles (passages of 7-9 m occur)
  double low_fraction = 0.33;    // mixed: share of the obstacles lower than altitude - 2 m
  // walls
  int walls = 2;                 // walls across the line
  int doors = 1;                 // doors per wall
  double door_width_m = 8.0;     // > 2 d_safe + 1 m, or no route exists
  double wall_yaw_max_deg = 15.0;  // walls are turned by up to this from across the line
  // buildings
  int buildings = 4;             // boxes and L-shapes
  double building_min_m = 4.0;   // footprint side range
  double building_max_m = 12.0;
  double l_fraction = 0.5;       // share of L-shapes
  // utrap
  double trap_width_m = 16.0;    // between the U's arms
  double trap_depth_m = 12.0;    // arm length
  int dead_ends = 2;             // small cul-de-sacs beside the U, open toward the start
  // poles
  int poles = 30;
  double pole_radius_min_m = 0.1;
  double pole_radius_max_m = 0.3;
  // field
  double field_length_m = 40.0;  // survey polygon along x
  double field_width_m = 30.0;   // and along y
  int field_tall = 5;            // tall obstacles on the stripes
  int field_low = 4;             // low ones (below altitude - 2 m)

  template <class V>
  void visit(V& v) {
    v.choice("kind", kind, {"forest", "walls", "buildings", "utrap", "poles", "mixed", "field"}, "world kind");
    v.param("seed", seed, 0, 1000000000, "", "seed: with kind and the options, fixes the world");
    v.choice("mission", mission, {"", "line", "survey"}, "mission flown; empty: the kind's default");
    v.param("altitude_m", altitude_m, 0.0, 200.0, "m", "flight altitude; 0: line 5 m, survey 20 m");
    v.param("speed_mps", speed_mps, 0.5, 20.0, "m/s", "cruise speed of the mission");
    v.param("d_safe_m", d_safe_m, 0.5, 20.0, "m", "safety distance of the route check (mapper.d_safe_m)");
    v.param("length_m", length_m, 20.0, 500.0, "m", "line mission length along +x");
    v.param("max_attempts", max_attempts, 1, 1000, "", "generations tried until the route check passes");
    v.param("spread_m", spread_m, 2.0, 100.0, "m", "obstacles within this of the line");
    v.param("extra_height_min_m", extra_height_min_m, 3.0, 100.0, "m", "tall obstacles: altitude + at least this");
    v.param("extra_height_max_m", extra_height_max_m, 3.0, 100.0, "m", "tall obstacles: altitude + at most this");
    v.param("density", density, 0.01, 10.0, "1/100 m²", "forest, mixed: pillars per 100 m²");
    v.param("radius_min_m", radius_min_m, 0.05, 10.0, "m", "forest, mixed: least pillar radius");
    v.param("radius_max_m", radius_max_m, 0.05, 10.0, "m", "forest, mixed: largest pillar radius");
    v.param("min_gap_m", min_gap_m, 0.0, 100.0, "m", "forest, mixed, poles: least surface gap between pillars");
    v.param("low_fraction", low_fraction, 0.0, 1.0, "", "mixed: share of low obstacles");
    v.param("walls", walls, 1, 10, "", "walls: walls across the line");
    v.param("doors", doors, 1, 5, "", "walls: doors per wall");
    v.param("door_width_m", door_width_m, 0.5, 50.0, "m", "walls: door width");
    v.param("wall_yaw_max_deg", wall_yaw_max_deg, 0.0, 60.0, "deg", "walls: largest turn from across the line");
    v.param("buildings", buildings, 1, 20, "", "buildings: boxes and L-shapes");
    v.param("building_min_m", building_min_m, 1.0, 50.0, "m", "buildings: least footprint side");
    v.param("building_max_m", building_max_m, 1.0, 50.0, "m", "buildings: largest footprint side");
    v.param("l_fraction", l_fraction, 0.0, 1.0, "", "buildings: share of L-shapes");
    v.param("trap_width_m", trap_width_m, 4.0, 60.0, "m", "utrap: width between the arms");
    v.param("trap_depth_m", trap_depth_m, 2.0, 60.0, "m", "utrap: arm length");
    v.param("dead_ends", dead_ends, 0, 6, "", "utrap: cul-de-sacs beside the U");
    v.param("poles", poles, 1, 200, "", "poles: number of thin poles");
    v.param("pole_radius_min_m", pole_radius_min_m, 0.1, 0.3, "m", "poles: least radius");
    v.param("pole_radius_max_m", pole_radius_max_m, 0.1, 0.3, "m", "poles: largest radius");
    v.param("field_length_m", field_length_m, 10.0, 500.0, "m", "field: survey polygon along x");
    v.param("field_width_m", field_width_m, 10.0, 500.0, "m", "field: survey polygon along y");
    v.param("field_tall", field_tall, 0, 50, "", "field: tall obstacles on the stripes");
    v.param("field_low", field_low, 0, 50, "", "field: low obstacles");
  }
  std::string check() const;
};

struct GeneratedWorld {
  std::string name;              // e.g. "forest-s3-line-a5"
  sim::WorldSpec world;
  MissionSpec mission;           // the mission flown over it (line: waypoints + photo_spacing_m 5; survey: polygon, altitude, camera)
  SafeRoute route;               // the accepted route check (found == true)
  int attempts = 1;              // generations tried until the route check passed
  WorldGenOptions options;       // what produced it (resolved: mission and altitude filled in)
};

// The kinds, in --list order, and a line describing each.
const std::vector<std::string>& world_kinds();
const std::string& world_kind_description(const std::string& kind);

// Throws config::Error when the options are invalid or no world in max_attempts has a safe route.
GeneratedWorld generate_world(const WorldGenOptions& o);

// The detour-worlds command line that reproduces g (non-default knobs as --set).
std::string generator_command(const GeneratedWorld& g);

// Writes DIR/<name>.yaml (a complete scenario: `include:` of the defaults in config/ with paths relative to the
// written file or absolute, `name:`, `world:` and `mission:` sections, and a comment header saying the generator
// command that reproduces it) and DIR/<name>.png (obstacles, their d_safe zone, the mission, the safe route).
// Returns the yaml path.
std::string write_generated(const GeneratedWorld& g, const std::string& dir, const std::string& config_dir);

}  // namespace detour::supervisor
