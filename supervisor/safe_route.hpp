// The shortest safe route through a mission on the true geometry: the world's horizontal slices
// inflated by d_safe, rasterized, and searched with planner/optimum. The yardstick the metrics compare a
// flight with, and the check every generated world (supervisor/world_gen) must pass.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "components/core/grid2d.hpp"
#include "sim/world.hpp"

namespace detour::supervisor {

// An obstacle is in the slice at z when its vertical extent reaches within this of z: the mapper's
// default band is the flight altitude ± 1.5 m, so what it can see is what the route must avoid.
constexpr double kBelowToleranceM = 1.5;
// The slice box around the waypoints' bounding box, so that detours round wide obstacles fit.
constexpr double kSliceMarginM = 20.0;

// The true geometry's horizontal slice at altitude z, rasterized: 100 where the slice is inside an obstacle,
// 80 within d_safe of it (Euclidean, exact signed_distance_2d from sim::World), 0 elsewhere. Obstacles whose
// top is below z - below_tolerance_m (or bottom above z + ...) do not appear in the slice. Cells are judged
// at their centres; an obstacle that only reaches into the tolerance band counts with its cross-section at
// the height nearest z.
Grid2D true_inflated_slice(const sim::World& world, double z, double d_safe_m, double res_m,
                           const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

struct SafeRoute {
  bool found = false;                 // every leg found
  double length_m = 0.0;              // sum of the legs' optimum lengths
  std::vector<Eigen::Vector2d> path;  // concatenated
  std::vector<int> skipped;           // waypoint indices dropped because they lie within d_safe of an obstacle
  std::string why;                    // when !found: which leg has no route
};

// Shortest collision-free route through the waypoints in order (each at its own altitude's slice; a leg
// whose ends differ in altitude uses the slices of both), on the true geometry inflated by d_safe,
// with planner/optimum. Waypoints inside the inflated zone are skipped (recorded), as the master skips them.
// The slices span the waypoints' bounding box plus kSliceMarginM.
SafeRoute shortest_safe_route(const sim::World& world, const std::vector<Eigen::Vector3d>& waypoints,
                              double d_safe_m, double res_m = 0.2);

}  // namespace detour::supervisor
