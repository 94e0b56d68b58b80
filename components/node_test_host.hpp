// A NodeHost for node tests: one process, the in-memory transport, a sim clock the test sets.
// The node under test and the test's own bus share the transport, as processes share LCM.
#pragma once

#include <map>
#include <string>

#include "components/node_host.hpp"
#include "components/transport.hpp"

namespace detour {

class NodeTestHost final : public NodeHost {
 public:
  explicit NodeTestHost(std::string name, bool lockstep = false)
      : name_(std::move(name)), lockstep_(lockstep), bus_(transport_), loop_(bus_, clock_) {}

  const std::string& name() const override { return name_; }
  Bus& bus() override { return bus_; }
  SimClock& clock() override { return clock_; }
  Loop& loop() override { return loop_; }
  bool lockstep() const override { return lockstep_; }
  void follow_sim_clock(bool follow) override { follow_clock_ = follow; }
  void set_state(NodeState s, const std::string& detail = "") override {
    state_ = s;
    detail_ = detail;
  }
  NodeState state() const override { return state_; }
  void set_counter(const std::string& key, double value) override { counters_[key] = value; }
  void add_progress(int64_t n = 1) override { progress_ += n; }

  MemoryTransport& transport() { return transport_; }
  double counter(const std::string& key) const {
    auto it = counters_.find(key);
    return it == counters_.end() ? 0.0 : it->second;
  }
  int64_t progress() const { return progress_; }
  bool follows_sim_clock() const { return follow_clock_; }
  // Sets the clock and runs the loop once without waiting: delivers what was published, then fires
  // the timers due (sim timers on this clock).
  void step_to(int64_t utime) {
    clock_.update(utime);
    loop_.run_once(0);
  }

 private:
  std::string name_;
  bool lockstep_;
  MemoryTransport transport_;
  Bus bus_;
  SimClock clock_;
  Loop loop_;
  bool follow_clock_ = true;
  NodeState state_ = NodeState::kStarting;
  std::string detail_;
  std::map<std::string, double> counters_;
  int64_t progress_ = 0;
};

}  // namespace detour
