// Planner problems from a run's log (see flight_problems.hpp).
#include "supervisor/flight_problems.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/bus.hpp"
#include "components/grid_msg.hpp"
#include "planner/optimum.hpp"
#include "supervisor/inspect.hpp"

namespace detour::inspect {

namespace {
constexpr std::size_t kMapsKept = 16;  // recent LOCAL_MAPs by utime: a plan names the one it used
}

std::vector<PlannerProblem> extract_problems(const std::string& log_path, const ProblemExtractOptions& opt,
                                             ProblemExtractStats* stats) {
  ProblemExtractStats st;
  std::vector<PlannerProblem> out;
  struct Map {
    Grid2D grid;
    double d_corner, d_safe;
    bool judged = false;  // a plan on it was looked at already (one problem per map at most)
  };
  std::map<int64_t, Map> maps;  // utime -> map
  plan_request_t request{};
  bool have_request = false, have_position = false;
  Eigen::Vector2d position(0, 0);
  double last_kept_s = -1e18;
  const std::string prefix = opt.name_prefix.empty() ? "flight" : opt.name_prefix;
  st.log = read_log(log_path, [&](const LogEvent& ev) {
    if (ev.channel == "LOCAL_MAP") {
      occupancy_grid_t m;
      if (!decode_message(ev.data, ev.size, m) || !grid_problem(m).empty()) return true;
      maps[m.utime] = {to_grid(m), m.d_corner, m.d_safe};
      if (maps.size() > kMapsKept) maps.erase(maps.begin());
    } else if (ev.channel == "VEHICLE_STATE") {
      vehicle_state_t m;
      if (!decode_message(ev.data, ev.size, m)) return true;
      const Eigen::Vector2d p(m.position[0], m.position[1]);
      if (p.allFinite()) position = p, have_position = true;
    } else if (ev.channel == "PLAN_REQUEST") {
      plan_request_t m;
      if (!decode_message(ev.data, ev.size, m) || (have_request && m.request_id < request.request_id)) return true;
      request = m;
      have_request = true;
    } else if (ev.channel == "SAFE_PATH") {
      path_t m;
      if (!decode_message(ev.data, ev.size, m) || !have_request || !request.active || !have_position ||
          m.request_id != request.request_id)
        return true;
      const auto map = maps.find(m.map_utime);
      const Eigen::Vector2d goal(request.target[0], request.target[1]);
      if (map == maps.end() || !goal.allFinite()) return true;
      ++st.plans;
      const double t_s = m.utime * 1e-6;
      if (map->second.judged || t_s - last_kept_s < opt.every_s || (opt.max_problems > 0 && st.kept >= opt.max_problems))
        return true;
      map->second.judged = true;
      ++st.considered;
      PlannerProblem p;
      char stamp[32];  // the prefix is not cut: a long one must not make two problems one file
      std::snprintf(stamp, sizeof stamp, "-t%05.1f", t_s);
      p.name = prefix + stamp;
      p.grid = map->second.grid;
      p.start = position;
      p.goal = goal;
      const bool cross_rim = request.escalation >= plan_request_t::ESCALATION_CROSS_RIM;
      p.rule = {cross_rim ? std::max(opt.blocked_from, opt.escalated_blocked_from) : opt.blocked_from,
                opt.unknown_is_free};
      char src[256];
      std::snprintf(src, sizeof src, "%s: LOCAL_MAP utime %lld (d_corner %.1f m, d_safe %.1f m), PLAN_REQUEST %lld escalation %d, "
                    "SAFE_PATH %lld",
                    log_path.c_str(), static_cast<long long>(m.map_utime), map->second.d_corner, map->second.d_safe,
                    static_cast<long long>(request.request_id), static_cast<int>(request.escalation),
                    static_cast<long long>(m.plan_id));
      p.source = src;
      // The planner moves blocked endpoints to the nearest free cell; judge the problem as it does.
      const GridChecker check(p.grid, p.rule);
      const auto s = check.nearest_free(p.start), g = check.nearest_free(p.goal);
      if (!s || !g) {
        ++st.unsolvable;
        return true;
      }
      if (check.segment_free(*s, *g) && !opt.include_trivial) {
        ++st.trivial;
        return true;
      }
      if (!shortest_path(check, *s, *g).found) {
        ++st.unsolvable;
        return true;
      }
      last_kept_s = t_s;
      ++st.kept;
      out.push_back(std::move(p));
    }
    return true;
  });
  if (stats) *stats = st;
  return out;
}

}  // namespace detour::inspect
