// The planner process's policy, as a node on the bus (components/node_host.hpp):
//   in:  LOCAL_MAP (occupancy_grid_t), VEHICLE_STATE, PLAN_REQUEST
//   out: SAFE_PATH (path_t, one per plan), MAP_REQUEST (maximize_map after repeated failures)
// RRT* on the latest map from the latest position while a request is active. A request with a newer
// id supersedes the one being planned (its failures and previous tree are forgotten); an older id
// is ignored. The schedule: at most planner.max_rate_hz plans per second of sim time, or, uncapped,
// one per simulator step in lockstep and back to back free-running.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>

#include <Eigen/Core>

#include <detour/occupancy_grid_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/node_host.hpp"
#include "planner/rrt_star.hpp"

namespace detour {

class PlannerNode {
 public:
  // Subscribes on host.bus() and sets up the schedule; the host outlives the node.
  PlannerNode(NodeHost& host, const RrtOptions& opts, uint64_t seed);

  // The options a run plans with: in lockstep an iteration count instead of the wall-clock budget,
  // so that the paths depend neither on the machine nor on its load.
  static RrtOptions run_options(RrtOptions opts, bool lockstep);

  // One plan for the current request, published on SAFE_PATH; nothing without an active request,
  // a map and a position. The schedule calls it; public for tests.
  void tick();

  int64_t request_id() const { return request_id_; }
  bool active() const { return active_; }

 private:
  void on_map(const occupancy_grid_t& m);
  void on_vehicle(const vehicle_state_t& m);
  void on_request(const plan_request_t& m);
  void maybe_maximize();
  void record_time(int64_t us);
  bool can_plan() const { return active_ && have_map_ && have_position_; }

  NodeHost& host_;
  RrtOptions opts_;
  std::unique_ptr<RrtStar> rrt_;
  uint64_t seed_ = 1;
  Grid2D map_;
  int64_t map_utime_ = 0;
  bool have_map_ = false, have_position_ = false, active_ = false, have_previous_ = false, cross_rim_ = false;
  Eigen::Vector2d position_{0, 0}, target_{0, 0};
  double altitude_ = 0.0;
  int64_t request_id_ = 0, plan_id_ = 0, plans_ = 0, total_failures_ = 0;
  int failures_ = 0;
  int64_t last_success_us_ = 0;
  double bad_maps_ = 0, bad_requests_ = 0, maximize_requests_ = 0;
  std::deque<int64_t> times_;
};

}  // namespace detour
