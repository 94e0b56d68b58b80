// Planner benchmark problems from a flight: the LOCAL_MAP + PLAN_REQUEST the planner was given,
// read back from a run's bus.lcmlog (`detour-inspect problems`), for planner_bench's race.
#pragma once

#include <string>
#include <vector>

#include "planner/planner_problems.hpp"
#include "supervisor/inspect.hpp"

namespace detour::inspect {

struct ProblemExtractOptions {
  double every_s = 2.0;        // at most one problem per this much sim time (the planner plans at up to 500 Hz)
  int max_problems = 10;       // per log; 0 = no limit
  bool include_trivial = false;  // also maps where start sees the target (every planner answers at once)
  std::string name_prefix;     // file names: PREFIX-tSSS.S.problem ("" = "flight")
  // The planner's rule for a request (config/planner.yaml's defaults; the log does not hold the
  // planner's config): blocked_from, and blocked_from from ESCALATION_CROSS_RIM on.
  int blocked_from = 30;
  int escalated_blocked_from = 80;
  bool unknown_is_free = true;
};

struct ProblemExtractStats {
  int plans = 0;       // SAFE_PATH answers to an active request with its map and a vehicle state in the log
  int considered = 0;  // of those, the ones looked at: one per map, every_s apart from the last kept
  int trivial = 0;     // the straight line start–target is free
  int unsolvable = 0;  // no collision-free path on the map at all
  int kept = 0;
  LogSummary log;      // how the reading went (a damaged tail: truncated)
};

// One problem per kept plan: the local map it was planned on (map_utime) as the planner's grid
// (square inflation, rim, unknown cells as recorded), the vehicle position of the last
// VEHICLE_STATE before the plan as start, the request's target as goal. Throws InputError when
// the log is unreadable; a damaged tail ends the reading (the problems before it are kept).
std::vector<PlannerProblem> extract_problems(const std::string& log_path, const ProblemExtractOptions& opt,
                                             ProblemExtractStats* stats = nullptr);

}  // namespace detour::inspect
