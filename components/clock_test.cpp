// Timers run on sim time: the same number of firings per sim second at real-time factors 0.5 and 4.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <detour/sim_status_t.hpp>

#include "components/runtime.hpp"

namespace detour {
namespace {

// Publishes SIM_STATUS at 200 Hz of sim time, paced so that sim time runs at `rtf` x wall time,
// and counts a 10 Hz sim-time timer over 2 s of sim time.
int ticks_at_rtf(double rtf) {
  Bus bus("memq://");
  SimClock clock;
  bus.subscribe<sim_status_t>("SIM_STATUS", std::function<void(const sim_status_t&)>(
                                                [&](const sim_status_t& s) { clock.update(s.utime); }));
  Loop loop(bus, clock);
  int ticks = 0;
  loop.every(0.1, [&] { ++ticks; });
  const int64_t step_us = 5000;
  auto t0 = std::chrono::steady_clock::now();
  for (int64_t t = 0; t <= 2000000; t += step_us) {
    sim_status_t s{};
    s.utime = t;
    bus.publish("SIM_STATUS", s);
    auto due = t0 + std::chrono::microseconds(static_cast<int64_t>(t / rtf));
    std::this_thread::sleep_until(due);
    loop.run_once(0);
  }
  return ticks;
}

TEST(SimClock, TimersFollowSimTimeAtHalfSpeed) { EXPECT_EQ(ticks_at_rtf(0.5), 21); }
TEST(SimClock, TimersFollowSimTimeAtFourTimesSpeed) { EXPECT_EQ(ticks_at_rtf(4.0), 21); }

TEST(SimClock, NoSimTimerFiresBeforeTheFirstClockMessage) {
  Bus bus("memq://");
  SimClock clock;
  Loop loop(bus, clock);
  int ticks = 0;
  loop.every(0.01, [&] { ++ticks; });
  for (int i = 0; i < 20; ++i) loop.run_once(1);
  EXPECT_EQ(ticks, 0);
  clock.update(1000);
  loop.run_once(0);
  EXPECT_EQ(ticks, 1);
}

}  // namespace
}  // namespace detour
