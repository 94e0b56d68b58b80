// When the supervisor takes a component for dead: it stops answering (no heartbeat for
// heartbeat_timeout_s), or it stops making progress while it has input (its heartbeat's progress
// counter unchanged for progress_timeout_s while its inputs keep arriving). A slow component, whose
// heartbeats come from a thread the work cannot block and whose progress still moves, is alive.
// No transport here: the supervisor feeds heartbeats and input counts (supervisor_main.cpp's Run).
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace detour::supervisor {

// What a component's inputs are: the channels whose messages are its work (the other processes'
// "pub.CHANNEL" heartbeat counters count them), or the wall clock (the simulator, free-running or
// resending its step in lockstep, always has something to do).
struct ComponentInputs {
  std::vector<std::string> channels;
  bool wall_clock = false;
};
// mapper: DEPTH_IMAGE; planner: LOCAL_MAP; master: VEHICLE_STATE; sim: the wall clock.
ComponentInputs component_inputs(const std::string& component);

struct LivenessOptions {
  double heartbeat_timeout_s = 1.0;  // silence (wall) that is a fault
  double progress_timeout_s = 5.0;   // progress standing still this long (wall) while inputs arrive; 0: never
  double input_lag_s = 0.5;          // inputs counted from this long after the last progress (heartbeats of
                                     // different processes arrive up to a beat apart)
  double startup_grace_s = 10.0;     // silence allowed before the first heartbeat (exec, libraries, config
                                     // on a loaded machine: a planner took 5.2 s at load ~45, a mapper
                                     // 6.2 s at load ~20); then heartbeat_timeout_s
  // A silent process that still runs or waits for a CPU (its threads' CPU time plus run-queue wait
  // grew by at least busy_share of the last busy_window_s) is starved by a loaded machine, or its
  // heartbeats were lost on the way: not dead, up to max_silence_s. A stopped (SIGSTOP) or blocked
  // process neither runs nor waits to run.
  double busy_share = 0.05;
  double busy_window_s = 0.5;
  double max_silence_s = 10.0;
};

// One incarnation of one component.
class LivenessWatch {
 public:
  explicit LivenessWatch(LivenessOptions o = {}) : o_(o) {}
  // A new process: grace of startup_grace_s from now (at least the heartbeat timeout), progress unknown.
  void start(double now_s);
  // A heartbeat of this process, with its "progress" counter when it has one.
  void heartbeat(double now_s, std::optional<double> progress);
  // How many input messages have been published so far (any monotonic count; for the wall clock,
  // the time itself).
  void inputs(double now_s, double published);
  // The process's CPU time plus run-queue wait so far, all threads (seconds; /proc/PID/task/*/schedstat).
  void activity(double now_s, double busy_s);
  // "" while alive, else why it is taken for dead ("silent for 1.2 s", "no progress for 5.0 s while
  // 150 inputs arrived").
  std::string verdict(double now_s) const;

 private:
  LivenessOptions o_;
  double last_heartbeat_s_ = 0.0;
  bool heard_ = false;  // a heartbeat of this process has come
  std::optional<double> progress_;
  double progress_s_ = 0.0;              // when progress_ last changed
  std::optional<double> inputs_at_progress_;  // inputs input_lag_s after that
  double inputs_ = 0.0;
  std::deque<std::pair<double, double>> busy_;  // (time, busy_s), the last second or so
};

}  // namespace detour::supervisor
