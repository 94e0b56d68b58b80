// detour-sim: the simulator node (sim/sim_node.hpp) on LCM. Owns the clock (SIM_STATUS), publishes
// VEHICLE_STATE and DEPTH_IMAGE, follows SETPOINT, obeys SIM_COMMAND, reports collisions.
#include <memory>

#include "components/runtime.hpp"
#include "sim/sim_node.hpp"

int main(int argc, char** argv) {
  std::unique_ptr<detour::SimNode> sim;
  detour::SimSetup setup;
  return detour::component_main(
      argc, argv, "sim", "The Bullet simulator: clock, vehicle, depth camera, gusts, collisions.",
      [&](detour::Component& c) { sim = std::make_unique<detour::SimNode>(c, setup); },
      [&](const detour::config::Document& d) { setup = detour::load_sim_setup(d); });
}
