// Unit tests of the lockstep bookkeeping: the simulator's barrier and the handling order.
#include "components/lockstep.hpp"

#include <gtest/gtest.h>

namespace detour {
namespace {

TEST(LockstepBarrier, WaitsForEveryComponent) {
  LockstepBarrier b({"mapper", "planner", "master"});
  EXPECT_FALSE(b.acked(10));
  b.on_ack("mapper", 10, false);
  b.on_ack("planner", 10, false);
  EXPECT_FALSE(b.acked(10));
  EXPECT_EQ(b.missing(10), std::vector<std::string>{"master"});
  b.on_ack("master", 10, false);
  EXPECT_TRUE(b.acked(10));
  EXPECT_FALSE(b.acked(20));
  EXPECT_EQ(b.missing(20).size(), 3u);
}

TEST(LockstepBarrier, LaterAckCountsAndOldDuplicateDoesNotUndoIt) {
  LockstepBarrier b({"mapper"});
  b.on_ack("mapper", 30, true);
  EXPECT_TRUE(b.acked(20));  // a component that joined later acknowledges the newest step
  b.on_ack("mapper", 20, false);
  EXPECT_TRUE(b.acked(30));
  EXPECT_TRUE(b.started(30));
}

TEST(LockstepBarrier, IgnoresUnknownComponents) {
  LockstepBarrier b({"master"});
  EXPECT_FALSE(b.on_ack("probe", 10, true));
  EXPECT_FALSE(b.acked(10));
  EXPECT_TRUE(b.on_ack("master", 10, false));
  EXPECT_TRUE(b.acked(10));
}

TEST(LockstepBarrier, StartNeedsEveryComponentToHaveSeenIt) {
  LockstepBarrier b({"mapper", "master"});
  b.on_ack("mapper", 5, true);
  b.on_ack("master", 5, false);
  EXPECT_TRUE(b.acked(5));
  EXPECT_FALSE(b.started(5));
  b.on_ack("master", 5, true);  // the repeated SIM_STATUS after RUN_EVENT START_MISSION
  EXPECT_TRUE(b.started(5));
}

TEST(LockstepBarrier, NoComponentsIsAlwaysAcked) {
  LockstepBarrier b({});
  EXPECT_TRUE(b.acked(100));
  EXPECT_TRUE(b.started(100));
}

TEST(LockstepOrder, AnswersSortedByChannelThenSimulatorOutputsInArrivalOrder) {
  const std::vector<std::string> sim{"VEHICLE_STATE", "DEPTH_IMAGE"};
  // Two interleavings of the same answers give the same order.
  std::vector<std::string> a{"PLAN_REQUEST", "MAP_REQUEST", "MASTER_STATUS", "PLAN_REQUEST", "DEPTH_IMAGE", "VEHICLE_STATE"};
  std::vector<std::string> b{"MAP_REQUEST", "PLAN_REQUEST", "PLAN_REQUEST", "MASTER_STATUS", "DEPTH_IMAGE", "VEHICLE_STATE"};
  auto channels = [](const std::vector<std::string>& in, const std::vector<std::size_t>& idx) {
    std::vector<std::string> out;
    for (auto i : idx) out.push_back(in[i]);
    return out;
  };
  const std::vector<std::string> want{"MAP_REQUEST", "MASTER_STATUS", "PLAN_REQUEST", "PLAN_REQUEST", "DEPTH_IMAGE",
                                      "VEHICLE_STATE"};
  EXPECT_EQ(channels(a, lockstep_order(a, sim)), want);
  EXPECT_EQ(channels(b, lockstep_order(b, sim)), want);
  // One channel keeps its arrival order (the two PLAN_REQUESTs of `a` are indices 0 and 3).
  auto idx = lockstep_order(a, sim);
  EXPECT_EQ(idx[2], 0u);
  EXPECT_EQ(idx[3], 3u);
}

TEST(LockstepOrder, Empty) { EXPECT_TRUE(lockstep_order({}, {"VEHICLE_STATE"}).empty()); }

}  // namespace
}  // namespace detour
