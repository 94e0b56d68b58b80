// Conversions between occupancy_grid_t and Grid2D, with the checks every reader of a map needs.
#pragma once

#include <string>

#include <detour/occupancy_grid_t.hpp>

#include "components/core/grid2d.hpp"

namespace detour {

// "" when the message is a well-formed grid, else what is wrong with it.
inline std::string grid_problem(const occupancy_grid_t& m) {
  if (m.width <= 0 || m.height <= 0) return "empty grid";
  if (static_cast<int64_t>(m.width) * m.height != m.num_cells) return "num_cells != width * height";
  if (!(m.resolution > 0) || m.resolution > 100) return "bad resolution";
  if (static_cast<int64_t>(m.width) * m.height > 50'000'000) return "grid too large";
  if (!std::isfinite(m.origin_x) || !std::isfinite(m.origin_y)) return "bad origin";
  return "";
}

// Where a grid lies and its size: the fields Grid2D and occupancy_grid_t share by name.
template <class From, class To>
void copy_grid_frame(const From& from, To& to) {
  to.origin_x = from.origin_x;
  to.origin_y = from.origin_y;
  to.resolution = from.resolution;
  to.width = from.width;
  to.height = from.height;
}

inline Grid2D to_grid(const occupancy_grid_t& m) {
  Grid2D g;
  copy_grid_frame(m, g);
  g.cells = m.values;
  return g;
}

inline occupancy_grid_t to_message(const Grid2D& g) {
  occupancy_grid_t m{};
  copy_grid_frame(g, m);
  m.num_cells = static_cast<int32_t>(g.cells.size());
  m.values = g.cells;
  return m;
}

}  // namespace detour
