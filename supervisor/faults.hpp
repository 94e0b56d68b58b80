// Fault injection: the schedule that turns the scenario's `faults` section (components/fault_options.hpp)
// into actions, the per-run fault figures (detection, recovery, time held) and the suite's table.
// No transport here.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/fault_options.hpp"

namespace detour::faults {

// Master modes by name, in master_status_t.MODE_* order.
const std::vector<std::string>& mode_names();
int mode_index(const std::string& name);  // -1 when unknown

// An action due now, for the supervisor to execute.
struct FaultAction {
  enum class Kind { kKill, kStop, kContinue, kGust, kLoadStart, kLoadStop };
  Kind kind = Kind::kKill;
  int event = 0;  // index into FaultOptions::events
  std::string component;
  std::vector<double> force_n;
  double duration_s = 0.0;
  int core = 0;
};
const char* action_name(FaultAction::Kind k);

// Turns the events into actions: triggers on sim time or on the master's mode changes, then the
// end of a freeze or a load on wall time. Each action is returned once.
class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<FaultEvent> events);
  // Every MASTER_STATUS mode (repeats are fine: only changes count).
  void on_master_mode(int mode, double sim_s);
  // The actions due at this sim and wall time (seconds; wall from any fixed origin).
  std::vector<FaultAction> due(double sim_s, double wall_s);
  // No action is pending any more (every event has fired and ended).
  bool finished() const;

 private:
  struct Pending {
    FaultEvent ev;
    int entries = 0;                 // when_mode entries seen
    std::optional<double> fire_sim;  // armed: fires at this sim time
    std::optional<double> end_wall;  // fired; its end (freeze, load) at this wall time
    bool fired = false, ended = false;
  };
  std::vector<Pending> p_;
  int mode_ = -1;
};

// Per-run fault figures, fed by the supervisor as the run goes.
class FaultStats {
 public:
  void injected(double wall_s);          // a kill or freeze (or any fault) was executed
  void detected(double wall_s);          // the supervisor declared a component faulty
  // degraded: a component missing or not ready, or the master or the simulator holding;
  // holding: the master or the simulator holds position. sim_s drives the held time.
  void sample(double wall_s, double sim_s, bool degraded, bool holding);

  std::optional<double> detection_s() const;  // first detection after the first injection
  std::optional<double> recovery_s() const;   // first injection -> last return to healthy
  double held_s() const { return held_s_; }   // sim seconds holding
  bool degraded_at_end() const { return degraded_; }

 private:
  std::optional<double> inject_wall_, detect_wall_, healthy_wall_;
  bool degraded_ = false, holding_ = false, seen_degraded_ = false;
  double held_s_ = 0.0, last_sim_ = -1.0;
};

// One run of the suite and the table rows built from them.
struct FaultRun {
  std::string fault, world;
  int seed = 0;
  std::string outcome;
  bool completed = false, collided = false;
  std::optional<double> detection_s, recovery_s;
  double held_s = 0.0;
};
struct FaultRow {
  std::string fault;
  int runs = 0, completed = 0, collisions = 0;
  std::optional<double> detection_mean, detection_max, recovery_mean, recovery_max;
  double held_mean = 0.0, held_max = 0.0;
};
std::vector<FaultRow> summarize(const std::vector<FaultRun>& runs);  // rows in first-seen fault order
std::string faults_markdown(const std::vector<FaultRow>& rows, const std::string& title);
std::string faults_csv(const std::vector<FaultRow>& rows);

// A fault file of the suite (config/faults/*.yaml): `fault` (this) and `faults` (the schedule).
struct SuiteEntry {
  std::string name;          // row label (default: the file's stem)
  std::string description;   // one line for faults.md
  std::vector<std::string> set;  // extra key=value overrides of every run (e.g. sim.real_time_factor=2)
  // How the suite flies it. A fault that does not test wall-clock timing runs in lockstep (as fast as
  // the machine allows, several at once); one that does stays free-running, at most `jobs` at once.
  bool lockstep = false;         // sim.lockstep=true for every run of this fault
  int jobs = 0;                  // most runs at once (0: the suite's --jobs); 1: one at a time
  template <class V>
  void visit(V& v) {
    v.param("name", name, "row label (default: the file name)");
    v.param("description", description, "what the fault is");
    v.strings("set", set, "key=value overrides applied to every run of this fault");
    v.param("lockstep", lockstep, "fly this fault's runs in lockstep (faults that do not test wall-clock timing)");
    v.param("jobs", jobs, 0, 64, "", "at most this many runs at once (0: the suite's --jobs; 1: alone, e.g. 4x real time)");
  }
};

}  // namespace detour::faults
