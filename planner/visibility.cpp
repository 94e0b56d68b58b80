// Visibility-graph shortest path with lazy edge checks (see visibility.hpp).
#include "planner/visibility.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <functional>
#include <limits>

namespace detour {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
enum : uint8_t { kUnseen = 0, kTentative = 1, kVerified = 2, kClosed = 3 };

// A path can only wrap round a corner vertex, never turn into its blocked cell: the line through
// it must stay out of the blocked quadrant on both sides (as planner/optimum.cpp).
bool tangent(int8_t sign, const Eigen::Vector2d& d) {
  const double s = d.x() * d.y();
  return sign > 0 ? s <= 0.0 : s >= 0.0;
}

}  // namespace

bool VisibilityPlanner::find_corners(const GridChecker& check, int max_corners, double offset_m) {
  const Grid2D& g = check.grid();
  const int w = g.width, h = g.height;
  if (w < 2 || h < 2) return true;
  // A 2 × 2 window holds exactly one blocked cell only where its two rows differ, so only columns
  // where row j's cells differ from row j-1's (eight at a time) are looked at; on square-inflated
  // maps that is the obstacles' top and bottom edges.
  for (int j = 1; j < h; ++j) {
    const int8_t* lo = &g.cells[g.index(0, j - 1)];
    const int8_t* hi = &g.cells[g.index(0, j)];
    if (std::memcmp(lo, hi, static_cast<std::size_t>(w)) == 0) continue;
    int last_i = 0;  // windows up to this column are done
    for (int k = 0; k < w; k += 8) {
      uint64_t x = 0;
      if (k + 8 <= w) {
        uint64_t a, b;
        std::memcpy(&a, lo + k, 8);
        std::memcpy(&b, hi + k, 8);
        x = a ^ b;
      } else {
        for (int t = 0; k + t < w; ++t)
          if (lo[k + t] != hi[k + t]) x |= uint64_t{0xff} << (8 * t);
      }
      while (x != 0) {
        const int byte = std::countr_zero(x) / 8;
        x = byte == 7 ? 0 : x & ~((uint64_t{1} << (8 * (byte + 1))) - 1);  // drop this byte and those below
        const int c = k + byte;
        // Windows (c-1, c) and (c, c+1), i.e. right-hand columns i = c and c + 1.
        for (int i = std::max(c, last_i + 1); i <= std::min(c + 1, w - 1); ++i) {
          last_i = i;
          const bool b00 = check.value_blocked(lo[i - 1]), b10 = check.value_blocked(lo[i]);
          const bool b01 = check.value_blocked(hi[i - 1]), b11 = check.value_blocked(hi[i]);
          if (b00 + b10 + b01 + b11 != 1) continue;
          // Offset away from the one blocked cell, into the diagonally opposite free cell.
          const double sx = (b00 || b01) ? 1.0 : -1.0, sy = (b00 || b10) ? 1.0 : -1.0;
          // A corner in the middle of a 45° staircase (the blocked cell's two diagonal neighbours
          // across the free side cells are blocked too) is never a strict bend of a shortest path:
          // a path wrapping it would have to arrive at least as steep as it leaves (see
          // visibility.hpp). Round-inflated maps have many (world2: 28 of 82).
          const int bx = sx > 0 ? -1 : 1, by = sy > 0 ? -1 : 1;  // towards the blocked cell
          const int cx = bx > 0 ? i : i - 1, cy = by > 0 ? j : j - 1;
          if (!check.cell_free(cx + bx, cy - by) && !check.cell_free(cx - bx, cy + by)) continue;
          if (static_cast<int>(p_.size()) - 2 >= max_corners) return false;
          p_.emplace_back(g.origin_x + i * g.resolution + sx * offset_m, g.origin_y + j * g.resolution + sy * offset_m);
          sign_.push_back((b00 || b11) ? 1 : -1);
          block_.emplace_back(-sx, -sy);
        }
      }
    }
  }
  return true;
}

VisibilityPlanner::Result VisibilityPlanner::solve(const GridChecker& check, const Eigen::Vector2d& start,
                                                   const Eigen::Vector2d& goal, int max_corners,
                                                   std::vector<Eigen::Vector2d>& path, double offset_m) {
  Result r;
  path.clear();
  ++r.segment_checks;
  if (check.segment_free(start, goal)) {
    r.found = true;
    path = {start, goal};
    return r;
  }
  p_.assign({start, goal});
  sign_.assign(2, 0);
  block_.assign(2, Eigen::Vector2d::Zero());
  if (!find_corners(check, max_corners, offset_m)) {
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
  const auto cmp = std::greater<>();
  auto push = [&](int v) {
    heap_.push_back({tent_[v] + h_[v], v});
    std::push_heap(heap_.begin(), heap_.end(), cmp);
  };
  // Whether u → v (d = p_v − p_u, u closed) can be an edge of a shortest path: the line stays
  // tangent at both corners, and the path bends round u's blocked cell, not away from it (taut).
  auto edge_ok = [&](int u, int v, const Eigen::Vector2d& d) {
    if ((u >= 2 && !tangent(sign_[u], d)) || (v >= 2 && !tangent(sign_[v], d))) return false;
    if (u < 2 || par_[u] < 0) return true;
    const Eigen::Vector2d in = p_[u] - p_[par_[u]];
    const double turn = in.x() * d.y() - in.y() * d.x();
    const double side = in.x() * block_[u].y() - in.y() * block_[u].x();
    return turn * side >= 0.0;
  };
  // Closes u and offers every vertex a tentative edge from it (checked only when popped).
  auto close = [&](int u) {
    state_[u] = kClosed;
    closed_list_.push_back(u);
    const Eigen::Vector2d pu = p_[u];
    for (int v = 1; v < n; ++v) {
      if (state_[v] == kClosed) continue;
      const Eigen::Vector2d d = p_[v] - pu;
      if (!edge_ok(u, v, d)) continue;
      const double c = g_[u] + d.norm();
      if (c >= tent_[v]) continue;
      tent_[v] = c;
      par_[v] = u;
      state_[v] = kTentative;
      push(v);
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
      if (check.segment_free(p_[par_[v]], p_[v])) {
        state_[v] = kVerified;
      } else {
        // Lazy again: the next cheapest closed vertex becomes v's tentative parent, checked only
        // if v comes up again (most hidden corners never do: their f grows past the goal's).
        const double tc = tent_[v];
        const int tu = par_[v];
        tent_[v] = kInf;
        par_[v] = -1;
        state_[v] = kUnseen;
        for (int u : closed_list_) {
          const Eigen::Vector2d d = p_[v] - p_[u];
          if (!edge_ok(u, v, d)) continue;
          const double c = g_[u] + d.norm();
          if ((c < tc || (c == tc && u <= tu)) || c > tent_[v] || (c == tent_[v] && u > par_[v])) continue;
          tent_[v] = c;
          par_[v] = u;
        }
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
