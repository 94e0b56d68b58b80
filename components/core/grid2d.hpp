// A 2-D occupancy grid in the world's x-y plane: the mapper's output, the planner's and master's input.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace detour {

// Cell values of the authors' code (the LOCAL_MAP convention).
namespace cell {
constexpr int8_t kUnknown = -1;
constexpr int8_t kFree = 0;
constexpr int8_t kOuterRim = 30;
constexpr int8_t kSafety = 80;
constexpr int8_t kOccupied = 100;
}  // namespace cell

// Row-major, cell (0,0) at the origin corner, cell = floor((p - origin) / resolution).
struct Grid2D {
  double origin_x = 0.0;
  double origin_y = 0.0;
  double resolution = 0.2;  // [m]
  int width = 0;            // cells along x
  int height = 0;           // cells along y
  std::vector<int8_t> cells;

  Grid2D() = default;
  Grid2D(double ox, double oy, double res, int w, int h, int8_t fill = cell::kUnknown)
      : origin_x(ox), origin_y(oy), resolution(res), width(w), height(h),
        cells(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}

  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  bool contains(double x, double y) const { return inside(cell_x(x), cell_y(y)); }
  int cell_x(double x) const { return static_cast<int>(std::floor((x - origin_x) / resolution)); }
  int cell_y(double y) const { return static_cast<int>(std::floor((y - origin_y) / resolution)); }
  double center_x(int ix) const { return origin_x + (ix + 0.5) * resolution; }
  double center_y(int iy) const { return origin_y + (iy + 0.5) * resolution; }
  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(iy) * width + ix; }
  int8_t at(int ix, int iy) const { return cells[index(ix, iy)]; }
  int8_t& at(int ix, int iy) { return cells[index(ix, iy)]; }
  // Value at a world point; cells outside the grid read as `outside`.
  int8_t value_at(double x, double y, int8_t outside = cell::kOccupied) const {
    int ix = cell_x(x), iy = cell_y(y);
    return inside(ix, iy) ? at(ix, iy) : outside;
  }
  double max_x() const { return origin_x + width * resolution; }
  double max_y() const { return origin_y + height * resolution; }
};

}  // namespace detour
