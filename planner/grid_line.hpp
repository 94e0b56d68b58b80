// Every grid cell a straight segment passes (supercover traversal), for path checks on the local map.
#pragma once

#include <cmath>
#include <cstdlib>
#include <limits>

#include "components/core/grid2d.hpp"

namespace detour {

// Calls visit(ix, iy) for every cell the segment (x0,y0)-(x1,y1) touches, in order from the start,
// including both cells at a corner crossing. Stops early and returns false when visit returns false.
template <class Visit>
bool for_each_cell_on_segment(const Grid2D& g, double x0, double y0, double x1, double y1, Visit&& visit) {
  const double fx0 = (x0 - g.origin_x) / g.resolution, fy0 = (y0 - g.origin_y) / g.resolution;
  const double fx1 = (x1 - g.origin_x) / g.resolution, fy1 = (y1 - g.origin_y) / g.resolution;
  int ix = static_cast<int>(std::floor(fx0)), iy = static_cast<int>(std::floor(fy0));
  const int ex = static_cast<int>(std::floor(fx1)), ey = static_cast<int>(std::floor(fy1));
  const double dx = fx1 - fx0, dy = fy1 - fy0;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0), sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : inf, tdy = sy != 0 ? std::abs(1.0 / dy) : inf;
  double tx = sx > 0 ? (std::floor(fx0) + 1 - fx0) * tdx : (sx < 0 ? (fx0 - std::floor(fx0)) * tdx : inf);
  double ty = sy > 0 ? (std::floor(fy0) + 1 - fy0) * tdy : (sy < 0 ? (fy0 - std::floor(fy0)) * tdy : inf);
  if (!visit(ix, iy)) return false;
  int guard = std::abs(ex - ix) + std::abs(ey - iy) + 2;
  while ((ix != ex || iy != ey) && guard-- > 0) {
    if (std::abs(tx - ty) < 1e-12) {
      // Exactly through a corner: both side cells count as touched.
      if (!visit(ix + sx, iy) || !visit(ix, iy + sy)) return false;
      ix += sx;
      iy += sy;
      tx += tdx;
      ty += tdy;
    } else if (tx < ty) {
      ix += sx;
      tx += tdx;
    } else {
      iy += sy;
      ty += tdy;
    }
    if (!visit(ix, iy)) return false;
  }
  return true;
}

// Highest cell value along the segment; cells outside the grid count as `outside`.
inline int8_t max_value_on_segment(const Grid2D& g, double x0, double y0, double x1, double y1,
                                   int8_t outside = cell::kOccupied) {
  int8_t m = cell::kUnknown;
  for_each_cell_on_segment(g, x0, y0, x1, y1, [&](int ix, int iy) {
    int8_t v = g.inside(ix, iy) ? g.at(ix, iy) : outside;
    if (v > m) m = v;
    return true;
  });
  return m;
}

}  // namespace detour
