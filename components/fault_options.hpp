// The scenario's `faults` section: process faults (kill, freeze, gust, load) the supervisor executes
// and message faults (drop, delay) each process applies to its own bus. Here, below the runtime,
// because every component checks the whole section and applies its message faults; the schedule,
// the figures and the suite's table are supervisor/faults.hpp.
#pragma once

#include <string>
#include <vector>

namespace detour::faults {

// One process fault (kill, freeze), gust or CPU load, executed by the supervisor.
struct FaultEvent {
  std::string action = "kill";       // kill | freeze | gust | load
  std::string component = "planner"; // kill, freeze: sim | mapper | planner | master
  double at_s = -1.0;                // sim time (the simulator's clock) it happens; -1: on when_mode
  std::string when_mode;             // or when the master enters this mode (mission, avoiding, ...)
  int occurrence = 1;                // ... for the n-th time
  double after_s = 0.0;              // sim seconds after the trigger
  double duration_s = 2.0;           // freeze: SIGSTOP this long (wall) before SIGCONT; gust (sim), load (wall)
  std::vector<double> force_n;       // gust: force [fx, fy, fz] in the world frame
  int core = 0;                      // load: the core the busy loop is pinned to

  template <class V>
  void visit(V& v) {
    v.choice("action", action, {"kill", "freeze", "gust", "load"}, "what happens");
    v.choice("component", component, {"sim", "mapper", "planner", "master"}, "process killed or frozen");
    v.param("at_s", at_s, -1.0, 1e6, "s", "sim time it happens (-1: when the master enters when_mode)");
    v.choice("when_mode", when_mode, {"", "mission", "avoiding", "returning", "holding", "done", "aborted"},
             "trigger when the master enters this mode");
    v.param("occurrence", occurrence, 1, 1000, "", "the n-th entry into when_mode");
    v.param("after_s", after_s, 0.0, 1e4, "s", "sim time from the trigger to the fault");
    v.param("duration_s", duration_s, 0.0, 1e5, "s", "freeze (wall), gust (sim) or load (wall) duration");
    v.vec("force_n", force_n, 0, 3, -1e3, 1e3, "N", "gust force [fx, fy, fz]");
    v.param("core", core, 0, 1023, "", "core the load's busy loop is pinned to");
  }
  std::string check() const {
    if ((at_s < 0) == when_mode.empty()) return "a fault needs exactly one of at_s or when_mode";
    if (action == "gust" && force_n.size() != 3) return "a gust needs force_n: [fx, fy, fz]";
    return "";
  }
};

// Drop a fraction of, or delay, the messages one process receives on one channel (tests only).
struct MessageFault {
  std::string component = "master";  // the receiving process
  std::string channel;     // exact channel name
  double fraction = 0.0;   // drop: this fraction of the messages
  double delay_s = 0.0;    // delay: hand each message over this much later (wall)
  double from_s = 0.0;     // active from this sim time ...
  double until_s = 1e9;    // ... until this one

  template <class V>
  void visit(V& v) {
    v.choice("component", component, {"sim", "mapper", "planner", "master"}, "process whose bus drops or delays");
    v.param("channel", channel, "channel, exact name");
    v.param("fraction", fraction, 0.0, 1.0, "", "fraction of its messages dropped");
    v.param("delay_s", delay_s, 0.0, 10.0, "s", "wall time each message is held back");
    v.param("from_s", from_s, 0.0, 1e9, "s", "sim time the fault begins");
    v.param("until_s", until_s, 0.0, 1e9, "s", "sim time the fault ends");
  }
  std::string check() const {
    if (channel.empty()) return "a message fault needs a channel";
    if (until_s <= from_s) return "until_s must be after from_s";
    return "";
  }
};

// The scenario's `faults` section.
struct FaultOptions {
  std::vector<FaultEvent> events;   // process faults, gusts, load
  std::vector<MessageFault> drop;   // message loss (fraction)
  std::vector<MessageFault> delay;  // message delay (delay_s)
  int seed = 1;                     // drop decisions (mixed with the scenario seed)

  template <class V>
  void visit(V& v) {
    v.list("events", events);
    v.list("drop", drop);
    v.list("delay", delay);
    v.param("seed", seed, 0, 1 << 30, "", "random seed of the drop decisions (mixed with the scenario seed)");
  }
  std::string check() const {
    for (const auto& d : drop)
      if (d.fraction <= 0) return "faults.drop: every entry needs fraction > 0";
    for (const auto& d : delay)
      if (d.delay_s <= 0) return "faults.delay: every entry needs delay_s > 0";
    return "";
  }
};

}  // namespace detour::faults
