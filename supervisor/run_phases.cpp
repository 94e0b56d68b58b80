// The run's and its children's phases (see run_phases.hpp).
#include "supervisor/run_phases.hpp"

#include <iterator>
#include <utility>

#include "components/core/demand.hpp"

namespace detour::supervisor {

const char* run_phase_name(RunPhaseKind k) {
  static constexpr const char* kNames[] = {"spawning", "awaiting ready", "flying", "ending", "ended"};
  static_assert(std::size(kNames) == std::variant_size_v<RunPhase>);
  return kNames[static_cast<int>(k)];
}

void RunPhases::go(RunPhase next) {
  DETOUR_DEMAND(phase_transition_allowed(kRunTransitions, kind(), static_cast<RunPhaseKind>(next.index())));
  phase_ = std::move(next);
}

void RunPhases::spawned() { go(run_phase::AwaitingReady{}); }

void RunPhases::start_mission(double sim_s, double now_s) { go(run_phase::Flying{sim_s, now_s}); }

bool RunPhases::end(const std::string& outcome, const std::string& detail) {
  DETOUR_DEMAND(!outcome.empty());  // an empty outcome would read as "still running"
  if (finished()) return false;
  std::optional<run_phase::Flying> flew;
  if (const auto* f = std::get_if<run_phase::Flying>(&phase_)) flew = *f;
  go(run_phase::Ending{outcome, detail, flew});
  return true;
}

void RunPhases::ended() {
  const auto* e = std::get_if<run_phase::Ending>(&phase_);
  DETOUR_DEMAND(e != nullptr);  // only an outcome ends a run
  go(run_phase::Ended{e->outcome, e->detail});
}

const run_phase::Flying* RunPhases::mission() const {
  if (const auto* f = std::get_if<run_phase::Flying>(&phase_)) return f;
  if (const auto* e = std::get_if<run_phase::Ending>(&phase_); e && e->flew) return &*e->flew;
  return nullptr;
}

run_phase::Flying* RunPhases::mission() { return const_cast<run_phase::Flying*>(std::as_const(*this).mission()); }

const std::string& RunPhases::outcome() const {
  static const std::string none;
  if (const auto* e = std::get_if<run_phase::Ending>(&phase_)) return e->outcome;
  if (const auto* e = std::get_if<run_phase::Ended>(&phase_)) return e->outcome;
  return none;
}

const std::string& RunPhases::detail() const {
  static const std::string none;
  if (const auto* e = std::get_if<run_phase::Ending>(&phase_)) return e->detail;
  if (const auto* e = std::get_if<run_phase::Ended>(&phase_)) return e->detail;
  return none;
}

const char* child_phase_name(ChildPhaseKind k) {
  static constexpr const char* kNames[] = {"starting", "ready", "awaiting respawn"};
  static_assert(std::size(kNames) == std::variant_size_v<ChildPhase>);
  return kNames[static_cast<int>(k)];
}

void ChildState::go(ChildPhase next) {
  DETOUR_DEMAND(phase_transition_allowed(kChildTransitions, kind(), static_cast<ChildPhaseKind>(next.index())));
  phase_ = std::move(next);
}

std::optional<double> ChildState::respawn_at() const {
  if (const auto* a = std::get_if<child_phase::AwaitingRespawn>(&phase_)) return a->at_s;
  return std::nullopt;
}

bool ChildState::became_ready() {
  if (kind() != ChildPhaseKind::kStarting) return false;
  go(child_phase::Ready{});
  return true;
}

void ChildState::killed(double at_s) { go(child_phase::AwaitingRespawn{at_s}); }

void ChildState::respawned() { go(child_phase::Starting{}); }

}  // namespace detour::supervisor
