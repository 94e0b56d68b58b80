// The in-memory transport, and the bus on it: delivery, channel matching, decoding, run ids and the
// message faults the runtime injects (drop, delay, lockstep hold), all in one process.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <detour/channels.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/bus.hpp"
#include "components/transport.hpp"

namespace detour {
namespace {

sim_status_t status_at(int64_t utime) {
  sim_status_t s{};
  s.utime = utime;
  return s;
}

std::function<void(const sim_status_t&)> collect(std::vector<int64_t>* out) {
  return [out](const sim_status_t& s) { out->push_back(s.utime); };
}

TEST(MemoryTransport, QueuedDeliversInPublishOrderOnHandle) {
  MemoryTransport t;
  std::vector<std::string> heard;
  t.subscribe("A", [&](const RawMessage& m, const std::string& ch) {
    heard.push_back(ch + ":" + std::string(static_cast<const char*>(m.data), m.data_size));
  });
  t.publish("A", "1", 1);
  t.publish("B", "x", 1);
  t.publish("A", "2", 1);
  EXPECT_TRUE(heard.empty()) << "queued: nothing runs inside publish";
  EXPECT_EQ(t.pending(), 3u);
  EXPECT_EQ(t.handle(0), 3);  // every message is handled, heard or not
  EXPECT_EQ(heard, (std::vector<std::string>{"A:1", "A:2"}));
  EXPECT_EQ(t.handle(0), 0);
  EXPECT_EQ(t.published(), 3);
}

TEST(MemoryTransport, SynchronousDeliversInsidePublish) {
  MemoryTransport t(MemoryTransport::Delivery::kSynchronous);
  int heard = 0;
  t.subscribe("A", [&](const RawMessage&, const std::string&) { ++heard; });
  t.publish("A", "1", 1);
  EXPECT_EQ(heard, 1);
  EXPECT_EQ(t.pending(), 0u);
}

TEST(MemoryTransport, MatchesChannelsAsLcmDoes) {
  MemoryTransport t;
  std::vector<std::string> all, exact, prefix;
  t.subscribe(".*", [&](const RawMessage&, const std::string& ch) { all.push_back(ch); });
  t.subscribe("SIM_STATUS", [&](const RawMessage&, const std::string& ch) { exact.push_back(ch); });
  t.subscribe("SIM_.*", [&](const RawMessage&, const std::string& ch) { prefix.push_back(ch); });
  for (const char* ch : {"SIM_STATUS", "SIM_STATUS_X", "VEHICLE_STATE"}) t.publish(ch, "", 0);
  t.handle(0);
  EXPECT_EQ(all, (std::vector<std::string>{"SIM_STATUS", "SIM_STATUS_X", "VEHICLE_STATE"}));
  EXPECT_EQ(exact, (std::vector<std::string>{"SIM_STATUS"})) << "the whole name, not a prefix";
  EXPECT_EQ(prefix, (std::vector<std::string>{"SIM_STATUS", "SIM_STATUS_X"}));
}

TEST(MemoryTransport, HandleWakesOnAPublishFromAnotherThread) {
  MemoryTransport t;
  std::atomic<int> heard{0};
  t.subscribe("A", [&](const RawMessage&, const std::string&) { ++heard; });
  std::thread publisher([&] { t.publish("A", "1", 1); });
  int n = 0;
  for (int i = 0; i < 100 && n == 0; ++i) n += t.handle(100);  // bounded: at most 10 s
  publisher.join();
  EXPECT_EQ(n, 1);
  EXPECT_EQ(heard.load(), 1);
}

TEST(BusOnMemory, TypedRoundTripStampsTheRunId) {
  MemoryTransport t;
  Bus bus(t, 7);
  std::vector<int64_t> run_ids;
  bus.subscribe<sim_status_t>(channel::kSimStatus, std::function<void(const sim_status_t&, const ReceiveInfo&)>(
                                                     [&](const sim_status_t& s, const ReceiveInfo& ri) {
                                                       run_ids.push_back(s.run_id);
                                                       EXPECT_EQ(ri.channel, channel::kSimStatus);
                                                       EXPECT_GT(ri.size, 8);
                                                     }));
  sim_status_t s = status_at(5);
  bus.publish(channel::kSimStatus, s);
  EXPECT_EQ(bus.handle(0), 1);
  EXPECT_EQ(run_ids, (std::vector<int64_t>{7}));
  EXPECT_EQ(bus.published(), 1);
  EXPECT_EQ(bus.received(), 1);
  EXPECT_EQ(bus.url(), "memory://");
}

TEST(BusOnMemory, CountsForeignRunsAndBadBytesAndDropsThem) {
  MemoryTransport t;
  Bus mine(t, 7), other(t, 8);
  std::vector<int64_t> heard;
  mine.subscribe<sim_status_t>(channel::kSimStatus, collect(&heard));
  sim_status_t s = status_at(1);
  other.publish(channel::kSimStatus, s);                 // another run's
  mine.publish_bytes(channel::kSimStatus, "garbage!!", 9);  // not a message
  const uint8_t truncated[12] = {};
  mine.publish_bytes(channel::kSimStatus, truncated, sizeof truncated);
  mine.handle(0);
  EXPECT_TRUE(heard.empty());
  EXPECT_EQ(mine.foreign_run(), 1);
  EXPECT_EQ(mine.decode_errors(), 2);
  EXPECT_EQ(mine.stats().at(channel::kSimStatus).decode_errors, 2);
}

TEST(BusOnMemory, DropFaultDropsTheChannelOnly) {
  MemoryTransport t;
  Bus bus(t);
  std::vector<int64_t> status;
  int states = 0;
  bus.subscribe<sim_status_t>(channel::kSimStatus, collect(&status));
  bus.subscribe<vehicle_state_t>(channel::kVehicleState,
                                 std::function<void(const vehicle_state_t&)>([&](const vehicle_state_t&) { ++states; }));
  int dropped = 0;
  bus.on_dropped([&] { ++dropped; });
  bus.set_drop_fraction(channel::kSimStatus, 1.0);
  for (int i = 0; i < 5; ++i) {
    sim_status_t s = status_at(i);
    vehicle_state_t v{};
    bus.publish(channel::kSimStatus, s);
    bus.publish(channel::kVehicleState, v);
  }
  bus.handle(0);
  EXPECT_TRUE(status.empty());
  EXPECT_EQ(states, 5);
  EXPECT_EQ(bus.stats().at(channel::kSimStatus).dropped, 5);
  EXPECT_EQ(dropped, 5);  // each told (the component's progress counts them)
  bus.set_drop_fraction(channel::kSimStatus, 0.0);  // over: delivered again
  sim_status_t s = status_at(9);
  bus.publish(channel::kSimStatus, s);
  bus.handle(0);
  EXPECT_EQ(status, (std::vector<int64_t>{9}));
}

TEST(BusOnMemory, DelayFaultHandsOverLateInArrivalOrder) {
  MemoryTransport t;
  Bus bus(t);
  std::vector<int64_t> heard;
  bus.subscribe<sim_status_t>(channel::kSimStatus, collect(&heard));
  bus.set_delay(channel::kSimStatus, 0.05);
  for (int64_t i = 1; i <= 3; ++i) {
    sim_status_t s = status_at(i);
    bus.publish(channel::kSimStatus, s);
  }
  bus.handle(0);
  EXPECT_TRUE(heard.empty()) << "held back";
  EXPECT_EQ(bus.stats().at(channel::kSimStatus).delayed, 3);
  // handle() waits no longer than the first held message is due; bounded at 10 s.
  for (int i = 0; i < 100 && heard.size() < 3; ++i) bus.handle(100);
  EXPECT_EQ(heard, (std::vector<int64_t>{1, 2, 3}));
}

TEST(BusOnMemory, LockstepHoldsUntilFlushedAndHandsTheSimulatorsOutputsLast) {
  MemoryTransport t;
  Bus bus(t);
  std::vector<std::string> order;
  bus.subscribe<sim_status_t>(channel::kSimStatus, std::function<void(const sim_status_t&)>(
                                                     [&](const sim_status_t&) { order.push_back(channel::kSimStatus); }));
  bus.subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>([&](const vehicle_state_t&) {
                                   order.push_back(channel::kVehicleState);
                                 }));
  bus.subscribe<sim_status_t>("ZZZ_OTHER", std::function<void(const sim_status_t&)>(
                                               [&](const sim_status_t&) { order.push_back("ZZZ_OTHER"); }));
  bus.defer({channel::kSimStatus}, {channel::kVehicleState});
  vehicle_state_t v{};
  sim_status_t s = status_at(1);
  bus.publish(channel::kVehicleState, v);
  bus.publish("ZZZ_OTHER", s);
  bus.publish(channel::kSimStatus, s);
  bus.handle(0);
  EXPECT_EQ(order, (std::vector<std::string>{channel::kSimStatus})) << "only the immediate channel";
  EXPECT_EQ(bus.flush_deferred(), 2);
  EXPECT_EQ(order, (std::vector<std::string>{channel::kSimStatus, "ZZZ_OTHER", channel::kVehicleState}));
}

TEST(BusOnMemory, LockstepFlushStopsAtTheLimitsAndKeepsTheRestForTheNextStep) {
  // A burst: three on one channel, two handlers on another (each message counted once).
  MemoryTransport t;
  Bus bus(t);
  std::vector<int64_t> a, b, b2;
  bus.subscribe<sim_status_t>("A", collect(&a));
  bus.subscribe<sim_status_t>("B", collect(&b));
  bus.subscribe<sim_status_t>("B", collect(&b2));
  bus.defer({channel::kSimStatus}, {});
  int held = 0;
  bus.on_held([&] { ++held; });
  for (int64_t i = 1; i <= 3; ++i) {
    sim_status_t s = status_at(i);
    bus.publish("A", s);
    bus.publish("B", s);
  }
  bus.handle(0);
  EXPECT_EQ(held, 1) << "once per handle that held something";
  EXPECT_EQ(bus.arrived().at("A"), 3);
  EXPECT_EQ(bus.arrived().at("B"), 3);
  EXPECT_TRUE(bus.reads("A"));
  EXPECT_FALSE(bus.reads("C"));
  bus.flush_deferred({{"A", 2}, {"B", 1}});
  EXPECT_EQ(a, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(b, (std::vector<int64_t>{1}));
  EXPECT_EQ(b2, (std::vector<int64_t>{1}));
  bus.flush_deferred();
  EXPECT_EQ(a, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(b, (std::vector<int64_t>{1, 2, 3}));
  std::vector<std::string> channels;
  std::vector<int64_t> published;
  bus.counted_published(channels, published);
  EXPECT_EQ(channels, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(published, (std::vector<int64_t>{3, 3}));
}

TEST(BusOnMemory, ABusThatEndsLeavesTheSharedTransportUsable) {
  MemoryTransport t;
  Bus stays(t);
  std::vector<int64_t> heard;
  stays.subscribe<sim_status_t>(channel::kSimStatus, collect(&heard));
  {
    Bus goes(t);
    std::vector<int64_t> gone;
    goes.subscribe<sim_status_t>(channel::kSimStatus, collect(&gone));
  }
  sim_status_t s = status_at(3);
  stays.publish(channel::kSimStatus, s);
  stays.handle(0);
  EXPECT_EQ(heard, (std::vector<int64_t>{3}));
}

TEST(BusOnMemory, OwnsItsTransport) {
  Bus bus(std::make_unique<MemoryTransport>(MemoryTransport::Delivery::kSynchronous), 3);
  std::vector<int64_t> heard;
  bus.subscribe<sim_status_t>(channel::kSimStatus, collect(&heard));
  sim_status_t s = status_at(4);
  bus.publish(channel::kSimStatus, s);
  EXPECT_EQ(heard, (std::vector<int64_t>{4}));
}

}  // namespace
}  // namespace detour
