// Incrementally maintained projection of the band onto the 2-D grid (see projected_map.hpp).
#include "mapper/projected_map.hpp"

#include <algorithm>
#include <cassert>

namespace detour::mapper {

namespace {
constexpr int kKeyCenter = 32768;  // OctoMap tree_max_val at depth 16
constexpr int kGrowMargin = 128;   // cells added around a growth, so growing is rare
}  // namespace

ProjectedMap::ProjectedMap(double resolution_m) : res_(resolution_m) { clear(); }

void ProjectedMap::clear() {
  grid_ = Grid2D(0.0, 0.0, res_, 0, 0);
  known_.clear();
  occupied_.clear();
  kx0_ = ky0_ = 0;
}

void ProjectedMap::ensure(int kx0, int kx1, int ky0, int ky1) {
  if (grid_.width > 0 && covers(kx0, ky0) && covers(kx1, ky1)) return;
  int nx0 = kx0 - kGrowMargin, nx1 = kx1 + kGrowMargin, ny0 = ky0 - kGrowMargin, ny1 = ky1 + kGrowMargin;
  if (grid_.width > 0) {
    nx0 = std::min(nx0, kx0_);
    ny0 = std::min(ny0, ky0_);
    nx1 = std::max(nx1, kx0_ + grid_.width - 1);
    ny1 = std::max(ny1, ky0_ + grid_.height - 1);
  }
  nx0 = std::max(nx0, 0);
  ny0 = std::max(ny0, 0);
  nx1 = std::min(nx1, 2 * kKeyCenter - 1);
  ny1 = std::min(ny1, 2 * kKeyCenter - 1);
  const int w = nx1 - nx0 + 1, h = ny1 - ny0 + 1;
  Grid2D g((nx0 - kKeyCenter) * res_, (ny0 - kKeyCenter) * res_, res_, w, h, cell::kUnknown);
  std::vector<uint16_t> known(g.cells.size(), 0), occupied(g.cells.size(), 0);
  for (int y = 0; y < grid_.height; ++y) {
    const std::size_t src = grid_.index(0, y);
    const std::size_t dst = g.index(kx0_ - nx0, ky0_ - ny0 + y);
    std::copy_n(grid_.cells.begin() + src, grid_.width, g.cells.begin() + dst);
    std::copy_n(known_.begin() + src, grid_.width, known.begin() + dst);
    std::copy_n(occupied_.begin() + src, grid_.width, occupied.begin() + dst);
  }
  grid_ = std::move(g);
  known_ = std::move(known);
  occupied_ = std::move(occupied);
  kx0_ = nx0;
  ky0_ = ny0;
}

void ProjectedMap::change(int level, int kx, int ky, int voxels_per_column, VoxelState before, VoxelState after) {
  if (before == after || voxels_per_column <= 0) return;
  const int dk = ((after != VoxelState::kUnknown) - (before != VoxelState::kUnknown)) * voxels_per_column;
  const int dox = ((after == VoxelState::kOccupied) - (before == VoxelState::kOccupied)) * voxels_per_column;
  const int n = 1 << level;
  assert(covers(kx, ky) && covers(kx + n - 1, ky + n - 1));
  for (int y = ky - ky0_; y < ky - ky0_ + n; ++y) {
    std::size_t i = grid_.index(kx - kx0_, y);
    for (int x = 0; x < n; ++x, ++i) {
      known_[i] = static_cast<uint16_t>(known_[i] + dk);
      occupied_[i] = static_cast<uint16_t>(occupied_[i] + dox);
      grid_.cells[i] = occupied_[i] > 0 ? cell::kOccupied : (known_[i] > 0 ? cell::kFree : cell::kUnknown);
    }
  }
}

}  // namespace detour::mapper
