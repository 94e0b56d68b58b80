// Lockstep bookkeeping (sim.lockstep: true), kept free of LCM so that it is tested in-process:
// which components have acknowledged which simulator step, and the order in which a lockstep
// component handles the messages it received between two steps.
#pragma once

#include <detour/channels.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace detour {

// What detour-sim waits for before it steps on: an acknowledgement of step T (or later) from every
// lockstep component, and, while it holds at the first step, every one of them reporting that it
// has seen the mission start.
class LockstepBarrier {
 public:
  explicit LockstepBarrier(std::vector<std::string> components);

  // Records an acknowledgement; those of components not in the list are ignored (returns false).
  bool on_ack(const std::string& component, int64_t utime, bool mission_started);
  // Every component has acknowledged utime or a later step.
  bool acked(int64_t utime) const;
  // acked(utime), and each of those acknowledgements reported the mission start.
  bool started(int64_t utime) const;
  // The components whose acknowledgement of utime is missing (for the log).
  std::vector<std::string> missing(int64_t utime) const;
  const std::vector<std::string>& components() const { return components_; }

 private:
  struct Ack {
    int64_t utime = -1;
    bool mission_started = false;
  };
  std::vector<std::string> components_;
  std::map<std::string, Ack> last_;
};

// The order in which a lockstep component handles the messages held since the previous step,
// given their channels in arrival order. The other components' answers to step T-1 arrive in an
// order that depends on the scheduler; sorted by channel name (stable: one publisher per channel
// keeps its own order) they are handled the same way in every run. The simulator's outputs of
// step T (`sim_channels`: VEHICLE_STATE, DEPTH_IMAGE) always arrive after them, in the
// simulator's publishing order, and are handled last in that order.
std::vector<std::size_t> lockstep_order(const std::vector<std::string>& channels,
                                        const std::vector<std::string>& sim_channels);

}  // namespace detour
