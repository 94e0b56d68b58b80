// The master's states, each owning its data (a std::variant, no flag beside it that could contradict
// it), and the table of the transitions between them. Master::go (master.cpp) is the one place a state
// is replaced; it demands the change be in kTransitions. The published Mode (master_status_t) is read
// off the state: a Detour or Refly says whether it is avoiding or returning.
#pragma once

#include <Eigen/Core>
#include <detour/channels.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace detour {

// master_status_t.MODE_* (generated from lcmtypes/master_status_t.lcm).
using Mode = msg::master_status::Mode;

// Steps of the no-path ladder; values match plan_request_t.ESCALATION_* (kSkip is the master's own).
enum class Escalation : int8_t { kNone = 0, kGrowMap = 1, kCrossRim = 2, kRetarget = 3, kWholeMap = 4, kSkip = 5 };

// A SAFE_PATH as the master reads it (mirrors path_t).
struct PathMsg {
  int64_t request_id = 0;
  int64_t plan_id = 0;
  std::vector<Eigen::Vector2d> points;  // start ... target
  double length = 0.0;
  int status = 0;  // 0 exact; anything else is rejected
};

namespace master_state {

// Where a detour goes.
struct Target {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int inc = -1;      // incremental waypoint index (a detour back to the line)
  int photo = -1;    // photo index (a re-fly, or a photo a detour takes on its way)
  bool via = false;  // a pending photo a detour passes through (photo_weight_m), not a re-fly
  int then_inc = -1; // via: the detour's target incremental waypoint
};

// The planner path being followed.
struct FollowedPath {
  std::vector<Eigen::Vector2d> nodes;
  std::size_t cur = 0;
  int64_t plan_id = 0;
  std::vector<int> photo;    // per node: the pending photo the path was bent through there, else -1
  double via_extra_m = 0.0;  // metres the bends add (each below photo_weight_m)
  int vias = 0;              // photos still to take on the way
};

// The plan request out at the planner (a detour has one while it depends on the planner).
struct Request {
  int64_t id = 0;
  double sent_t = 0.0;        // last (re)sent, step time
  int64_t last_plan_id = -1;  // the newest SAFE_PATH taken for it
};

struct Idle {};  // before start() / resume()

struct Mission {
  // A restarted master's (resume()): the route, built at the first fresh step, has no lead-in and
  // skips what lies behind the drone.
  bool taking_over = false;
};

// Off the straight mission line, to a target: a free incremental waypoint ahead (around a block, back
// from off course), or a pending photo just beside the way there (target.via).
struct Detour {
  // The published mode: avoiding or returning. A detour begun in this step shows the mode it was
  // begun from until its first detour step decides (the record of mode changes is as before).
  Mode mode = Mode::kAvoiding;
  Target target;
  double start_t = 0.0;
  std::string cause;  // why it began (or its target moved): the reason of its next mode change
  std::optional<Request> request;
  std::optional<FollowedPath> path;
  std::optional<PathMsg> incoming;  // the newest SAFE_PATH for the request, not yet weighed
  Escalation escalation = Escalation::kNone;  // the no-path ladder's step
  double no_path_since = -1.0;  // step time it last lost (or began without) a valid path
  double progress_t = 0.0;      // step time of the last progress toward the target
  double best_distance = 0.0;   // closest the drone has come to the target
};

// A detour to a missed photo (the refly queue's front): the same data, its own timeout.
struct Refly : Detour {};

// Inputs stale: the drone holds where the hold began; `resume` is the state taken up again (with all
// its data) once they are fresh.
struct Holding {
  std::string reason;
  std::optional<Eigen::Vector3d> position;  // none when no vehicle state ever came
  std::variant<Mission, Detour, Refly> resume;
};

struct Done {};  // hovering at the last waypoint

struct Aborted {  // the no-path ladder gave up the mission: holding
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

}  // namespace master_state

using MasterState = std::variant<master_state::Idle, master_state::Mission, master_state::Detour,
                                 master_state::Refly, master_state::Holding, master_state::Done,
                                 master_state::Aborted>;

// The alternatives of MasterState, in order (MasterState::index()).
enum class StateKind : int8_t { kIdle, kMission, kDetour, kRefly, kHolding, kDone, kAborted };
inline StateKind state_kind(const MasterState& s) { return static_cast<StateKind>(s.index()); }
const char* state_name(StateKind k);  // "idle", "mission", "detour", "refly", "holding", "done", "aborted"

struct StateTransition {
  StateKind from, to;
  const char* when;
};

// Every transition there is (docs/architecture.md has the same table). A change of state not listed
// here is a bug (DETOUR_DEMAND in Master::go).
inline constexpr StateTransition kStateTransitions[] = {
    {StateKind::kIdle, StateKind::kMission, "start() or resume()"},
    {StateKind::kMission, StateKind::kDetour, "straight path blocked, or off course: to the next free incremental waypoint"},
    {StateKind::kMission, StateKind::kRefly, "last waypoint passed with missed photos to re-fly"},
    {StateKind::kMission, StateKind::kDone, "last waypoint reached, nothing (more) to re-fly"},
    {StateKind::kMission, StateKind::kHolding, "inputs stale"},
    {StateKind::kDetour, StateKind::kDetour, "a pending photo beside the free way first; the ladder's skip"},
    {StateKind::kDetour, StateKind::kRefly, "target reached, this detour's missed photos to re-fly (after_detour)"},
    {StateKind::kDetour, StateKind::kMission, "target reached, or a photo on the way given up"},
    {StateKind::kDetour, StateKind::kHolding, "inputs stale"},
    {StateKind::kDetour, StateKind::kAborted, "the no-path ladder found nothing of the mission left to fly"},
    {StateKind::kRefly, StateKind::kRefly, "stop triggered, photo given up, or stop no longer free; the tour's next stop"},
    {StateKind::kRefly, StateKind::kMission, "photo re-flown or given up; the queue is empty"},
    {StateKind::kRefly, StateKind::kHolding, "inputs stale"},
    {StateKind::kHolding, StateKind::kMission, "inputs fresh again"},
    {StateKind::kHolding, StateKind::kDetour, "inputs fresh again"},
    {StateKind::kHolding, StateKind::kRefly, "inputs fresh again"},
};

constexpr bool state_transition_allowed(StateKind from, StateKind to) {
  for (const StateTransition& tr : kStateTransitions)
    if (tr.from == from && tr.to == to) return true;
  return false;
}

// A change of state, as Master::go made it (Master::state_changes()).
struct StateChange {
  double t = 0.0;
  StateKind from = StateKind::kIdle, to = StateKind::kIdle;
};

}  // namespace detour
