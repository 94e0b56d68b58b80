// Point and segment validity on a Grid2D (see path_check.hpp).
#include "planner/path_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace detour {

void GridChecker::reset(const Grid2D& grid, GridRule rule) {
  grid_ = &grid;
  rule_ = rule;
  for (int u = 0; u < 256; ++u) {
    const int v = static_cast<int8_t>(static_cast<uint8_t>(u));
    const bool blocked = v == cell::kUnknown ? !rule.unknown_is_free : v >= rule.blocked_from;
    blocked_lut_[u] = blocked ? 1 : 0;
  }
  coarse_.origin_x = grid.origin_x;
  coarse_.origin_y = grid.origin_y;
  coarse_.resolution = grid.resolution * kBlock;
  bw_ = (grid.width + kBlock - 1) / kBlock;
  bh_ = (grid.height + kBlock - 1) / kBlock;
  swar_ = rule.blocked_from >= 1 && rule.blocked_from <= 127;
  blocks_.assign(static_cast<std::size_t>(bw_) * bh_, kUnseen);
}

uint8_t GridChecker::block_state(int bx, int by) const {
  if (bx < 0 || by < 0 || bx >= bw_ || by >= bh_) return kDirty;
  uint8_t& st = blocks_[static_cast<std::size_t>(by) * bw_ + bx];
  if (st != kUnseen) return st;
  const Grid2D& g = *grid_;
  const int ix0 = bx * kBlock, iy0 = by * kBlock;
  if (!swar_ || ix0 + kBlock > g.width || iy0 + kBlock > g.height) return st = kDirty;  // edge blocks: cellwise
  // Eight cells at a time: byte b (as unsigned) is blocked when 1 <= thr <= b <= 127, or when it
  // is 0xFF (unknown) and unknown counts as blocked.
  constexpr uint64_t kLow = 0x0101010101010101ULL, kHigh = 0x8080808080808080ULL;
  const uint64_t add = static_cast<uint64_t>(128 - rule_.blocked_from) * kLow;
  uint64_t any = 0;
  for (int r = 0; r < kBlock; ++r) {
    uint64_t x;
    std::memcpy(&x, &g.cells[g.index(ix0, iy0 + r)], sizeof x);
    any |= ((x & ~kHigh) + add) & ~x & kHigh;
    if (!rule_.unknown_is_free) any |= (~x - kLow) & x & kHigh;  // bytes equal to 0xFF
  }
  return st = any ? kDirty : kClear;
}

bool GridChecker::segment_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const Eigen::Vector2d d = b - a;
  if (std::abs(d.x()) + std::abs(d.y()) < coarse_.resolution) return segment_free_cellwise(a, b);
  const double bs = coarse_.resolution;
  return for_each_cell_on_segment(coarse_, a.x(), a.y(), b.x(), b.y(), [&](int bx, int by) {
    if (block_state(bx, by) == kClear) return true;
    // The part of the segment inside this block (closed box, padded), checked cell by cell.
    double t0 = 0.0, t1 = 1.0;
    const double lo[2] = {coarse_.origin_x + bx * bs, coarse_.origin_y + by * bs};
    const double pa[2] = {a.x(), a.y()}, pd[2] = {d.x(), d.y()};
    for (int k = 0; k < 2; ++k) {
      if (std::abs(pd[k]) < 1e-15) continue;
      double e0 = (lo[k] - pa[k]) / pd[k], e1 = (lo[k] + bs - pa[k]) / pd[k];
      if (e0 > e1) std::swap(e0, e1);
      t0 = std::max(t0, e0);
      t1 = std::min(t1, e1);
    }
    const double pad = 1e-9;
    t0 = std::max(0.0, t0 - pad);
    t1 = std::min(1.0, t1 + pad);
    if (t0 > t1) t0 = 0.0, t1 = 1.0;  // numerically empty: check it all rather than skip
    return segment_free_cellwise(a + t0 * d, a + t1 * d);
  });
}

std::optional<Eigen::Vector2d> GridChecker::nearest_free(const Eigen::Vector2d& p) const {
  const Grid2D& g = *grid_;
  if (point_free(p)) return p;
  if (g.width <= 0 || g.height <= 0) return std::nullopt;
  // Ring search around p's cell (clamped into the grid); every cell centre on the ring at
  // Chebyshev distance r is at least r - 1 cells from p, which bounds when the search may stop.
  const int cx = std::clamp(g.cell_x(p.x()), 0, g.width - 1), cy = std::clamp(g.cell_y(p.y()), 0, g.height - 1);
  const double px = (p.x() - g.origin_x) / g.resolution, py = (p.y() - g.origin_y) / g.resolution;
  double best = std::numeric_limits<double>::infinity();
  int bx = -1, by = -1;
  const int max_r = std::max(g.width, g.height);
  auto consider = [&](int ix, int iy) {
    if (!cell_free(ix, iy)) return;
    const double dx = ix + 0.5 - px, dy = iy + 0.5 - py, d = dx * dx + dy * dy;
    if (d < best) best = d, bx = ix, by = iy;
  };
  for (int r = 0; r <= max_r; ++r) {
    const double lower = std::max(0.0, r - 1.0);
    if (bx >= 0 && lower * lower > best) break;
    for_each_cell_on_ring(cx, cy, r, consider);
  }
  if (bx < 0) return std::nullopt;
  return Eigen::Vector2d(g.center_x(bx), g.center_y(by));
}

double path_length(const std::vector<Eigen::Vector2d>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

}  // namespace detour
