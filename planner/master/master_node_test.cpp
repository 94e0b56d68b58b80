// The master node in one process on the in-memory transport: nothing but status before the start,
// the start (and "resume") on RUN_EVENT, setpoints and plan-request ids after it, bad maps and a
// respawned mapper counted, and the braking limits taken from the vehicle section.
#include <gtest/gtest.h>

#include <vector>

#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/setpoint_t.hpp>

#include "components/grid_msg.hpp"
#include "components/node_test_host.hpp"
#include "planner/master/master_node.hpp"

namespace detour {
namespace {

class MasterNodeTest : public ::testing::Test {
 protected:
  MasterNodeTest() : host_("master"), out_(host_.transport()) {
    out_.subscribe<setpoint_t>(channel::kSetpoint, [this](const setpoint_t& m) { setpoints_.push_back(m); });
    out_.subscribe<master_status_t>(channel::kMasterStatus, [this](const master_status_t& m) { status_.push_back(m); });
    out_.subscribe<mission_t>(channel::kMission, [this](const mission_t& m) { missions_.push_back(m); });
    out_.subscribe<plan_request_t>(channel::kPlanRequest, [this](const plan_request_t& m) { requests_.push_back(m); });
    MissionSpec spec;
    spec.cruise_speed = 4.0;
    node_ = std::make_unique<MasterNode>(host_, MasterOptions{}, build_mission(spec));
  }
  // dt of sim time: the node takes what was published, its timers fire, its outputs are delivered.
  void step(int64_t dt_us = 10'000) {
    host_.step_to(t_us_ += dt_us);
    host_.transport().handle(0);
  }
  void run_for(double seconds) {
    for (int64_t end = t_us_ + static_cast<int64_t>(seconds * 1e6); t_us_ < end;) step();
  }
  void vehicle_at(double x, double y, double z) {
    vehicle_state_t v{};
    v.utime = t_us_;
    v.position[0] = x, v.position[1] = y, v.position[2] = z;
    v.orientation[0] = 1;
    out_.publish(channel::kVehicleState, v);
  }
  void free_map() {
    occupancy_grid_t m = to_message(Grid2D(-10.0, -20.0, 0.2, 350, 200, cell::kFree));
    m.utime = t_us_;
    out_.publish(channel::kLocalMap, m);
  }
  void event(int8_t what, const std::string& component = "", const std::string& detail = "") {
    run_event_t e{};
    e.utime = t_us_;
    e.event = what;
    e.component = component;
    e.detail = detail;
    out_.publish(channel::kRunEvent, e);
  }
  NodeTestHost host_;
  Bus out_;  // the other processes' side of the bus
  std::unique_ptr<MasterNode> node_;
  int64_t t_us_ = 1'000'000;
  std::vector<setpoint_t> setpoints_;
  std::vector<master_status_t> status_;
  std::vector<mission_t> missions_;
  std::vector<plan_request_t> requests_;
};

TEST_F(MasterNodeTest, IdleUntilTheMissionStartsThenStreamsSetpoints) {
  EXPECT_EQ(host_.state(), NodeState::kReady);
  vehicle_at(0, 0, 5);
  free_map();
  run_for(1.5);
  EXPECT_TRUE(setpoints_.empty());
  EXPECT_FALSE(node_->started());
  ASSERT_FALSE(status_.empty());  // status at 10 Hz from the first step
  EXPECT_EQ(status_.back().mode, +master_status_t::MODE_IDLE);
  ASSERT_FALSE(missions_.empty());  // the mission once a second, for the log
  EXPECT_EQ(missions_.back().num_waypoints, static_cast<int32_t>(missions_.back().waypoints.size()));
  EXPECT_GT(missions_.back().num_waypoints, 1);

  event(run_event_t::EVENT_START_MISSION);
  for (int i = 0; i < 100; ++i) {
    vehicle_at(0, 0, 5);
    free_map();
    step();
  }
  EXPECT_TRUE(node_->started());
  EXPECT_EQ(host_.counter("resumed"), 0);
  ASSERT_FALSE(setpoints_.empty());
  EXPECT_NE(status_.back().mode, +master_status_t::MODE_IDLE);
  EXPECT_GT(host_.progress(), 0);
  const std::size_t before = setpoints_.size();
  run_for(1.0);
  // 30 Hz: about 30 setpoints in a second of sim time.
  EXPECT_GE(setpoints_.size() - before, 25u);
  EXPECT_LE(setpoints_.size() - before, 35u);
}

TEST_F(MasterNodeTest, AResumeStartsOnceAndPlanRequestIdsFollowTheClock) {
  vehicle_at(0, 0, 5);
  step();
  event(run_event_t::EVENT_START_MISSION, "", "resume");
  step();
  EXPECT_TRUE(node_->started());
  EXPECT_EQ(host_.counter("resumed"), 1);
  event(run_event_t::EVENT_START_MISSION);  // a repeated start changes nothing
  step();
  EXPECT_EQ(host_.counter("resumed"), 1);
  // A blocked line: the master asks for a plan, with an id above the sim milliseconds at the start.
  Grid2D g(-10.0, -20.0, 0.2, 350, 200, cell::kFree);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (g.center_x(ix) > 8 && g.center_x(ix) < 12) g.at(ix, iy) = cell::kOccupied;
  for (int i = 0; i < 200 && requests_.empty(); ++i) {
    vehicle_at(0, 0, 5);
    occupancy_grid_t m = to_message(g);
    m.utime = t_us_;
    out_.publish(channel::kLocalMap, m);
    step();
  }
  ASSERT_FALSE(requests_.empty());
  EXPECT_GT(requests_.front().request_id, 1'000);  // sim ms at the start: 1010
}

TEST_F(MasterNodeTest, CountsBadMapsAndARespawnedMapper) {
  occupancy_grid_t bad{};
  bad.width = 4, bad.height = 4, bad.resolution = 0.2;  // no values
  bad.utime = t_us_;
  out_.publish(channel::kLocalMap, bad);
  step();
  EXPECT_EQ(host_.counter("bad_maps"), 1);
  event(run_event_t::EVENT_FAULT, "mapper");  // before the start: ignored
  step();
  EXPECT_EQ(host_.counter("mapper_restarts"), 0);
  vehicle_at(0, 0, 5);
  event(run_event_t::EVENT_START_MISSION);
  step();
  event(run_event_t::EVENT_FAULT, "mapper");
  step();
  EXPECT_EQ(host_.counter("mapper_restarts"), 1);
  EXPECT_TRUE(node_->master().awaiting_recovered_map());
}

TEST(MasterNodeOptions, BrakingFollowsTheVehicle) {
  const auto doc = config::Document::from_string("vehicle:\n  MPC_ACC_HOR: 2.5\n  MPC_JERK_AUTO: 7.0\n");
  const MasterOptions o = MasterNode::run_options(doc);
  EXPECT_EQ(o.brake_accel, 2.5);
  EXPECT_EQ(o.brake_jerk, 7.0);
  const MasterOptions d = MasterNode::run_options(config::Document::from_string("master: {}\n"));
  EXPECT_GT(d.brake_accel, 0);
  EXPECT_GT(d.brake_jerk, 0);
}

}  // namespace
}  // namespace detour
