// The world generator (see world_gen.hpp). Each kind places primitives with one seeded RNG; every value is
// rounded to the precision it is written with before the route check, so the YAML is exactly what was checked.
#include "supervisor/world_gen.hpp"

#include <unistd.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "planner/path_check.hpp"
#include "supervisor/plots.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kWallThicknessM = 0.3;
constexpr double kLowMarginM = 2.0;        // low obstacles end at least this below the flight altitude
constexpr double kEndClearanceM = 1.0;     // start, goal, polygon corners: d_safe + this from every obstacle
constexpr double kChallengeM = 0.5;        // the safe route must be at least this longer than the mission

const std::vector<std::pair<std::string, std::string>>& kind_table() {
  static const std::vector<std::pair<std::string, std::string>> k = {
      {"forest", "round pillars (cylinders, radius_min_m-radius_max_m) at `density`, min_gap_m apart, some on the line"},
      {"walls", "long thin walls across the line (turned up to wall_yaw_max_deg), each with `doors` doors of door_width_m"},
      {"buildings", "rotated boxes and L-shapes (two boxes) at any yaw, some on the line"},
      {"utrap", "a U opening toward the start around the line, plus dead-end cul-de-sacs beside it"},
      {"poles", "many thin poles (cylinders r 0.1-0.3 m), some on the line"},
      {"mixed", "like forest, with low_fraction of the obstacles (cylinders and boxes) lower than altitude - 2 m"},
      {"field", "a survey polygon (field_length_m x field_width_m) with tall obstacles on the stripes and low ones"},
  };
  return k;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
double round_to(double v, double step) { return std::round(v / step) * step; }
double r3(double v) { return round_to(v, 1e-3) + 0.0; }  // + 0.0: no "-0.000"

// FNV-1a: a hash of the kind that is the same on every platform (std::hash is not).
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// mt19937_64 with our own conversions: std's distributions differ between standard libraries.
class Rng {
 public:
  Rng(const std::string& kind, int seed, int attempt)
      : g_(fnv1a(kind) ^ (static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ULL) ^
           (static_cast<uint64_t>(attempt) * 0xBF58476D1CE4E5B9ULL)) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(g_() % static_cast<uint64_t>(hi - lo + 1)); }

 private:
  std::mt19937_64 g_;
};

WorldGenOptions resolved(const WorldGenOptions& in) {
  WorldGenOptions o = in;
  if (o.mission.empty()) o.mission = o.kind == "field" ? "survey" : "line";
  if (o.altitude_m <= 0.0) o.altitude_m = o.mission == "survey" ? 20.0 : 5.0;
  return o;
}

MissionSpec make_mission(const WorldGenOptions& o) {
  MissionSpec m;
  m.cruise_speed = o.speed_mps;
  if (o.mission == "line") {
    m.type = "waypoints";
    m.waypoints = {{0.0, 0.0, o.altitude_m}, {o.length_m, 0.0, o.altitude_m}};
    m.photo_spacing_m = 5.0;
  } else {
    m.type = "survey";
    m.waypoints.clear();
    m.altitude = o.altitude_m;
    m.polygon = {{0.0, 0.0}, {o.field_length_m, 0.0}, {o.field_length_m, o.field_width_m}, {0.0, o.field_width_m}};
  }
  return m;
}

// The mission the obstacles are placed on and the route is checked through: a survey's stripes as they
// cross the polygon (cover_edges off), so that extending the flown stripes past the field leaves every
// generated world as it was.
MissionSpec placement_mission(MissionSpec m) {
  m.cover_edges = false;
  return m;
}

// One generation attempt: the obstacle area (the line's corridor or the survey field), the mission's stripes
// to put obstacles on, and the points that must stay clear.
class Builder {
 public:
  Builder(const WorldGenOptions& o, const MissionSpec& mission, int attempt)
      : o_(o), rng_(o.kind, o.seed, attempt), alt_(o.altitude_m) {
    const Mission m = build_mission(placement_mission(mission));
    if (mission.type == "waypoints") {
      x0_ = 0.0, x1_ = o.length_m, yc_ = 0.0, spread_ = o.spread_m;
      for (std::size_t i = 1; i < m.waypoints.size(); ++i) legs_.push_back({m.waypoints[i - 1].head<2>(), m.waypoints[i].head<2>()});
      keep_clear_ = {m.waypoints.front().head<2>(), m.waypoints.back().head<2>()};
    } else {
      x0_ = 0.0, x1_ = o.field_length_m, yc_ = 0.5 * o.field_width_m, spread_ = 0.5 * o.field_width_m;
      for (std::size_t i = 1; i < m.waypoints.size(); i += 2) legs_.push_back({m.waypoints[i - 1].head<2>(), m.waypoints[i].head<2>()});
      // The corners and every stripe end: no waypoint of the survey falls inside a zone.
      keep_clear_ = mission.polygon;
      for (const auto& p : m.waypoints) keep_clear_.push_back(p.head<2>());
    }
  }

  std::vector<sim::ObstacleSpec> build() {
    const std::string& k = o_.kind;
    if (k == "forest") pillars(count_for_density(), 0.0, "pillar");
    else if (k == "mixed") pillars(count_for_density(), o_.low_fraction, "pillar");
    else if (k == "poles") poles();
    else if (k == "walls") walls();
    else if (k == "buildings") buildings();
    else if (k == "utrap") utrap();
    else field();
    return obs_;
  }

 private:
  struct Disc {
    Eigen::Vector2d c;
    double r;
  };

  double tall_height() { return r3(alt_ + rng_.uniform(o_.extra_height_min_m + 0.1, o_.extra_height_max_m + 0.1)); }
  double low_height() {
    const double top = alt_ - kLowMarginM - 0.1;
    return r3(rng_.uniform(std::max(0.5, 0.3 * top), top));
  }
  int count_for_density() const { return std::max(1, static_cast<int>(std::lround(o_.density * (x1_ - x0_) * 2 * spread_ / 100.0))); }

  // A point on the mission's lines (the survey's stripes), `jitter` across.
  Eigen::Vector2d on_route(double jitter) {
    const auto& [a, b] = legs_[rng_.integer(0, static_cast<int>(legs_.size()) - 1)];
    const Eigen::Vector2d d = (b - a).normalized();
    return a + (b - a) * rng_.uniform(0.15, 0.85) + Eigen::Vector2d(-d.y(), d.x()) * rng_.uniform(-jitter, jitter);
  }
  Eigen::Vector2d in_area(double frac) {
    return {rng_.uniform(x0_, x1_), yc_ + rng_.uniform(-frac * spread_, frac * spread_)};
  }

  // Footprint rule: at least min_gap_m (surface) from the footprints placed so far.
  bool gap_ok(const Disc& d) const {
    for (const Disc& e : discs_)
      if ((d.c - e.c).norm() - d.r - e.r < o_.min_gap_m) return false;
    return true;
  }
  // Start, goal and polygon corners keep d_safe + 1 m from every part (its own cross-section).
  bool ends_clear(const std::vector<sim::ObstacleSpec>& parts) const {
    for (const auto& s : parts) {
      const sim::Obstacle ob = sim::make_obstacle(s, 0);
      for (const auto& p : keep_clear_)
        if (ob.signed_distance_2d(Eigen::Vector3d(p.x(), p.y(), ob.center.z())) <= o_.d_safe_m + kEndClearanceM)
          return false;
    }
    return true;
  }
  // Adds the parts when they keep the ends clear (and, for a footprint, the gap); false otherwise.
  bool add(const std::vector<sim::ObstacleSpec>& parts, const Disc* footprint = nullptr) {
    if (footprint && !gap_ok(*footprint)) return false;
    if (!ends_clear(parts)) return false;
    obs_.insert(obs_.end(), parts.begin(), parts.end());
    if (footprint) discs_.push_back(*footprint);
    return true;
  }

  sim::ObstacleSpec cylinder(const std::string& name, const Eigen::Vector2d& c, double r, double h) {
    sim::ObstacleSpec s;
    s.type = "cylinder";
    s.name = name;
    s.center = {r3(c.x()), r3(c.y())};
    s.radius = r3(r);
    s.height = h;
    return s;
  }
  sim::ObstacleSpec box(const std::string& name, const Eigen::Vector2d& c, double sx, double sy, double h, double yaw_deg) {
    sim::ObstacleSpec s;
    s.type = "box";
    s.name = name;
    s.center = {r3(c.x()), r3(c.y())};
    s.size = {r3(sx), r3(sy), h};
    s.yaw_deg = round_to(yaw_deg, 0.1) + 0.0;
    return s;
  }
  // A box given in a frame at `origin` turned by `yaw_deg` (local centre `lc`).
  sim::ObstacleSpec box_in(const std::string& name, const Eigen::Vector2d& origin, double yaw_deg, const Eigen::Vector2d& lc,
                           double sx, double sy, double h) {
    const double yaw = round_to(yaw_deg, 0.1);
    return box(name, origin + Eigen::Rotation2Dd(yaw * kPi / 180.0) * lc, sx, sy, h, yaw);
  }

  // Round pillars: the first on the line, the second too (low in mixed: it must not count), the rest anywhere.
  void pillars(int count, double low_fraction, const std::string& label) {
    int placed = 0;
    for (int tries = 0; placed < count && tries < 60 * count; ++tries) {
      const bool forced = placed < 2;
      const Eigen::Vector2d c = forced ? on_route(1.0) : in_area(1.0);
      const bool low = placed == 1 ? low_fraction > 0.0 : placed > 1 && rng_.chance(low_fraction);
      const double r = r3(rng_.uniform(o_.radius_min_m, o_.radius_max_m));
      const std::string name = label + " " + std::to_string(placed) + (low ? " low" : "");
      const double h = low ? low_height() : tall_height();
      // Low obstacles in mixed are cylinders and turned boxes alike.
      const sim::ObstacleSpec s = low && rng_.chance(0.5) ? box(name, c, 2 * r, 2 * r * rng_.uniform(0.5, 1.5), h, rng_.uniform(0, 180))
                                                          : cylinder(name, c, r, h);
      const Disc d{c, s.size.empty() ? r : 0.5 * std::hypot(s.size[0], s.size[1])};
      if (add({s}, &d)) ++placed;
    }
  }

  void poles() {
    int placed = 0;
    for (int tries = 0; placed < o_.poles && tries < 60 * o_.poles; ++tries) {
      const Eigen::Vector2d c = placed < 3 ? on_route(1.0) : in_area(1.0);
      const double r = r3(rng_.uniform(o_.pole_radius_min_m, o_.pole_radius_max_m));
      const Disc d{c, r};
      if (add({cylinder("pole " + std::to_string(placed), c, r, tall_height())}, &d)) ++placed;
    }
  }

  void walls() {
    const double half = spread_ + 40.0;  // far past the route check's slice: no way round
    for (int i = 0; i < o_.walls; ++i) {
      const Eigen::Vector2d c(x0_ + (x1_ - x0_) * (i + 1) / (o_.walls + 1) + rng_.uniform(-2.0, 2.0), yc_);
      const double yaw = rng_.uniform(-o_.wall_yaw_max_deg, o_.wall_yaw_max_deg);
      const double h = tall_height(), w = o_.door_width_m;
      // Door centres along the wall, within the obstacle spread, at least 2 m of wall between doors.
      std::vector<double> doors;
      for (int tries = 0; static_cast<int>(doors.size()) < o_.doors && tries < 200; ++tries) {
        const double s = r3(rng_.uniform(-spread_ + 0.5 * w, spread_ - 0.5 * w));
        bool ok = true;
        for (double e : doors) ok = ok && std::abs(s - e) >= w + 2.0;
        if (ok) doors.push_back(s);
      }
      std::sort(doors.begin(), doors.end());
      std::vector<sim::ObstacleSpec> parts;
      double from = -half;
      for (std::size_t k = 0; k <= doors.size(); ++k) {
        const double to = k < doors.size() ? doors[k] - 0.5 * w : half;
        if (to - from > 0.01)
          parts.push_back(box_in("wall " + std::to_string(i) + " part " + std::to_string(k), c, yaw,
                                 {0.0, 0.5 * (from + to)}, kWallThicknessM, to - from, h));
        if (k < doors.size()) from = doors[k] + 0.5 * w;
      }
      add(parts);
    }
  }

  void buildings() {
    int placed = 0;
    for (int tries = 0; placed < o_.buildings && tries < 80 * o_.buildings; ++tries) {
      const Eigen::Vector2d c = placed < 2 ? on_route(1.0) : in_area(0.7);
      const double yaw = rng_.uniform(0.0, 180.0), h = tall_height();
      const std::string name = "building " + std::to_string(placed);
      std::vector<sim::ObstacleSpec> parts;
      double radius;
      if (rng_.chance(o_.l_fraction)) {
        // Two arms from one corner, the L's bounding box centred on c.
        const double a = r3(rng_.uniform(o_.building_min_m, o_.building_max_m) + 2.0);
        const double b = r3(rng_.uniform(o_.building_min_m, o_.building_max_m) + 2.0);
        const double t = r3(rng_.uniform(0.4, 0.6) * o_.building_min_m + 1.0);
        parts.push_back(box_in(name + " L arm a", c, yaw, {0.0, 0.5 * (t - b)}, a, t, h));
        parts.push_back(box_in(name + " L arm b", c, yaw, {0.5 * (t - a), 0.0}, t, b, h));
        radius = 0.5 * std::hypot(a, b);
      } else {
        const double sx = rng_.uniform(o_.building_min_m, o_.building_max_m);
        const double sy = rng_.uniform(o_.building_min_m, o_.building_max_m);
        parts.push_back(box(name, c, sx, sy, h, yaw));
        radius = 0.5 * std::hypot(sx, sy);
      }
      const Disc d{c, radius};
      if (add(parts, &d)) ++placed;
    }
  }

  // A U (three walls) with its back centred at `back`, turned by yaw, opening toward -x.
  std::vector<sim::ObstacleSpec> u_walls(const std::string& name, const Eigen::Vector2d& back, double yaw, double width,
                                         double depth, double h) {
    const double t = kWallThicknessM;
    return {box_in(name + " back", back, yaw, {0.0, 0.0}, t, width + t, h),
            box_in(name + " arm +y", back, yaw, {-0.5 * depth, 0.5 * width}, depth, t, h),
            box_in(name + " arm -y", back, yaw, {-0.5 * depth, -0.5 * width}, depth, t, h)};
  }

  void utrap() {
    const double width = o_.trap_width_m, depth = o_.trap_depth_m;
    const Eigen::Vector2d back(x0_ + 0.6 * (x1_ - x0_) + rng_.uniform(-2.0, 2.0), yc_ + rng_.uniform(-2.0, 2.0));
    const double yaw = rng_.uniform(-10.0, 10.0);
    add(u_walls("U-trap", back, yaw, width, depth, tall_height()));
    // Cul-de-sacs beside the U's arms, alternately +y and -y, each outside the last, with a passage between.
    double reach[2] = {0.5 * width, 0.5 * width};
    for (int i = 0; i < o_.dead_ends; ++i) {
      const int side = i % 2;
      const double sign = side ? -1.0 : 1.0;
      const double w = rng_.uniform(2 * o_.d_safe_m + 1.5, 2 * o_.d_safe_m + 4.0), gap = rng_.uniform(2 * o_.d_safe_m + 1.5, 2 * o_.d_safe_m + 4.0);
      const double off = reach[side] + kWallThicknessM + gap + 0.5 * w;
      reach[side] = off + 0.5 * w;
      const Eigen::Vector2d b = back + Eigen::Vector2d(-rng_.uniform(0.0, 0.5 * depth), sign * off);
      add(u_walls("dead end " + std::to_string(i), b, yaw, w, rng_.uniform(0.5, 0.9) * depth, tall_height()));
    }
  }

  // Tall obstacles on the stripes (cylinders and turned boxes), low ones anywhere in the field.
  void field() {
    int tall = 0, low = 0;
    for (int tries = 0; (tall < o_.field_tall || low < o_.field_low) && tries < 80 * (o_.field_tall + o_.field_low); ++tries) {
      const bool is_tall = tall < o_.field_tall;
      const Eigen::Vector2d c = is_tall ? on_route(1.0) : in_area(1.0);
      const std::string name = (is_tall ? "tall " + std::to_string(tall) : "low " + std::to_string(low));
      const double h = is_tall ? tall_height() : low_height();
      const double r = rng_.uniform(o_.radius_min_m, 2.0 * o_.radius_max_m);
      const sim::ObstacleSpec s = rng_.chance(0.5) ? cylinder(name, c, r, h)
                                                   : box(name, c, 2 * r, 2 * r * rng_.uniform(0.5, 1.5), h, rng_.uniform(0, 180));
      const Disc d{c, s.size.empty() ? s.radius : 0.5 * std::hypot(s.size[0], s.size[1])};
      if (add({s}, &d)) ++(is_tall ? tall : low);
    }
  }

  const WorldGenOptions& o_;
  Rng rng_;
  double alt_;
  double x0_ = 0, x1_ = 0, yc_ = 0, spread_ = 0;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> legs_;
  std::vector<Eigen::Vector2d> keep_clear_;
  std::vector<Disc> discs_;
  std::vector<sim::ObstacleSpec> obs_;
};

std::string options_name(const WorldGenOptions& o) {
  return o.kind + "-s" + std::to_string(o.seed) + "-" + o.mission + "-a" + fmt("%g", o.altitude_m);
}

double kept_length(const std::vector<Eigen::Vector3d>& wps, const std::vector<int>& skipped) {
  std::vector<Eigen::Vector2d> kept;
  for (int i = 0; i < static_cast<int>(wps.size()); ++i)
    if (std::find(skipped.begin(), skipped.end(), i) == skipped.end()) kept.push_back(wps[i].head<2>());
  return detour::path_length(kept);
}

}  // namespace

std::string WorldGenOptions::check() const {
  if (radius_min_m > radius_max_m) return "radius_min_m must not exceed radius_max_m";
  if (pole_radius_min_m > pole_radius_max_m) return "pole_radius_min_m must not exceed pole_radius_max_m";
  if (building_min_m > building_max_m) return "building_min_m must not exceed building_max_m";
  if (extra_height_min_m > extra_height_max_m) return "extra_height_min_m must not exceed extra_height_max_m";
  const WorldGenOptions r = resolved(*this);
  if ((kind == "mixed" || kind == "field") && r.altitude_m < 4.0)
    return "altitude_m: " + fmt("%g", r.altitude_m) + " m leaves no room for obstacles 2 m below it (kind " + kind +
           " needs >= 4 m)";
  return "";
}

const std::vector<std::string>& world_kinds() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> out;
    for (const auto& [name, doc] : kind_table()) out.push_back(name);
    return out;
  }();
  return k;
}

const std::string& world_kind_description(const std::string& kind) {
  for (const auto& [name, doc] : kind_table())
    if (name == kind) return doc;
  throw config::Error("unknown world kind '" + kind + "'");
}

GeneratedWorld generate_world(const WorldGenOptions& in) {
  WorldGenOptions o = resolved(in);
  config::validate(o, "worlds");
  GeneratedWorld g;
  g.options = o;
  g.name = options_name(o);
  g.mission = make_mission(o);
  const std::vector<Eigen::Vector3d> wps = build_mission(placement_mission(g.mission)).waypoints;
  std::string last;
  for (int attempt = 0; attempt < o.max_attempts; ++attempt) {
    Builder b(o, g.mission, attempt);
    g.world = sim::WorldSpec{};
    g.world.name = g.name;
    g.world.obstacles = b.build();
    const sim::World world(g.world);
    g.route = shortest_safe_route(world, wps, o.d_safe_m);
    g.attempts = attempt + 1;
    if (!g.route.found) {
      last = g.route.why;
      continue;
    }
    if (g.route.length_m < kept_length(wps, g.route.skipped) + kChallengeM) {
      last = "the obstacles leave the mission's lines free (no detour needed)";
      continue;
    }
    return g;
  }
  throw config::Error("worlds: kind " + o.kind + " seed " + std::to_string(o.seed) + ": no world with a safe route (d_safe " +
                      fmt("%g", o.d_safe_m) + " m) in " + std::to_string(o.max_attempts) + " attempts; last: " + last);
}

std::string generator_command(const GeneratedWorld& g) {
  const WorldGenOptions& o = g.options;
  std::ostringstream cmd;
  cmd << "tools/worlds --kind " << o.kind << " --seed " << o.seed << " --mission " << o.mission << " --altitude "
      << fmt("%g", o.altitude_m) << " --speed " << fmt("%g", o.speed_mps);
  WorldGenOptions copy = o, defaults;
  const YAML::Node now = config::dump(copy), def = config::dump(defaults);
  for (const auto& kv : now) {
    const std::string key = kv.first.as<std::string>();
    if (key == "kind" || key == "seed" || key == "mission" || key == "altitude_m" || key == "speed_mps") continue;
    if (kv.second.as<std::string>() != def[key].as<std::string>())
      cmd << " --set " << key << "=" << kv.second.as<std::string>();
  }
  return cmd.str();
}

std::string write_generated(const GeneratedWorld& g, const std::string& dir, const std::string& config_dir) {
  fs::create_directories(dir);
  const fs::path out_dir = fs::weakly_canonical(fs::absolute(dir));
  const fs::path cfg = fs::weakly_canonical(fs::absolute(config_dir));
  auto include_path = [&](const std::string& file) {
    const fs::path rel = (cfg / file).lexically_relative(out_dir);
    return rel.empty() ? (cfg / file).string() : rel.string();
  };
  const WorldGenOptions& o = g.options;
  const auto p3 = [](double v) { return fmt("%.3f", v + 0.0); };
  std::ostringstream y;
  y << "# Generated world " << g.name << ": " << world_kind_description(o.kind) << ".\n"
    << "# " << o.mission << " mission at " << p3(o.altitude_m) << " m, " << p3(o.speed_mps) << " m/s; shortest safe route with d_safe "
    << p3(o.d_safe_m) << " m: " << p3(g.route.length_m) << " m (attempt " << g.attempts << ", "
    << g.route.skipped.size() << " waypoints skipped).\n"
    << "# Reproduce: " << generator_command(g) << " --out DIR\n"
    << "include:\n";
  for (const char* f : {"sim.yaml", "vehicle.yaml", "camera.yaml", "mapper.yaml", "planner.yaml", "master.yaml", "supervisor.yaml"})
    y << "  - " << include_path(f) << "\n";
  y << "name: " << g.name << "\nseed: 1\nworld:\n  name: " << g.name << "\n  ground: true\n  obstacles:\n";
  for (const auto& s : g.world.obstacles) {
    y << "    - {type: " << s.type << ", name: " << s.name << ", center: [" << p3(s.center[0]) << ", " << p3(s.center[1]) << "]";
    if (s.type == "box")
      y << ", size: [" << p3(s.size[0]) << ", " << p3(s.size[1]) << ", " << p3(s.size[2]) << "], yaw_deg: " << fmt("%.1f", s.yaw_deg);
    else
      y << ", radius: " << p3(s.radius) << ", height: " << p3(s.height);
    y << "}\n";
  }
  const MissionSpec& m = g.mission;
  y << "mission:\n  type: " << m.type << "\n  cruise_speed: " << p3(m.cruise_speed) << "\n";
  if (m.type == "waypoints") {
    y << "  waypoints: [";
    for (std::size_t i = 0; i < m.waypoints.size(); ++i)
      y << (i ? ", " : "") << "[" << p3(m.waypoints[i].x()) << ", " << p3(m.waypoints[i].y()) << ", " << p3(m.waypoints[i].z()) << "]";
    y << "]\n  photo_spacing_m: " << p3(m.photo_spacing_m) << "\n";
  } else {
    y << "  polygon: [";
    for (std::size_t i = 0; i < m.polygon.size(); ++i)
      y << (i ? ", " : "") << "[" << p3(m.polygon[i].x()) << ", " << p3(m.polygon[i].y()) << "]";
    y << "]\n  altitude: " << p3(m.altitude) << "\n  camera:\n"
      << "    sensor_width_mm: " << p3(m.camera.sensor_width_mm) << "\n    sensor_height_mm: " << p3(m.camera.sensor_height_mm)
      << "\n    focal_length_mm: " << p3(m.camera.focal_length_mm) << "\n    image_width_px: " << m.camera.image_width_px
      << "\n    image_height_px: " << m.camera.image_height_px << "\n  front_overlap_pct: " << p3(m.front_overlap_pct)
      << "\n  side_overlap_pct: " << p3(m.side_overlap_pct) << "\n  stripe_direction: " << m.stripe_direction << "\n";
  }
  y << "mapper:\n  d_safe_m: " << p3(o.d_safe_m) << "\n  d_corner_m: " << p3(std::max(6.0, o.d_safe_m))
    << "\n  band_min_z: " << p3(o.altitude_m - kBelowToleranceM) << "\n  band_max_z: " << p3(o.altitude_m + kBelowToleranceM) << "\n"
    << "planner:\n  max_rate_hz: 50        # leaves CPU for the simulator and mapper on two cores\n"
    << "  time_budget_ms: 2      # anytime RRT*: best path found within 2 ms per replan\n";
  const std::string yaml_path = (out_dir / (g.name + ".yaml")).string();
  // Several `sweep --only` jobs (other hosts too, on a shared folder) write the same worlds at once:
  // a world already there as generated is kept, a new one appears whole (written aside, renamed).
  if (fs::exists(yaml_path) && fs::exists(out_dir / (g.name + ".png"))) {
    std::ifstream in(yaml_path);
    std::ostringstream have;
    have << in.rdbuf();
    if (have.str() == y.str()) return yaml_path;
  }
  const std::string tmp_tag = ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(yaml_path + tmp_tag);
    f << y.str();
    if (!f) throw config::Error("worlds: cannot write '" + yaml_path + "'");
  }
  fs::rename(yaml_path + tmp_tag, yaml_path);
  // The picture: the d_safe zone at the flight altitude over the route check's box, mission, photos, route.
  const sim::World world(g.world);
  const Mission flown = build_mission(m);
  Eigen::Vector2d lo = flown.waypoints.front().head<2>(), hi = lo;
  for (const auto& p : flown.waypoints) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
  const Grid2D zone = true_inflated_slice(world, o.altitude_m, o.d_safe_m, 0.2, lo.array() - kSliceMarginM,
                                          hi.array() + kSliceMarginM);
  const fs::path png = out_dir / (g.name + ".png");
  plot_world_route(world, zone, flown.waypoints, flown.photos, g.route.path, png.string() + tmp_tag + ".png",
                   g.name + " - safe route " + fmt("%.1f", g.route.length_m) + " m (d_safe " + fmt("%g", o.d_safe_m) + " m)");
  fs::rename(png.string() + tmp_tag + ".png", png);
  return yaml_path;
}

}  // namespace detour::supervisor
