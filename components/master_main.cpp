// detour-master: the master node (planner/master/master_node.hpp) on LCM: streams SETPOINT, asks for
// plans (PLAN_REQUEST) when the line is blocked or the drone is off course, follows SAFE_PATH,
// triggers photos, reports MASTER_STATUS.
#include <memory>

#include "components/core/mission.hpp"
#include "components/runtime.hpp"
#include "planner/master/master_node.hpp"

int main(int argc, char** argv) {
  std::unique_ptr<detour::MasterNode> node;
  detour::MasterOptions opts;
  detour::Mission mission;
  return detour::component_main(
      argc, argv, "master", "Mission master: flies the survey, detours, returns.",
      [&](detour::Component& c) { node = std::make_unique<detour::MasterNode>(c, opts, mission); },
      [&](const detour::config::Document& d) {
        opts = detour::MasterNode::run_options(d);
        mission = detour::build_mission(detour::load_mission(d));
      });
}
