// The invariant tier of the three failure tiers (bad input throws a clear error at the edge):
// DETOUR_DEMAND(cond) checks always, DETOUR_ASSERT(cond) only in debug builds (no NDEBUG), for checks
// too costly for a flight. A broken invariant is a bug: the process prints where and what, and aborts.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace detour::detail {
[[noreturn]] inline void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: invariant broken: %s\n", file, line, condition);
  std::fflush(stderr);
  std::abort();
}
}  // namespace detour::detail

#define DETOUR_DEMAND(condition) \
  ((condition) ? static_cast<void>(0) : ::detour::detail::demand_failed(#condition, __FILE__, __LINE__))

#ifdef NDEBUG
#define DETOUR_ASSERT(condition) static_cast<void>(sizeof(static_cast<bool>(condition)))
#else
#define DETOUR_ASSERT(condition) DETOUR_DEMAND(condition)
#endif
