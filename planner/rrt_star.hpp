// RRT* on a Grid2D: goal-biased sampling, cheapest parent in the near radius, rewiring, and
// anytime improvement (informed sampling, path shortcutting fed back into the tree); a query
// without a usable warm path starts from the visibility graph's shortest path when the map has
// few blocked corners (visibility.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/core/grid2d.hpp"
#include "planner/path_check.hpp"
#include "planner/visibility.hpp"

namespace detour {

// Section `planner`. Defaults are detour's own settings; `preset: authors` starts from the
// paper's settings instead (see load_rrt_options), and keys given beside it still apply.
struct RrtOptions {
  std::string preset = "detour";       // base values: "detour" or "authors" (the paper's RRT*)
  double step_m = 10.0;                // max extension per iteration (authors: expand 6 m)
  double path_resolution_m = 0.0;      // returned path resampled to this spacing; 0 = vertices only (authors 1.5)
  double goal_bias = 0.1;              // fraction of samples that are the goal (authors 0.2)
  double goal_connect_m = 1000.0;      // new nodes this close to the goal try a straight edge to it; 0 = step_m
  int max_iterations = 0;              // iterations per plan(); 0 = no cap (authors 500)
  double time_budget_ms = 1.0;         // wall-clock budget per plan(); 0 = none
  bool stop_at_first_solution = false; // return as soon as any path exists
  std::string near_radius = "shrinking";  // "fixed" (near_radius_m) or "shrinking" (gamma_m)
  double near_radius_m = 7.0;          // fixed near radius (authors 7 m)
  double gamma_m = 40.0;               // shrinking radius min(step_m, gamma·(log n / n)^½)
  bool informed = true;                // after a solution, sample only where a shorter path can be
  bool shortcut = true;                // shorten each new best path on the grid and insert it into the tree
  bool warm_start = true;              // replan(): seed the tree with the still-valid part of the last path
  int visibility_max_corners = 64;     // begin(): the visibility graph's shortest path seeds the tree when the
                                       // map has at most this many blocked corners; 0 = off (authors 0)
  int blocked_from = 30;               // cell values >= this may not be entered (30: outer rim and up)
  int escalated_blocked_from = 80;     // process: the same once the master's ladder lets it cross the rim
  bool unknown_is_free = true;         // unknown (-1) cells count as free
  double max_rate_hz = 500.0;          // process: publish at most this often while a request is active
  int lockstep_iterations = 400;        // process, sim.lockstep: iterations per plan (replaces time_budget_ms)
  int max_failures_before_maximize = 3;  // process: consecutive plans without a path before maximize_map
  double no_solution_ms_before_maximize = 500.0;  // process: or this long without any path

  template <class V>
  void visit(V& v) {
    v.choice("preset", preset, {"detour", "authors"},
             "base values before the other keys: detour's settings or the paper's (expand 6 m, path "
             "resolution 1.5 m, goal bias 0.2, 500 iterations, fixed near radius 7 m)");
    v.param("step_m", step_m, 0.05, 1000.0, "m", "max distance a new node is steered from its nearest node");
    v.param("path_resolution_m", path_resolution_m, 0.0, 100.0, "m",
            "spacing of the points of the returned path (0: tree vertices only); segments are always "
            "checked over every cell they pass");
    v.param("goal_bias", goal_bias, 0.0, 1.0, "", "fraction of samples that are the goal");
    v.param("goal_connect_m", goal_connect_m, 0.0, 10000.0, "m",
            "a new node within this distance of the goal tries a straight edge to it (0: step_m, as the authors)");
    v.param("max_iterations", max_iterations, 0, 100000000, "", "iteration cap per plan (0: none)");
    v.param("time_budget_ms", time_budget_ms, 0.0, 60000.0, "ms", "wall-clock budget per plan (0: none)");
    v.param("stop_at_first_solution", stop_at_first_solution, "return as soon as a first path exists");
    v.choice("near_radius", near_radius, {"fixed", "shrinking"},
             "parent-choice and rewiring radius: fixed near_radius_m, or gamma_m·(log n / n)^½ capped at step_m");
    v.param("near_radius_m", near_radius_m, 0.0, 1000.0, "m", "near radius when near_radius is fixed");
    v.param("gamma_m", gamma_m, 0.0, 10000.0, "m", "scale of the shrinking near radius");
    v.param("informed", informed, "after a first path, sample only the ellipse where shorter paths can lie");
    v.param("shortcut", shortcut,
            "shorten every new best path (line-of-sight shortcuts, corner cutting) and add it to the tree");
    v.param("warm_start", warm_start, "replan() seeds the tree with the still-valid prefix of the last path");
    v.param("visibility_max_corners", visibility_max_corners, 0, 100000, "",
            "every plan starts from the shortest path over the blocked cells' convex corners (visibility graph, "
            "A* with lazy edge checks) when the map has at most this many corners; 0 = off");
    v.param("blocked_from", blocked_from, 1, 127, "", "cell values from this up may not be entered");
    v.param("escalated_blocked_from", escalated_blocked_from, 1, 127, "",
            "process: blocked_from for a plan request at ESCALATION_CROSS_RIM and up (80: the rim may be crossed, "
            "never the safety zone)");
    v.param("unknown_is_free", unknown_is_free, "unknown (-1) cells count as free");
    v.param("max_rate_hz", max_rate_hz, 0.0, 100000.0, "Hz",
            "process: highest rate at which paths are published; 0 = back to back (the time budget is the limit)");
    v.param("lockstep_iterations", lockstep_iterations, 1, 100000000, "",
            "process, sim.lockstep only: iterations per plan in place of time_budget_ms, so that paths do not "
            "depend on the machine (400: what 2 ms gave on the 2-core development machine during a sweep)");
    v.param("max_failures_before_maximize", max_failures_before_maximize, 1, 1000000, "",
            "process: consecutive plans without a path before it asks the mapper for a larger map");
    v.param("no_solution_ms_before_maximize", no_solution_ms_before_maximize, 0.0, 600000.0, "ms",
            "process: time without any path before it asks for a larger map (whichever comes first)");
  }
  std::string check() const;
  GridRule rule() const { return {blocked_from, unknown_is_free}; }
  // One line naming the algorithm variant these options select.
  std::string variant() const;
};

// The paper's settings (also `preset: authors`).
RrtOptions authors_rrt_options();
// Reads section `planner`: the preset's values first, then every key given (strict, see config).
RrtOptions load_rrt_options(const config::Section& section);

struct PlanResult {
  enum class Status {
    kSolved,      // path holds a collision-free path from start to goal
    kNoSolution,  // the iteration cap or time budget ran out before any path was found
    kNoFreeCell,  // the grid has no free cell to move the start or goal to
  };
  Status status = Status::kNoSolution;
  std::vector<Eigen::Vector2d> path;  // start (as moved), ..., goal (as moved)
  double length = 0.0;                // [m] of path
  double cost = 0.0;                  // [m] tree cost of the goal (= length)
  int iterations = 0;
  int64_t time_us = 0;                // wall-clock time of the plan call
  int64_t first_solution_us = -1;     // time to the first path, -1 when none
  bool start_moved = false, target_moved = false;  // moved out of blocked cells to the nearest free one
  Eigen::Vector2d start{0, 0}, goal{0, 0};           // the points actually planned between
  std::string variant;
  bool solved() const { return status == Status::kSolved; }
};
const char* to_string(PlanResult::Status s);

// The planner. Keeps its buffers between calls, so one object serves every replan without
// allocating. The grid passed to plan()/begin() must stay alive and unchanged until the next call.
// Same seed, map, endpoints and options give the same path when the iteration cap stops the
// search (time_budget_ms 0); a time budget makes the iteration count, hence the path, depend on
// the machine's speed.
//
// Reusing state across replans: keep one RrtStar; call plan() for a new request and replan()
// while it stays active. replan() rebuilds the tree on the new map but first inserts the last
// path (re-anchored at the new start, vertices the start already sees past dropped) up to its
// first blocked edge, so an unchanged map has a path before the first iteration, and a changed
// one keeps the still-valid prefix as tree branches. The old tree itself is not kept: its edges
// would all need re-checking on the new map, which costs more than regrowing it. When neither
// the straight line nor a warm path reaches the goal, the visibility graph's shortest path
// (options().visibility_max_corners) goes into the tree before the first iteration.
class RrtStar {
 public:
  explicit RrtStar(RrtOptions options = {});
  const RrtOptions& options() const { return opt_; }
  void set_options(const RrtOptions& o);

  // A query from scratch, within the options' iteration cap and time budget.
  PlanResult plan(const Grid2D& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, uint64_t seed);
  // The same, but (when options().warm_start) the tree starts with the part of the previous
  // result's path that is still collision-free on `grid`, re-anchored at the new start and goal.
  PlanResult replan(const Grid2D& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, uint64_t seed);

  // Anytime use: begin() sets the query up (warm_path, if given, seeds the tree), run() grows
  // the tree, result() reads the best path at any time. begin() returns false when no free cell
  // exists for start or goal.
  bool begin(const Grid2D& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, uint64_t seed,
             const std::vector<Eigen::Vector2d>* warm_path = nullptr);
  // Runs until max_iterations more iterations (0: no cap) or budget_us (0: none) are spent,
  // or, with stop_at_first_solution, until a path exists.
  void run(int64_t max_iterations, int64_t budget_us);
  PlanResult result() const;
  // Called at every improvement of the best path: (microseconds since begin, new cost).
  void set_improvement_callback(std::function<void(int64_t, double)> f) { on_improve_ = std::move(f); }

  // Tree introspection (tests): node 0 is the start, node 1 the goal (parent -1 until reached).
  int node_count() const { return static_cast<int>(nodes_.size()); }
  Eigen::Vector2d node_point(int i) const { return nodes_[i].p; }
  int node_parent(int i) const { return nodes_[i].parent; }
  double node_cost(int i) const { return nodes_[i].cost; }
  // "" when every cost equals its parent's plus the edge, child lists match parents, no cycles.
  std::string check_tree() const;

 private:
  struct Node {
    Eigen::Vector2d p;
    double cost;
    int parent, first_child, next_sibling, prev_sibling, next_in_bucket;
  };
  int add_node(const Eigen::Vector2d& p, int parent, double cost);
  void link(int child, int parent);
  void unlink(int child);
  void reparent(int child, int parent, double cost);
  void bucket_insert(int i);
  void rebucket(double size_m);
  int nearest(const Eigen::Vector2d& p) const;
  void near(const Eigen::Vector2d& p, double r, std::vector<int>& out) const;
  double near_radius() const;
  Eigen::Vector2d sample();
  void iterate();
  void rewire_around(int k, const std::vector<int>& cand);
  void try_goal(int k);
  void after_improvement();
  // Adds pts[1..] as a branch from the start (pts[0]) and the last point as the goal's parent if
  // cheaper; verified: the segments are known free; rewire: each node rewires its neighbours.
  bool inject_chain(const std::vector<Eigen::Vector2d>& pts, bool verified, bool rewire = true);
  std::vector<Eigen::Vector2d> tree_path() const;
  int64_t elapsed_us() const;
  uint64_t next_u64();
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  RrtOptions opt_;
  GridChecker check_;
  const Grid2D* grid_ = nullptr;
  // The grid begin() was given, as it was then: run() demands it is still there (same cells), and
  // in debug builds unchanged (grid_sum_).
  const int8_t* grid_cells_ = nullptr;
  std::size_t grid_size_ = 0;
  uint64_t grid_sum_ = 0;
  void demand_grid_unchanged() const;
  Eigen::Vector2d start_{0, 0}, goal_{0, 0};
  bool start_moved_ = false, goal_moved_ = false, ready_ = false, fixed_radius_ = false;
  std::vector<Node> nodes_;
  // Uniform buckets over the grid for nearest and near queries.
  double bucket_m_ = 2.0;
  int bw_ = 0, bh_ = 0;
  std::vector<int> bucket_head_;
  mutable std::vector<int> scratch_;
  std::vector<int> near_, stack_;
  std::vector<std::pair<double, int>> order_;
  uint64_t rng_[4] = {1, 2, 3, 4};
  int64_t t0_ns_ = 0;
  int64_t first_solution_us_ = -1;
  int iterations_ = 0;
  double best_cost_;      // goal cost at the last improvement event
  bool warm_used_ = false;
  bool visibility_used_ = false;  // the tree holds the visibility graph's path
  VisibilityPlanner visibility_;
  std::vector<Eigen::Vector2d> visibility_path_;
  bool tighten_next_ = true;  // after_improvement() may tighten the new best path
  std::vector<Eigen::Vector2d> last_path_;
  std::function<void(int64_t, double)> on_improve_;
  std::string variant_;  // opt_.variant(), formatted once
};

// One-shot convenience: RrtStar(options).plan(...).
PlanResult plan(const Grid2D& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                const RrtOptions& options, uint64_t seed);

// Path post-processing on the grid, exposed for the master and the tests. Both keep every
// segment free under `check` and never lengthen the path; endpoints stay fixed.
// Drops vertices that later vertices can be seen past (line of sight on the grid).
void shortcut_path(const GridChecker& check, std::vector<Eigen::Vector2d>& path);
// Shortcuts, cuts corners and slides vertices toward the chord for `rounds` rounds.
void tighten_path(const GridChecker& check, std::vector<Eigen::Vector2d>& path, int rounds = 2);

}  // namespace detour
