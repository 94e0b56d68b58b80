// Photogrammetry coverage of a run: each photo's ground footprint (a nadir camera's rectangle on
// z = 0, turned by the vehicle's yaw) rasterized over the mission's coverage area.
#pragma once

#include <Eigen/Core>

#include <array>
#include <functional>
#include <optional>
#include <vector>

namespace detour::supervisor {

using Quad = std::array<Eigen::Vector2d, 4>;

// Footprint of a photo taken at `position` (height z above the ground) with heading `yaw`: front_per_m · z
// along the heading, side_per_m · z across it, centred under the camera. Corners counter-clockwise.
Quad footprint(const Eigen::Vector3d& position, double yaw, double side_per_m, double front_per_m);

// Views a point needs for the planned overlaps: on a perfect grid every point is seen by at least
// floor(1 / (1 − front)) photos along a stripe times floor(1 / (1 − side)) stripes.
int required_views(double front_overlap_pct, double side_overlap_pct);

struct Coverage {
  double coverage_pct = 0.0;    // share of the area's cells seen by at least one photo
  double overlap_ok_pct = 0.0;  // share seen by at least `required` photos
  double largest_gap_m2 = 0.0;  // largest 4-connected region of unseen cells inside the area
  int required = 1;
  // The raster: cell (i, j) centre = origin + (i + 0.5, j + 0.5) · res; views −1 outside the area.
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double res = 0.25;
  int nx = 0, ny = 0;
  std::vector<int> views;       // row-major (j · nx + i)
  std::vector<int> gap_label;   // 0, or the id of the unseen region (largest: largest_label)
  int largest_label = 0;
};

// `area`: union of simple polygons (a survey polygon, a line's corridor rectangles). Empty area: all 0.
Coverage compute_coverage(const std::vector<std::vector<Eigen::Vector2d>>& area, const std::vector<Quad>& footprints,
                          int required, double res_m = 0.25);

// The target's measure: of the cells where `plan` (the planned photos' footprints on the same area and raster)
// reaches its required views and `ground_free` holds (no obstacle stands there), the share where `actual`
// reaches its required views too. Edges the plan itself leaves thin do not count against a flight.
// Nullopt when no cell qualifies. Throws std::invalid_argument when the rasters differ.
std::optional<double> overlap_vs_plan_pct(const Coverage& actual, const Coverage& plan,
                                          const std::function<bool(const Eigen::Vector2d&)>& ground_free);

// Issue #13's target measure, "obstacle-free area covered with the planned overlap": of the area's cells
// where `ground_free` holds (no obstacle's ground footprint), the share `c` sees with c.required views.
// Unlike overlap_vs_plan_pct nothing is excused: not the edges the plan leaves thin, not the ground only a
// photo in an inflated zone would see. Nullopt when no cell of the area is free.
std::optional<double> obstacle_free_overlap_ok_pct(const Coverage& c,
                                                   const std::function<bool(const Eigen::Vector2d&)>& ground_free);

// The honest ceiling of obstacle_free_overlap_ok_pct on a waypoint line (one view a point): of the area's cells
// where `ground_free` holds, the share that one photo at least can see from a position `position_free` accepts
// (at the flight altitude, clear of the true obstacles inflated as the mapper inflates them): a footprint
// 2 half_front_m along the heading yaw_at(cell) gives, or across it, holds the cell. Ground no such photo sees is
// genuinely unreachable. Positions are tried on a step_m lattice round each cell (each lattice point's freedom
// asked once). Nullopt when no cell qualifies.
std::optional<double> obstacle_free_seeable_pct(const Coverage& c,
                                                const std::function<bool(const Eigen::Vector2d&)>& ground_free,
                                                const std::function<bool(const Eigen::Vector2d&)>& position_free,
                                                const std::function<double(const Eigen::Vector2d&)>& yaw_at,
                                                double half_front_m, double half_side_m, double step_m = 0.25);

// A footprint rectangle (corners as footprint() gives them) with every edge moved inward by d_m: the
// ground a photo sees wherever within d_m of its position it is taken. Degenerates to its centre.
Quad inset_rectangle(const Quad& q, double d_m);

// Heading of the mission leg nearest to p (horizontal; vertical legs skipped): the planned photo's yaw.
double nearest_leg_yaw(const std::vector<Eigen::Vector3d>& waypoints, const Eigen::Vector3d& p);

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

}  // namespace detour::supervisor
