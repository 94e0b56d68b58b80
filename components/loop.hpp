// The sim clock and the poll loop a process runs on: bus messages first, then the timers due, on
// sim time (from SIM_STATUS) or wall time. Free of LCM: the node tests run it on the in-memory bus.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "components/bus.hpp"

namespace detour {

int64_t wall_utime();  // wall clock, us since epoch

// Sim time as published by detour-sim on SIM_STATUS; no time before the first message.
class SimClock {
 public:
  void update(int64_t utime) {
    if (utime > utime_ || !valid_) utime_ = utime;
    valid_ = true;
    last_update_wall_ = wall_utime();
  }
  bool valid() const { return valid_; }
  int64_t now_us() const { return utime_; }
  double now_s() const { return static_cast<double>(utime_) * 1e-6; }
  int64_t last_update_wall() const { return last_update_wall_; }

 private:
  bool valid_ = false;
  int64_t utime_ = 0;
  int64_t last_update_wall_ = 0;
};

enum class TimeBase { kSim, kWall };

// A poll loop: dispatches bus messages, then fires the timers that are due.
// Sim-time timers fire only once the clock is valid and advance with it, so a real-time factor
// other than 1 changes nothing in their logic.
class Loop {
 public:
  Loop(Bus& bus, const SimClock& clock) : bus_(bus), clock_(clock) {}
  void every(double period_s, std::function<void()> fn, TimeBase base = TimeBase::kSim);
  // Called every iteration; returns how long the loop may sleep waiting for messages [ms].
  void set_idle(std::function<int()> fn) { idle_ = std::move(fn); }
  void run(const std::atomic<bool>& stop);
  void run_once(int max_wait_ms);
  // Lockstep: run_once() fires only wall-clock timers; the component fires the sim-time timers
  // itself, through fire_sim_timers(), when it handles a simulator step.
  void set_sim_timers_external(bool external) { sim_timers_external_ = external; }
  void fire_sim_timers();

 private:
  struct Timer {
    double period_s;
    std::function<void()> fn;
    TimeBase base;
    int64_t next_us = -1;
  };
  int64_t now_us(TimeBase b) const;
  void fire(bool wall, bool sim);  // the due timers of these bases, in registration order
  bool sim_timers_external_ = false;
  Bus& bus_;
  const SimClock& clock_;
  std::vector<Timer> timers_;
  std::function<int()> idle_;
};

}  // namespace detour
