// PROJECTED_MAP: the altitude band of the OctoMap flattened to a 2-D grid, kept up to date from
// the voxels each frame changes (per column: how many band voxels are known, how many occupied).
#pragma once

#include <cstdint>
#include <vector>

#include "components/core/grid2d.hpp"

namespace detour::mapper {

enum class VoxelState : uint8_t { kUnknown, kFree, kOccupied };

// Columns are addressed by OctoMap keys (key k covers [(k - 32768)·res, (k - 32767)·res)), so
// grid cells and voxel columns coincide. The grid only grows.
class ProjectedMap {
 public:
  explicit ProjectedMap(double resolution_m);
  void clear();
  // Makes the grid cover the columns with keys kx0..kx1, ky0..ky1 (inclusive).
  void ensure(int kx0, int kx1, int ky0, int ky1);
  // `voxels_per_column` band voxels in each of the 2^level × 2^level columns starting at key
  // (kx, ky) went from `before` to `after`. The columns must be covered (ensure).
  void change(int level, int kx, int ky, int voxels_per_column, VoxelState before, VoxelState after);
  const Grid2D& grid() const { return grid_; }
  bool covers(int kx, int ky) const {
    return kx >= kx0_ && ky >= ky0_ && kx < kx0_ + grid_.width && ky < ky0_ + grid_.height;
  }

 private:
  double res_;
  int kx0_ = 0, ky0_ = 0;  // key of grid cell (0, 0)
  Grid2D grid_;
  std::vector<uint16_t> known_, occupied_;  // per cell, band voxels
};

}  // namespace detour::mapper
