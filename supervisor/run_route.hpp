// The run report's yardstick: the length of the shortest safe route (supervisor/safe_route.hpp)
// through a mission's planned waypoints on the run's true world, for RunInfo::shortest_safe.
#pragma once

#include "sim/world.hpp"
#include "supervisor/report.hpp"

namespace detour::supervisor {

// d_safe_m is the scenario's mapper.d_safe_m; world must outlive the returned function. The route's
// skipped waypoints (inside the inflated zone) are left out, as the master leaves them out.
decltype(RunInfo::shortest_safe) shortest_safe_length(const sim::World& world, double d_safe_m);

}  // namespace detour::supervisor
