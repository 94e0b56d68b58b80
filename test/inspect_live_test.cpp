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

// Publishes 20 vehicle states, 5 heartbeats and 3 messages of an unknown type.
void publish_some() {
  Bus bus;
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

// listen() on its own bus while another thread publishes, starting once the subscription exists.
Traffic listen_to_publisher(TimeBase base) {
  Bus bus;
  std::thread publisher;
  Traffic t = listen(bus, 2.0, base, nullptr, [&] { publisher = std::thread(publish_some); });
  publisher.join();
  return t;
}

TEST(InspectLive, ListenCountsEveryChannel) {
  ASSERT_TRUE(in_isolated_network()) << "run through tools/isolate";
  auto rows = listen_to_publisher(TimeBase::kReceive).rows();
  ASSERT_EQ(rows.size(), 3u) << format_table(rows);
  EXPECT_EQ(rows[0].channel, "FOREIGN");
  EXPECT_EQ(rows[0].type, "?");
  EXPECT_EQ(rows[0].count, 3);
  EXPECT_EQ(rows[0].undecodable, 3);
  EXPECT_EQ(rows[1].channel, "HEARTBEAT");
  EXPECT_EQ(rows[1].count, 5);
  EXPECT_EQ(rows[2].channel, "VEHICLE_STATE");
  EXPECT_EQ(rows[2].type, "vehicle_state_t");
  EXPECT_EQ(rows[2].count, 20);
  EXPECT_EQ(rows[2].undecodable, 0);
  EXPECT_GT(rows[2].hz, 0.0);

  // On sim time the utime steps of 10 ms are exactly 100 Hz, whatever the wall clock did.
  EXPECT_NEAR(listen_to_publisher(TimeBase::kSim).rows().at(2).hz, 100.0, 1e-9);
}

TEST(InspectLive, StopFlagEndsListeningEarly) {
  Bus bus;
  std::atomic<bool> stop{true};
  auto start = std::chrono::steady_clock::now();
  listen(bus, 30, TimeBase::kReceive, &stop);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

TEST(InspectLive, ExecutablePrintsTheLiveTable) {
  FILE* p = ::popen((std::string(DETOUR_INSPECT_EXE) + " --live --seconds 2 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[512] = "";
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);  // the tool says when it has subscribed
  EXPECT_EQ(std::string(line).rfind("detour-inspect: listening on udpm://", 0), 0u) << line;
  publish_some();
  std::string out;
  while (std::fgets(line, sizeof line, p)) out += line;
  int status = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_EQ(out.rfind("live udpm://", 0), 0u) << out;
  EXPECT_NE(out.find("| VEHICLE_STATE | vehicle_state_t |    20 |"), std::string::npos) << out;
  EXPECT_NE(out.find("| FOREIGN       | ?               |     3 |"), std::string::npos) << out;

  auto r = testing::run(std::string(DETOUR_INSPECT_EXE) + " --live --seconds 1 --lcm-url bogus://nowhere");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(r.out, "detour-inspect: cannot start LCM on 'bogus://nowhere' (Error: LCM provider \"bogus\" not found)\n");
}

}  // namespace
}  // namespace detour::inspect
