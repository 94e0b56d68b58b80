// The planner's visibility-graph start: the shortest path over the convex corners of the blocked
// cells, found by A* with lazy edge checks, fast enough to run before every RRT* plan on the
// planner's square-inflated local maps (a few dozen corners).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "planner/path_check.hpp"

namespace detour {

// Keeps its buffers between calls (one object per planner). Not thread-safe.
class VisibilityPlanner {
 public:
  struct Result {
    bool found = false;
    bool too_many_corners = false;  // gave up before searching (more than max_corners)
    int corners = 0;
    int segment_checks = 0;
  };
  // Shortest path start → goal whose segments all pass check.segment_free, through corner vertices
  // placed offset_m diagonally off each convex corner of the blocked cells (so it exceeds the
  // true infimum by at most ~2·offset per corner). start and goal must be free. Edges are checked
  // only when A* pops their end (lazy), so corners the search never reaches cost no check.
  // Corners in the middle of a 45° staircase are left out: with blocked cell c and its free side
  // cells a (along x) and b (along y), blocked cells beyond a (along x) and beyond b (along y)
  // force the segment on a's side to be at least as steep as 45° and the one on b's side at most as
  // steep, so a path through the corner cannot bend round c there.
  Result solve(const GridChecker& check, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, int max_corners,
               std::vector<Eigen::Vector2d>& path, double offset_m = 1e-4);

 private:
  // Collects the corners; false when there are more than max_corners.
  bool find_corners(const GridChecker& check, int max_corners, double offset_m);

  std::vector<Eigen::Vector2d> p_;  // 0 start, 1 goal, then corners
  std::vector<int8_t> sign_;        // corners: which diagonal the blocked cell is on (tangent test)
  std::vector<Eigen::Vector2d> block_;  // corners: direction from the vertex to its blocked cell (taut test)
  std::vector<double> h_, g_, tent_;
  std::vector<int> par_, closed_list_;
  std::vector<uint8_t> state_;  // 0 open/unseen, 1 tentative unverified, 2 tentative verified, 3 closed
  std::vector<std::pair<double, int>> heap_;
};

}  // namespace detour
