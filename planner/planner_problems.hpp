// The benchmark worlds for the planner (the paper's world 1 and the U-wall of world 2, on the
// inflated 0.2 m grid), shared by planner_bench and the tests; and problem files, the flight
// maps that `detour-inspect problems` extracts from a run's log for the same bench.
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "components/core/grid2d.hpp"
#include "planner/path_check.hpp"

namespace detour {

struct Box2 {
  double x0, y0, x1, y1;  // [m], x0 < x1, y0 < y1
};

struct PlannerProblem {
  std::string name;
  Grid2D grid;
  Eigen::Vector2d start, goal;
  GridRule rule{};     // what may not be entered (a flight map: the planner's rule for its request)
  std::string source;  // where it comes from (a flight map: log, map time, request), one line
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

// ---- problem files ----
// Text, one "key value" per line, then the cells run-length encoded as "value:count" tokens in
// row-major order (a local map is a few long runs per row, so a file is a few KB):
//   detour-planner-problem 1
//   name world1-t12.3
//   source runs/x/bus.lcmlog LOCAL_MAP utime 12300000, PLAN_REQUEST 4 escalation 0
//   origin -4.6 -9.8
//   resolution 0.2
//   size 190 120            (width height, cells)
//   start 12.1 0.3          (the vehicle, as recorded: may lie in a blocked cell)
//   goal 30 0               (the request's target)
//   rule 30 1               (blocked_from, unknown_is_free)
//   cells
//   0:1200 30:5 80:10 100:4 ...
struct ProblemFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
void write_problem(std::ostream& out, const PlannerProblem& p);
// Throws ProblemFileError naming `what` (the file) and the line on malformed input.
PlannerProblem read_problem(std::istream& in, const std::string& what);
PlannerProblem load_problem_file(const std::string& path);
void save_problem_file(const std::string& path, const PlannerProblem& p);
// Every *.problem file of dir, sorted by name; empty when dir does not exist.
std::vector<PlannerProblem> load_problem_dir(const std::string& dir);

}  // namespace detour
