// Re-flying missed photos: the visiting order (nearest neighbour, then 2-opt) and, for a photo whose
// planned position lies in an inflated zone, the free positions that still see its ground (a set of
// substitutes; before them: the closest free position, or a pair along the stripe).
#pragma once

#include <Eigen/Core>

#include <functional>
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

// The order of a tour's stops from `start` over every stop to `end` (when given; else open): refly_order on
// refly_legs. Every tour the master queues is ordered so; a line's set topped up after a lost position with the
// stops still queued (the new ones put in front of them cost world 1 a second loop round pillar 2).
std::vector<int> tour_order(const Grid2D& g, const MapRules& rules, const Eigen::Vector2d& start,
                            const std::vector<Eigen::Vector2d>& stops, const std::optional<Eigen::Vector2d>& end);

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

// Substitute photos for one that cannot be taken in place (its position lies in an inflated zone): up
// to max_photos free positions (known cells below rim_value) at the same altitude whose footprints, each
// with the photo's heading (yaw, the leg's) or across it, together see its obstacle-free ground. The ground is the
// planned footprint (front_m along yaw, side_m across) less the obstacles' own cells (>= cell::kOccupied);
// every footprint, the planned one and the substitutes', is taken margin_m smaller on each side (the
// ground it sees wherever within margin_m of its position it is triggered). Greedy set cover: each
// substitute is the free lattice position that sees the most ground no substitute before it sees (ties:
// nearer the planned position), until min_share of the ground's views are given or no position adds any.
// Each ground cell needs one view (the planned photo's own share of the planned overlap count, the other
// photos giving the rest as planned), or, with `needed`, needed(p) views (0 to the required count: what
// the other photos taken in place leave short of it); a cell that needs none is not ground.
struct SubstituteSet {
  std::vector<Eigen::Vector2d> positions;  // in the order chosen (most ground first)
  std::vector<double> yaws;                // the heading of each: the photo's, or across it
  double share = 0.0;   // of the ground's views the positions give (1 when there is no ground)
  int ground_cells = 0;  // cells of the raster that are ground (0: all obstacle, or seen enough by the others)
  double res_m = 0.0;   // the raster's cell size
  long views_needed = 0;  // the views the ground needs (share is of these); max_photos 0: this and ground_cells only
};
// What a substitute costs to fly to, for the greedy choice: marginal gain per metre. A candidate costs stop_m
// (its stop: braking, a turn) plus its way from the nearest point the tour passes anyway: from(p) (e.g. the
// way over the map from the drone) beyond the least from() of all candidates, or leg(q, p) from a position q
// chosen before it. The greedy then takes
// the candidate with the most views still missing per metre of that cost; when that set falls short of
// min_share, the plain greedy's (most views first) is taken instead if it does better.
struct SubstituteReach {
  std::function<double(const Eigen::Vector2d&)> from;
  std::function<double(const Eigen::Vector2d&, const Eigen::Vector2d&)> leg;  // none: the straight line
  double stop_m = 5.0;
};
// The ground a set is asked to see. By default the planned footprint less margin_m on
// each side (a survey: the neighbours' overlap sees the rim). A waypoint line's photos
// touch edge to edge (0 % front overlap): there the whole footprint is the photo's alone, and the rim the margin
// leaves out was world 1's unseen strips beside the pillars.
struct SubstituteGround {
  double half_front_m = -1.0;  // [m] along the heading from the planned position; < 0: front_m / 2 - margin_m
  double half_side_m = -1.0;   // [m] across it; < 0: side_m / 2 - margin_m
};
// across: also positions turned 90 degrees (false: the photo's heading only, e.g. yaw_mode mission);
// usable: when given, only positions it accepts are candidates (e.g. those the drone reaches by a short way);
// reach: when given (with `from`), the choice weighs each candidate's cost as SubstituteReach says.
SubstituteSet substitute_photo_set(const Grid2D& g, int rim_value, const Eigen::Vector2d& planned, double yaw,
                                   double front_m, double side_m, double margin_m, int max_photos, double min_share,
                                   bool across = true,
                                   const std::function<bool(const Eigen::Vector2d&)>& usable = nullptr,
                                   const std::function<int(const Eigen::Vector2d&)>& needed = nullptr,
                                   const SubstituteReach* reach = nullptr, const SubstituteGround& ground = {});

// Length of the shortest 8-connected way from `from` to every cell over cells below pass_value (unknown
// cells pass), in metres; infinity where none (or off the map). Row-major like the grid.
std::vector<double> way_lengths(const Grid2D& g, int pass_value, const Eigen::Vector2d& from);

// How far a photo may move and still see the planned ground: a survey's footprint (footprint_m > 0,
// its shorter side) shifted by d still overlaps the planned one by (footprint - d) / footprint, so
// d <= footprint * (1 - overlap_min), at most cap_m; a line mission (no footprint) allows line_m.
double refly_shift_limit(double footprint_m, double overlap_min, double cap_m, double line_m);

}  // namespace detour
