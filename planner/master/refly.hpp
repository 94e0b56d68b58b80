// Re-flying missed photos: the visiting order (nearest neighbour, then 2-opt) and, for a photo whose
// planned position lies in an inflated zone, the closest free position that still sees its ground.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

#include "components/core/grid2d.hpp"
#include "planner/master/path_smoothing.hpp"

namespace detour {

// A straight line the local map blocks costs this many times its length (a detour around what
// blocks it): the order then prefers legs known to be free without forbidding the others.
constexpr double kBlockedLegFactor = 2.0;

// Symmetric leg lengths between the tour's points: index 0 is the start, then the photos, then the
// end when the tour has one. dist[i][j] in metres.
using LegMatrix = std::vector<std::vector<double>>;

// Straight-line lengths; a leg with a cell >= rules.blocked_value on it is multiplied by kBlockedLegFactor.
LegMatrix refly_legs(const Grid2D& g, const MapRules& rules, const std::vector<Eigen::Vector2d>& points);

// Length of start -> photos in `order` (indices 0..n-1 into the photos) -> end (when has_end).
// The matrix holds 1 + n (+ 1) points as above.
double tour_length(const LegMatrix& d, const std::vector<int>& order, bool has_end);

// Extra length of start -> via -> target over start -> target, each leg costed as in refly_legs. A detour
// flies through a photo it would miss when this is below master.photo_weight_m (the worth of one photo).
double via_extra_m(const Grid2D& g, const MapRules& rules, const Eigen::Vector2d& start, const Eigen::Vector2d& via,
                   const Eigen::Vector2d& target);

// Nearest first from the start, then from each photo in turn (what the master did before 2-opt).
std::vector<int> nearest_first_order(const LegMatrix& d, int n);

// Nearest neighbour, then 2-opt: reverse any run of the order that shortens the tour, until none does.
// The start is fixed; the end is fixed too when has_end (the point where the mission resumes), else open.
std::vector<int> refly_order(const LegMatrix& d, int n, bool has_end);

// Where a missed photo can be re-flown: its planned position when that cell is below rim_value
// (not in an inflated zone), else the centre of the closest such cell within max_shift_m; none
// when there is no such cell.
std::optional<Eigen::Vector2d> reachable_photo_position(const Grid2D& g, int rim_value, const Eigen::Vector2d& planned,
                                                        double max_shift_m);

// Two positions that together see what a photo at `planned` would see, when no single one near enough is
// free: one each side of it along `along` (the stripe's direction, a unit vector), the first free cells
// (below rim_value) at distances a behind and b ahead. Two footprints `front_m` long along the stripe,
// a + b apart, see the planned one whole when a + b <= front_m; the pair is returned when a + b <= max_sum_m
// (front_m less the trigger tolerance at both photos), behind first. None otherwise.
std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> replacement_pair(const Grid2D& g, int rim_value,
                                                                            const Eigen::Vector2d& planned,
                                                                            const Eigen::Vector2d& along, double max_sum_m);

// How far a photo may move and still see the planned ground: a survey's footprint (footprint_m > 0,
// its shorter side) shifted by d still overlaps the planned one by (footprint - d) / footprint, so
// d <= footprint * (1 - overlap_min), at most cap_m; a line mission (no footprint) allows line_m.
double refly_shift_limit(double footprint_m, double overlap_min, double cap_m, double line_m);

}  // namespace detour
