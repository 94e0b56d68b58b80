// The fault suite: every config/faults/*.yaml as a resumable sweep (worlds x seeds), then one row per
// fault in faults.md and faults.csv; and the busy loop a `load` fault starts.
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

namespace detour::supervisor {

// `detour-supervisor faults [--out DIR] [--seeds N] [--jobs N|auto] [--only NAME,...] [--worlds W,...]
// [--speed V]` (argv[1] is "faults"). Returns 130 when stopped (the same command resumes).
int faults_main(int argc, char** argv, const std::atomic<bool>& stop);

// The suite's scheduler: one pool for the runs of every fault. Runs of `jobs: 1` kinds ("alone": a
// busy core, rtf 4) run first, each with nothing beside it; then the other wall-clock ("timed") runs,
// `jobs` at a time, and beside them the lockstep runs, whose results do not depend on timing, at the
// lowest priority (nice 19) so that they take only the CPU the timed runs leave; lockstep runs left
// after the timed ones run lockstep_jobs at a time. With jobs 1, one run at a time of any kind.
struct PoolCounts {
  std::size_t alone_left = 0, timed_left = 0, lockstep_left = 0;  // runs not started yet
  int alone_active = 0, timed_active = 0, lockstep_active = 0;    // runs running
};
struct PoolStart {
  enum Kind { kAlone, kTimed, kLockstep } kind;
  int nice;
};
// The runs to start now, in order.
std::vector<PoolStart> pool_starts(const PoolCounts& c, int jobs, int lockstep_jobs);

// `detour-supervisor busy CORE`: spins on one core until stop (the `load` fault).
int busy_main(int argc, char** argv, const std::atomic<bool>& stop);

}  // namespace detour::supervisor
