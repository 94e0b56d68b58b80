// Exact shortest collision-free path on a Grid2D, the yardstick for the planner's path quality:
// a visibility graph over the convex corners of the blocked cells, searched with A*.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/path_check.hpp"

namespace detour {

struct OptimumResult {
  bool found = false;
  double length = 0.0;                // [m]
  std::vector<Eigen::Vector2d> path;  // start, corner vertices, goal
  int corner_vertices = 0;            // size of the visibility graph without start and goal
};

// The shortest path from start to goal whose every segment passes checker.segment_free.
// The infimum runs through the blocked cells' convex corners, which a valid path may only
// approach; the vertices are therefore placed `corner_offset_m` diagonally off each corner,
// so the result is itself valid and exceeds the infimum by at most ~2·offset per corner.
OptimumResult shortest_path(const GridChecker& checker, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                            double corner_offset_m = 1e-5);

}  // namespace detour
