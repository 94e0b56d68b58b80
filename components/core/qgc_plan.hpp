// QGroundControl `.plan` files (JSON, fileType "Plan"): waypoint SimpleItems and survey ComplexItems
// read into the local ENU frame around plannedHomePosition, survey transects rebuilt as QGC builds
// them, and plans written back (the photos still missing).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "components/core/geo.hpp"

namespace detour {

// One `complexItemType: "survey"` item, in the plan's ENU frame [m].
struct QgcSurvey {
  std::vector<Eigen::Vector2d> polygon;
  double angle_deg = 0.0;      // QGC `angle`: compass direction of the transects (0: north-south)
  double altitude_m = 0.0;     // CameraCalc.DistanceToSurface (relative to home)
  double spacing_m = 0.0;      // CameraCalc.AdjustedFootprintSide: distance between transects
  double trigger_m = 0.0;      // CameraCalc.AdjustedFootprintFrontal: distance between photos
  double turnaround_m = 0.0;   // TurnAroundDistance, added before and after every transect
  int entry_location = 0;      // 0 top left, 1 top right, 2 bottom left, 3 bottom right
  bool fly_alternate = false;  // flyAlternateTransects
  bool camera_known = false;   // false: a manual camera (footprints from the Adjusted* values)
  double sensor_width_mm = 0, sensor_height_mm = 0, focal_length_mm = 0;
  int image_width_px = 0, image_height_px = 0;
  double front_overlap_pct = 0, side_overlap_pct = 0;
  // Positions of the NAV_WAYPOINT (16) items QGC generated into TransectStyleComplexItem.Items, in file
  // order: what QGC itself would fly (a check on the rebuilt transects).
  std::vector<Eigen::Vector3d> qgc_waypoints;
};

struct QgcItem {
  // kCapture: MAV_CMD_IMAGE_START_CAPTURE (2000) right after a waypoint, a photo at that waypoint.
  enum class Kind { kWaypoint, kCapture, kSurvey } kind = Kind::kWaypoint;
  std::string where;           // "mission.items[2] (SimpleItem)" for messages
  Eigen::Vector3d waypoint = Eigen::Vector3d::Zero();  // kWaypoint, ENU
  QgcSurvey survey;            // kSurvey
};

struct QgcPlan {
  std::string file;
  GeoOrigin home;              // plannedHomePosition
  std::vector<QgcItem> items;
};

// Reads and checks a plan; throws config::Error "FILE: mission.items[i] (TYPE): FIELD: problem" for a
// missing or wrong field, an unknown item type or command, or an unsupported altitude mode.
QgcPlan read_qgc_plan(const std::string& path);
QgcPlan parse_qgc_plan(const std::string& json_text, const std::string& file_name);

// A survey's transects in flight order, each {entry, exit} on the polygon boundary, built as
// QGroundControl's SurveyComplexItem does: north-south lines spaced spacing_m across the polygon's
// bounding box, rotated clockwise by angle_deg about its centre, clipped to the polygon (the two
// farthest crossings), entry location and alternate transects applied, then flown as a lawnmower.
std::vector<std::array<Eigen::Vector2d, 2>> qgc_transects(const QgcSurvey& s);

// A plan of simple waypoint items (NAV_WAYPOINT, relative altitude) at `points` (ENU), each followed
// by an image capture (MAV_CMD_IMAGE_START_CAPTURE, 2000): the photos still to be taken.
std::string qgc_waypoint_plan(const GeoOrigin& home, const std::vector<Eigen::Vector3d>& points);

}  // namespace detour
