// The benchmark worlds (see planner_problems.hpp).
#include "planner/planner_problems.hpp"

#include "mapper/mapper_options.hpp"

#include <algorithm>
#include <cmath>

namespace detour {

namespace {
constexpr double kResolution = 0.2;  // [m]
const double kInflate = mapper::MapperOptions{}.d_safe_m;  // [m] the mapper's d_safe (the paper's 3 m)
}  // namespace

Grid2D make_box_grid(const Box2& bounds, const std::vector<Box2>& boxes, double resolution, double inflate_m) {
  const int w = static_cast<int>(std::lround((bounds.x1 - bounds.x0) / resolution));
  const int h = static_cast<int>(std::lround((bounds.y1 - bounds.y0) / resolution));
  Grid2D g(bounds.x0, bounds.y0, resolution, w, h, cell::kFree);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const double cx = g.center_x(ix), cy = g.center_y(iy);
      int8_t v = cell::kFree;
      for (const Box2& b : boxes) {
        const double dx = std::max({b.x0 - cx, 0.0, cx - b.x1}), dy = std::max({b.y0 - cy, 0.0, cy - b.y1});
        const double d2 = dx * dx + dy * dy;
        if (d2 == 0.0) {
          v = cell::kOccupied;
          break;
        }
        if (d2 <= inflate_m * inflate_m) v = cell::kSafety;
      }
      g.at(ix, iy) = v;
    }
  }
  return g;
}

std::vector<Box2> world1_boxes() {
  // Pillars 2 m along x × 1 m along y.
  std::vector<Box2> out;
  for (auto [x, y] : {std::pair{17.5, 0.0}, {35.5, 0.0}, {26.0, 6.0}, {26.0, -6.0}})
    out.push_back({x - 1.0, y - 0.5, x + 1.0, y + 0.5});
  return out;
}

std::vector<Box2> world2_boxes() {
  return {
      {34.0, -21.0, 34.2, 20.8},   // back wall
      {22.0, 20.8, 39.2, 21.0},    // thin arms
      {22.0, -21.2, 39.2, -21.0},
      {22.0, 21.0, 27.0, 22.0},    // 1 m thick part of the arms
      {22.0, -22.2, 27.0, -21.2},
  };
}

PlannerProblem world1_problem() {
  return {"world1", make_box_grid({-5, -25, 55, 25}, world1_boxes(), kResolution, kInflate), {0, 0}, {50, 0}};
}

PlannerProblem world2_problem() {
  return {"world2", make_box_grid({-5, -35, 55, 35}, world2_boxes(), kResolution, kInflate), {0, 0}, {50, 0}};
}

PlannerProblem world2_inside_problem() {
  PlannerProblem p = world2_problem();
  p.name = "world2_inside";
  p.start = {25, 0};
  return p;
}

PlannerProblem local_problem() {
  // Box of start and goal grown by 10 m; the cell edges coincide with world1's grid.
  return {"local", make_box_grid({2, -10, 40, 10}, world1_boxes(), kResolution, kInflate), {12, 0}, {30, 0}};
}

std::vector<PlannerProblem> benchmark_problems() {
  return {world1_problem(), world2_problem(), world2_inside_problem(), local_problem()};
}

}  // namespace detour
