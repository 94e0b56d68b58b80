// The benchmark worlds for the planner (the paper's world 1 and the U-wall of world 2, on the
// inflated 0.2 m grid), shared by planner_bench and the tests.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mapper/grid2d.hpp"

namespace detour {

struct Box2 {
  double x0, y0, x1, y1;  // [m], x0 < x1, y0 < y1
};

struct PlannerProblem {
  std::string name;
  Grid2D grid;
  Eigen::Vector2d start, goal;
};

// A grid over [x0, x1] × [y0, y1]; cells whose centre lies in a box are kOccupied, cells whose
// centre is within `inflate_m` of a box (round inflation) are kSafety, the rest kFree.
Grid2D make_box_grid(const Box2& bounds, const std::vector<Box2>& boxes, double resolution, double inflate_m);

std::vector<Box2> world1_boxes();  // the four pillars
std::vector<Box2> world2_boxes();  // the U-wall

PlannerProblem world1_problem();
PlannerProblem world2_problem();
PlannerProblem world2_inside_problem();
PlannerProblem local_problem();  // world1 cropped around start (12,0) and goal (30,0), 10 m margin
// All four, in the order world1, world2, world2_inside, local.
std::vector<PlannerProblem> benchmark_problems();

}  // namespace detour
