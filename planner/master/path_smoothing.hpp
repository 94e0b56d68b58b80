// The master's checks on the LOCAL_MAP: segment scans, the paper's node-skipping smoothing, its path
// cost (remaining length + outer-rim penalty), the hysteresis rule for switching paths, braking distance.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <vector>

#include "components/core/grid2d.hpp"

namespace detour {

// How the master reads cell values (the planner is stricter: it may not enter the rim at all).
struct MapRules {
  int blocked_value = cell::kSafety;  // cells >= this block the master (safety zone, occupied)
  int rim_value = cell::kOuterRim;    // cells in [rim_value, blocked_value) are the outer rim
  double rim_weight = 0.8;            // the paper's 80 %: penalty per rim cell, in cell sizes
  // A segment that comes less deep than this into the blocked safety-zone cells (their union) is
  // not blocked by them. Planner paths pass the zones' corners within millimetres; a drone tracking
  // such a path a few centimetres off would otherwise read it as blocked. Occupied cells always block.
  double graze_m = 0.0;
};

struct SegmentScan {
  bool blocked = false;
  double blocked_at = std::numeric_limits<double>::infinity();  // distance from a to the first blocking cell
  int blocking_value = 0;                                       // value of that cell
  int rim_cells = 0;                                            // rim cells passed (up to a block)
};

// Scans every cell the segment a-b passes; cells outside the grid read as unknown (the local map is
// cropped; what lies beyond it is not known to be blocked). With `escape`, the run of safety-zone cells
// the segment starts in is ignored (not occupied ones), so a drone pushed into the safety zone may leave.
SegmentScan scan_segment(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const MapRules& rules, bool escape = false);

// The paper's smoothing, from the drone at `from`: while node k+1 is directly reachable (no cell
// >= blocked_value on the segment), node k is dropped. Returns the first node to fly to (>= first).
std::size_t skip_reachable_nodes(const Grid2D& g, const Eigen::Vector2d& from,
                                 const std::vector<Eigen::Vector2d>& nodes, std::size_t first,
                                 const MapRules& rules);

struct PathCost {
  bool valid = false;  // every segment from `from` through the nodes is free of cells >= blocked_value
  double length = std::numeric_limits<double>::infinity();  // remaining length [m]
  int rim_cells = 0;                                         // n_OR: outer-rim cells passed
  double cost = std::numeric_limits<double>::infinity();     // C = length + n_OR * cell_size * rim_weight
  std::size_t first_node = 0;                                // node flown to first
};

// Cost of flying from `from` through nodes[first..end] on the current map (invalid: cost = inf).
PathCost path_cost(const Grid2D& g, const Eigen::Vector2d& from, const std::vector<Eigen::Vector2d>& nodes,
                   std::size_t first, const MapRules& rules);

// Smooths from `from` (skip_reachable_nodes), then costs what is left.
PathCost smoothed_path_cost(const Grid2D& g, const Eigen::Vector2d& from,
                            const std::vector<Eigen::Vector2d>& nodes, std::size_t first, const MapRules& rules);

// The paper's choice: an incoming path replaces the current one only when it is valid and cheaper by
// at least `hysteresis_m`, or when the current one is invalid (blocked by newly seen cells) or absent.
bool should_replace(const PathCost& current, const PathCost& incoming, double hysteresis_m);

// Distance to stop from horizontal speed v under PX4's jerk-limited deceleration (MPC_JERK_AUTO,
// MPC_ACC_HOR): 7.35 m from 6 m/s and 4 m from 4 m/s with jerk 4 and accel 5.
double braking_distance(double v, double accel, double jerk);

}  // namespace detour
