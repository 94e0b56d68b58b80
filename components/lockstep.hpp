// Lockstep bookkeeping (sim.lockstep: true), kept free of LCM so that it is tested in-process:
// which components have acknowledged which simulator step, and the order in which a lockstep
// component handles the messages it received between two steps.
#pragma once

#include <detour/channels.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <set>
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

// The channels whose messages an acknowledgement counts (lockstep_ack_t.published): all but the
// acknowledgements themselves, the steps (SIM_STATUS, resent on the wall clock), the supervisor's
// RUN_EVENT and SIM_COMMAND and the heartbeats, which are handled at once or not in lockstep.
bool lockstep_counted(const std::string& channel);

// What a lockstep process has received of what the others published: it handles step T only once
// every message counted in the others' acknowledgements of the step before, and in the
// simulator's of T, has arrived. LCM on loopback does not promise it: a datagram can come after
// the next step (a delayed softirq on another core) or not at all (a full socket or LCM queue);
// then the process waits, and a message that never comes is reported as lost, never left to
// change a run in silence. Free of LCM (lockstep_test).
class LockstepDelivery {
 public:
  // What an acknowledgement of `component` (this process's own are ignored) counts.
  explicit LockstepDelivery(std::string self) : self_(std::move(self)) {}
  void on_ack(const std::string& component, int64_t utime, const std::vector<std::string>& channels,
              const std::vector<int64_t>& published);

  struct Gap {
    std::string channel;
    int64_t expected = 0, arrived = 0;  // since this process's first check
  };
  struct Check {
    std::vector<std::string> waiting_for;  // acknowledgements still to come
    std::vector<Gap> gaps;                 // messages counted but not (yet) arrived
    // Per channel, how many of the messages arrived so far (this process's count) belong to the
    // step: those beyond (the answers to the step itself, already there) wait for the next one.
    std::map<std::string, int64_t> limits;
    bool complete() const { return waiting_for.empty() && gaps.empty(); }
  };
  // Step `utime`, the previous one at `prev_utime`: it needs every known peer's acknowledgement of
  // prev_utime and the simulator's ("sim") of utime, and on each channel that `reads`, the messages
  // they count (those acknowledgements, not later ones: the answers to this step belong to the next). `arrived`: this process's count per channel since its start.
  // The first check that uses a peer's counts takes what has arrived by then as the start on its
  // channels (messages published before this process listened, or in flight at a respawn, are not
  // waited for); so does a publisher's restart (its counts fall).
  Check check(int64_t prev_utime, int64_t utime, const std::map<std::string, int64_t>& arrived,
              const std::function<bool(const std::string&)>& reads);
  // Gives up on the gaps of a check (they are lost): they are not waited for again.
  void give_up(const Check& c);
  int64_t lost() const { return lost_; }

 private:
  // Each peer's counts per step it acknowledged (the last few): an acknowledgement of the next
  // step, with its answers to it, may come before this process handles the step.
  using Counts = std::map<std::string, int64_t>;
  struct Peer {
    std::map<int64_t, Counts> by_step;
    bool seen = false;  // its counts were used in a check: what it published before is known
    std::set<std::string> channels;  // every channel it has counted: one missing later counts 0 (a restart)
  };
  std::string self_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, int64_t> base_;      // expected - arrived at the start (per channel)
  std::map<std::string, int64_t> expected_;  // per channel, the last count a check used
  int64_t lost_ = 0;
};

}  // namespace detour
