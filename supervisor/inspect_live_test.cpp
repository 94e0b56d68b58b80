// Live mode of detour-inspect on a real bus (runs inside tools/isolate): the library's listen()
// and the executable's --live both count exactly what another bus published.
#include <detour/heartbeat_t.hpp>
#include <detour/vehicle_state_t.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "components/bus.hpp"
#include "supervisor/inspect.hpp"
#include "supervisor/inspect_test_util.hpp"

namespace detour::inspect {
namespace {

using namespace std::chrono_literals;

// Publishes 20 vehicle states, 5 heartbeats and 3 messages of an unknown type after a delay
// that lets the listener subscribe first.
void publish_some(std::chrono::milliseconds delay) {
  Bus bus;
  std::this_thread::sleep_for(delay);
  for (int i = 0; i < 20; ++i) {
    vehicle_state_t v{};
    v.utime = 10'000 * i;
    bus.publish("VEHICLE_STATE", v);
    std::this_thread::sleep_for(5ms);
  }
  for (int i = 0; i < 5; ++i) {
    heartbeat_t h{};
    h.component = "test";
    bus.publish("HEARTBEAT", h);
  }
  std::vector<uint8_t> foreign(40, 0x11);
  for (int i = 0; i < 3; ++i) bus.publish_bytes("FOREIGN", foreign.data(), static_cast<int>(foreign.size()));
}

TEST(InspectLive, ListenCountsEveryChannel) {
  ASSERT_TRUE(in_isolated_network()) << "run through tools/isolate";
  Bus bus;
  std::thread publisher(publish_some, 200ms);
  Traffic t = listen(bus, 1.5, TimeBase::kReceive);
  publisher.join();
  auto rows = t.rows();
  ASSERT_EQ(rows.size(), 3u) << format_table(rows);
  EXPECT_EQ(rows[0].channel, "FOREIGN");
  EXPECT_EQ(rows[0].count, 3);
  EXPECT_EQ(rows[0].undecodable, 3);
  EXPECT_EQ(rows[1].channel, "HEARTBEAT");
  EXPECT_EQ(rows[1].count, 5);
  EXPECT_EQ(rows[2].channel, "VEHICLE_STATE");
  EXPECT_EQ(rows[2].type, "vehicle_state_t");
  EXPECT_EQ(rows[2].count, 20);
  EXPECT_EQ(rows[2].undecodable, 0);
  EXPECT_GT(rows[2].hz, 0.0);

  // The same traffic on sim time: utime steps of 10 ms are exactly 100 Hz, whatever the wall clock did.
  Bus bus2;
  std::thread again(publish_some, 200ms);
  Traffic sim = listen(bus2, 1.5, TimeBase::kSim);
  again.join();
  EXPECT_NEAR(sim.rows().at(2).hz, 100.0, 1e-9);
}

TEST(InspectLive, StopFlagEndsListeningEarly) {
  Bus bus;
  std::atomic<bool> stop{true};
  auto start = std::chrono::steady_clock::now();
  listen(bus, 30, TimeBase::kReceive, &stop);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

TEST(InspectLive, ExecutablePrintsTheLiveTable) {
  testing::RunResult r;
  std::thread tool([&] { r = testing::run(std::string(DETOUR_INSPECT_EXE) + " --live --seconds 2"); });
  publish_some(700ms);  // the tool needs a moment to start and subscribe
  tool.join();
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("live udpm://", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("| VEHICLE_STATE | vehicle_state_t |    20 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| FOREIGN       | ?               |     3 |"), std::string::npos) << r.out;

  r = testing::run(std::string(DETOUR_INSPECT_EXE) + " --live --seconds 1 --lcm-url bogus://nowhere");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

}  // namespace
}  // namespace detour::inspect
