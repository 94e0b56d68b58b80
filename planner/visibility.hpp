// The planner's visibility-graph start: the shortest path over the convex corners of the blocked
// cells, found by A* with lazy edge checks, fast enough to run before every RRT* plan on the
// planner's square-inflated local maps (a few dozen corners). The grid is read once per query into
// a bitmap of its blocked cells (a bit per cell, rows of 64-bit words): the corners are found on
// 64 columns at a time, and the A*'s segment checks test whole row spans of the bitmap.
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
  // only when A* pops their end (lazy), so corners the search never reaches cost no check; an edge
  // into a vertex that surely crosses a wall found by an earlier failed edge into it (a witness)
  // is dropped without one.
  // Corners in the middle of a 45° staircase are left out: with blocked cell c and its free side
  // cells a (along x) and b (along y), blocked cells beyond a (along x) and beyond b (along y)
  // force the segment on a's side to be at least as steep as 45° and the one on b's side at most as
  // steep, so a path through the corner cannot bend round c there.
  // straight_blocked: the caller has found check.segment_free(start, goal) false (not checked again).
  Result solve(const GridChecker& check, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, int max_corners,
               std::vector<Eigen::Vector2d>& path, double offset_m = kCornerOffsetM, bool straight_blocked = false);
  static constexpr double kCornerOffsetM = 1e-4;

  // Reads check's grid into the bitmap (solve() does this itself); segment_free() then answers
  // for that grid until the next call.
  void build_bitmap(const GridChecker& check);
  // A blocked row run (row iy, columns c0..c1) and column run (column ix, rows r0..r1) through one
  // blocked cell, in cells: a segment that surely passes through one of their cells is blocked.
  struct Witness {
    int iy, c0, c1, ix, r0, r1;
  };
  // check.segment_free(a, b), answered from the bitmap: a blocked cell the segment surely passes
  // through (its open interior) means false, no blocked cell it can touch means true; only a
  // segment that grazes a blocked cell (within ~1e-6 cells) or the grid's edge, or is free but ends
  // on a grid line, is left to check.segment_free. Row spans of 64 cells at a time, and 8 rows at a
  // time where a band of rows has no blocked cell in the columns the segment crosses. When it is
  // blocked for sure, *witness (if given) gets the runs through the blocked cell nearest b (else
  // its iy is -1).
  bool segment_free(const GridChecker& check, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    Witness* witness = nullptr) const;
  // Whether the segment a-b (in cell units: (p - origin) / resolution) surely passes through a
  // cell of w's runs, so that check.segment_free would say false.
  static bool surely_blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Witness& w);
  // The runs through blocked cell (ix, iy) of the bitmap (the column run at most 64 cells each way).
  Witness witness_at(int ix, int iy) const;

 private:
  // segment_free() with a and b also in cell units (ca, cb), as the A* keeps its vertices.
  bool segment_free(const GridChecker& check, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& ca, const Eigen::Vector2d& cb, Witness* witness) const;
  void start_bitmap(const GridChecker& check);   // sizes the bitmap for check's grid
  void build_row(const GridChecker& check, int iy);  // row iy of the bitmap (and its band)
  // Builds the bitmap and collects the corners; false (bitmap part-built) when there are more than
  // max_corners.
  bool bitmap_and_corners(const GridChecker& check, int max_corners, double offset_m);
  // Appends the corners of the windows on rows j-1 and j (rows up to j+1 built); false when that
  // makes more than max_corners.
  bool window_corners(const GridChecker& check, int j, int max_corners, double offset_m);
  bool blocked_bit(int ix, int iy) const {  // outside the grid counts as blocked
    return ix < 0 || iy < 0 || ix >= gw_ || iy >= gh_ || ((bits_[iy * words_ + (ix >> 6)] >> (ix & 63)) & 1);
  }

  int gw_ = 0, gh_ = 0, words_ = 0;  // grid size in cells, 64-bit words per bitmap row
  std::vector<uint64_t> bits_;     // blocked cells, row-major, bit ix & 63 of word ix >> 6
  std::vector<uint64_t> band_;     // per band of 8 rows: the OR of its rows (a column is clear in the band)

  std::vector<Eigen::Vector2d> p_;  // 0 start, 1 goal, then corners
  std::vector<int8_t> sign_;        // corners: which diagonal the blocked cell is on (tangent test)
  std::vector<Eigen::Vector2d> block_;  // corners: direction from the vertex to its blocked cell (taut test)
  std::vector<double> h_, g_, tent_;
  std::vector<int> par_, closed_list_;
  std::vector<uint8_t> state_;  // 0 open/unseen, 1 tentative unverified, 2 tentative verified, 3 closed
  std::vector<std::pair<double, int>> heap_;
  // Per vertex, the walls that blocked its last kWitnesses failed edges (a ring, witness_count_
  // counts all): a candidate edge that surely crosses one is rejected without a grid check.
  static constexpr int kWitnesses = 4;
  std::vector<Eigen::Vector2d> pc_;  // the vertices in cell units
  std::vector<double> px_, py_, sgn_, lim_;  // the vertices, sign_ and open tent_, as arrays for the A*'s loops
  static constexpr int kClosedFields = 9;
  std::vector<double> closed_;  // the closed vertices' fields for the A*'s loops (solve())
  std::vector<Witness> witnesses_;
  std::vector<uint32_t> witness_count_;
};

}  // namespace detour
