// detour-planner: the planner node (planner/planner_node.hpp) on LCM: RRT* on the latest LOCAL_MAP
// while a PLAN_REQUEST is active, every path on SAFE_PATH, a larger map asked for when it finds none.
#include <memory>

#include "components/runtime.hpp"
#include "planner/planner_node.hpp"

int main(int argc, char** argv) {
  std::unique_ptr<detour::PlannerNode> node;
  detour::RrtOptions opts;
  return detour::component_main(
      argc, argv, "planner", "RRT* planner: plans while a PLAN_REQUEST is active.",
      [&](detour::Component& c) { node = std::make_unique<detour::PlannerNode>(c, opts, detour::scenario_seed(c.config())); },
      [&](const detour::config::Document& d) {
        opts = detour::PlannerNode::run_options(detour::load_rrt_options(d.section("planner")), detour::scenario_lockstep(d));
      });
}
