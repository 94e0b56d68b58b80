// The master process's policy, as a node on the bus (components/node_host.hpp), around the Master
// (master.hpp, which has no bus at all):
//   in:  VEHICLE_STATE, LOCAL_MAP (occupancy_grid_t), SAFE_PATH (path_t), RUN_EVENT (start, resume,
//        a respawned mapper)
//   out: SETPOINT at 30 Hz, PLAN_REQUEST, CAMERA_TRIGGER, MASTER_STATUS (10 Hz and on every change),
//        MISSION once a second
// The mission starts on the supervisor's EVENT_START_MISSION once the sim clock runs ("resume":
// from where the drone is); plan request ids start above any a predecessor used (sim milliseconds).
#pragma once

#include <cstdint>
#include <memory>

#include <detour/path_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/core/config.hpp"
#include "components/core/mission.hpp"
#include "components/node_host.hpp"
#include "planner/master/master.hpp"

namespace detour {

class MasterNode {
 public:
  static constexpr double kRateHz = 30.0;  // setpoint stream (PX4 wants >= 2 Hz offboard; the issue >= 20 Hz)

  // Subscribes on host.bus() and sets up the timers; the host outlives the node.
  MasterNode(NodeHost& host, MasterOptions opts, Mission mission);

  // The master section of a scenario, with the braking limits from the vehicle's own PX4
  // parameters (one source: the vehicle section, whose ranges the supervisor and the sim check).
  static MasterOptions run_options(const config::Document& doc);

  // One step of the mission logic and its messages; the 30 Hz timer calls it. Public for tests.
  void tick();
  void publish_mission();

  const Master& master() const { return *master_; }
  bool started() const { return started_; }

 private:
  void on_vehicle(const vehicle_state_t& m);
  void on_path(const path_t& m);
  void on_run_event(const run_event_t& e);

  NodeHost& host_;
  MasterOptions opts_;
  Mission mission_;
  std::unique_ptr<Master> master_;
  bool started_ = false;
  int64_t ticks_ = 0;
  double bad_maps_ = 0, photos_ = 0, mapper_restarts_ = 0;
};

}  // namespace detour
