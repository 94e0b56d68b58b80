// RRT* on a Grid2D (see rrt_star.hpp).
#include "planner/rrt_star.hpp"

#include "components/core/demand.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace detour {

namespace {

using Vec = Eigen::Vector2d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBruteForceNearest = 48;  // below this many nodes a linear scan beats the buckets
// Bucket side: about the near radius, so a near query scans ~9 buckets; rebuilt as the shrinking
// radius halves (O(n) each time, so O(n) amortised).
constexpr double kMinBucket = 0.5, kMaxBucket = 4.0;

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

// ---- options ----------------------------------------------------------------------------

std::string RrtOptions::check() const {
  if (max_iterations == 0 && time_budget_ms == 0.0)
    return "max_iterations and time_budget_ms are both 0: a plan would never stop";
  if (near_radius == "fixed" && near_radius_m <= 0.0) return "near_radius_m must be > 0 when near_radius is fixed";
  return "";
}

std::string RrtOptions::variant() const {
  std::string s = "rrt* step " + fmt("%g", step_m) + " m, goal bias " + fmt("%g", goal_bias) + ", near r ";
  s += near_radius == "fixed" ? fmt("%g m", near_radius_m)
                              : "min(" + fmt("%g", step_m) + ", " + fmt("%g", gamma_m) + "·(log n/n)^½) m";
  const double gc = goal_connect_m > 0.0 ? goal_connect_m : step_m;
  if (gc != step_m) s += ", goal edge ≤ " + fmt("%g", gc) + " m";
  if (visibility_max_corners > 0) s += ", visibility start (≤ " + std::to_string(visibility_max_corners) + " corners)";
  if (informed) s += ", informed";
  if (shortcut) s += ", shortcut";
  if (stop_at_first_solution) s += ", first solution";
  return s;
}

RrtOptions authors_rrt_options() {
  RrtOptions o;
  o.preset = "authors";
  o.step_m = 6.0;
  o.path_resolution_m = 1.5;
  o.goal_bias = 0.2;
  o.goal_connect_m = 0.0;
  o.max_iterations = 500;
  o.time_budget_ms = 0.0;
  o.stop_at_first_solution = false;
  o.near_radius = "fixed";
  o.near_radius_m = 7.0;
  o.informed = false;
  o.shortcut = false;
  o.warm_start = false;
  o.visibility_max_corners = 0;
  return o;
}

RrtOptions load_rrt_options(const config::Section& section) {
  RrtOptions o;
  if (section.has("preset")) {
    const YAML::Node& n = section.node()["preset"];
    if (n.IsScalar() && n.Scalar() == "authors") o = authors_rrt_options();
  }
  config::load(section, o);  // validates preset itself and applies every explicit key
  return o;
}

const char* to_string(PlanResult::Status s) {
  switch (s) {
    case PlanResult::Status::kSolved: return "solved";
    case PlanResult::Status::kNoSolution: return "no_solution";
    case PlanResult::Status::kNoFreeCell: return "no_free_cell";
  }
  return "?";
}

// ---- path post-processing -----------------------------------------------------------------

void shortcut_path(const GridChecker& check, std::vector<Vec>& path) {
  if (path.size() < 3) return;
  std::vector<Vec> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    // Farthest vertex in sight, scanning from the end: the first success is the longest jump.
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !check.segment_free(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  path.swap(out);
}

namespace {

// Replaces the corner at v by two points on its edges, as far from v as the grid allows.
bool cut_corner(const GridChecker& check, const Vec& a, const Vec& v, const Vec& b, Vec& qa, Vec& qb) {
  const Vec ua = a - v, ub = b - v;
  const double la = ua.norm(), lb = ub.norm();
  if (la < 1e-9 || lb < 1e-9) return false;
  const double cosang = ua.dot(ub) / (la * lb);
  if (cosang < -0.985) return false;  // nearly straight already (turn < ~10°)
  const Vec da = ua / la, db = ub / lb;
  double lo = 0.0, hi = std::min(la, lb) * 0.5;
  if (check.segment_free(v + hi * da, v + hi * db)) {
    lo = hi;
  } else {
    for (int k = 0; k < 7; ++k) {
      const double mid = 0.5 * (lo + hi);
      (check.segment_free(v + mid * da, v + mid * db) ? lo : hi) = mid;
    }
  }
  if (lo < 1e-3) return false;
  qa = v + lo * da;
  qb = v + lo * db;
  return true;
}

// Moves v toward its projection on the chord a-b as far as both edges stay free; never longer.
void slide_vertex(const GridChecker& check, const Vec& a, Vec& v, const Vec& b) {
  const Vec ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 < 1e-18) return;
  const double t = std::clamp((v - a).dot(ab) / l2, 0.0, 1.0);
  const Vec q = a + t * ab, dv = q - v;
  if (dv.squaredNorm() < 1e-10) return;
  double lo = 0.0, hi = 1.0;
  for (int k = 0; k < 6; ++k) {
    const double mid = 0.5 * (lo + hi);
    const Vec m = v + mid * dv;
    (check.segment_free(a, m) && check.segment_free(m, b) ? lo : hi) = mid;
  }
  if (lo > 0.0) v += lo * dv;
}

}  // namespace

void tighten_path(const GridChecker& check, std::vector<Vec>& path, int rounds) {
  if (path.size() < 3) return;
  const std::vector<Vec> original = path;
  const double before = path_length(path);
  shortcut_path(check, path);
  for (int r = 0; r < rounds && path.size() >= 3; ++r) {
    std::vector<Vec> cut{path.front()};
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      Vec qa, qb;
      if (cut_corner(check, cut.back(), path[i], path[i + 1], qa, qb)) {
        cut.push_back(qa);
        cut.push_back(qb);
      } else {
        cut.push_back(path[i]);
      }
    }
    cut.push_back(path.back());
    path.swap(cut);
    for (std::size_t i = 1; i + 1 < path.size(); ++i) slide_vertex(check, path[i - 1], path[i], path[i + 1]);
    shortcut_path(check, path);
  }
  // Sub-segments of free segments are free in exact arithmetic; re-check rather than trust it.
  bool ok = path_length(path) <= before + 1e-9;
  for (std::size_t i = 1; ok && i < path.size(); ++i) ok = check.segment_free(path[i - 1], path[i]);
  if (!ok) path = original;
}

// ---- the tree ---------------------------------------------------------------------------

RrtStar::RrtStar(RrtOptions options) : opt_(std::move(options)), best_cost_(kInf), variant_(opt_.variant()) {}

void RrtStar::set_options(const RrtOptions& o) {
  opt_ = o;
  variant_ = opt_.variant();
}

uint64_t RrtStar::next_u64() {
  // xoshiro256**: fast, and the same sequence on every platform for a given seed.
  uint64_t* s = rng_;
  const uint64_t result = std::rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = std::rotl(s[3], 45);
  return result;
}

int64_t RrtStar::elapsed_us() const { return (now_ns() - t0_ns_) / 1000; }

int RrtStar::add_node(const Vec& p, int parent, double cost) {
  const int i = static_cast<int>(nodes_.size());
  nodes_.push_back({p, cost, -1, -1, -1, -1, -1});
  if (parent >= 0) link(i, parent);
  bucket_insert(i);
  return i;
}

void RrtStar::link(int c, int p) {
  DETOUR_DEMAND(c > 0 && p >= 0 && p != 1 && c != p);  // the start is the root; the goal is never a parent
  Node& n = nodes_[c];
  n.parent = p;
  n.prev_sibling = -1;
  n.next_sibling = nodes_[p].first_child;
  if (n.next_sibling >= 0) nodes_[n.next_sibling].prev_sibling = c;
  nodes_[p].first_child = c;
}

void RrtStar::unlink(int c) {
  Node& n = nodes_[c];
  if (n.parent < 0) return;
  if (n.prev_sibling >= 0) nodes_[n.prev_sibling].next_sibling = n.next_sibling;
  else nodes_[n.parent].first_child = n.next_sibling;
  if (n.next_sibling >= 0) nodes_[n.next_sibling].prev_sibling = n.prev_sibling;
  n.parent = n.prev_sibling = n.next_sibling = -1;
}

void RrtStar::reparent(int c, int p, double cost) {
  const double old = nodes_[c].cost;
  unlink(c);
  link(c, p);
  nodes_[c].cost = cost;
  if (!(old < kInf)) return;  // the goal's first connection: it has no children
  const double delta = old - cost;
  stack_.clear();
  for (int ch = nodes_[c].first_child; ch >= 0; ch = nodes_[ch].next_sibling) stack_.push_back(ch);
  while (!stack_.empty()) {
    const int d = stack_.back();
    stack_.pop_back();
    nodes_[d].cost -= delta;
    for (int ch = nodes_[d].first_child; ch >= 0; ch = nodes_[ch].next_sibling) stack_.push_back(ch);
  }
}

void RrtStar::rebucket(double size_m) {
  const Grid2D& g = *grid_;
  bucket_m_ = std::max(size_m, 2.0 * g.resolution);
  bw_ = std::max(1, static_cast<int>(std::ceil(g.width * g.resolution / bucket_m_)));
  bh_ = std::max(1, static_cast<int>(std::ceil(g.height * g.resolution / bucket_m_)));
  bucket_head_.assign(static_cast<std::size_t>(bw_) * bh_, -1);
  for (int i = 0; i < static_cast<int>(nodes_.size()); ++i) bucket_insert(i);
}

void RrtStar::bucket_insert(int i) {
  if (i == 1) return;  // the goal is never a parent, so never a query result
  const Grid2D& g = *grid_;
  const int bx = std::clamp(static_cast<int>((nodes_[i].p.x() - g.origin_x) / bucket_m_), 0, bw_ - 1);
  const int by = std::clamp(static_cast<int>((nodes_[i].p.y() - g.origin_y) / bucket_m_), 0, bh_ - 1);
  int& head = bucket_head_[by * bw_ + bx];
  nodes_[i].next_in_bucket = head;
  head = i;
}

int RrtStar::nearest(const Vec& p) const {
  const int n = static_cast<int>(nodes_.size());
  int best = 0;
  double bd = kInf;
  if (n <= kBruteForceNearest) {
    for (int i = 0; i < n; ++i) {
      if (i == 1) continue;
      const double d = (nodes_[i].p - p).squaredNorm();
      if (d < bd) bd = d, best = i;
    }
    return best;
  }
  const Grid2D& g = *grid_;
  const int cx = std::clamp(static_cast<int>((p.x() - g.origin_x) / bucket_m_), 0, bw_ - 1);
  const int cy = std::clamp(static_cast<int>((p.y() - g.origin_y) / bucket_m_), 0, bh_ - 1);
  const int max_r = std::max(bw_, bh_);
  auto scan = [&](int bx, int by) {
    if (bx < 0 || by < 0 || bx >= bw_ || by >= bh_) return;
    for (int i = bucket_head_[by * bw_ + bx]; i >= 0; i = nodes_[i].next_in_bucket) {
      const double d = (nodes_[i].p - p).squaredNorm();
      if (d < bd) bd = d, best = i;
    }
  };
  for (int r = 0; r <= max_r; ++r) {
    // Every point of a bucket on ring r is at least (r - 1) bucket widths from p.
    const double lower = std::max(0, r - 1) * bucket_m_;
    if (lower * lower > bd) break;
    for_each_cell_on_ring(cx, cy, r, scan);
  }
  return best;
}

void RrtStar::near(const Vec& p, double r, std::vector<int>& out) const {
  out.clear();
  const Grid2D& g = *grid_;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - r - g.origin_x) / bucket_m_)));
  const int x1 = std::min(bw_ - 1, static_cast<int>(std::floor((p.x() + r - g.origin_x) / bucket_m_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - r - g.origin_y) / bucket_m_)));
  const int y1 = std::min(bh_ - 1, static_cast<int>(std::floor((p.y() + r - g.origin_y) / bucket_m_)));
  const double r2 = r * r;
  for (int by = y0; by <= y1; ++by)
    for (int bx = x0; bx <= x1; ++bx)
      for (int i = bucket_head_[by * bw_ + bx]; i >= 0; i = nodes_[i].next_in_bucket)
        if ((nodes_[i].p - p).squaredNorm() <= r2) out.push_back(i);
}

double RrtStar::near_radius() const {
  if (fixed_radius_) return opt_.near_radius_m;
  const double n = static_cast<double>(nodes_.size());
  return std::min(opt_.step_m, opt_.gamma_m * std::sqrt(std::log(n + 1.0) / (n + 1.0)));
}

Vec RrtStar::sample() {
  if (uniform() < opt_.goal_bias) return goal_;
  const Grid2D& g = *grid_;
  const double w = g.width * g.resolution, h = g.height * g.resolution;
  const double c_best = nodes_[1].cost;
  if (opt_.informed && c_best < kInf) {
    // Uniform in the ellipse with foci start and goal whose points lie on paths shorter than c_best.
    const Vec mid = 0.5 * (start_ + goal_), axis = goal_ - start_;
    const double c_min = axis.norm();
    const double a = 0.5 * c_best, b = 0.5 * std::sqrt(std::max(0.0, c_best * c_best - c_min * c_min));
    const Vec e1 = c_min > 1e-9 ? Vec(axis / c_min) : Vec(1, 0), e2(-e1.y(), e1.x());
    for (int tries = 0; tries < 16; ++tries) {
      const double rr = std::sqrt(uniform()), th = 2.0 * M_PI * uniform();
      const Vec q = mid + e1 * (a * rr * std::cos(th)) + e2 * (b * rr * std::sin(th));
      if (check_.point_free(q)) return q;
    }
  }
  for (int tries = 0; tries < 16; ++tries) {
    const Vec q(g.origin_x + uniform() * w, g.origin_y + uniform() * h);
    if (check_.point_free(q)) return q;
  }
  return Vec(g.origin_x + uniform() * w, g.origin_y + uniform() * h);
}

namespace {
uint64_t cell_sum(const Grid2D& g) {  // FNV-1a over the cells (debug builds only)
  uint64_t h = 1469598103934665603ull;
  for (int8_t c : g.cells) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return h;
}
}  // namespace

void RrtStar::demand_grid_unchanged() const {
  DETOUR_DEMAND(grid_ != nullptr && grid_->cells.data() == grid_cells_ && grid_->cells.size() == grid_size_);
  DETOUR_ASSERT(cell_sum(*grid_) == grid_sum_);
}

bool RrtStar::begin(const Grid2D& grid, const Vec& start, const Vec& goal, uint64_t seed,
                    const std::vector<Vec>* warm_path) {
  t0_ns_ = now_ns();
  grid_ = &grid;
  grid_cells_ = grid.cells.data();
  grid_size_ = grid.cells.size();
#ifndef NDEBUG
  grid_sum_ = cell_sum(grid);
#endif
  check_.reset(grid, opt_.rule());
  nodes_.clear();
  iterations_ = 0;
  first_solution_us_ = -1;
  best_cost_ = kInf;
  warm_used_ = false;
  visibility_used_ = false;
  ready_ = false;
  uint64_t s = seed;
  for (auto& r : rng_) r = splitmix64(s);

  const auto fs = check_.nearest_free(start), fg = check_.nearest_free(goal);
  start_ = fs ? *fs : start;
  goal_ = fg ? *fg : goal;
  start_moved_ = fs && *fs != start;
  goal_moved_ = fg && *fg != goal;
  if (!fs || !fg) return false;

  fixed_radius_ = opt_.near_radius == "fixed";
  rebucket(std::clamp(std::min(opt_.step_m, fixed_radius_ ? opt_.near_radius_m : opt_.step_m) * 0.5,
                      kMinBucket, kMaxBucket));
  add_node(start_, -1, 0.0);
  nodes_.push_back({goal_, kInf, -1, -1, -1, -1, -1});
  ready_ = true;

  if (check_.segment_free(start_, goal_)) {
    reparent(1, 0, (goal_ - start_).norm());
  } else {
    if (warm_path && warm_path->size() >= 2) {
      std::vector<Vec> chain{start_};
      chain.insert(chain.end(), warm_path->begin() + 1, warm_path->end() - 1);
      chain.push_back(goal_);
      // Vertices the vehicle has already passed drop out where the start sees past them.
      std::size_t far = 1;
      for (std::size_t j = chain.size() - 1; j >= 1; --j)
        if (check_.segment_free(start_, chain[j])) {
          far = j;
          break;
        }
      chain.erase(chain.begin() + 1, chain.begin() + far);
      warm_used_ = inject_chain(chain, false) || nodes_.size() > 2;
    }
    // No (whole) warm path: the shortest path there is, up to the corner offset, when the map's
    // corners are few enough; the tree grows round it.
    if (nodes_[1].parent < 0 && opt_.visibility_max_corners > 0 &&
        visibility_.solve(check_, start_, goal_, opt_.visibility_max_corners, visibility_path_,
                          VisibilityPlanner::kCornerOffsetM, /*straight_blocked=*/true)
            .found) {
      inject_chain(visibility_path_, true, nodes_.size() > 2);  // rewire only round a warm prefix
      visibility_used_ = true;
    }
  }
  // The warm path was tightened when it was found (only its first edge is new); the visibility
  // path is already the shortest.
  tighten_next_ = !warm_used_ && !visibility_used_;
  after_improvement();
  tighten_next_ = true;
  return true;
}

bool RrtStar::inject_chain(const std::vector<Vec>& pts, bool verified, bool rewire) {
  int prev = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const bool last = i + 1 == pts.size();
    if (!verified && (!check_.point_free(pts[i]) || !check_.segment_free(nodes_[prev].p, pts[i]))) return false;
    const double c = nodes_[prev].cost + (pts[i] - nodes_[prev].p).norm();
    if (last) {
      if (c < nodes_[1].cost - 1e-12) reparent(1, prev, c);
      return true;
    }
    const int k = add_node(pts[i], prev, c);
    // The visibility graph's shortest path into a tree of start and goal alone (rewire false): no
    // node of it reaches another or the goal cheaper than the chain itself does, so the checks of
    // rewiring would all fail (the goal's straight edge from each node is a long one).
    if (rewire) {
      near(pts[i], near_radius(), near_);
      rewire_around(k, near_);
    }
    prev = k;
  }
  return false;
}

std::vector<Vec> RrtStar::tree_path() const {
  std::vector<Vec> out;
  if (!(nodes_.size() > 1 && nodes_[1].parent >= 0)) return out;
  for (int i = 1; i >= 0; i = nodes_[i].parent) out.push_back(nodes_[i].p);
  std::reverse(out.begin(), out.end());
  return out;
}

void RrtStar::rewire_around(int k, const std::vector<int>& cand) {
  const Vec pk = nodes_[k].p;
  for (int c : cand) {
    if (c == k || c == nodes_[k].parent || c == 0) continue;
    const double nc = nodes_[k].cost + (nodes_[c].p - pk).norm();
    if (nc < nodes_[c].cost - 1e-12 && check_.segment_free(pk, nodes_[c].p)) reparent(c, k, nc);
  }
  try_goal(k);
}

void RrtStar::try_goal(int k) {
  const Vec d = goal_ - nodes_[k].p;
  const double l = d.norm();
  if (l > (opt_.goal_connect_m > 0.0 ? opt_.goal_connect_m : opt_.step_m)) return;
  const double nc = nodes_[k].cost + l;
  if (nc < nodes_[1].cost - 1e-12 && check_.segment_free(nodes_[k].p, goal_)) reparent(1, k, nc);
}

void RrtStar::after_improvement() {
  if (!(nodes_[1].cost < best_cost_ - 1e-9)) return;
  if (first_solution_us_ < 0) first_solution_us_ = elapsed_us();
  best_cost_ = nodes_[1].cost;
  if (on_improve_) on_improve_(elapsed_us(), best_cost_);
  if (opt_.shortcut && tighten_next_) {
    std::vector<Vec> p = tree_path();
    if (p.size() >= 3) {
      tighten_path(check_, p);
      if (path_length(p) < nodes_[1].cost - 1e-9) inject_chain(p, true);
    }
    if (nodes_[1].cost < best_cost_ - 1e-9) {
      best_cost_ = nodes_[1].cost;
      if (on_improve_) on_improve_(elapsed_us(), best_cost_);
    }
  }
}

void RrtStar::iterate() {
  ++iterations_;
  const Vec q = sample();
  const int ni = nearest(q);
  const Vec pn = nodes_[ni].p;
  Vec d = q - pn;
  const double l = d.norm();
  if (l < 1e-9) return;
  const Vec pnew = l > opt_.step_m ? Vec(pn + d * (opt_.step_m / l)) : q;
  const double edge = std::min(l, opt_.step_m);
  if (!check_.point_free(pnew) || !check_.segment_free(pn, pnew)) return;

  const bool at_goal = (pnew - goal_).squaredNorm() < 1e-18;
  const double radius = std::max(near_radius(), 1e-9);
  if (radius < 0.5 * bucket_m_ && bucket_m_ > kMinBucket) rebucket(std::max(radius, kMinBucket));
  near(pnew, radius, near_);
  // Cheapest parent: try candidates in order of cost through them; the nearest is known free.
  const double via_nearest = nodes_[ni].cost + edge;
  order_.clear();
  for (int c : near_)
    if (c != ni) {
      const double v = nodes_[c].cost + (nodes_[c].p - pnew).norm();
      if (v < via_nearest) order_.push_back({v, c});
    }
  std::sort(order_.begin(), order_.end());
  int parent = ni;
  double cost = via_nearest;
  for (const auto& [v, c] : order_)
    if (check_.segment_free(nodes_[c].p, pnew)) {
      parent = c;
      cost = v;
      break;
    }
  if (at_goal) {
    if (cost < nodes_[1].cost - 1e-12) reparent(1, parent, cost);
  } else {
    const int k = add_node(pnew, parent, cost);
    rewire_around(k, near_);
  }
  after_improvement();
}

void RrtStar::run(int64_t max_iterations, int64_t budget_us) {
  if (!ready_) return;
  demand_grid_unchanged();  // the grid must outlive the query (rrt_star.hpp)
  const int64_t deadline = budget_us > 0 ? now_ns() + budget_us * 1000 : 0;
  for (int64_t i = 0; max_iterations <= 0 || i < max_iterations; ++i) {
    if (opt_.stop_at_first_solution && nodes_[1].parent >= 0) break;
    if (deadline && (i & 7) == 0 && now_ns() >= deadline) break;
    iterate();
  }
}

PlanResult RrtStar::result() const {
  PlanResult r;
  r.iterations = iterations_;
  r.time_us = elapsed_us();
  r.first_solution_us = first_solution_us_;
  r.start_moved = start_moved_;
  r.target_moved = goal_moved_;
  r.start = start_;
  r.goal = goal_;
  r.variant = variant_ + (visibility_used_ ? ", visibility path" : warm_used_ ? ", warm start" : "");
  if (!ready_) {
    r.status = PlanResult::Status::kNoFreeCell;
    return r;
  }
  DETOUR_ASSERT(check_tree().empty());  // parents, costs, children lists, no cycles: O(n), debug only
  r.path = tree_path();
  if (r.path.empty()) {
    r.status = PlanResult::Status::kNoSolution;
    return r;
  }
  r.status = PlanResult::Status::kSolved;
  r.cost = nodes_[1].cost;
  if (opt_.path_resolution_m > 0.0) {
    std::vector<Vec> dense{r.path.front()};
    for (std::size_t i = 1; i < r.path.size(); ++i) {
      const Vec a = r.path[i - 1], b = r.path[i];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / opt_.path_resolution_m - 1e-9)));
      for (int k = 1; k < n; ++k) dense.push_back(a + (b - a) * (static_cast<double>(k) / n));
      dense.push_back(b);
    }
    r.path.swap(dense);
  }
  r.length = path_length(r.path);
  return r;
}

PlanResult RrtStar::plan(const Grid2D& grid, const Vec& start, const Vec& goal, uint64_t seed) {
  begin(grid, start, goal, seed, nullptr);
  run(opt_.max_iterations, static_cast<int64_t>(opt_.time_budget_ms * 1000.0));
  PlanResult r = result();
  if (r.solved()) last_path_ = r.path;
  return r;
}

PlanResult RrtStar::replan(const Grid2D& grid, const Vec& start, const Vec& goal, uint64_t seed) {
  const bool warm = opt_.warm_start && !last_path_.empty();
  const std::vector<Vec> prev = last_path_;
  begin(grid, start, goal, seed, warm ? &prev : nullptr);
  run(opt_.max_iterations, static_cast<int64_t>(opt_.time_budget_ms * 1000.0));
  PlanResult r = result();
  if (r.solved()) last_path_ = r.path;
  return r;
}

std::string RrtStar::check_tree() const {
  const int n = node_count();
  for (int i = 0; i < n; ++i) {
    const Node& nd = nodes_[i];
    if (i == 0) {
      if (nd.parent != -1 || nd.cost != 0.0) return "start must be the root with cost 0";
      continue;
    }
    if (nd.parent < 0) {
      if (i != 1) return "node " + std::to_string(i) + " has no parent";
      continue;
    }
    if (nd.parent == 1) return "node " + std::to_string(i) + " hangs below the goal";
    const double want = nodes_[nd.parent].cost + (nd.p - nodes_[nd.parent].p).norm();
    if (std::abs(nd.cost - want) > 1e-6 * std::max(1.0, want))
      return "node " + std::to_string(i) + " cost " + fmt("%.9g", nd.cost) + " != parent + edge " + fmt("%.9g", want);
    bool listed = false;
    for (int c = nodes_[nd.parent].first_child; c >= 0 && !listed; c = nodes_[c].next_sibling) listed = c == i;
    if (!listed) return "node " + std::to_string(i) + " missing from its parent's children";
    int steps = 0;
    for (int a = i; a >= 0; a = nodes_[a].parent)
      if (++steps > n) return "cycle through node " + std::to_string(i);
  }
  return "";
}

PlanResult plan(const Grid2D& grid, const Vec& start, const Vec& goal, const RrtOptions& options, uint64_t seed) {
  RrtStar p(options);
  return p.plan(grid, start, goal, seed);
}

}  // namespace detour
