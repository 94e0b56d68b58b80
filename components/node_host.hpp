// What a process gives the node that holds its policy (planner/planner_node.hpp, ...): the bus, the
// sim clock, the loop for timers, and the figures its heartbeat reports. detour's processes host
// their node in a Component (runtime.hpp, on LCM); the node tests host it in one process on the
// in-memory transport (NodeTestHost, node_test_host.hpp).
#pragma once

#include <cstdint>
#include <string>

#include "components/bus.hpp"
#include "components/loop.hpp"

namespace detour {

enum class NodeState : int8_t { kStarting = 0, kReady = 1, kError = 2, kStopping = 3 };

class NodeHost {
 public:
  virtual ~NodeHost() = default;
  virtual const std::string& name() const = 0;
  virtual Bus& bus() = 0;
  virtual SimClock& clock() = 0;
  virtual Loop& loop() = 0;
  // sim.lockstep and this process is one of sim.lockstep_components (see Component::lockstep).
  virtual bool lockstep() const = 0;
  // When false the process publishes the clock itself (the simulator) and does not follow SIM_STATUS.
  virtual void follow_sim_clock(bool follow) = 0;
  virtual void set_state(NodeState s, const std::string& detail = "") = 0;
  virtual NodeState state() const = 0;
  // A figure the heartbeat reports, and the progress counter it carries (units of work done).
  virtual void set_counter(const std::string& key, double value) = 0;
  virtual void add_progress(int64_t n = 1) = 0;
};

}  // namespace detour
