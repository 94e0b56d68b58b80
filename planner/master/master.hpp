// The mission master's decision logic (the paper's "master" node) without transport or threads:
// incremental waypoints, straight-path checks on the LOCAL_MAP, plan requests, path choice and smoothing,
// braking, returning to the mission line, photo triggers and heading. components/ wraps it in LCM.
#pragma once

#include <Eigen/Core>
#include <detour/channels.hpp>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <unordered_set>
#include <variant>
#include <vector>

#include "components/core/grid2d.hpp"
#include "components/core/mission.hpp"
#include "planner/master/master_state.hpp"
#include "planner/master/path_smoothing.hpp"
#include "planner/master/refly.hpp"
#include "planner/master/speed_profile.hpp"

namespace detour {

// Mode: master_status_t.MODE_* (master_state.hpp).
inline const char* mode_name(Mode m) { return msg::master_status::to_string(m).data(); }  // "idle", ...

struct MasterOptions {
  double increment_m = 3.0;          // incremental waypoints this far apart along the mission (paper: 3 m)
  double acceptance_m = 0.7;         // an incremental waypoint or path node is reached within this (paper: 0.7 m)
  int blocked_value = 80;            // cells >= this block the master: safety zone (80) and occupied (100)
  int rim_value = 30;                // cells >= this (and below blocked_value) are the outer rim
  double rim_weight = 0.8;           // path cost: n_OR * cell_size * rim_weight is added (paper: 80 %)
  double graze_m = 0.0;              // a path may graze the safety zone this deep (0: never; planner paths hug its corners)
  double hysteresis_m = 1.0;         // an incoming path replaces the current one only if this much cheaper
  double off_course_m = 1.5;         // farther than this from the mission line (a gust): request a plan
  double check_ahead_m = 8.0;        // the straight path is checked at least this far along the mission
  double setpoint_lead_m = 8.0;      // mission setpoint: the farthest incremental waypoint within this
                                     // distance (same mission leg, straight path free); 0: the current one
  double brake_accel = 5.0;          // braking distance: the vehicle's MPC_ACC_HOR (no key of its own;
  double brake_jerk = 4.0;           // detour-master sets both from the vehicle section), MPC_JERK_AUTO
  double brake_margin_m = 1.0;       // added to the braking distance; also kept before a block when waiting
  double stale_s = 0.5;              // hold when the local map or vehicle state is older than this
  std::string yaw_mode = "flight_direction";  // flight_direction | mission
  double look_before_turn_deg = 35.0; // flight_direction: heading this far off the way ahead -> turn first (0: off)
  bool turn_in_place = true;          // stop and turn where braking straight on is free of the safety zone
  double look_speed_mps = 1.0;        // otherwise: speed along the way ahead while the camera turns
  double photo_tolerance_m = 1.0;    // a photo is taken when the drone passes within this of its position
  bool refly_missed = true;          // fly back to missed photos (where reachable), report the others
  double photo_weight_m = 15.0;      // with refly_missed: a detour bends through a pending photo when that costs
                                     // fewer extra metres than this (the worth of one photo; 0: never)
  std::string refly_when = "after_detour";  // after_detour (each detour's, then back to the line) | end_of_mission
  double refly_timeout_s = 60.0;     // give up re-flying one photo after this long
  double refly_no_path_s = 10.0;     // or a stop of its tour that long without a valid path, counted from the ladder's
                                     // last step (refly_ladder; 0: off, only the timeout)
  double lead_clear_m = 3.0;         // a held heading's lead beyond a stop ends this far from cells never looked at
                                     // (shortened a metre at a time, down to 1 m; 0: off)
  bool refly_ladder = true;          // a re-fly stop without a valid path climbs the ladder's map steps (grow map,
                                     // cross rim, whole map), escalate_after_s each
  double refly_shift_max_m = 1.5;    // line missions: a missed photo in an inflated zone may be taken this far away
  double refly_overlap_min = 0.9;    // survey: a shifted photo's footprint still overlaps the planned one this much
  double refly_shift_cap_m = 5.0;    // survey: shift at most min(footprint * (1 - refly_overlap_min), this)
  // A missed photo whose position is in an inflated zone is replaced by a set of up to this many free
  // positions whose footprints together see its obstacle-free ground (substitute_photo_set); 0: the old
  // rule (the closest free position within the shift limit, else a pair along the stripe). Every detour's
  // set positions are flown as one tour (README, *Substitute photo sets*).
  int substitute_max_photos = 6;
  double substitute_min_share = 0.9;   // the set must see this share of the photo's obstacle-free ground (less the margin)
  double substitute_margin_m = 0.5;    // every footprint counted this much smaller on each side (trigger offset)
  double substitute_stop_m = 5.0;      // the set choice weighs a substitute's way plus this (its stop) against its views
  // Substitute sets on waypoint lines too (a mission without a survey footprint, as the paper's worlds): on by
  // default, as on surveys (README, *Sets on lines by default*). A line's sets see whole footprints, its photos are
  // taken close to their place (tight_triggers) and its zones' photos are shot in passing on the detours
  // (passing_shots); false: the shift rule (refly_shift_max_m), photos in zones given up. Only with refly_missed.
  bool substitute_lines = true;
  // A line with sets: a detour still in a dead end first flies the positions there that see a photo's ground and that
  // the set after the detour could not take (Master::dead_end_stops; README *A dead end's ground is shot before the
  // detour leaves it*). On by default since session 18 (utrap lines 94.7-99.5 -> 99.3-100 %, world 2 114.1 -> 107.7 s).
  bool dead_end_stops = true;
  // A planner path is not flown faster than the drone can stop (from its speed and acceleration, plus
  // brake_margin_m) within the cells the camera has looked at along it (Master::sight_cap; without the speed profile).
  bool sight_cap = true;
  // In a detour, a drone whose setpoint at speed (above look_speed_mps) turns more than 45 deg off its velocity stops
  // first when its stopping way along the velocity (speed and acceleration, x 1.2, + brake_margin_m) enters a safety
  // zone (Master::brake_guard).
  bool brake_guard = true;
  double request_resend_s = 1.0;     // repeat the active plan request (same id, current start); 0: never
  double planner_silent_s = 1.0;     // hold when a plan request has had no SAFE_PATH for this long
  double escape_max_m = 1.5;         // a straight segment may start with at most this much safety zone
  // The no-path ladder (escalation): each step is taken after escalate_after_s without a valid path,
  // or stuck_s without getting progress_m closer to the target.
  double escalate_after_s = 3.0;     // no valid path this long -> next step
  double stuck_s = 20.0;             // no progress this long (with or without a path) -> next step
  double progress_m = 1.0;           // progress: this much closer to the detour target than ever before
  double retarget_ahead_m = 6.0;     // the re-target step moves the target at least this far along the mission
  bool climb_in_place = true;        // altitude changes between legs fly vertically (then level), never diagonally
  // Following: a time-parametrised speed profile along the way ahead (planner/master/speed_profile.hpp), streamed
  // as a moving setpoint with its velocity; off: a setpoint the vehicle stops at (the paper's master).
  bool speed_profile = false;
  double corner_cut_m = 0.5;         // a corner is rounded by an arc passing at most this far inside it
  double lateral_share = 0.6;        // share of brake_accel / brake_jerk the arcs may use (the rest: along the way)
  double yaw_rate_dps = 45.0;        // MPC_YAWRAUTO_MAX: the heading turns no faster (spread beside sharp arcs)
  double follow_lag_m = 1.0;         // the profile slows its clock for a vehicle further behind than this,
                                     // and stops it at twice this (PX4's MPC_XY_ERR_MAX time stretch)
  double seen_range_m = 8.0;         // a corner sharper than look_before_turn_deg is rounded (no stop) where
                                     // the camera has looked along its way on: within this range and
                                     // look_before_turn_deg of the heading, up to the first occupied cell (0: always a stop)
  double seen_half_angle_deg = 43.0;  // the seen cells span this each side of the heading: the camera's half
                                      // horizontal field of view (87 deg, config/camera.yaml) less a margin
  double sight_margin_m = 1.5;       // the way ends (a stop) this far before the first cell of the local map
                                     // that is unknown, blocked or outside it: the drone can always stop within
                                     // what it has seen (0: the way may lead into unseen space at speed)

  template <class V>
  void visit(V& v) {
    v.param("increment_m", increment_m, 0.2, 100.0, "m", "spacing of the incremental waypoints");
    v.param("acceptance_m", acceptance_m, 0.05, 10.0, "m", "waypoint and path-node acceptance radius");
    v.param("blocked_value", blocked_value, 1, 100, "", "cells >= this block the master's straight path");
    v.param("rim_value", rim_value, 1, 100, "", "cells >= this and < blocked_value are the outer rim");
    v.param("rim_weight", rim_weight, 0.0, 100.0, "", "path cost per outer-rim cell, in cell sizes");
    v.param("graze_m", graze_m, 0.0, 1.0, "m",
            "a segment that enters a blocked cell less deep than this is not blocked by it (paths hug the zones' edges)");
    v.param("hysteresis_m", hysteresis_m, 0.0, 1000.0, "m", "an incoming path must be this much cheaper");
    v.param("off_course_m", off_course_m, 0.1, 100.0, "m", "deviation from the mission line that triggers a plan request");
    v.param("check_ahead_m", check_ahead_m, 0.0, 1000.0, "m", "minimum distance checked along the mission");
    v.param("setpoint_lead_m", setpoint_lead_m, 0.0, 100.0, "m", "mission setpoint lead (0: current incremental waypoint)");
    v.param("brake_margin_m", brake_margin_m, 0.0, 50.0, "m", "margin added to the braking distance");
    v.param("stale_s", stale_s, 0.01, 60.0, "s", "hold when the local map or vehicle state is older");
    v.choice("yaw_mode", yaw_mode, {"flight_direction", "mission"}, "face the flight direction or the survey line");
    v.param("look_before_turn_deg", look_before_turn_deg, 0.0, 180.0, "deg",
            "flight_direction: heading this far from the way ahead -> turn in place or fly at look_speed_mps (0: off)");
    v.param("turn_in_place", turn_in_place,
            "flight_direction: stop and turn in place before a turn where braking straight on is free");
    v.param("look_speed_mps", look_speed_mps, 0.1, 30.0, "m/s",
            "speed along the way ahead while the camera turns (no turn in place, or braking straight on is blocked)");
    v.param("photo_tolerance_m", photo_tolerance_m, 0.01, 50.0, "m", "photo trigger distance from its planned position");
    v.param("refly_missed", refly_missed, "fly back to missed photos where reachable (report the others)");
    v.param("photo_weight_m", photo_weight_m, 0.0, 1000.0, "m",
            "with refly_missed: a detour flies through a photo it would miss when that adds fewer metres than this (0: never)");
    v.choice("refly_when", refly_when, {"after_detour", "end_of_mission"},
             "re-fly each detour's missed photos after it, or all of them in one pass at the end");
    v.param("refly_timeout_s", refly_timeout_s, 1.0, 3600.0, "s", "give up re-flying one photo after this long");
    v.param("refly_no_path_s", refly_no_path_s, 0.0, 3600.0, "s",
            "give up re-flying one photo when a stop of its tour has had no valid path this long (0: only the timeout)");
    v.param("lead_clear_m", lead_clear_m, 0.0, 20.0, "m",
            "a held heading's lead beyond a stop ends this far from cells the camera never looked at (0: off)");
    v.param("refly_ladder", refly_ladder,
            "a re-fly stop without a valid path climbs the no-path ladder's map steps (grow map, cross rim, whole map)");
    v.param("refly_shift_max_m", refly_shift_max_m, 0.0, 100.0, "m",
            "line missions: a missed photo inside an inflated zone may be re-flown from a free cell this close");
    v.param("refly_overlap_min", refly_overlap_min, 0.0, 1.0, "",
            "survey: share of the planned footprint a shifted photo must still cover (shift <= footprint * (1 - share))");
    v.param("refly_shift_cap_m", refly_shift_cap_m, 0.0, 100.0, "m", "survey: the largest shift, whatever the footprint");
    v.param("substitute_max_photos", substitute_max_photos, 0, 50, "",
            "a missed photo in an inflated zone: at most this many substitute positions that together see its ground (0: shift or pair)");
    v.param("substitute_min_share", substitute_min_share, 0.0, 1.0, "",
            "share of the photo's obstacle-free ground the substitutes must see, else it is unreachable");
    v.param("substitute_margin_m", substitute_margin_m, 0.0, 50.0, "m",
            "substitutes: every footprint is counted this much smaller on each side (the trigger may be that far off)");
    v.param("substitute_stop_m", substitute_stop_m, 0.0, 1000.0, "m",
            "substitutes: the set choice takes the most views per metre of way, each position costing this much more (its stop)");
    v.param("substitute_lines", substitute_lines,
            "substitute sets on waypoint lines as well as on surveys (false: lines keep the shift rule)");
    v.param("dead_end_stops", dead_end_stops,
            "lines with sets: a detour in a dead end first flies the positions there that see a photo's ground");
    v.param("sight_cap", sight_cap,
            "a planner path is flown no faster than the drone can stop within the cells the camera has looked at along it");
    v.param("brake_guard", brake_guard,
            "in a detour, a setpoint far off the velocity waits while the stopping way along the velocity enters a safety zone");
    v.param("request_resend_s", request_resend_s, 0.0, 60.0, "s", "repeat the active plan request (0: never)");
    v.param("escape_max_m", escape_max_m, 0.0, 100.0, "m",
            "straight segments from inside the safety zone: longest run of safety cells allowed before leaving it");
    v.param("planner_silent_s", planner_silent_s, 0.05, 60.0, "s",
            "hold when an active plan request has had no SAFE_PATH (of any outcome) for this long");
    v.param("escalate_after_s", escalate_after_s, 0.1, 600.0, "s",
            "no-path ladder: this long without a valid path -> next step (grow map, cross rim, re-target, whole map, skip)");
    v.param("stuck_s", stuck_s, 1.0, 3600.0, "s", "no-path ladder: this long without progress toward the target -> next step");
    v.param("progress_m", progress_m, 0.01, 100.0, "m", "progress: getting this much closer to the detour target");
    v.param("retarget_ahead_m", retarget_ahead_m, 0.0, 1000.0, "m",
            "no-path ladder: the re-target step moves the target at least this far along the mission");
    v.param("climb_in_place", climb_in_place,
            "a leg that changes altitude climbs or descends vertically at its start, then flies level");
    v.param("speed_profile", speed_profile,
            "follow the way ahead with a curvature-aware speed profile (off: stop at each setpoint, the paper's)");
    v.param("corner_cut_m", corner_cut_m, 0.0, 5.0, "m", "speed_profile: the arc rounding a corner passes at most this far inside it");
    v.param("lateral_share", lateral_share, 0.1, 0.9, "", "speed_profile: share of brake_accel and brake_jerk left to the arcs");
    v.param("yaw_rate_dps", yaw_rate_dps, 1.0, 360.0, "deg/s", "speed_profile: heading rate limit on arcs (MPC_YAWRAUTO_MAX)");
    v.param("follow_lag_m", follow_lag_m, 0.1, 10.0, "m",
            "speed_profile: the profile waits for a vehicle this far behind (stops at twice this)");
    v.param("seen_range_m", seen_range_m, 0.0, 100.0, "m",
            "speed_profile: a sharp corner is rounded where the camera has looked along its way on within this range (0: a stop)");
    v.param("seen_half_angle_deg", seen_half_angle_deg, 1.0, 90.0, "deg",
            "speed_profile: the cells counted seen span this each side of the heading (the camera's half horizontal field of view)");
    v.param("sight_margin_m", sight_margin_m, 0.0, 20.0, "m",
            "speed_profile: the way stops this far before the first unknown, blocked or unmapped cell on it (0: off)");
  }
  std::string check() const;
};

// Inputs and outputs, mirroring path_t, vehicle_state_t, plan_request_t, setpoint_t, camera_trigger_t
// and master_status_t. Times are sim seconds.
// (PathMsg, like the states, in master_state.hpp.)
struct VehicleIn {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // (sight_cap: the stop begins from it)
};
// Escalation: the steps of the no-path ladder (master_state.hpp).
const char* escalation_name(Escalation e);

struct PlanRequestOut {
  int64_t request_id = 0;
  bool active = false;
  Escalation escalation = Escalation::kNone;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};
struct SetpointOut {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double max_speed = 0.0;
  bool has_velocity = false;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};
struct TriggerOut {
  int index = 0;  // into Mission::photos
  Eigen::Vector3d planned = Eigen::Vector3d::Zero();
  Eigen::Vector3d actual = Eigen::Vector3d::Zero();
  bool reflown = false;
};
struct MasterStatusOut {
  Mode mode = Mode::kIdle;
  int waypoint_index = 0;  // incremental waypoint flown to
  int num_waypoints = 0;   // incremental waypoints in the mission
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double deviation = 0.0;  // horizontal distance from the mission line [m]
  double path_cost = 0.0;  // cost of what is being followed [m]; -1 while waiting for a path
  int64_t request_id = 0;  // active plan request, 0 when none
  std::string reason;      // why the last mode change happened
  std::string activity;    // what the master does right now (braking, following plan 7, ...)
  Escalation escalation = Escalation::kNone;  // step of the no-path ladder of the current detour
  int segments_skipped = 0;
  int photos_skipped = 0;
  int photos_unreachable = 0;  // missed photos whose re-fly was given up (PhotoRecord::refly_failed)
};

// A part of the mission given up by the last step of the no-path ladder.
struct SkippedSegment {
  double t = 0.0;
  int from_inc = 0, to_inc = 0;  // incremental waypoints [from_inc, to_inc) were not flown
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  std::vector<int> photos;       // photo indices given up with it
  std::string reason;
};

struct IncrementalWaypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double s = 0.0;    // arc length along the mission from its first waypoint (negative on the lead-in)
  double yaw = 0.0;  // direction of the mission leg it lies on
  int leg = -1;      // mission segment index; -1 on the lead-in from the start position
};

struct PhotoRecord {
  // kSkipped: behind the drone when a restarted master resumed (its predecessor's business);
  // kGivenUp: in a mission segment the no-path ladder skipped.
  enum class State { kPending, kTaken, kMissed, kReflown, kSkipped, kGivenUp };
  Eigen::Vector3d planned = Eigen::Vector3d::Zero();
  double s = 0.0;  // arc length along the mission
  State state = State::kPending;
  Eigen::Vector3d actual = Eigen::Vector3d::Zero();
  double actual_yaw = 0.0;  // the vehicle's heading at that trigger (its footprint's)
  bool refly_failed = false;  // a re-fly was attempted and given up (or the position is not reachable)
  std::string unreachable_reason;  // why, when refly_failed
  // Where the re-fly (or a detour taking the photo on its way) flew to: the planned position, or the
  // closest free one that still sees its ground when the planned one lies in an inflated zone (refly_shift_m away).
  std::optional<Eigen::Vector3d> refly_position;
  double refly_shift_m = 0.0;
  // A photo in a zone is replaced by several positions whose footprints together see its ground (the
  // substitutes of substitute_photo_set, or the old rule's pair along its stripe): each is a stop of the
  // re-fly tour (Master::ReflyStop), refly_position the one flown to now or last, and every trigger carries
  // the photo's index. refly_set_size counts the set's positions (0: a single position); set_taken holds
  // those triggered so far (position, heading), which still count when a blocked one is replaced.
  int refly_set_size = 0;
  std::vector<std::pair<Eigen::Vector3d, double>> set_taken;
  // Substitutes are chosen with a heading (the leg's or across it; substitute_yaw for refly_position): at
  // each the drone turns to it (or its opposite, the same footprint) before the trigger, unless it arrives
  // so, for at most kSubstituteTurnS from turn_since.
  bool substitute = false;
  double substitute_yaw = 0.0;
  double turn_since = -1.0;
  // A line with sets: the views of its ground a shot from the drone's pose would have added at the last step
  // (Master::passing_shots takes one at the peak).
  long pass_views = 0;
  // A line with sets: its first set saw less than substitute_min_share (chosen on a map that held little of its
  // ground): it is flown, then chosen once more for what it left, on the map its flight saw (Master::rechoose_sets),
  // before the photo is given up. `rechosen`: that second choice was made.
  bool partial_set = false;
  bool rechosen = false;
  // The set's positions the growing zone swallowed before they were flown (Master::replace_blocked_stop): never
  // chosen again, and they count toward the set's 2 x substitute_max_photos positions in all.
  std::vector<Eigen::Vector2d> lost_at;
  // dead_end_stops: the positions shot in the photo's open dead-end round (-1: none open), and the rounds whose
  // positions were all dropped (no way to them, or swallowed by the zones) with none shot: after
  // kDeadEndFailedRoundsMax of those, no more rounds.
  int dead_end_round_shots = -1;
  int dead_end_failed_rounds = 0;
  // All positions shot in its dead-end rounds, and those of its rounds the zones swallowed (in lost_at too): extra
  // to the set's 2 x substitute_max_photos (Master::set_budget).
  int dead_end_shots = 0;
  int dead_end_lost = 0;
};

struct ModeChange {
  double t = 0.0;
  Mode mode = Mode::kIdle;
  std::string reason;
};

// Call order per tick: on_vehicle / on_local_map / on_path as messages arrive, then step(t) at >= 20 Hz.
// The first step after start() with fresh inputs subdivides the mission from the vehicle's position
// (a lead-in leg is added when it is not at the first waypoint, e.g. on the ground for take-off).
class Master {
 public:
  Master(const MasterOptions& opts, const Mission& mission);

  void start(double t);                        // the mission begins
  // A restarted master takes over a mission in flight: no lead-in; the incremental waypoints and
  // photos behind the drone's projection on the mission line are skipped.
  void resume(double t);
  // Plan request ids start here, so that a restarted master's requests supersede its predecessor's
  // at the planner and the mapper (they ignore lower ids). Call before start()/resume().
  void set_first_request_id(int64_t id) { next_request_id_ = std::max<int64_t>(1, id); }
  void on_vehicle(const VehicleIn& v);
  // t = receive time, published_t = the mapper's publication time (the message's utime), sim seconds.
  void on_local_map(const Grid2D& g, double t, double published_t = -1e300);
  // The supervisor respawned the mapper at sim time t (RUN_EVENT): hold ("mapper restarted: waiting
  // for its recovered map") until a local map published after t arrives — the successor's, cut from
  // the map it recovered (mapper.restore_map), not one its predecessor sent before it died.
  void on_mapper_restarted(double t) { map_recovery_after_ = t; }
  bool awaiting_recovered_map() const { return map_recovery_after_.has_value(); }
  void on_path(const PathMsg& p);                // ignored unless request_id is the active one

  struct Output {
    std::optional<SetpointOut> setpoint;       // none while idle or before any vehicle state
    std::vector<PlanRequestOut> plan_requests; // new, repeated or deactivated requests
    std::vector<TriggerOut> triggers;
    MasterStatusOut status;
    bool status_changed = false;               // mode or reason differ from the previous step
  };
  Output step(double t);

  // Queries for tests and the process.
  Mode mode() const;  // read off the state
  StateKind state() const { return state_kind(state_); }
  const std::vector<StateChange>& state_changes() const { return state_changes_; }
  const std::string& reason() const { return reason_; }
  const std::vector<ModeChange>& history() const { return history_; }
  const std::vector<IncrementalWaypoint>& incremental_waypoints() const { return inc_; }
  const std::vector<PhotoRecord>& photos() const { return photos_; }
  // Remaining nodes of the followed planner path (empty when none).
  std::vector<Eigen::Vector2d> current_path() const;
  // The way ahead the speed profile follows (empty: none this step).
  const std::vector<Eigen::Vector3d>& way() const { return way_; }
  int64_t active_request_id() const;
  int paths_accepted() const { return paths_accepted_; }
  int paths_rejected() const { return paths_rejected_; }
  int paths_ignored() const { return paths_ignored_; }
  const MapRules& map_rules() const { return rules_; }
  Escalation escalation() const;
  const std::vector<SkippedSegment>& skipped() const { return skipped_; }
  int photos_given_up() const { return photos_given_up_; }
  int photos_unreachable() const;
  // How far a missed photo may be moved out of an inflated zone (from the options and the mission's footprint).
  double refly_shift_limit_m() const;

 private:
  using Target = master_state::Target;
  using FollowedPath = master_state::FollowedPath;
  using Detour = master_state::Detour;
  struct Block {
    bool blocked = false;
    int end_inc = 0;  // the incremental waypoint ending the blocked segment
    Eigen::Vector2d at = Eigen::Vector2d::Zero();
    int value = 0;
    double distance = 0.0;  // from the drone, along the checked line
  };

  struct Projection {
    double distance = 0.0;  // horizontal, from the drone to the mission line
    double s = 0.0;         // arc length of the nearest point
  };

  std::string stale_reason(double t) const;
  void look_before_turning(SetpointOut* sp) const;
  void skip_behind();
  void assign_arc_lengths(const std::vector<Eigen::Vector3d>& line);
  void build(const Eigen::Vector3d& start);
  SetpointOut mission_step(double t);
  SetpointOut detour_step(double t);
  SetpointOut finish_detour(double t);
  SetpointOut next_leg(double t, const std::string& why);
  // After a photo taken (or given up) on a detour's way: the mission from abreast of it (never beyond the
  // detour's target, via.then_inc), not from where the detour began.
  SetpointOut after_via(double t, Target via, const std::string& why);
  void begin_detour(double t, const Target& target, const std::string& cause, bool request_now);
  // The path choice weighs photos against metres: the photos this detour would miss (pending, up to its
  // target waypoint; at their reachable position) are inserted into P where both new legs are free on the
  // local map and the bend adds less than photo_weight_m (via_extra_m); nodes[cur..] from the drone.
  void bend_through_photos(FollowedPath* P) const;
  // Its cost for the choice between paths: C (path_cost) + the bends' metres − photo_weight_m per photo.
  double photo_cost(const PathCost& c, const FollowedPath& P) const;
  // Whether P (from P.cur) still bends through a pending photo.
  bool photo_ahead(const FollowedPath& P) const;
  // The same on the straight way to the target when it is free: a pending photo worth flying through, with
  // both legs free (pos -> photo -> target); none when none.
  std::optional<Target> via_photo() const;
  // Takes the photo at node k of the followed path (a bend).
  void take_photo_on_the_way(double t, FollowedPath& P, std::size_t k);
  // The no-path ladder: true when it changed the detour (a new step, target, skip or abort).
  bool escalate_if_stuck(double t);
  void note_progress(double t, bool have_path);
  void abort_mission(double t, const std::string& why);
  // First incremental waypoint from `from` on whose cell is free (below the rim); -1 when none.
  int first_free_inc(int from) const;
  void consume_incoming();
  Block check_ahead() const;
  int next_free_inc(int from) const;
  int lead_inc() const;
  double deviation() const;
  // scan_segment with the escape from the safety zone, limited to escape_max_m of it.
  SegmentScan escape_scan(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // The paper's node skipping from the drone, with escape_scan.
  std::size_t skip_nodes(const std::vector<Eigen::Vector2d>& nodes, std::size_t first,
                         const std::vector<int>* photo = nullptr) const;  // never past a node with a photo
  Projection project() const;
  double lookahead() const;
  void send_request(double t, bool new_id);
  // Withdraws the request out, if any; the withdrawal names `named` as its target (default: the detour's).
  void deactivate_request(const std::optional<Eigen::Vector3d>& named = std::nullopt);
  void pass_inc(int j);
  void update_photos(double dt);
  void take_photo(int i, bool reflown);
  // One position of the re-fly tour: a missed photo's own (or shifted) position, or one of its set's.
  struct ReflyStop {
    int photo = -1;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double yaw = 0.0;  // a substitute's heading (or its opposite)
    bool map_wait = false;  // rechoose_sets' stop at the photo's blocked place: a map round it first, then the set
  };
  // Queues missed photos for a re-fly: every position of every set, as one tour in the order of
  // refly_order() over them all. With all, every missed photo never tried (end of mission), else the current
  // detour's. Returns "; photo N unreachable: ..." for each one that cannot be reached.
  std::string queue_refly(bool all);
  // A line's partial set chosen once (PhotoRecord::partial_set): true when it is flown again after its flight
  // (the photo not given up yet), with `note` for the status; false: the photo is to be given up now.
  bool fly_partial_first(int i, const std::string& why, std::string* note);
  // Photos whose partial set has been flown (no stop queued): the set chosen again for what it left.
  std::string rechoose_sets();
  // Where missed photo i can be re-flown from: the planned position when free, else the closest free one
  // within the shift limit, else a pair either side along its stripe (second set); none when neither.
  struct Replacement {
    Eigen::Vector3d first;
    std::vector<Eigen::Vector3d> more;  // further positions of a set (a pair's second, the other substitutes)
    bool substitute = false;            // a substitute set: each trigger with its heading in `yaws` (first, more...)
    std::vector<double> yaws;
    bool partial = false;  // a line's best set, short of substitute_min_share: flown, the photo reported unreachable
    double share = 1.0;    // a substitute set's share of the photo's obstacle-free ground (its part the shots leave)
  };
  // The stripe's direction at photo i: that of the incremental waypoint nearest it along the mission.
  double photo_leg_yaw(int i) const;
  // Puts replacement q into photo i's record and returns its stops (unordered).
  std::vector<ReflyStop> assign_replacement(int i, const Replacement& q);
  std::optional<Replacement> replacement_for(int i) const;
  // The second choice q of photo i's set: flown, flown as a partial set (the photo given up), or none (given up).
  std::string rechoose_photo(int i, const std::optional<Replacement>& q);
  // Whether p lies in the mission's coverage area (a survey polygon, a line's corridor; true when it has none).
  bool in_coverage_area(const Eigen::Vector2d& p) const;
  // Whether the local map holds photo i's planned footprint and kSetMapMarginM round it (to choose a set on).
  bool ground_in_map(int i) const;
  // Photo i's ground and the positions that see it (margin_m round its footprint) lie in the local map.
  bool ground_in_map(int i, double margin_m) const;
  double view_margin(int i) const;  // that margin for the positions: half the footprint's longer side
  bool substitutes_on() const;
  // A line with substitute sets: its photos are taken close to their place (trigger_tolerance) and flown through.
  bool tight_triggers() const;
  // How close to its place a photo is taken (photo_tolerance_m; on a line with sets kLineTriggerM: on the line, on
  // a path's node, beside the way, re-flown in place; a photo passed farther off is missed and re-flown).
  double trigger_tolerance() const;
  // A photo flown to at `at` is taken now: within tol (on a line with sets: at the closest approach within it).
  bool photo_reached(const Eigen::Vector3d& at, double tol) const;  // substitute sets (master.substitute_max_photos > 0, a camera footprint known)
  // Photo i's substitute set on the local map; `also` are footprints (position, heading) counted as views
  // already given (its set's positions taken or still queued, when one of them is replaced). No position is
  // chosen where another photo's set has one (taken, queued, or chosen earlier in the same queue_refly). When no
  // set gives every view that is short, a fallback counts those sets' views too and asks this set for at most
  // one view per ground cell (its photo's own share; neighbours missing too give theirs with their own sets).
  // max_photos: substitute_max_photos when < 0 (0: the ground and the views it needs only); min_share:
  // substitute_min_share when < 0. Positions within kSamePositionM of one in `also` are not chosen.
  // dead_end_of: when given, only positions that the way rule excludes from there (a dead end seen from the
  // detour's target: Master::dead_end_stops).
  SubstituteSet substitutes_for(int i, const std::vector<std::pair<Eigen::Vector3d, double>>& also = {},
                                int max_photos = -1, double min_share = -1.0,
                                const std::optional<Eigen::Vector2d>& dead_end_of = std::nullopt) const;
  // A line with sets, a detour about to begin toward incremental waypoint j: for each pending photo up to it whose
  // position is in a zone, the positions seeing its ground that the set chosen after the detour (from beside j)
  // could not take are queued now, shot before the detour leaves them (kept in set_taken like shots in passing).
  // Returns the notes; the stops go to the (empty) re-fly queue.
  std::string dead_end_stops(int j);
  // A pending photo's dead-end stop was dropped: when none of its round is left, the round has ended (a failed one
  // when none of it was shot).
  void end_dead_end_round_if_empty(int i);
  // Photo i's set so far: the positions taken, and with queued those still in the re-fly queue.
  std::vector<std::pair<Eigen::Vector3d, double>> set_so_far(int i, bool queued) const;
  // The re-fly stops of photo i for a chosen set's positions, at the photo's altitude.
  std::vector<ReflyStop> set_stops(int i, const SubstituteSet& set) const;
  // The stop at the queue's front can no longer be flown to (its cell is in a zone now): it is dropped and
  // its photo's set topped up with the positions that see what the rest of the set leaves short (the set
  // is kept), or, failing that, replaced whole.
  // Returns why the photo is given up, or none (note: what was done).
  std::optional<std::string> replace_blocked_stop(std::string* note);
  // Stops put at the queue's front, nearest first from the drone; on a line, ordered with the queued ones as one
  // tour again (to tour_end_).
  void push_front_tour(const std::vector<ReflyStop>& add);
  // A line with sets, on a detour round a zone: a photo in the zone is shot in passing where the drone's own pose
  // sees much of its ground (kPassShareMin, at the peak); its set is chosen later for what those shots leave.
  void passing_shots();
  // Photo i (missed) needs no set: its shots in passing leave at most kPassLeftMax of its ground's views unseen.
  bool passing_shots_suffice(int i) const;
  // Triggers stop s (popped from the queue): "re-flown photo N[, k of M][ ...replaced by M substitutes]".
  std::string trigger_stop(const ReflyStop& s);
  // Queued stops (not the front) the drone is at now with their heading: triggered in passing.
  std::string stops_in_passing();
  // The setpoint toward the queue's front stop on a free straight way: kStopLeadM beyond it (flown through,
  // not to, once the heading fits), and a substitute's heading held from kSubstituteAlignM before it.
  SetpointOut stop_setpoint();
  // A setpoint at `at`, or with `lead` lead_m beyond it on the drone's line through it where that is free (and
  // known, when the heading is held): the drone passes it at speed instead of creeping up to it.
  SetpointOut through_setpoint(const Eigen::Vector3d& at, bool lead, double lead_m);
  // Every cell from a to b known on the local map (free or not).
  bool known_way(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // A photo's set may take (lost positions counted) 2 x substitute_max_photos positions, plus those its dead-end
  // rounds shot or lost.
  int set_budget(const PhotoRecord& r) const;
  // No cell within r of c that the camera has never looked at, other than known zones and obstacles (cells >=
  // blocked_value): a point seen free can still lie within d_safe of an obstacle never in the image.
  bool clear_of_unseen(const Eigen::Vector2d& c, double r) const;
  // Along the way from the drone (pos2, then `points`): the distance to the first cell the camera has not looked
  // at (beyond kKnownNear_m) or blocked after a free one, or unknown; kInf if none within `until`.
  double sight_along(const std::vector<Eigen::Vector2d>& points, double until) const;
  // Caps sp->max_speed so the drone can stop (from its speed and acceleration, x kSightStopFactor, plus
  // brake_margin_m) within the cells looked at along `points`: a planner path is not flown faster than the
  // camera has seen ahead.
  void sight_cap(const std::vector<Eigen::Vector2d>& points, SetpointOut* sp);
  // The stop a drone needs from its speed and acceleration along it (x kSightStopFactor, + brake_margin_m) [m].
  double stop_need(double v) const;
  void brake_guard(SetpointOut* sp);
  // flight_direction: within kSubstituteAlignM of a photo position `at`, over known cells, the heading is
  // held at yaw (or its opposite, whichever is nearer), so the photo is taken with it. A tour's stop (tour_stop)
  // also needs its lead_clear_m surroundings looked at first, unless the drone is within 1 m of it.
  void hold_photo_heading(double yaw, const Eigen::Vector2d& at, bool tour_stop = false);
  // Points the photo's record at a tour stop (its re-fly position and shift; a new turn to make).
  void at_stop(const ReflyStop& s);
  // Notes in this step's published reason that the photo's whole set was flown (the sweep counts it); returns the note.
  const std::string& note_substituted(int photo);
  int stops_queued(int photo) const;
  void drop_stops(int photo);
  double stop_tolerance(int photo) const;
  bool heading_fits(const ReflyStop& s) const;
  // Why replacement_for(i) found none, for the unreachable report.
  std::string no_replacement_reason(int i) const;
  // Marks photo i unreachable and returns "photo i unreachable: why".
  std::string give_up_photo(int i, const std::string& why);
  // The speed profile: mission_step / detour_step name the way ahead (set_way); step() then streams the
  // profile's reference along it instead of their setpoint (follow), or drops the profile (no way).
  void set_way(const std::string& key, std::vector<Eigen::Vector3d> points);
  // Appends `to` when the leg from `from` is free on the local map; else the point brake_margin_m short of the
  // leg's first blocked cell (if any) and false: the way ends there.
  bool append_if_free(const Eigen::Vector3d& from, const Eigen::Vector3d& to, std::vector<Eigen::Vector3d>* points) const;
  // The mission line beyond incremental waypoint j, up to lead_m() further (the way on after a detour), up to
  // its first blocked leg (false: cut there).
  bool append_continuation(int j, std::vector<Eigen::Vector3d>* points) const;
  // The way on after a detour's target: the continuation beyond it, or, for a photo on the way (via), the
  // detour's target incremental waypoint and the continuation beyond that.
  // Returns the way key's note for a way cut short of a blocked leg ("" when whole).
  std::string append_way_on(const Target& target, std::vector<Eigen::Vector3d>* points) const;
  bool follow(double dt, SetpointOut* sp);
  // Distance along the way (pos2, then points) to its first cell the local map does not know free: unknown,
  // unmapped, or blocked past a free cell (infinity: none); follow() ends the way sight_margin_m before it.
  double first_unseen_along(const std::vector<Eigen::Vector2d>& points) const;
  // The walk both use: from the drone along `points` in `step`s, the first unknown (or unmapped) cell or blocked cell
  // after a free one at least `skip` along, or (`looked`) a cell beyond kKnownNear_m the camera has not looked at;
  // kInf if none within `until`.
  double unseen_walk(const std::vector<Eigen::Vector2d>& points, double step, double skip, bool looked, double until) const;
  // The way from the drone (pos2, then points) with its corners rounded where the map lets them be.
  RoundedPath rounded_way(const std::vector<Eigen::Vector2d>& points, const SpeedLimits& lim) const;
  // Whether the camera has looked along the start of a new way (to the stopping distance from v) that starts
  // err (rad) off the heading, so that it is taken up without a stop and a turn in place.
  bool looked_along(const RoundedPath& path, double v, double err) const;
  // With the speed profile: whether the drone, braking from its speed now, still meets every corner of that
  // way up to its first stop (a bend through a photo it cannot turn at is not taken).
  bool way_flyable(const std::vector<Eigen::Vector2d>& points) const;
  SpeedLimits speed_limits() const;
  // The cells the camera has looked at (seen_range_m, look_before_turn_deg of the heading, up to the first
  // occupied cell of the local map): marked each step; a sharp corner whose way on lies in them is rounded.
  void note_seen();
  bool seen(const Eigen::Vector2d& p) const;
  double lead_m() const;  // mission setpoint lead: setpoint_lead_m, or the profile's stopping distance from cruise
  double mission_yaw() const;
  double yaw_for(const Eigen::Vector3d& setpoint) const;
  SetpointOut setpoint_at(const Eigen::Vector3d& p) const;
  // The one place the state changes: `next` replaces it (a transition kStateTransitions must list) and
  // the published mode's change is recorded with `reason`, as set_mode does; no reason: none recorded (a
  // detour just begun records its mode at its first step).
  void go(double t, MasterState next, const std::optional<std::string>& reason, bool force = false);
  // A change of the published mode within the state (a detour's avoiding / returning, a new hold
  // reason), recorded with its reason; in the same mode only when forced (or a new hold reason).
  void set_mode(double t, Mode m, const std::string& reason, bool force = false);
  // Records the change from mode `from` to the mode now, as set_mode describes.
  void record_mode(double t, Mode from, const std::string& reason, bool force);
  // The current detour (or re-fly), also while holding with it to resume; none otherwise.
  Detour* detour();
  const Detour* detour() const;
  Detour& active_detour();  // the state itself is a Detour or a Refly (demanded)
  bool in_detour() const;   // the state itself is a Detour or a Refly
  bool reached(const Eigen::Vector3d& p, double tol) const;
  Eigen::Vector3d pos() const { return vehicle_->position; }
  Eigen::Vector2d pos2() const { return vehicle_->position.head<2>(); }
  double speed_h() const { return vehicle_->velocity.head<2>().norm(); }

  MasterOptions opts_;
  Mission mission_;
  MapRules rules_;
  std::vector<IncrementalWaypoint> inc_;  // empty until the route is built (the first fresh step)
  std::vector<PhotoRecord> photos_;
  std::vector<int> missed_order_;  // photo indices in the order they were missed
  std::size_t missed_mark_ = 0;    // missed_order_ size when the current mission detour began

  std::optional<VehicleIn> vehicle_;
  std::optional<Grid2D> map_;
  double map_t_ = 0.0;
  std::optional<double> map_recovery_after_;  // a respawned mapper's first map not here yet
  MasterState state_;  // Idle first
  std::vector<StateChange> state_changes_;
  std::string reason_ = "waiting for start";  // of the last recorded mode change
  std::string activity_;
  std::optional<double> yaw_hold_;  // this step's setpoint heading, when a substitute photo waits for it
  std::vector<ModeChange> history_;
  int k_ = 0;  // next incremental waypoint of the mission

  int64_t next_request_id_ = 1;
  double request_begin_t_ = 0.0;  // requests have been out since (without a pause)
  double last_path_t_ = -1.0;     // a SAFE_PATH (of any request) last arrived (step time)
  double deactivated_t_ = -1.0;   // step time a request was last withdrawn
  std::deque<ReflyStop> refly_;
  std::optional<Eigen::Vector2d> tour_end_;  // where the last tour queued ends (the mission resumes), if it has an end
  double dead_end_check_t_ = -1e9;  // detour_step: when dead_end_stops last looked
  std::vector<ReflyStop> assigning_;  // queue_refly: the stops chosen so far in this call, not yet in refly_
  std::vector<int> via_dropped_;  // photos whose via was given up (no path soon): not tried as a via again
  int paths_accepted_ = 0, paths_rejected_ = 0, paths_ignored_ = 0;
  std::vector<SkippedSegment> skipped_;
  int photos_given_up_ = 0;

  std::vector<Eigen::Vector3d> way_;  // this step's way ahead (empty: not following)
  std::string way_key_;
  std::optional<SpeedProfile> profile_;
  std::string profile_key_;
  bool profile_cut_ = false;     // the profile's way was cut short of the unseen (taken up again as the sight grows)
  double profile_stop_s_ = 0.0;  // just past the profile's first stop corner (its way on is looked at again there)
  std::unordered_set<int64_t> seen_;  // note_seen's cells (kSeenCell_m), x index << 32 | y index
  double seen_map_t_ = -1.0;          // the map and view (x, y, yaw) note_seen last looked with
  Eigen::Vector3d seen_pose_ = Eigen::Vector3d::Constant(1e18);

  double last_yaw_ = 0.0;
  double last_step_t_ = -1.0;
  double set_map_wait_t_ = -1.0;  // since when a blocked stop waits for a map round its photo (-1: not waiting)
  // rechoose_sets' second choice on the map it had, per photo whose stop waits for a map round it (map_wait)
  std::map<int, std::optional<Replacement>> rechoice_before_;
  double path_cost_ = 0.0;
  std::vector<PlanRequestOut> requests_out_;
  std::vector<TriggerOut> triggers_out_;
  std::string last_status_reason_;  // as published (with the step's notes)
  std::vector<std::string> step_notes_;  // "photo N replaced by M substitutes" this step (see step())
  Mode last_status_mode_ = Mode::kIdle;
  bool first_status_ = true;
};

}  // namespace detour
