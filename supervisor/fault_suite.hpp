// The fault suite: every config/faults/*.yaml as a resumable sweep (worlds x seeds), then one row per
// fault in faults.md and faults.csv; and the busy loop a `load` fault starts.
#pragma once

#include <atomic>

namespace detour::supervisor {

// `detour-supervisor faults [--out DIR] [--seeds N] [--jobs N|auto] [--only NAME,...] [--worlds W,...]
// [--speed V]` (argv[1] is "faults"). Returns 130 when stopped (the same command resumes).
int faults_main(int argc, char** argv, const std::atomic<bool>& stop);

// `detour-supervisor busy CORE`: spins on one core until stop (the `load` fault).
int busy_main(int argc, char** argv, const std::atomic<bool>& stop);

}  // namespace detour::supervisor
