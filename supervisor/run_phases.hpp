// The phases of one supervised run (supervisor/run.cpp) and of each of its child processes, as
// states owning their data, with the tables of their transitions. RunPhases::go and ChildState::go are
// the one place each changes; both demand the change be in their table (docs/architecture.md).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <variant>

namespace detour::supervisor {

namespace run_phase {
struct Spawning {};       // the recorder and the components being started
struct AwaitingReady {};  // every component spawned, not all of them ready yet
struct Flying {           // the mission started
  double start_sim_s = 0.0;   // sim time of the start (the timeout counts from here)
  double start_sent_s = 0.0;  // run seconds the start event was last sent (repeated while the master idles)
};
struct Ending {  // an outcome is known (the first one stands): stop everything, write the report
  std::string outcome, detail;
  std::optional<Flying> flew;  // the mission had started
};
struct Ended {  // everything stopped, the manifest and the report written
  std::string outcome, detail;
};
}  // namespace run_phase

using RunPhase = std::variant<run_phase::Spawning, run_phase::AwaitingReady, run_phase::Flying,
                              run_phase::Ending, run_phase::Ended>;
enum class RunPhaseKind : int { kSpawning, kAwaitingReady, kFlying, kEnding, kEnded };  // RunPhase::index()
const char* run_phase_name(RunPhaseKind k);

template <class Kind>
struct PhaseTransition {
  Kind from, to;
  const char* when;
};

inline constexpr PhaseTransition<RunPhaseKind> kRunTransitions[] = {
    {RunPhaseKind::kSpawning, RunPhaseKind::kAwaitingReady, "every component spawned"},
    {RunPhaseKind::kAwaitingReady, RunPhaseKind::kFlying, "every component ready: the mission starts"},
    {RunPhaseKind::kAwaitingReady, RunPhaseKind::kEnding, "a fault, not ready in time, or a signal"},
    {RunPhaseKind::kFlying, RunPhaseKind::kEnding, "done, aborted, collided, timed out, a fault, or a signal"},
    {RunPhaseKind::kEnding, RunPhaseKind::kEnded, "everything stopped, the report written"},
};

template <class Kind, std::size_t N>
constexpr bool phase_transition_allowed(const PhaseTransition<Kind> (&table)[N], Kind from, Kind to) {
  for (const auto& tr : table)
    if (tr.from == from && tr.to == to) return true;
  return false;
}

class RunPhases {
 public:
  const RunPhase& phase() const { return phase_; }
  RunPhaseKind kind() const { return static_cast<RunPhaseKind>(phase_.index()); }

  void spawned();                                    // Spawning -> AwaitingReady
  void start_mission(double sim_s, double now_s);    // AwaitingReady -> Flying
  // -> Ending with this outcome (not empty), unless there is one already: then false, nothing changes.
  bool end(const std::string& outcome, const std::string& detail);
  void ended();                                      // Ending -> Ended

  bool finished() const { return kind() == RunPhaseKind::kEnding || kind() == RunPhaseKind::kEnded; }
  // The mission's start, while flying and once it ended after it had started; none before.
  const run_phase::Flying* mission() const;
  run_phase::Flying* mission();
  const std::string& outcome() const;  // empty until finished
  const std::string& detail() const;

 private:
  void go(RunPhase next);  // the one place the phase changes
  RunPhase phase_;
};

// A child process of the run (Child in run.cpp).
namespace child_phase {
struct Starting {};        // spawned, no READY heartbeat from it yet
struct Ready {};
struct AwaitingRespawn {   // a fault killed it; its successor is spawned at at_s (run seconds)
  double at_s = 0.0;
};
}  // namespace child_phase

using ChildPhase = std::variant<child_phase::Starting, child_phase::Ready, child_phase::AwaitingRespawn>;
enum class ChildPhaseKind : int { kStarting, kReady, kAwaitingRespawn };  // ChildPhase::index()
const char* child_phase_name(ChildPhaseKind k);

inline constexpr PhaseTransition<ChildPhaseKind> kChildTransitions[] = {
    {ChildPhaseKind::kStarting, ChildPhaseKind::kReady, "its first READY heartbeat"},
    {ChildPhaseKind::kStarting, ChildPhaseKind::kAwaitingRespawn, "dead or silent before it was ready (respawn allowed)"},
    {ChildPhaseKind::kReady, ChildPhaseKind::kAwaitingRespawn, "dead or silent (respawn allowed)"},
    {ChildPhaseKind::kAwaitingRespawn, ChildPhaseKind::kStarting, "its backoff over: the successor spawned"},
};

class ChildState {
 public:
  const ChildPhase& phase() const { return phase_; }
  ChildPhaseKind kind() const { return static_cast<ChildPhaseKind>(phase_.index()); }
  bool ready() const { return kind() == ChildPhaseKind::kReady; }
  std::optional<double> respawn_at() const;

  bool became_ready();          // Starting -> Ready; false (nothing changes) unless starting
  void killed(double at_s);     // -> AwaitingRespawn
  void respawned();             // AwaitingRespawn -> Starting

 private:
  void go(ChildPhase next);  // the one place the phase changes
  ChildPhase phase_;
};

}  // namespace detour::supervisor
