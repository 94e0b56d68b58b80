// The simulator process's policy, as a node on the bus (components/node_host.hpp):
//   in:  SETPOINT (followed), SIM_COMMAND (pause, resume, reset, gust); in lockstep also LOCKSTEP
//        (the components' acknowledgements) and RUN_EVENT (the mission start)
//   out: SIM_STATUS (the clock), VEHICLE_STATE, DEPTH_IMAGE, RUN_EVENT (a collision)
// The pacing: free-running, the physics follows the wall clock at sim.real_time_factor; in lockstep
// (sim.lockstep) it settles silently, holds at the first step (SIM_STATUS paused) until every
// lockstep component has acknowledged it having seen the mission start, then steps one state
// period at a time, each time waiting for every acknowledgement of the last step.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "components/core/config.hpp"
#include "components/node_host.hpp"
#include "sim/simulator.hpp"

namespace detour {

// The simulator's sections of the scenario; the start is sim.start, else the mission's first waypoint.
struct SimSetup {
  sim::SimOptions opts;
  sim::WorldSpec world;
  sim::VehicleParams vehicle;
  sim::CameraOptions camera;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
};

// Throws config::Error on a bad section.
SimSetup load_sim_setup(const config::Document& doc);

class SimNode {
 public:
  // Builds the world, subscribes on host.bus() and paces from host.loop()'s idle call; publishes
  // the clock itself (host.follow_sim_clock(false)). The host outlives the node.
  SimNode(NodeHost& host, const SimSetup& setup);
  ~SimNode();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace detour
