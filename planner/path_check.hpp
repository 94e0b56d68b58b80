// Point and segment validity on a Grid2D: the one rule that the planner, its tests, the optimum
// and the OMPL comparison share, so that "collision-free" means the same everywhere.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "components/core/grid2d.hpp"
#include "planner/grid_line.hpp"

namespace detour {

// Which cell values may not be entered. Cells outside the grid are never enterable.
struct GridRule {
  int blocked_from = cell::kOuterRim;  // values >= this (the outer rim and up) are blocked
  bool unknown_is_free = true;         // -1 cells: free (the authors' behaviour) or blocked
};

// Answers "may the vehicle be here / move straight from a to b" on one grid. Holds a pointer:
// the grid must outlive the checker and its cells must not change until the next reset().
// Segment checks skip 8 × 8-cell blocks that hold no blocked cell (summarised lazily, on first
// touch), so a check in open space costs a few block steps instead of one step per cell.
// Not thread-safe (the block summaries are filled in by const calls).
class GridChecker {
 public:
  static constexpr int kBlock = 8;  // cells per block side

  GridChecker() = default;
  GridChecker(const Grid2D& grid, GridRule rule) { reset(grid, rule); }
  void reset(const Grid2D& grid, GridRule rule);

  const Grid2D& grid() const { return *grid_; }
  const GridRule& rule() const { return rule_; }
  bool value_blocked(int8_t v) const { return blocked_lut_[static_cast<uint8_t>(v)] != 0; }
  bool cell_free(int ix, int iy) const { return grid_->inside(ix, iy) && !value_blocked(grid_->at(ix, iy)); }
  bool point_free(double x, double y) const { return cell_free(grid_->cell_x(x), grid_->cell_y(y)); }
  bool point_free(const Eigen::Vector2d& p) const { return point_free(p.x(), p.y()); }
  // True when no cell the segment touches (grid_line's supercover, corners included) is blocked.
  bool segment_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // The same, visiting every cell (no block skipping): the reference for tests.
  bool segment_free_cellwise(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const Grid2D& g = *grid_;
    const uint8_t* lut = blocked_lut_.data();
    return for_each_cell_on_segment(g, a.x(), a.y(), b.x(), b.y(), [&](int ix, int iy) {
      return g.inside(ix, iy) && lut[static_cast<uint8_t>(g.cells[g.index(ix, iy)])] == 0;
    });
  }
  // Centre of the free cell nearest to p (Euclidean, from p to the cell centre); p itself when
  // its cell is free; nullopt when the grid has no free cell at all.
  std::optional<Eigen::Vector2d> nearest_free(const Eigen::Vector2d& p) const;

 private:
  enum : uint8_t { kUnseen = 0, kClear = 1, kDirty = 2 };
  uint8_t block_state(int bx, int by) const;

  const Grid2D* grid_ = nullptr;
  GridRule rule_;
  std::array<uint8_t, 256> blocked_lut_{};  // indexed by the cell value as uint8
  Grid2D coarse_;                           // block geometry only (no cells), for the block walk
  int bw_ = 0, bh_ = 0;
  bool swar_ = false;                       // rule expressible as a bytewise range test
  mutable std::vector<uint8_t> blocks_;
};

// Calls f(ix, iy) for every cell at Chebyshev distance exactly r from (cx, cy) (unclipped),
// for ring searches outward from a cell.
template <class F>
void for_each_cell_on_ring(int cx, int cy, int r, F&& f) {
  for (int ix = cx - r; ix <= cx + r; ++ix) {
    f(ix, cy - r);
    if (r > 0) f(ix, cy + r);
  }
  for (int iy = cy - r + 1; iy <= cy + r - 1; ++iy) {
    f(cx - r, iy);
    f(cx + r, iy);
  }
}

// Length of a polyline.
double path_length(const std::vector<Eigen::Vector2d>& path);

}  // namespace detour
