// Visibility-graph shortest path with lazy edge checks (see visibility.hpp).
#include "planner/visibility.hpp"

#include "components/core/demand.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace detour {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
enum : uint8_t { kUnseen = 0, kTentative = 1, kVerified = 2, kClosed = 3 };

}  // namespace

void VisibilityPlanner::start_bitmap(const GridChecker& check) {
  const Grid2D& g = check.grid();
  gw_ = g.width;
  gh_ = g.height;
  words_ = (gw_ + 63) / 64;
  bits_.resize(static_cast<std::size_t>(gh_) * words_);
  band_.assign(static_cast<std::size_t>((gh_ + 7) / 8) * words_, 0);
}

void VisibilityPlanner::build_bitmap(const GridChecker& check) {
  start_bitmap(check);
  for (int iy = 0; iy < gh_; ++iy) build_row(check, iy);
}

void VisibilityPlanner::build_row(const GridChecker& check, int iy) {
  const Grid2D& g = check.grid();
  const GridRule& rule = check.rule();
  // The rule as a bytewise test: blocked when blocked_from <= v (signed), or v is unknown (-1)
  // and unknown counts as blocked; other rules go cell by cell.
  const bool bytewise = rule.blocked_from >= 1 && rule.blocked_from <= 127;
  {
    const int8_t* row = &g.cells[g.index(0, iy)];
    uint64_t* out = &bits_[static_cast<std::size_t>(iy) * words_];
    int k = 0;  // words done
#if defined(__SSE2__)
    if (bytewise) {
      const __m128i below = _mm_set1_epi8(static_cast<char>(rule.blocked_from - 1));
      const __m128i unknown = _mm_set1_epi8(static_cast<char>(cell::kUnknown));
      const bool unknown_blocked = !rule.unknown_is_free;
      auto mask16 = [&](const int8_t* c) -> uint64_t {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(c));
        __m128i blk = _mm_cmpgt_epi8(v, below);
        if (unknown_blocked) blk = _mm_or_si128(blk, _mm_cmpeq_epi8(v, unknown));
        return static_cast<uint32_t>(_mm_movemask_epi8(blk));
      };
      for (; (k + 1) * 64 <= gw_; ++k) {
        const int8_t* c = row + k * 64;
        out[k] = mask16(c) | mask16(c + 16) << 16 | mask16(c + 32) << 32 | mask16(c + 48) << 48;
      }
      // The row's last word: 16 cells at a time while the loads stay inside the grid (they may
      // reach into the next row; those bits are cleared).
      if (k < words_) {
        uint64_t m = 0;
        int ix = k * 64;
        const int8_t* end = g.cells.data() + g.cells.size();
        for (; ix < gw_ && row + ix + 16 <= end; ix += 16) m |= mask16(row + ix) << (ix & 63);
        for (; ix < gw_; ++ix)
          if (check.value_blocked(row[ix])) m |= uint64_t{1} << (ix & 63);
        out[k++] = m & (~uint64_t{0} >> (63 - ((gw_ - 1) & 63)));
      }
    }
#endif
    for (; k < words_; ++k) {
      uint64_t m = 0;
      for (int ix = k * 64; ix < std::min(gw_, (k + 1) * 64); ++ix)
        if (check.value_blocked(row[ix])) m |= uint64_t{1} << (ix & 63);
      out[k] = m;
    }
    uint64_t* band = &band_[static_cast<std::size_t>(iy >> 3) * words_];
    for (int w = 0; w < words_; ++w) band[w] |= out[w];
  }
}

bool VisibilityPlanner::bitmap_and_corners(const GridChecker& check, int max_corners, double offset_m) {
  // Row by row, so that a map with too many corners is given up on part way, as soon as it is
  // known; a window's corners need the row above it (the staircase rule), so they lag one row.
  start_bitmap(check);
  for (int iy = 0; iy < gh_; ++iy) {
    build_row(check, iy);
    if (iy >= 2 && gw_ >= 2 && !window_corners(check, iy - 1, max_corners, offset_m)) return false;
  }
  return gh_ < 2 || gw_ < 2 || window_corners(check, gh_ - 1, max_corners, offset_m);
}

bool VisibilityPlanner::window_corners(const GridChecker& check, int j, int max_corners, double offset_m) {
  const Grid2D& g = check.grid();
  // A convex corner is a 2 × 2 window (columns i-1, i; rows j-1, j) with exactly one blocked cell;
  // 64 windows at a time: bit i of b00 is cell (i-1, j-1), of b10 cell (i, j-1), and so on.
  {
    const uint64_t* lo = &bits_[static_cast<std::size_t>(j - 1) * words_];
    const uint64_t* hi = &bits_[static_cast<std::size_t>(j) * words_];
    uint64_t change = 0;  // (a loop, not std::equal: that calls memcmp for a few words, on every row)
    for (int k = 0; k < words_; ++k) change |= lo[k] ^ hi[k];
    if (change == 0) return true;  // most rows: no change from the row below
    uint64_t carry_lo = 0, carry_hi = 0;
    for (int k = 0; k < words_; ++k) {
      const uint64_t b10 = lo[k], b11 = hi[k];
      const uint64_t b00 = (b10 << 1) | carry_lo, b01 = (b11 << 1) | carry_hi;
      carry_lo = b10 >> 63;
      carry_hi = b11 >> 63;
      const uint64_t two = (b00 & b10) | (b01 & b11) | ((b00 | b10) & (b01 | b11));  // at least two blocked
      uint64_t x = (b00 ^ b10 ^ b01 ^ b11) & ~two;
      if (k == 0) x &= ~uint64_t{1};                                          // no window left of column 0
      if (k == words_ - 1 && (gw_ & 63) != 0) x &= (uint64_t{1} << (gw_ & 63)) - 1;  // nor right of the grid
      while (x != 0) {
        const int bit = std::countr_zero(x);
        x &= x - 1;
        const int i = k * 64 + bit;
        const bool c00 = (b00 >> bit) & 1, c10 = (b10 >> bit) & 1, c01 = (b01 >> bit) & 1, c11 = (b11 >> bit) & 1;
        // Offset away from the one blocked cell, into the diagonally opposite free cell.
        const double sx = (c00 || c01) ? 1.0 : -1.0, sy = (c00 || c10) ? 1.0 : -1.0;
        // A corner in the middle of a 45° staircase (the blocked cell's two diagonal neighbours
        // across the free side cells are blocked too) is never a strict bend of a shortest path:
        // a path wrapping it would have to arrive at least as steep as it leaves (see
        // visibility.hpp). Round-inflated maps have many (world2: 28 of 82).
        const int bx = sx > 0 ? -1 : 1, by = sy > 0 ? -1 : 1;  // towards the blocked cell
        const int cx = bx > 0 ? i : i - 1, cy = by > 0 ? j : j - 1;
        if (blocked_bit(cx + bx, cy - by) && blocked_bit(cx - bx, cy + by)) continue;
        if (static_cast<int>(p_.size()) - 2 >= max_corners) return false;
        p_.emplace_back(g.origin_x + i * g.resolution + sx * offset_m, g.origin_y + j * g.resolution + sy * offset_m);
        sign_.push_back((c00 || c11) ? 1 : -1);
        block_.emplace_back(-sx, -sy);
      }
    }
  }
  return true;
}

namespace {

constexpr double kEps = 1e-6;  // [cells] margin for what the supercover walk may or must visit

// Whether row holds a set bit in columns [a, b] (0 <= a <= b < 64 · words).
bool any_bit(const uint64_t* row, int a, int b) {
  const int wa = a >> 6, wb = b >> 6;
  const uint64_t lo = ~uint64_t{0} << (a & 63), hi = ~uint64_t{0} >> (63 - (b & 63));
  if (wa == wb) return (row[wa] & lo & hi) != 0;
  if ((row[wa] & lo) != 0) return true;
  for (int k = wa + 1; k < wb; ++k)
    if (row[k] != 0) return true;
  return (row[wb] & hi) != 0;
}

// The cells [lo, hi] of line k (t in (k, k+1); a row when t is y, a column when t is x) whose open
// interior the segment (s0, t0)-(s1, t1) surely passes through (in cell units); none when lo > hi.
// The margins cover kEps and the rounding of s(t), so the supercover walk visits every one of them.
void sure_cells(double s0, double t0, double s1, double t1, int k, int& lo, int& hi) {
  lo = 1;
  hi = 0;
  const double ds = s1 - s0, dt = t1 - t0;
  double u, v, grow = kEps;
  if (dt == 0.0) {
    if (!(t0 > k + kEps && t0 < k + 1 - kEps)) return;
    u = std::min(s0, s1);
    v = std::max(s0, s1);
  } else {
    const double y0 = std::max(std::min(t0, t1), k + kEps), y1 = std::min(std::max(t0, t1), k + 1 - kEps);
    if (y0 > y1) return;
    const double slope = ds / dt;
    grow += std::abs(slope) * (kEps + 1e-12);
    u = s0 + (y0 - t0) * slope;
    v = s0 + (y1 - t0) * slope;
    if (u > v) std::swap(u, v);
    u = std::max(u, std::min(s0, s1));
    v = std::min(v, std::max(s0, s1));
  }
  lo = static_cast<int>(std::floor(u + grow));
  hi = static_cast<int>(std::floor(v - grow));
}

}  // namespace

bool VisibilityPlanner::surely_blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Witness& w) {
  // Each run is a rectangle of blocked cells. A segment through a point kEps or more inside it
  // passes through the open interior of one of its cells over a length of at least ~kEps (it
  // leaves the rectangle on both sides, or starts in it), unless it runs along a grid line inside
  // it: axis-parallel segments go cell by cell (sure_cells). Otherwise the exact segment-box test
  // (bounding boxes overlap, and the box's corners are not all on one side of the line), without
  // a division: this runs for every offered edge into a witnessed vertex.
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  if (dx != 0.0 && dy != 0.0) {
    const double ax = a.x(), ay = a.y(), lx = std::min(ax, b.x()), hx = std::max(ax, b.x());
    const double ly = std::min(ay, b.y()), hy = std::max(ay, b.y());
    auto crosses = [&](double x0, double y0, double x1, double y1) {
      x0 += kEps;
      y0 += kEps;
      x1 -= kEps;
      y1 -= kEps;
      if ((hx < x0) | (lx > x1) | (hy < y0) | (ly > y1)) return false;
      const double f00 = dx * (y0 - ay) - dy * (x0 - ax), f10 = dx * (y0 - ay) - dy * (x1 - ax);
      const double f01 = dx * (y1 - ay) - dy * (x0 - ax), f11 = dx * (y1 - ay) - dy * (x1 - ax);
      return !(((f00 > 0.0) & (f10 > 0.0) & (f01 > 0.0) & (f11 > 0.0)) |
               ((f00 < 0.0) & (f10 < 0.0) & (f01 < 0.0) & (f11 < 0.0)));
    };
    return crosses(w.c0, w.iy, w.c1 + 1.0, w.iy + 1.0) || crosses(w.ix, w.r0, w.ix + 1.0, w.r1 + 1.0);
  }
  int lo, hi;
  sure_cells(a.x(), a.y(), b.x(), b.y(), w.iy, lo, hi);
  if (std::max(lo, w.c0) <= std::min(hi, w.c1)) return true;
  sure_cells(a.y(), a.x(), b.y(), b.x(), w.ix, lo, hi);
  return std::max(lo, w.r0) <= std::min(hi, w.r1);
}

VisibilityPlanner::Witness VisibilityPlanner::witness_at(int ix, int iy) const {
  Witness w{iy, ix, ix, ix, iy, iy};
  // The blocked run along the row, a word at a time (bits past the grid's width are clear).
  const uint64_t* row = &bits_[static_cast<std::size_t>(iy) * words_];
  int k = ix >> 6;
  uint64_t m = ~row[k] & (~uint64_t{0} << (ix & 63));
  while (m == 0 && k + 1 < words_) m = ~row[++k];
  w.c1 = m == 0 ? gw_ - 1 : k * 64 + std::countr_zero(m) - 1;
  k = ix >> 6;
  m = (ix & 63) == 0 ? 0 : ~row[k] & ((uint64_t{1} << (ix & 63)) - 1);
  while (m == 0 && k > 0) m = ~row[--k];
  w.c0 = m == 0 ? 0 : k * 64 + 63 - std::countl_zero(m) + 1;
  // Along the column, at most kColumnRun cells each way (a shorter run is as valid a witness).
  constexpr int kColumnRun = 64;
  while (w.r1 + 1 < gh_ && w.r1 - iy < kColumnRun && blocked_bit(ix, w.r1 + 1)) ++w.r1;
  while (w.r0 > 0 && iy - w.r0 < kColumnRun && blocked_bit(ix, w.r0 - 1)) --w.r0;
  return w;
}

bool VisibilityPlanner::segment_free(const GridChecker& check, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                     Witness* witness) const {
  const Grid2D& g = check.grid();
  return segment_free(check, a, b, {(a.x() - g.origin_x) / g.resolution, (a.y() - g.origin_y) / g.resolution},
                      {(b.x() - g.origin_x) / g.resolution, (b.y() - g.origin_y) / g.resolution}, witness);
}

bool VisibilityPlanner::segment_free(const GridChecker& check, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                     const Eigen::Vector2d& ca, const Eigen::Vector2d& cb, Witness* witness) const {
  // In cell units (ca, cb). The supercover walk (grid_line.hpp) visits every cell whose open interior the
  // segment passes through and, when its end b does not lie on a grid line, no cell farther than
  // its 1e-12 tolerance from the segment. Row by row, with [x_lo, x_hi] the segment's x-range
  // over the row's strip: cells [floor(x_lo - grow), floor(x_hi + grow)] hold every cell it may
  // visit; sure_cells() those it surely visits. Rows are taken from b's end, so that a witness is
  // the blocked cell nearest b.
  if (witness) witness->iy = -1;
  const double fx0 = ca.x(), fy0 = ca.y(), fx1 = cb.x(), fy1 = cb.y();
  const double dx = fx1 - fx0, dy = fy1 - fy0;
  if (dy != 0.0 && std::abs(dy) < 1e-3) return check.segment_free(a, b);  // x(y) ill-conditioned
  // An end on a grid line: the walk may not meet its end cell exactly there and then runs a step or
  // two past the end (grid_line.hpp's guard), so only the walk itself can say the segment is free;
  // the cells before the end it visits all the same, so a blocked cell on the way still decides.
  auto on_line = [](double f) { return std::abs(f - std::floor(f + 0.5)) < 1e-6; };
  const bool end_on_line = on_line(fx1) || on_line(fy1);
  const double xmin = std::min(fx0, fx1), xmax = std::max(fx0, fx1);
  const double ylo = std::min(fy0, fy1), yhi = std::max(fy0, fy1);
  const double slope = dy != 0.0 ? dx / dy : 0.0;
  const double grow = kEps + std::abs(slope) * (kEps + 1e-12);
  const int r_lo = static_cast<int>(std::floor(ylo - kEps)), r_hi = static_cast<int>(std::floor(yhi + kEps));
  if (r_lo < 0 || r_hi >= gh_ || std::floor(xmin - grow) < 0 || std::floor(xmax + grow) >= gw_)
    return check.segment_free(a, b);  // touches the grid's edge
  // The segment's x-range over y in [y0, y1] ∩ [ylo, yhi] (not empty here).
  auto x_range = [&](double y0, double y1, double& xa, double& xb) {
    if (dy == 0.0) {
      xa = xmin;
      xb = xmax;
      return;
    }
    double u = fx0 + (std::max(y0, ylo) - fy0) * slope, v = fx0 + (std::min(y1, yhi) - fy0) * slope;
    if (u > v) std::swap(u, v);
    xa = std::max(u, xmin);
    xb = std::min(v, xmax);
  };
  auto cell = [](double x) { return static_cast<int>(std::floor(x)); };
  const bool down = fy1 >= fy0;  // b at the top: rows from r_hi down
  const int step = down ? -1 : 1;
  bool graze = false;
  double xa, xb;
  for (int band = (down ? r_hi : r_lo) >> 3; down ? band >= (r_lo >> 3) : band <= (r_hi >> 3); band += step) {
    const int ra = std::max(r_lo, band * 8), rb = std::min(r_hi, band * 8 + 7);
    x_range(ra, rb + 1, xa, xb);
    if (!any_bit(&band_[static_cast<std::size_t>(band) * words_], cell(xa - grow), cell(xb + grow)))
      continue;  // no blocked cell in the band's columns the segment may touch
    for (int iy = down ? rb : ra; down ? iy >= ra : iy <= rb; iy += step) {
      const uint64_t* row = &bits_[static_cast<std::size_t>(iy) * words_];
      x_range(iy, iy + 1, xa, xb);
      if (!any_bit(row, cell(xa - grow), cell(xb + grow))) continue;
      int sa, sb;
      sure_cells(fx0, fy0, fx1, fy1, iy, sa, sb);
      if (sa <= sb && any_bit(row, sa, sb)) {
        if (witness) {  // the blocked cell of [sa, sb] nearest b
          int ix = fx1 >= fx0 ? sb : sa;
          while (!blocked_bit(ix, iy)) ix += fx1 >= fx0 ? -1 : 1;
          *witness = witness_at(ix, iy);
        }
        return false;
      }
      graze = true;
    }
  }
  return graze || end_on_line ? check.segment_free(a, b) : true;
}

VisibilityPlanner::Result VisibilityPlanner::solve(const GridChecker& check, const Eigen::Vector2d& start,
                                                   const Eigen::Vector2d& goal, int max_corners,
                                                   std::vector<Eigen::Vector2d>& path, double offset_m,
                                                   bool straight_blocked) {
  Result r;
  path.clear();
  p_.assign({start, goal});
  sign_.assign(2, 0);
  block_.assign(2, Eigen::Vector2d::Zero());
  const bool few = bitmap_and_corners(check, max_corners, offset_m);
  r.segment_checks += !straight_blocked;
  if (!straight_blocked &&
      (few ? segment_free(check, start, goal) : check.segment_free(start, goal))) {  // (the bitmap is part-built)
    r.found = true;
    path = {start, goal};
    return r;
  }
  if (!few) {
    r.too_many_corners = true;
    r.corners = static_cast<int>(p_.size()) - 2;
    return r;
  }
  const int n = static_cast<int>(p_.size());
  r.corners = n - 2;
  h_.resize(n);
  for (int v = 0; v < n; ++v) h_[v] = (goal - p_[v]).norm();
  g_.assign(n, kInf);
  tent_.assign(n, kInf);
  par_.assign(n, -1);
  state_.assign(n, kUnseen);
  closed_list_.clear();
  heap_.clear();
  const Grid2D& grid = check.grid();
  pc_.resize(n);
  for (int v = 0; v < n; ++v)
    pc_[v] = {(p_[v].x() - grid.origin_x) / grid.resolution, (p_[v].y() - grid.origin_y) / grid.resolution};
  witnesses_.resize(static_cast<std::size_t>(n) * kWitnesses);
  witness_count_.assign(n, 0);
  // Whether a wall that blocked an earlier edge into v blocks u → v as well (no grid check needed).
  auto witnessed = [&](int u, int v) {
    const int k = std::min<int>(witness_count_[v], kWitnesses);
    for (int i = 0; i < k; ++i)
      if (surely_blocked(pc_[u], pc_[v], witnesses_[static_cast<std::size_t>(v) * kWitnesses + i])) {
        DETOUR_ASSERT(!check.segment_free(p_[u], p_[v]));
        return true;
      }
    return false;
  };
  const auto cmp = std::greater<>();
  auto push = [&](int v) {
    heap_.push_back({tent_[v] + h_[v], v});
    std::push_heap(heap_.begin(), heap_.end(), cmp);
  };
  // Whether u → v can be an edge of a shortest path: the line stays tangent at both corners
  // (sign · dx · dy <= 0; start and goal have sign 0), and the path bends round u's blocked cell,
  // not away from it (taut: turn · side >= 0, side 0 where there is no bend). The loops below run
  // over every vertex at every close and over every closed vertex at every failed edge; cold
  // branch predictors made them the A*'s main cost, so the tests run two vertices at a time
  // without branches over structure-of-arrays copies (padded to an even count), into bit masks
  // of the few vertices that pass.
  const int np = (n + 1) & ~1;
  px_.assign(np, 0.0);
  py_.assign(np, 0.0);
  sgn_.assign(np, 0.0);
  lim_.assign(np, -kInf);  // tent_ while a vertex is open; -inf once closed (and for the padding)
  for (int v = 0; v < n; ++v) {
    px_[v] = p_[v].x();
    py_[v] = p_[v].y();
    sgn_[v] = sign_[v];
    lim_[v] = v == 0 ? -kInf : kInf;
  }
  // The closed vertices in closing order: position, cost, sign, incoming edge, taut-test side
  // (0: none) and index (as a double, for the vector compares); one slot of padding.
  closed_.assign(static_cast<std::size_t>(kClosedFields) * (np + 2), 0.0);
  int nc = 0;
  auto cf = [&](int field) { return &closed_[static_cast<std::size_t>(field) * (np + 2)]; };
  double *cx = cf(0), *cy = cf(1), *cg = cf(2), *csg = cf(3), *cix = cf(4), *ciy = cf(5), *cside = cf(6),
         *cid = cf(7), *cand = cf(8);
  // Closes u and offers every vertex a tentative edge from it (checked only when popped).
  auto close = [&](int u) {
    state_[u] = kClosed;
    lim_[u] = -kInf;
    closed_list_.push_back(u);
    double ix = 0.0, iy = 0.0, side = 0.0;
    if (u >= 2 && par_[u] >= 0) {
      ix = px_[u] - px_[par_[u]];
      iy = py_[u] - py_[par_[u]];
      side = ix * block_[u].y() - iy * block_[u].x();
    }
    const double ux = px_[u], uy = py_[u], gu = g_[u], su = sgn_[u];
    cx[nc] = ux;
    cy[nc] = uy;
    cg[nc] = gu;
    csg[nc] = su;
    cix[nc] = ix;
    ciy[nc] = iy;
    cside[nc] = side;
    cid[nc] = u;
    ++nc;
    for (int base = 0; base < np; base += 64) {
      // Bit k: vertex base + k passes the tangent and taut tests, is open, and the cost test
      // without the square root (a superset of gu + |uv| < tent_[v]; most vertices fail here).
      uint64_t m = 0;
      const int end = std::min(np, base + 64);
#if defined(__SSE2__)
      const __m128d vux = _mm_set1_pd(ux), vuy = _mm_set1_pd(uy), vgu = _mm_set1_pd(gu), vsu = _mm_set1_pd(su);
      const __m128d vix = _mm_set1_pd(ix), viy = _mm_set1_pd(iy), vside = _mm_set1_pd(side);
      const __m128d zero = _mm_setzero_pd(), slack = _mm_set1_pd(1.0 + 1e-9);
      for (int v = base; v < end; v += 2) {
        const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&px_[v]), vux), dy = _mm_sub_pd(_mm_loadu_pd(&py_[v]), vuy);
        const __m128d s = _mm_mul_pd(dx, dy), d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
        const __m128d room = _mm_sub_pd(_mm_loadu_pd(&lim_[v]), vgu);
        __m128d ok = _mm_and_pd(_mm_cmple_pd(_mm_mul_pd(vsu, s), zero),
                                _mm_cmple_pd(_mm_mul_pd(_mm_loadu_pd(&sgn_[v]), s), zero));
        ok = _mm_and_pd(ok, _mm_cmpge_pd(_mm_mul_pd(_mm_sub_pd(_mm_mul_pd(vix, dy), _mm_mul_pd(viy, dx)), vside), zero));
        ok = _mm_and_pd(ok, _mm_cmpgt_pd(room, zero));
        ok = _mm_and_pd(ok, _mm_cmple_pd(d2, _mm_mul_pd(_mm_mul_pd(room, room), slack)));
        m |= static_cast<uint64_t>(_mm_movemask_pd(ok)) << (v - base);
      }
#else
      for (int v = base; v < end; ++v) {
        const double dx = px_[v] - ux, dy = py_[v] - uy, s = dx * dy, d2 = dx * dx + dy * dy, room = lim_[v] - gu;
        const bool ok = (su * s <= 0.0) & (sgn_[v] * s <= 0.0) & ((ix * dy - iy * dx) * side >= 0.0) & (room > 0.0) &
                        (d2 <= room * room * (1.0 + 1e-9));
        m |= static_cast<uint64_t>(ok) << (v - base);
      }
#endif
      while (m != 0) {
        const int v = base + std::countr_zero(m);
        m &= m - 1;
        const double dx = px_[v] - ux, dy = py_[v] - uy;
        const double c = gu + std::sqrt(dx * dx + dy * dy);
        if (!(c < tent_[v]) || (witness_count_[v] != 0 && witnessed(u, v))) continue;
        tent_[v] = lim_[v] = c;
        par_[v] = u;
        state_[v] = kTentative;
        push(v);
      }
    }
  };
  // After the failed edge (tc, tu) into v: the next cheapest closed vertex in (cost, vertex) order
  // whose edge is tangent, taut and not witnessed becomes v's tentative parent (none: -1).
  auto next_parent = [&](int v, double tc, int tu) {
    const double vx = px_[v], vy = py_[v], sv = sgn_[v];
    // cand[k]: the cost through closed vertex k where it passes the tests and comes after (tc, tu).
#if defined(__SSE2__)
    const __m128d vvx = _mm_set1_pd(vx), vvy = _mm_set1_pd(vy), vsv = _mm_set1_pd(sv), zero = _mm_setzero_pd();
    const __m128d vtc = _mm_set1_pd(tc), vtu = _mm_set1_pd(tu), inf = _mm_set1_pd(kInf);
    for (int k = 0; k < nc; k += 2) {
      const __m128d dx = _mm_sub_pd(vvx, _mm_loadu_pd(&cx[k])), dy = _mm_sub_pd(vvy, _mm_loadu_pd(&cy[k]));
      const __m128d s = _mm_mul_pd(dx, dy);
      __m128d ok = _mm_and_pd(_mm_cmple_pd(_mm_mul_pd(_mm_loadu_pd(&csg[k]), s), zero), _mm_cmple_pd(_mm_mul_pd(vsv, s), zero));
      ok = _mm_and_pd(ok, _mm_cmpge_pd(_mm_mul_pd(_mm_sub_pd(_mm_mul_pd(_mm_loadu_pd(&cix[k]), dy),
                                                              _mm_mul_pd(_mm_loadu_pd(&ciy[k]), dx)),
                                                   _mm_loadu_pd(&cside[k])),
                                        zero));
      const __m128d c = _mm_add_pd(_mm_loadu_pd(&cg[k]), _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy))));
      ok = _mm_and_pd(ok, _mm_or_pd(_mm_cmpgt_pd(c, vtc),
                                    _mm_and_pd(_mm_cmpeq_pd(c, vtc), _mm_cmpgt_pd(_mm_loadu_pd(&cid[k]), vtu))));
      _mm_storeu_pd(&cand[k], _mm_or_pd(_mm_and_pd(ok, c), _mm_andnot_pd(ok, inf)));
    }
#else
    for (int k = 0; k < nc; ++k) {
      const double dx = vx - cx[k], dy = vy - cy[k], s = dx * dy;
      const double c = cg[k] + std::sqrt(dx * dx + dy * dy);
      const bool ok = (csg[k] * s <= 0.0) & (sv * s <= 0.0) & ((cix[k] * dy - ciy[k] * dx) * cside[k] >= 0.0) &
                      ((c > tc) | ((c == tc) & (cid[k] > tu)));
      cand[k] = ok ? c : kInf;
    }
#endif
    for (;;) {  // the least candidate; a witnessed one drops out and the next is taken
      int best = -1;
      double bc = kInf, bu = kInf;
      for (int k = 0; k < nc; ++k) {
        const bool better = (cand[k] < bc) | ((cand[k] == bc) & (cid[k] < bu) & (cand[k] < kInf));
        bc = better ? cand[k] : bc;
        bu = better ? cid[k] : bu;
        best = better ? k : best;
      }
      if (best < 0) return;
      const int u = static_cast<int>(bu);
      if (witnessed(u, v)) {
        cand[best] = kInf;
        continue;
      }
      tent_[v] = lim_[v] = bc;
      par_[v] = u;
      return;
    }
  };
  g_[0] = 0.0;
  par_[0] = -1;
  close(0);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const auto [f, v] = heap_.back();
    heap_.pop_back();
    if (state_[v] == kClosed || f != tent_[v] + h_[v]) continue;  // stale
    if (state_[v] == kTentative) {
      ++r.segment_checks;
      Witness w;
      const bool free = segment_free(check, p_[par_[v]], p_[v], pc_[par_[v]], pc_[v], &w);
      DETOUR_ASSERT(free == check.segment_free(p_[par_[v]], p_[v]));
      if (free) {
        state_[v] = kVerified;
      } else {
        // The wall nearest v on this edge: the edges from most other closed vertices cross it too.
        if (w.iy >= 0) witnesses_[static_cast<std::size_t>(v) * kWitnesses + witness_count_[v]++ % kWitnesses] = w;
        // Lazy again: the next cheapest closed vertex becomes v's tentative parent, checked only
        // if v comes up again (most hidden corners never do: their f grows past the goal's).
        const double tc = tent_[v];
        const int tu = par_[v];
        tent_[v] = lim_[v] = kInf;
        par_[v] = -1;
        state_[v] = kUnseen;
        next_parent(v, tc, tu);
        if (par_[v] >= 0) {
          state_[v] = kTentative;
          push(v);
        }
        continue;
      }
    }
    g_[v] = tent_[v];
    if (v == 1) {
      state_[v] = kClosed;
      break;
    }
    close(v);
  }
  if (state_[1] == kClosed) {
    for (int v = 1; v >= 0; v = par_[v]) path.push_back(p_[v]);
    std::reverse(path.begin(), path.end());
    r.found = true;
  }
  return r;
}

}  // namespace detour
