// The simulator node's lockstep pacing in one process on the in-memory transport: it holds at the
// first step until every lockstep component has seen the mission start, then steps one state
// period per acknowledgement of the last step, never on one from a component it does not wait for.
#include <gtest/gtest.h>

#include <vector>

#include <detour/lockstep_ack_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/node_test_host.hpp"
#include "sim/sim_node.hpp"

namespace detour {
namespace {

class SimNodePacing : public ::testing::Test {
 protected:
  SimNodePacing() : host_("sim"), out_(host_.transport()) {
    out_.subscribe<sim_status_t>(channel::kSimStatus, std::function<void(const sim_status_t&)>(
                                                          [this](const sim_status_t& s) { status_.push_back(s); }));
    out_.subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>(
                                                                [this](const vehicle_state_t& v) { states_.push_back(v.utime); }));
    SimSetup s;
    s.opts.lockstep = true;
    s.opts.lockstep_components = {"planner"};
    s.start = Eigen::Vector3d(0, 0, 5);
    node_ = std::make_unique<SimNode>(host_, s);
    period_us_ = static_cast<int64_t>(1e6 / s.opts.state_hz + 0.5);
  }
  // A few loop iterations without waiting, the node's outputs delivered after each.
  void spin(int n = 3) {
    for (int i = 0; i < n; ++i) {
      host_.loop().run_once(0);
      host_.transport().handle(0);
    }
  }
  void ack(const std::string& component, int64_t utime, bool started = true, int64_t setpoints = 0) {
    lockstep_ack_t a{};
    a.utime = utime;
    a.component = component;
    a.mission_started = started;
    if (setpoints > 0) {
      a.published_channels = {channel::kSetpoint};
      a.published = {setpoints};
      a.num_published = 1;
    }
    out_.publish(channel::kLockstep, a);
  }
  NodeTestHost host_;
  Bus out_;
  std::unique_ptr<SimNode> node_;
  std::vector<sim_status_t> status_;
  std::vector<int64_t> states_;
  int64_t period_us_ = 0;
};

TEST_F(SimNodePacing, HoldsForTheStartThenStepsOnEachAcknowledgement) {
  EXPECT_FALSE(host_.follows_sim_clock()) << "the simulator owns the clock";
  spin();
  ASSERT_FALSE(status_.empty());
  const int64_t t0 = status_.front().utime;
  for (const auto& s : status_) {
    EXPECT_TRUE(s.paused) << "holding for the mission start";
    EXPECT_EQ(s.utime, t0);
  }
  EXPECT_TRUE(states_.empty());
  EXPECT_EQ(host_.state(), NodeState::kReady);

  ack("planner", t0, false);  // acknowledged, but without having seen the start
  spin();
  EXPECT_TRUE(states_.empty());

  run_event_t e{};
  e.event = run_event_t::EVENT_START_MISSION;
  out_.publish(channel::kRunEvent, e);
  ack("planner", t0, true);
  spin();
  ASSERT_EQ(states_.size(), 1u) << "one step, then it waits";
  EXPECT_EQ(states_[0], t0 + period_us_);
  EXPECT_FALSE(status_.back().paused);
  EXPECT_EQ(status_.back().utime, t0 + period_us_);

  ack("mapper", t0 + period_us_);  // not one it waits for
  spin();
  EXPECT_EQ(states_.size(), 1u);

  for (int k = 1; k <= 3; ++k) {
    ack("planner", t0 + k * period_us_);
    spin();
    ASSERT_EQ(states_.size(), static_cast<std::size_t>(k + 1));
    EXPECT_EQ(states_.back(), t0 + (k + 1) * period_us_);
  }
  EXPECT_EQ(host_.clock().now_us(), t0 + 4 * period_us_);
}

TEST_F(SimNodePacing, StepsOnlyOnceTheSetpointsTheAcknowledgementCountsHaveArrived) {
  spin();
  ASSERT_FALSE(status_.empty());
  const int64_t t0 = status_.front().utime;
  run_event_t e{};
  e.event = run_event_t::EVENT_START_MISSION;
  out_.publish(channel::kRunEvent, e);
  ack("planner", t0, true);
  spin();
  ASSERT_EQ(states_.size(), 1u);
  // The planner says it sent a SETPOINT before acknowledging; it is late (or lost): no step.
  ack("planner", t0 + period_us_, true, 1);
  spin();
  EXPECT_EQ(states_.size(), 1u) << "stepped without the counted setpoint";
  setpoint_t sp{};
  out_.publish(channel::kSetpoint, sp);
  spin();
  EXPECT_EQ(states_.size(), 2u) << "the setpoint arrived: the step goes on";
}

}  // namespace
}  // namespace detour
