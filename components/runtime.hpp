// The component runtime every process uses: sim clock, timers on sim or wall time, heartbeat,
// command-line handling and a clean stop on SIGINT/SIGTERM.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <detour/heartbeat_t.hpp>

#include "components/bus.hpp"
#include "components/lockstep.hpp"
#include "components/core/config.hpp"
#include "components/lcm_transport.hpp"
#include "components/loop.hpp"
#include "components/node_host.hpp"
#include "components/scenario.hpp"

namespace detour {


// Publishes HEARTBEAT at 5 Hz (wall) from its own thread and its own LCM transport on the same URL,
// so that work on the component's loop (a long frame, a backlog) cannot delay it: the supervisor
// tells a slow process from a dead one by the progress counter the heartbeat carries. What the
// loop knows (state, counters, bus figures) reaches it as a snapshot the loop refreshes; progress
// and CPU time are read live. SIGSTOP stops this thread too, so a frozen process still goes silent.
class HeartbeatThread {
 public:
  HeartbeatThread(const std::string& lcm_url, double period_s, const std::atomic<int64_t>& progress);
  ~HeartbeatThread();  // publishes a pending snapshot, then stops
  // A new snapshot from the loop; `now`: publish it at once (a state change) rather than on the beat.
  void update(heartbeat_t snapshot, bool now);
  int64_t published() const { return published_.load(); }

 private:
  void run();
  void publish_locked(std::unique_lock<std::mutex>& lock);
  std::unique_ptr<LcmTransport> transport_;
  double period_s_;
  const std::atomic<int64_t>& progress_;
  std::mutex mu_;
  std::condition_variable cv_;
  heartbeat_t snapshot_;
  bool have_snapshot_ = false, publish_now_ = false, stop_ = false;
  int64_t snapshot_wall_us_ = 0;  // when the loop made the snapshot (steady clock)
  std::atomic<int64_t> published_{0};
  std::vector<uint8_t> buffer_;
  std::thread thread_;
};

// One process of detour: bus, clock (from SIM_STATUS), loop, heartbeat and signal handling; the
// host of the process's node.
class Component final : public NodeHost {
 public:
  using State = NodeState;

  Component(std::string name, ProcessArgs args, config::Document config);
  ~Component() override;

  const std::string& name() const override { return name_; }
  const config::Document& config() const { return config_; }
  Bus& bus() override { return *bus_; }
  SimClock& clock() override { return clock_; }
  Loop& loop() override { return *loop_; }
  // When false the component publishes the clock itself (the simulator) and does not follow SIM_STATUS.
  void follow_sim_clock(bool follow) override { follow_clock_ = follow; }
  // sim.lockstep and this component is one of sim.lockstep_components: it handles the messages
  // between two SIM_STATUS steps in a fixed order, fires its sim timers at each step and
  // acknowledges it on LOCKSTEP (components/lockstep.hpp).
  bool lockstep() const override { return lockstep_; }

  void set_state(State s, const std::string& detail = "") override;
  State state() const override { return state_; }
  // Counters reported in every heartbeat next to messages in/out and decode errors.
  void set_counter(const std::string& key, double value) override { counters_[key] = value; }
  // The progress counter every heartbeat carries ("progress"): units of the component's work
  // (frames integrated, plans made, setpoints sent, steps simulated). The supervisor kills a process
  // whose progress stands still while its inputs keep arriving (supervisor/liveness.hpp); any thread.
  void add_progress(int64_t n = 1) override { progress_.fetch_add(n, std::memory_order_relaxed); }
  int64_t progress() const { return progress_.load(std::memory_order_relaxed); }
  // Refreshes the heartbeat thread's snapshot and has it published now.
  void publish_heartbeat() { refresh_heartbeat(true); }

  // Runs until SIGINT/SIGTERM (or stop()); returns the process exit code.
  int run();
  void stop() { stop_requested().store(true); }
  static std::atomic<bool>& stop_requested();

 private:
  std::string name_;
  ProcessArgs args_;
  config::Document config_;
  std::unique_ptr<Bus> bus_;
  SimClock clock_;
  std::unique_ptr<Loop> loop_;
  struct MessageFault {
    std::string channel;
    double fraction, delay_s, from_s, until_s;
    bool active;
    uint32_t seed = 1;
  };
  void setup_message_faults();  // the scenario's faults.drop / faults.delay entries for this process
  void setup_lockstep();
  void on_sim_status(int64_t utime, bool paused);
  void try_step();  // the pending step, once everything counted for it has arrived (or is lost)
  void publish_ack(int64_t utime);
  void refresh_heartbeat(bool now);  // loop thread only: it reads the bus and the counters

  bool lockstep_ = false;
  bool stepped_ = false;          // lockstep: a (not paused) step has been handled
  int64_t stepped_utime_ = -1;
  bool mission_started_ = false;  // lockstep: RUN_EVENT START_MISSION seen with a valid clock
  std::unique_ptr<LockstepDelivery> delivery_;  // lockstep: what the others counted, what arrived
  int64_t pending_utime_ = -1;                  // lockstep: a step that waits for messages (-1: none)
  int64_t pending_prev_utime_ = -1;
  std::chrono::steady_clock::time_point pending_since_;
  bool pending_late_ = false;           // lockstep: the pending step has waited
  std::map<std::string, int64_t> lost_;  // lockstep: per channel, messages given up on
  std::map<std::string, int64_t> late_;  // lockstep: per channel, messages waited for
  double late_acks_ = 0;                 // lockstep: steps that waited for an acknowledgement

  bool follow_clock_ = true;
  std::vector<MessageFault> message_faults_;
  State state_ = State::kStarting;
  std::string detail_;
  std::map<std::string, double> counters_;
  std::atomic<int64_t> progress_{0};
  std::unique_ptr<HeartbeatThread> heartbeat_;  // last member: stopped (and joined) first
};

// Standard main: parses arguments, loads the scenario and checks it (the faults section, and `check`,
// which loads the component's own sections — keep what it loads for setup) before touching the bus,
// builds the component, calls setup, runs. Any exception becomes one line "NAME: error: ..." on stderr and exit code 1 (2 for
// configuration errors).
int component_main(int argc, char** argv, const std::string& name, const std::string& usage,
                   const std::function<void(Component&)>& setup,
                   const std::function<void(const config::Document&)>& check = {});

}  // namespace detour
