// See run_route.hpp.
#include "supervisor/run_route.hpp"

#include "supervisor/safe_route.hpp"

namespace detour::supervisor {

decltype(RunInfo::shortest_safe) shortest_safe_length(const sim::World& world, double d_safe_m) {
  return [&world, d_safe_m](const std::vector<Eigen::Vector3d>& waypoints) -> std::optional<double> {
    SafeRoute r = shortest_safe_route(world, waypoints, d_safe_m);
    if (!r.found) return std::nullopt;
    return r.length_m;
  };
}

}  // namespace detour::supervisor
