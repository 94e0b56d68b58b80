// The sim clock and the poll loop (see loop.hpp).
#include "components/loop.hpp"

#include <algorithm>
#include <chrono>

namespace detour {

int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Loop::every(double period_s, std::function<void()> fn, TimeBase base) {
  timers_.push_back(Timer{period_s, std::move(fn), base, -1});
}

int64_t Loop::now_us(TimeBase b) const {
  if (b == TimeBase::kWall) {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  return clock_.valid() ? clock_.now_us() : -1;
}

void Loop::run_once(int max_wait_ms) {
  // Sleep no longer than the next wall timer is due.
  int wait_ms = max_wait_ms;
  if (idle_) wait_ms = std::min(wait_ms, idle_());
  int64_t wall_now = now_us(TimeBase::kWall);
  for (const auto& t : timers_)
    if (t.base == TimeBase::kWall && t.next_us >= 0)
      wait_ms = std::min<int>(wait_ms, static_cast<int>(std::max<int64_t>(0, (t.next_us - wall_now) / 1000)));
  bus_.handle(std::max(0, wait_ms));
  fire(true, !sim_timers_external_);
}

void Loop::fire_sim_timers() { fire(false, true); }

void Loop::fire(bool wall, bool sim) {
  for (auto& t : timers_) {
    if (!(t.base == TimeBase::kWall ? wall : sim)) continue;
    int64_t now = now_us(t.base);
    if (now < 0) continue;  // no sim clock yet
    const int64_t period_us = static_cast<int64_t>(t.period_s * 1e6);
    if (t.next_us < 0) t.next_us = now;
    if (now >= t.next_us) {
      t.next_us += period_us;
      // Fell behind (e.g. the sim jumped or the process stalled): do not fire a burst.
      if (t.next_us <= now) t.next_us = now + period_us;
      t.fn();
    }
  }
}

void Loop::run(const std::atomic<bool>& stop) {
  while (!stop.load()) run_once(50);
}

}  // namespace detour
