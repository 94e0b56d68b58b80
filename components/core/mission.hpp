// Missions (config section `mission`): a waypoint list or a QGroundControl-style survey polygon,
// turned into the waypoints and photo positions the master flies.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/core/geo.hpp"
#include "components/core/qgc_plan.hpp"

namespace detour {

// The survey camera; defaults are a 1" 20 MP mapping camera (DJI Phantom 4 Pro-like).
struct CameraSpec {
  double sensor_width_mm = 13.2;
  double sensor_height_mm = 8.8;  // kept to match QGC camera definitions; landscape formulas use the width
  double focal_length_mm = 8.8;
  int image_width_px = 5472;
  int image_height_px = 3648;

  template <class V>
  void visit(V& v) {
    v.param("sensor_width_mm", sensor_width_mm, 0.1, 100.0, "mm", "sensor width (the image's long side)");
    v.param("sensor_height_mm", sensor_height_mm, 0.1, 100.0, "mm", "sensor height");
    v.param("focal_length_mm", focal_length_mm, 0.1, 1000.0, "mm", "lens focal length");
    v.param("image_width_px", image_width_px, 1, 100000, "px", "image width");
    v.param("image_height_px", image_height_px, 1, 100000, "px", "image height");
  }
};

// What the user asks for. `waypoints` and `polygon` are lists of points, which the generic visitor
// cannot declare: load_mission() reads them and visit() declares the scalar keys.
struct MissionSpec {
  std::string type = "waypoints";  // waypoints | survey | qgc_plan
  double cruise_speed = 4.0;       // [m/s] MPC_XY_CRUISE for the whole mission
  // type: waypoints
  std::vector<Eigen::Vector3d> waypoints = {{0.0, 0.0, 5.0}, {50.0, 0.0, 5.0}};  // the paper's line
  double photo_spacing_m = 0.0;  // photo positions every this far along the line; 0: no photos
  // type: survey
  std::vector<Eigen::Vector2d> polygon;  // survey area, x-y [m], at least 3 vertices, not self-intersecting
  double altitude = 5.0;                 // [m] above ground, > 0
  CameraSpec camera;
  double front_overlap_pct = 75.0;  // along a stripe, < 100
  double side_overlap_pct = 60.0;   // between stripes, < 100
  std::string stripe_direction = "longest_edge";  // longest_edge | angle
  double stripe_angle_deg = 0.0;                   // stripe direction from +x, counter-clockwise
  // Stripes and photos reach past the polygon as far as the footprint needs for every point of it to get
  // the planned overlap (false: stripes and photos end at the polygon's edge, as before; the world
  // generator places its obstacles on those).
  bool cover_edges = true;
  // With cover_edges: photos may be this far off their place and the plan still gives every point its views
  // (the master's trigger tolerance): the trigger distance and stripe spacing shrink to (footprint − 2 ·
  // margin) / views where that is shorter (never below half of them), and the edges get this much reach more.
  double overlap_margin_m = 1.0;
  // type: qgc_plan
  std::string file;  // QGroundControl .plan; relative to the file that sets the key (load_mission resolves it)
  std::shared_ptr<const QgcPlan> plan;  // read by load_mission
  // Geotags of missions without a plan: the local frame's origin [lat deg, lon deg, alt m AMSL]
  // (a plan's plannedHomePosition wins).
  GeoOrigin geo_origin;

  template <class V>
  void visit(V& v) {
    v.choice("type", type, {"waypoints", "survey", "qgc_plan"},
             "a waypoint list, a survey polygon or a QGroundControl .plan file");
    v.param("file", file, "qgc_plan: the .plan file, relative to the scenario file");
    v.param("cruise_speed", cruise_speed, 0.1, 30.0, "m/s", "horizontal cruise speed");
    v.param("photo_spacing_m", photo_spacing_m, 0.0, 10000.0, "m",
            "waypoints: photo positions every this far along the line (0: none)");
    v.param("altitude", altitude, 0.0, 10000.0, "m", "survey: flight altitude, > 0");
    v.section("camera", camera);
    v.param("front_overlap_pct", front_overlap_pct, 0.0, 100.0, "%", "survey: overlap along a stripe, < 100");
    v.param("side_overlap_pct", side_overlap_pct, 0.0, 100.0, "%", "survey: overlap between stripes, < 100");
    v.choice("stripe_direction", stripe_direction, {"longest_edge", "angle"},
             "survey: stripes along the polygon's longest edge or at stripe_angle_deg");
    v.param("stripe_angle_deg", stripe_angle_deg, -360.0, 360.0, "deg",
            "survey: stripe direction from +x, counter-clockwise (stripe_direction: angle)");
    v.param("cover_edges", cover_edges,
            "survey: extend stripes and photos past the polygon so that all of it gets the planned overlap");
    v.param("overlap_margin_m", overlap_margin_m, 0.0, 100.0, "m",
            "survey with cover_edges: the planned overlap holds for photos up to this far off their place");
  }
  // Cross-field and geometric rules (point lists included); "" when the mission is valid. Also bounds
  // the work: coordinates within ±1e6 m, at most 10000 stripes and 100000 photos.
  std::string check() const;
};

// QGroundControl Survey quantities for a spec (landscape camera).
struct SurveyGeometry {
  double gsd_m = 0.0;              // ground sample distance = alt * sensor_w / (image_w * f)
  double footprint_side_m = 0.0;   // gsd * image_w
  double footprint_front_m = 0.0;  // gsd * image_h
  double stripe_spacing_m = 0.0;   // footprint_side * (1 - side overlap)
  double trigger_distance_m = 0.0; // footprint_front * (1 - front overlap)
  double stripe_angle_rad = 0.0;   // direction of the stripes
};

// What the master flies, and what the photos are judged against.
struct Mission {
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<Eigen::Vector3d> photos;  // planned photo positions, in flight order
  double cruise_speed = 4.0;
  double footprint_m = 0.0;  // survey: the photo footprint's shorter side on the ground [m]; 0 for waypoint lines
  // Photogrammetry outcome. The area to cover: the survey polygon(s), or for a line with photos one
  // rectangle per leg, the footprint's side wide (empty: no coverage figures).
  std::vector<std::vector<Eigen::Vector2d>> coverage_area;
  double footprint_side_per_m = 0.0;   // ground footprint across the flight direction per metre of height
  double footprint_front_per_m = 0.0;  // and along it
  double front_overlap_pct = 0.0, side_overlap_pct = 0.0;  // planned (a line: front only)
  GeoOrigin geo_origin;                // of the ENU frame (plannedHomePosition, else mission.geo_origin)
  bool from_plan = false;              // built from a QGroundControl plan
};

// Reads section `section` of `doc` strictly (unknown keys, ranges, check()); throws config::Error
// naming the file, line and key. A missing section gives the defaults (the paper's 0 -> 50 m line).
MissionSpec load_mission(const config::Document& doc, const std::string& section = "mission");
// Makes section.file (type qgc_plan) absolute, relative to the file that set it, so that a resolved
// copy of the scenario written elsewhere (a run folder) still finds the plan.
void resolve_mission_file(config::Document& doc, const std::string& section = "mission");
// The resolved spec as YAML, point lists included (for the run manifest).
YAML::Node dump_mission(const MissionSpec& spec);

SurveyGeometry survey_geometry(const MissionSpec& spec);

// Builds waypoints and photos. Survey: lawnmower stripes spaced stripe_spacing_m and centred on the
// polygon's extent across them, flown alternately from the stripe end nearest the polygon's first vertex
// (a concave polygon may cut a stripe in pieces); photos every trigger_distance_m from each stripe's
// entry, plus one at its exit when the last one falls short. With cover_edges (the default) there are as
// many stripes as the side overlap needs at the polygon's sides (edge_reach_m), and each stripe spans the
// polygon's extent within its footprint's width, extended by edge_reach_m of the front overlap at both
// ends; the trigger distance and the stripe spacing are robust_spacing_m of QGC's (overlap_margin_m);
// without it, stripes are the polygon's crossings of their centre lines.
// Throws config::Error when spec.check() fails.
Mission build_mission(const MissionSpec& spec);

// How far past an area's edge the first photo (or stripe) of a grid with `spacing` must lie, along an axis
// on which a photo sees `footprint_m`, so that the points up to the edge get the grid's full views,
// floor(footprint / spacing) (supervisor/coverage's required_views per axis): the least reach,
// (views − 1) · spacing − footprint / 2, plus a margin of half the slack up to margin_m (photos a little
// off their place keep the views). Negative: the grid may stop short of the edge.
double edge_reach_m(double footprint_m, double spacing_m, double margin_m = 1.0, int views = 0);
// views: the views wanted (0: floor(footprint / spacing)).

// The spacing of a photo grid (along a stripe, or between stripes) that still gives every point
// floor(footprint / spacing) views when each photo is up to margin_m off its place: (footprint − 2 · margin)
// / views when that is shorter than `spacing` and at least half of it, else `spacing`.
double robust_spacing_m(double footprint_m, double spacing_m, double margin_m);

// Positions every `spacing` along a polyline from its start, plus its end when the last one falls short.
std::vector<Eigen::Vector3d> photos_along(const std::vector<Eigen::Vector3d>& line, double spacing);

}  // namespace detour
