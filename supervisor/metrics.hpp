// Run metrics from a recorded LCM log: the paper's table columns plus safety, photo, reaction,
// planner and process figures, all on sim time (message utime) against the true world geometry.
#pragma once

#include <Eigen/Core>
#include <detour/channels.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/core/grid2d.hpp"
#include "sim/world.hpp"

namespace detour::supervisor {

// Beside metrics.json in a lockstep run's folder: the figures measured on the wall clock.
inline constexpr const char* kMetricsWallFile = "metrics_wall.json";

// Section `metrics` of a scenario (load_metrics_options adds d_safe_m).
struct MetricsOptions {
  double d_safe_m = 3.0;             // clearance below this counts toward time_inside_dsafe_s (mapper.d_safe_m)
  double airframe_radius_m = 0.36;   // circumscribed horizontal radius of the 0.5 × 0.5 m airframe
  double turn_deviation_m = 0.3;     // a SETPOINT this far off the mission line "turns away"
  int visibility_rays_x = 64;        // sparse ray grid per depth frame for "obstacle visible"
  int visibility_rays_y = 24;
  int max_local_maps = 8;            // local maps kept for the plots (last one per plan target)
  // Straight legs (README "Faster detours"): long enough to reach 90 % of cruise from rest and stop again at
  // these limits (the master's speed profile along the way: MPC_ACC_HOR and MPC_JERK_AUTO x 0.8).
  double leg_accel = 4.0;            // m/s^2
  double leg_jerk = 3.2;             // m/s^3
  double leg_turn_deg = 10.0;        // a leg ends where the flight direction turns more than this from its start

  template <class V>
  void visit(V& v) {
    v.param("airframe_radius_m", airframe_radius_m, 0.0, 10.0, "m",
            "vehicle radius subtracted for min_clearance_airframe_m");
    v.param("turn_deviation_m", turn_deviation_m, 0.01, 100.0, "m",
            "setpoint distance from the mission line that counts as turning away (reaction latency)");
    v.param("visibility_rays_x", visibility_rays_x, 1, 4096, "", "rays across a depth frame for the visibility test");
    v.param("visibility_rays_y", visibility_rays_y, 1, 4096, "", "rays down a depth frame for the visibility test");
    v.param("max_local_maps", max_local_maps, 0, 1000, "", "local maps kept for the trajectory plot");
    v.param("leg_accel", leg_accel, 0.1, 50.0, "m/s^2", "straight legs: acceleration for the length needed to reach 90 % of cruise");
    v.param("leg_jerk", leg_jerk, 0.1, 100.0, "m/s^3", "straight legs: jerk for that length");
    v.param("leg_turn_deg", leg_turn_deg, 1.0, 90.0, "deg", "straight legs: a turn larger than this ends a leg");
  }
};

// master_status_t::MODE_* (generated from lcmtypes/master_status_t.lcm; no LCM header).
using Mode = msg::master_status::Mode;

// For the first obstacle the camera sees: sim-time latencies of the system's reaction.
struct ReactionLatency {
  std::optional<std::string> obstacle;  // name of the obstacle seen first
  std::optional<double> seen_s;         // its first DEPTH_IMAGE, seconds after mission start
  std::optional<double> to_path_ms;     // → first SAFE_PATH at or after that frame
  std::optional<double> to_turn_ms;     // → first SETPOINT more than turn_deviation_m off the mission line
};

// Every figure is std::nullopt when the log lacks the data for it (written as JSON null).
// The photo target's distance: a photo counts as taken where planned within this (photos_within_1m), and
// overlap_vs_plan_pct allows the planned footprints this much play on every side.
inline constexpr double kPhotoTargetM = 1.0;

struct RunMetrics {
  bool partial = false;     // the log ends in a broken event (killed run); read up to it
  // completed | completed_with_skips (DONE after the no-path ladder skipped a segment) | aborted
  // (MASTER_STATUS ABORTED) | collided | not_completed (the log ends first: timeout, fault)
  std::string outcome = "not_completed";
  bool completed = false;   // RUN_EVENT COMPLETED or MASTER_STATUS DONE, no collision, nothing skipped
  std::string aborted_reason;                 // the ABORTED status's reason
  int escalations = 0;                        // steps of the master's no-path ladder taken
  int segments_skipped = 0;                   // mission segments given up
  int photos_skipped = 0;                     // planned photos given up with them
  std::vector<std::string> skipped_segments;  // the reason of each skip (where, why, photos)
  bool collided = false;    // SIM_STATUS collided or RUN_EVENT COLLIDED
  std::optional<std::string> collision_object;
  std::optional<Eigen::Vector3d> collision_point;

  // The mission window runs from the master leaving IDLE (else RUN_EVENT START_MISSION, else the
  // first sample) to the first of DONE / RUN_EVENT COMPLETED, the collision, and the last sample.
  // Every figure below but mission_time_s and the counts is taken inside it.
  std::optional<double> v_max;                // max horizontal speed [m/s]
  // Straight legs of the flown track (heading within leg_turn_deg, moving): those long enough to reach 90 % of
  // cruise from rest and stop again (long_leg_m), how many, and the least V_max over them.
  std::optional<double> long_leg_m;
  int long_legs = 0;
  std::optional<double> v_max_long_legs;
  // The paper's "during the path planning": while a plan request is active, AVOIDING and RETURNING.
  std::optional<double> v_mean_rrt;           // mean horizontal speed over samples while planning [m/s]
  std::optional<double> rrt_rate_hz;          // found paths (EXACT/APPROXIMATE, with points) per sim second while planning
  std::optional<double> safe_path_rate_hz;    // every SAFE_PATH (failures too) per sim second while planning
  std::optional<double> plan_failure_pct;     // share of those SAFE_PATHs with no path (NO_SOLUTION, INVALID_*)
  std::optional<double> planning_time_s;      // sim time with a plan request active (AVOIDING + RETURNING)
  std::optional<double> distance_m;           // 3-D path length of the vehicle centre [m]
  std::optional<double> mission_time_s;       // mission start → done (null when never done)
  std::optional<double> avoiding_time_s;      // sim time spent in AVOIDING
  std::optional<double> min_clearance_m;      // vehicle centre to the nearest obstacle surface
  std::optional<double> min_clearance_airframe_m;  // min_clearance_m − airframe radius
  std::optional<double> time_inside_dsafe_s;  // sim time with clearance < d_safe
  double d_safe_m = 0.0;                      // the d_safe used
  // Shortest path that keeps mapper.d_safe_m from the true obstacles through the mission's
  // planned waypoints (supervisor/safe_route.hpp); null when the log has no mission or no route
  // exists. dtrv_ratio = distance_m / shortest_safe_m for a completed run, else null.
  std::optional<double> shortest_safe_m;
  std::optional<double> dtrv_ratio;
  std::optional<std::string> last_reason;     // reason of the last MASTER_STATUS (why it last changed mode)

  std::optional<double> cruise_speed;         // MISSION cruise speed [m/s]

  std::optional<int> photos_planned;   // MISSION photo positions
  int photos_taken = 0;                // distinct photo indices triggered
  std::optional<int> photos_missed;    // planned indices never triggered
  int photos_reflown = 0;              // triggers flagged reflown
  int camera_triggers = 0;             // every CAMERA_TRIGGER
  std::optional<double> photo_error_max_m;  // max |actual − planned| over triggers
  int photos_within_1m = 0;                 // distinct photo indices triggered within 1 m of their planned position
  // Photogrammetry outcome (README "Photogrammetry outcome"); null when the log or mission lacks the data.
  std::optional<int> photos_unreachable;    // photos the master gave up re-flying (MASTER_STATUS reasons)
  // Of those, the photos triggered all the same (a line's best set short of substitute_min_share, flown for what
  // it sees): the photo table counts them unreachable, not shifted. Null without MASTER_STATUS.
  std::optional<int> photos_unreachable_flown;
  // Photos not triggered within 1 m whose substitute set the master flew whole ("photo N replaced by M
  // substitutes" in MASTER_STATUS reasons): they count as taken for the photo target (README, *Substitute
  // photo sets*); null without MASTER_STATUS.
  std::optional<int> photos_substituted;
  std::optional<double> coverage_pct;       // share of the coverage area seen by >= 1 photo footprint
  std::optional<double> overlap_ok_pct;     // share seen by >= required_views() photos
  // Of the obstacle-free cells where the planned photos themselves reach required_views() (each planned
  // footprint less 1 m on every side, the trigger tolerance), the share the photos taken reach too (the
  // issue's "obstacle-free polygon area covered with the planned overlap").
  std::optional<double> overlap_vs_plan_pct;
  // Issue #13's target measure: of the coverage area less every obstacle's ground (outside every true obstacle at
  // 0.1 m and at the flight altitude), the share the photos taken see with required_views(); nothing excused.
  std::optional<double> obstacle_free_overlap_ok_pct;
  // The same share for the planned photos taken exactly where planned: the most a flight of this plan reaches.
  std::optional<double> obstacle_free_overlap_ok_plan_pct;
  // And for the photos taken, each as if exactly where planned: plan − this is what the photos never taken
  // cost, this − obstacle_free_overlap_ok_pct what taking the others off their place and heading cost.
  std::optional<double> obstacle_free_overlap_ok_taken_as_planned_pct;
  // A waypoint line: the share of that obstacle-free area one photo at least sees from a position outside the true
  // obstacles inflated by d_safe_m (obstacle_free_seeable_pct): the ceiling of obstacle_free_overlap_ok_pct there.
  std::optional<double> obstacle_free_seeable_pct;
  std::optional<double> largest_gap_m2;     // largest connected unseen region (0.25 m raster)
  std::optional<double> refly_extra_m;      // distance flown while the master's reason says re-flying
  std::optional<double> refly_extra_s;      // and the sim time

  ReactionLatency reaction_latency;

  int safe_paths = 0;                   // SAFE_PATH messages in the log
  int safe_paths_avoiding = 0;          // of those, received while AVOIDING
  int safe_paths_planning = 0;          // received while planning (AVOIDING + RETURNING)
  int paths_found_planning = 0;         // of those, with a path
  std::optional<double> planner_time_p50_ms;  // SAFE_PATH planning_time_us (wall clock)
  std::optional<double> planner_time_p95_ms;

  std::map<std::string, double> cpu_s;             // last HEARTBEAT "cpu_s" per component
  std::map<std::string, double> peak_rss_mb;       // [MiB] largest HEARTBEAT "max_rss_kb" per component
  std::map<std::string, int64_t> messages;         // events per channel
  std::map<std::string, int64_t> decode_errors;    // undecodable events per channel (only > 0)
  int64_t decode_errors_total = 0;
  std::optional<double> sim_duration_s;            // first → last VEHICLE_STATE

  // A lockstep run (the log has LOCKSTEP acknowledgements): the same scenario and seed give the
  // same metrics.json. What the wall clock decides — planner_time_p50/p95_ms, cpu_s, peak_rss_mb, sim_duration_s
  // (the log ends when the supervisor stops it) and `messages` (whole-log counts, with heartbeats,
  // acknowledgements and resent SIM_STATUS) — goes to metrics_wall.json instead and is null in
  // metrics.json, whose `messages` are then messages_in_mission.
  bool lockstep = false;
  // Messages per channel with a utime inside the mission window, without the channels that
  // carry wall-timed traffic (kWallTimedChannels).
  std::map<std::string, int64_t> messages_in_mission;
};

// Channels whose message counts depend on the wall clock even in lockstep: HEARTBEAT (5 Hz wall),
// LOCKSTEP and SIM_STATUS (resent while the simulator waits), RUN_EVENT and SIM_COMMAND (the
// supervisor's: start, end, pause, injected gusts).
extern const std::vector<std::string> kWallTimedChannels;

struct TrajectorySample {
  int64_t utime = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Mode mode = Mode::kIdle;  // master mode in force at this sample
  double yaw = 0.0;         // [rad] about +z
  double speed_xy() const { return velocity.head<2>().norm(); }
};

struct PlannedPath {
  int64_t utime = 0;
  int64_t request_id = 0;
  int64_t planning_time_us = 0;  // wall clock
  int8_t status = 0;             // path_t STATUS_*
  std::vector<Eigen::Vector3d> points;
  // A path was found: EXACT or APPROXIMATE with at least one point (failures are published too).
  bool found() const;
};

// What the plots need from a log, beside the metrics.
struct RunTrace {
  std::vector<TrajectorySample> samples;    // VEHICLE_STATE, sorted by utime
  int64_t mission_start_utime = 0;
  int64_t mission_end_utime = 0;            // done, collision, or the last sample
  std::vector<PlannedPath> paths;           // SAFE_PATH, sorted by utime
  std::vector<Grid2D> local_maps;           // last LOCAL_MAP per plan target, oldest first
  std::vector<Eigen::Vector3d> mission_waypoints;
  std::vector<Eigen::Vector3d> photo_positions;
  std::vector<Eigen::Vector3d> photos_taken;  // actual trigger positions
  struct Shot {
    int64_t utime = 0;
    int index = -1;
    Eigen::Vector3d planned = Eigen::Vector3d::Zero(), actual = Eigen::Vector3d::Zero();
    double yaw = 0.0;  // vehicle yaw at the trigger (last VEHICLE_STATE at or before it)
    bool reflown = false;
  };
  std::vector<Shot> shots;  // every CAMERA_TRIGGER, in time order
  std::optional<Eigen::Vector3d> collision_point;

  // Positions inside the mission window (what the trajectory plots draw).
  std::vector<Eigen::Vector3d> mission_positions() const;
};

struct RunAnalysis {
  RunMetrics metrics;
  RunTrace trace;
};

// Section `metrics` of doc, with d_safe_m from mapper.d_safe_m: one source for the safety distance
// the mapper inflates by and the metrics count against. Throws config::Error.
MetricsOptions load_metrics_options(const config::Document& doc);

// Reads the whole log (up to the first broken event). Throws std::runtime_error when the file
// cannot be opened.
RunAnalysis analyse_log(const std::string& log_path, const sim::World& world, const MetricsOptions& options);
RunMetrics compute_metrics(const std::string& log_path, const sim::World& world, const MetricsOptions& options);

// Sets shortest_safe_m and, when the run completed and the route is longer than 0, dtrv_ratio.
void set_shortest_safe(RunMetrics& m, std::optional<double> shortest_safe_m);

// metrics.json: every RunMetrics field, missing values as null; reaction_latency_ms is an
// object {obstacle, seen_s, to_path, to_turn}.
std::string metrics_json(const RunMetrics& m);
// metrics_wall.json of a lockstep run: the wall-clock figures left out of metrics.json.
std::string metrics_wall_json(const RunMetrics& m);
// Writes metrics.json to path and, for a lockstep run, metrics_wall.json beside it.
void write_metrics_json(const RunMetrics& m, const std::string& path);
// Reads a metrics.json back (what sweeps aggregate); unknown keys are ignored, missing ones stay
// unset. Throws std::runtime_error naming the file when it is not readable JSON.
RunMetrics read_metrics_json(const std::string& path);

// Percentile with linear interpolation between order statistics (numpy's default); nullopt
// for an empty sample.
std::optional<double> percentile(std::vector<double> values, double q);

// Horizontal distance from p to the polyline through `line` (a single point: distance to it).
double distance_to_polyline_xy(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& line);

}  // namespace detour::supervisor
