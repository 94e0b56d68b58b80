// The planner node in one process on the in-memory transport: a newer request supersedes the one
// being planned, an older one is ignored, and repeated failures ask the mapper for a larger map.
#include <gtest/gtest.h>

#include <vector>

#include <detour/map_request_t.hpp>
#include <detour/path_t.hpp>

#include "components/grid_msg.hpp"
#include "components/node_test_host.hpp"
#include "planner/planner_node.hpp"

namespace detour {
namespace {

class PlannerNodeTest : public ::testing::Test {
 protected:
  PlannerNodeTest() : host_("planner"), out_(host_.transport()) {
    out_.subscribe<path_t>(channel::kSafePath, std::function<void(const path_t&)>([this](const path_t& p) { paths_.push_back(p); }));
    out_.subscribe<map_request_t>(channel::kMapRequest, std::function<void(const map_request_t&)>(
                                                            [this](const map_request_t& m) { maps_.push_back(m); }));
  }
  void start(RrtOptions opts) {
    opts.max_rate_hz = 10;  // one plan per 0.1 s of sim time
    node_ = std::make_unique<PlannerNode>(host_, PlannerNode::run_options(opts, true), 1);
  }
  // 20 x 20 m, free; a wall across the middle when `blocked` (no path from x = 1 to x = 19).
  void publish_map(bool blocked) {
    Grid2D g(0, 0, 0.2, 100, 100, cell::kFree);
    for (int iy = blocked ? 0 : 30; iy < (blocked ? 100 : 70); ++iy)
      for (int ix = 45; ix < 55; ++ix) g.at(ix, iy) = cell::kOccupied;
    occupancy_grid_t m = to_message(g);
    m.utime = t_us_;
    out_.publish(channel::kLocalMap, m);
    vehicle_state_t v{};
    v.utime = t_us_;
    v.position[0] = 1;
    v.position[1] = 10;
    out_.publish(channel::kVehicleState, v);
  }
  void request(int64_t id, bool active, double target_y = 10) {
    plan_request_t r{};
    r.utime = t_us_;
    r.request_id = id;
    r.active = active;
    r.target[0] = 19;
    r.target[1] = target_y;
    out_.publish(channel::kPlanRequest, r);
  }
  // 0.1 s of sim time: the node takes what was published and plans once; its outputs are delivered.
  void step() {
    host_.step_to(t_us_ += 100'000);
    host_.transport().handle(0);
  }
  NodeTestHost host_;
  Bus out_;  // the other processes' side of the bus
  std::unique_ptr<PlannerNode> node_;
  std::vector<path_t> paths_;
  std::vector<map_request_t> maps_;
  int64_t t_us_ = 1'000'000;
};

TEST_F(PlannerNodeTest, ANewerRequestSupersedesAndAnOlderOneIsIgnored) {
  start(RrtOptions{});
  EXPECT_EQ(host_.state(), NodeState::kReady);
  publish_map(false);
  step();
  EXPECT_TRUE(paths_.empty()) << "no request: no plan";
  request(2, true);
  step();
  ASSERT_EQ(paths_.size(), 1u);
  EXPECT_EQ(paths_.back().request_id, 2);
  EXPECT_EQ(paths_.back().status, +path_t::STATUS_EXACT);
  EXPECT_NEAR(paths_.back().points.back()[1], 10, 0.5);

  request(1, true, 4);  // older: ignored
  step();
  ASSERT_EQ(paths_.size(), 2u);
  EXPECT_EQ(paths_.back().request_id, 2);
  EXPECT_NEAR(paths_.back().points.back()[1], 10, 0.5);

  request(3, true, 16);  // newer: answered from the next plan on, for its target
  step();
  ASSERT_EQ(paths_.size(), 3u);
  EXPECT_EQ(paths_.back().request_id, 3);
  EXPECT_NEAR(paths_.back().points.back()[1], 16, 0.5);
  EXPECT_GT(paths_.back().plan_id, paths_[1].plan_id);

  request(3, false);  // done: no more plans
  step();
  step();
  EXPECT_EQ(paths_.size(), 3u);
  EXPECT_FALSE(node_->active());
  EXPECT_TRUE(maps_.empty());
}

TEST_F(PlannerNodeTest, MaximizesTheMapAfterRepeatedFailuresOnly) {
  RrtOptions opts;
  opts.max_failures_before_maximize = 3;
  opts.no_solution_ms_before_maximize = 1e6;  // the count decides, not the time
  start(opts);
  publish_map(true);
  request(5, true);
  for (int i = 0; i < 2; ++i) step();
  EXPECT_EQ(paths_.size(), 2u);
  for (const path_t& p : paths_) EXPECT_NE(p.status, +path_t::STATUS_EXACT);
  EXPECT_TRUE(maps_.empty()) << "two failures are not yet three";
  step();
  ASSERT_EQ(maps_.size(), 1u);
  EXPECT_TRUE(maps_[0].maximize_map);
  EXPECT_EQ(maps_[0].request_id, 5);
  EXPECT_EQ(host_.counter("maximize_requests"), 1);
  for (int i = 0; i < 2; ++i) step();
  EXPECT_EQ(maps_.size(), 1u) << "the count starts again after a maximize";
  // A newer request starts the count afresh, too.
  request(6, true);
  for (int i = 0; i < 2; ++i) step();
  EXPECT_EQ(maps_.size(), 1u);
  step();
  ASSERT_EQ(maps_.size(), 2u);
  EXPECT_EQ(maps_[1].request_id, 6);
}

TEST_F(PlannerNodeTest, BadMapsAndTargetsAreCountedNotPlanned) {
  start(RrtOptions{});
  occupancy_grid_t bad{};
  out_.publish(channel::kLocalMap, bad);
  request(1, true, std::nan(""));
  step();
  EXPECT_TRUE(paths_.empty());
  EXPECT_EQ(host_.counter("bad_maps"), 1);
  EXPECT_EQ(host_.counter("bad_requests"), 1);
}

TEST(PlannerNodeOptions, LockstepPlansOnAnIterationCount) {
  RrtOptions o;
  o.time_budget_ms = 50;
  o.max_iterations = 0;
  o.lockstep_iterations = 1234;
  const RrtOptions l = PlannerNode::run_options(o, true);
  EXPECT_EQ(l.time_budget_ms, 0);
  EXPECT_EQ(l.max_iterations, 1234);
  o.max_iterations = 100;
  EXPECT_EQ(PlannerNode::run_options(o, true).max_iterations, 100);
  EXPECT_EQ(PlannerNode::run_options(o, false).time_budget_ms, 50);
}

}  // namespace
}  // namespace detour
