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

// ---- LockstepDelivery: a step waits for what the others' acknowledgements count ----

const auto kReadsAll = [](const std::string&) { return true; };

TEST(LockstepDelivery, WaitsForTheCountedMessagesThenCutsTheBatchAtThem) {
  LockstepDelivery d("planner");
  std::map<std::string, int64_t> arrived;
  // The hold at T0 = 100: the first check (step 110) counts from what has arrived.
  d.on_ack("mapper", 100, {"LOCAL_MAP"}, {2});
  d.on_ack("sim", 110, {"VEHICLE_STATE"}, {5});
  arrived = {{"LOCAL_MAP", 2}, {"VEHICLE_STATE", 5}};
  EXPECT_TRUE(d.check(100, 110, arrived, kReadsAll).complete());
  // Step 120: the mapper answered 110 with one LOCAL_MAP; the step's SIM_STATUS came first.
  d.on_ack("mapper", 110, {"LOCAL_MAP"}, {3});
  d.on_ack("sim", 120, {"VEHICLE_STATE"}, {6});
  arrived["VEHICLE_STATE"] = 6;
  auto c = d.check(110, 120, arrived, kReadsAll);
  ASSERT_FALSE(c.complete());
  ASSERT_EQ(c.gaps.size(), 1u);
  EXPECT_EQ(c.gaps[0].channel, "LOCAL_MAP");
  EXPECT_EQ(c.gaps[0].expected - c.gaps[0].arrived, 1);
  // It arrives, and so (a burst) does the mapper's answer to 120, already acknowledged: it
  // belongs to the next batch.
  arrived["LOCAL_MAP"] = 4;
  d.on_ack("mapper", 120, {"LOCAL_MAP"}, {4});
  c = d.check(110, 120, arrived, kReadsAll);
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.limits.at("LOCAL_MAP"), 3);
  EXPECT_EQ(c.limits.at("VEHICLE_STATE"), 6);
}

TEST(LockstepDelivery, WaitsForAcknowledgementsAndIgnoresItsOwnAndUnreadChannels) {
  LockstepDelivery d("master");
  d.on_ack("master", 10, {"SETPOINT"}, {99});  // its own
  d.on_ack("mapper", 10, {"LOCAL_MAP", "PROJECTED_MAP"}, {1, 1});
  EXPECT_TRUE(d.check(10, 20, {{"LOCAL_MAP", 1}}, [](const std::string& ch) { return ch == "LOCAL_MAP"; }).complete());
  d.on_ack("sim", 20, {}, {});  // the simulator, once heard, is waited for at every step
  auto c = d.check(20, 30, {{"LOCAL_MAP", 1}}, kReadsAll);
  EXPECT_EQ(c.waiting_for, (std::vector<std::string>{"mapper", "sim"}));
}

TEST(LockstepDelivery, ALostMessageIsGivenUpOnceAndCounted) {
  LockstepDelivery d("planner");
  d.on_ack("mapper", 10, {"LOCAL_MAP"}, {0});
  EXPECT_TRUE(d.check(10, 20, {}, kReadsAll).complete());
  d.on_ack("mapper", 20, {"LOCAL_MAP"}, {2});
  auto c = d.check(20, 30, {{"LOCAL_MAP", 1}}, kReadsAll);
  ASSERT_FALSE(c.complete());
  d.give_up(c);
  EXPECT_EQ(d.lost(), 1);
  EXPECT_TRUE(d.check(20, 30, {{"LOCAL_MAP", 1}}, kReadsAll).complete());
  d.on_ack("mapper", 30, {"LOCAL_MAP"}, {3});
  EXPECT_FALSE(d.check(30, 40, {{"LOCAL_MAP", 1}}, kReadsAll).complete());  // the next one is waited for again
  EXPECT_TRUE(d.check(30, 40, {{"LOCAL_MAP", 2}}, kReadsAll).complete());
}

TEST(LockstepDelivery, APublisherThatRestartsIsCountedFromItsRestart) {
  LockstepDelivery d("planner");
  d.on_ack("mapper", 10, {"LOCAL_MAP"}, {50});
  EXPECT_TRUE(d.check(10, 20, {{"LOCAL_MAP", 50}}, kReadsAll).complete());
  d.on_ack("mapper", 20, {"LOCAL_MAP"}, {1});  // respawned: its count starts again
  EXPECT_TRUE(d.check(20, 30, {{"LOCAL_MAP", 51}}, kReadsAll).complete());
  d.on_ack("mapper", 30, {"LOCAL_MAP"}, {3});
  EXPECT_FALSE(d.check(30, 40, {{"LOCAL_MAP", 52}}, kReadsAll).complete());
  EXPECT_TRUE(d.check(30, 40, {{"LOCAL_MAP", 53}}, kReadsAll).complete());
}

TEST(LockstepDelivery, APublisherThatRestartsAndAcknowledgesBeforeItsFirstMessageIsNotHeldBack) {
  // The respawned mapper of kill_mapper: its first acknowledgements count no LOCAL_MAP at all. Its
  // next maps must be handled as they come, not held back until its count passes the old one's.
  LockstepDelivery d("master");
  d.on_ack("mapper", 10, {"LOCAL_MAP"}, {50});
  EXPECT_TRUE(d.check(10, 20, {{"LOCAL_MAP", 50}}, kReadsAll).complete());
  EXPECT_FALSE(d.check(20, 30, {{"LOCAL_MAP", 50}}, kReadsAll).complete());  // the mapper is gone: waited for
  d.on_ack("mapper", 30, {}, {});  // respawned, nothing published yet
  auto c = d.check(30, 40, {{"LOCAL_MAP", 50}}, kReadsAll);
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.limits.at("LOCAL_MAP"), 50);
  d.on_ack("mapper", 40, {"LOCAL_MAP"}, {1});
  EXPECT_FALSE(d.check(40, 50, {{"LOCAL_MAP", 50}}, kReadsAll).complete());
  c = d.check(40, 50, {{"LOCAL_MAP", 51}}, kReadsAll);
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.limits.at("LOCAL_MAP"), 51);
}

TEST(LockstepDelivery, UncountedChannels) {
  EXPECT_FALSE(lockstep_counted("LOCKSTEP"));
  EXPECT_FALSE(lockstep_counted("SIM_STATUS"));
  EXPECT_FALSE(lockstep_counted("HEARTBEAT"));
  EXPECT_TRUE(lockstep_counted("SETPOINT"));
  EXPECT_TRUE(lockstep_counted("DEPTH_IMAGE"));
}

}  // namespace
}  // namespace detour
