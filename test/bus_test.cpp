// The runtime for real: two processes exchange typed messages over udpm inside a private network
// namespace (this binary runs under tools/isolate); bad bytes are counted; SIGTERM stops cleanly.
#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cstdlib>
#include <thread>

#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/lockstep_ack_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/path_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/sim_status_t.hpp>

#include "supervisor/child_process.hpp"
#include "components/runtime.hpp"

namespace detour {
namespace {

std::string bin(const std::string& name) {
  const char* d = std::getenv("DETOUR_BIN_DIR");
  return std::string(d ? d : DETOUR_TEST_BIN_DIR) + "/" + name;
}

// Spins the bus until pred() or the timeout; returns pred().
template <class Pred>
bool spin_until(Bus& bus, double timeout_s, Pred pred) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred() && std::chrono::steady_clock::now() < end) bus.handle(10);
  return pred();
}

class ProbeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    probe_ = ChildProcess::spawn({bin("bus-probe"), "--run-id", "7"});
    bus_ = std::make_unique<Bus>(kDefaultLcmUrl, 7);
    bus_->subscribe<heartbeat_t>("HEARTBEAT", std::function<void(const heartbeat_t&)>([this](const heartbeat_t& h) {
                                   if (h.component == "bus-probe") last_hb_ = h, ++heartbeats_;
                                 }));
    ASSERT_TRUE(spin_until(*bus_, 5.0, [&] { return heartbeats_ > 0 && last_hb_.state == 1; }))
        << "bus-probe never reported ready";
  }
  double counter(const std::string& name) {
    for (int i = 0; i < last_hb_.num_counters; ++i)
      if (last_hb_.counter_names[i] == name) return last_hb_.counter_values[i];
    return -1;
  }
  ChildProcess probe_;
  std::unique_ptr<Bus> bus_;
  heartbeat_t last_hb_{};
  int heartbeats_ = 0;
};

TEST_F(ProbeTest, TwoProcessesExchangeTypedMessages) {
  std::vector<std::string> echoes;
  bus_->subscribe<run_event_t>("PROBE_OUT", std::function<void(const run_event_t&)>(
                                                [&](const run_event_t& m) { echoes.push_back(m.detail); }));
  for (int i = 0; i < 5; ++i) {
    run_event_t m{};
    m.detail = "hello " + std::to_string(i);
    bus_->publish("PROBE_IN", m);
  }
  ASSERT_TRUE(spin_until(*bus_, 3.0, [&] { return echoes.size() == 5; }));
  EXPECT_EQ(echoes[0], "echo:hello 0");
  EXPECT_EQ(echoes[4], "echo:hello 4");
}

TEST_F(ProbeTest, GarbageAndForeignTypesAreCountedNotFatal) {
  const char garbage[] = "\x01\x02 this is not an LCM message";
  bus_->publish_bytes("PROBE_IN", garbage, sizeof garbage);
  bus_->publish_bytes("PROBE_IN", garbage, 3);  // truncated
  path_t foreign{};
  bus_->publish("PROBE_IN", foreign);  // a well-formed message of another type
  // A valid message of another run is ignored too.
  Bus other_run(kDefaultLcmUrl, 99);
  run_event_t m{};
  other_run.publish("PROBE_IN", m);
  ASSERT_TRUE(spin_until(*bus_, 3.0, [&] { return counter("decode_errors") >= 3 && counter("foreign_run") >= 1; }))
      << "decode_errors=" << counter("decode_errors") << " foreign_run=" << counter("foreign_run");
  EXPECT_TRUE(probe_.running());
  // It still answers afterwards.
  bool echoed = false;
  bus_->subscribe<run_event_t>("PROBE_OUT", std::function<void(const run_event_t&)>([&](const run_event_t&) {
                                 echoed = true;
                               }));
  bus_->publish("PROBE_IN", m);
  EXPECT_TRUE(spin_until(*bus_, 3.0, [&] { return echoed; }));
}

TEST_F(ProbeTest, TwoMegabyteMessageArrivesIntact) {
  depth_image_t big{};
  big.width = 1024;
  big.height = 1024;
  big.data_size = 2 * 1024 * 1024;
  big.data.resize(big.data_size);
  for (int i = 0; i < big.data_size; ++i) big.data[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);
  std::optional<depth_image_t> back;
  bus_->subscribe<depth_image_t>("PROBE_BIG_OUT", std::function<void(const depth_image_t&)>(
                                                      [&](const depth_image_t& m) { back = m; }));
  bus_->publish("PROBE_BIG", big);
  ASSERT_TRUE(spin_until(*bus_, 5.0, [&] { return back.has_value(); }));
  EXPECT_EQ(back->data_size, big.data_size);
  EXPECT_TRUE(back->data == big.data);
}

TEST_F(ProbeTest, SigtermStopsCleanlyWithinOneSecond) {
  auto t0 = std::chrono::steady_clock::now();
  probe_.signal(SIGTERM);
  auto st = probe_.wait(1.0);
  ASSERT_TRUE(st.has_value()) << "still running 1 s after SIGTERM";
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(LockstepBus, SideBusIsTheNextPortWithTheSameOptions) {
  EXPECT_EQ(lockstep_url("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"),
            "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=4194304");
  EXPECT_EQ(lockstep_url("udpm://239.255.76.68"), "udpm://239.255.76.68:7668");
  EXPECT_EQ(lockstep_url("memq://"), "");
  EXPECT_EQ(lockstep_url("udpm://239.255.76.67:x"), "");
  EXPECT_TRUE(on_lockstep_bus(channel::kLockstep));
  EXPECT_TRUE(on_lockstep_bus(channel::kSetpoint));
  EXPECT_FALSE(on_lockstep_bus(channel::kVehicleState));
}

// In lockstep the acknowledgements and setpoints reach their readers (exact and ".*" subscriptions)
// and never the main bus, which every process reads.
TEST(LockstepBus, AcknowledgementsAndSetpointsStayOffTheMainBus) {
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  Bus sender(url), reader(url), all(url);
  sender.use_lockstep_bus();
  lcm::LCM main_only(url);
  std::vector<std::string> on_main;
  struct Spy {
    std::vector<std::string>* seen;
    void handleMessage(const lcm::ReceiveBuffer*, const std::string& ch) {
      if (ch != "LCM_SELF_TEST") seen->push_back(ch);  // LCM's own, at start
    }
  } spy{&on_main};
  main_only.subscribe(".*", &Spy::handleMessage, &spy);
  int acks = 0, setpoints = 0, everything = 0;
  reader.subscribe<lockstep_ack_t>(channel::kLockstep, std::function<void(const lockstep_ack_t&)>([&](const lockstep_ack_t&) { ++acks; }));
  reader.subscribe<setpoint_t>(channel::kSetpoint, std::function<void(const setpoint_t&)>([&](const setpoint_t&) { ++setpoints; }));
  all.subscribe_raw(".*", [&](const lcm::ReceiveBuffer*, const std::string& ch) { everything += ch != "LCM_SELF_TEST"; });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  lockstep_ack_t a{};
  a.component = "master";
  setpoint_t sp{};
  sim_status_t st{};
  sender.publish(channel::kSetpoint, sp);
  sender.publish(channel::kLockstep, a);
  sender.publish(channel::kSimStatus, st);
  for (int i = 0; i < 50 && (acks < 1 || setpoints < 1 || everything < 3); ++i) {
    reader.handle(20);
    all.handle(20);
    main_only.handleTimeout(1);
  }
  while (main_only.handleTimeout(50) > 0) {
  }
  EXPECT_EQ(acks, 1);
  EXPECT_EQ(setpoints, 1);
  EXPECT_EQ(everything, 3);
  EXPECT_EQ(on_main, std::vector<std::string>{channel::kSimStatus});
}

TEST(ProcessMain, ConfigErrorIsOneLineAndNonZero) {
  std::string log = std::string(::testing::TempDir()) + "probe_err.log";
  std::remove(log.c_str());
  ChildProcess p = ChildProcess::spawn({bin("bus-probe"), "--set", "probe.tick_hz=-1"}, SpawnOptions{log});
  auto st = p.wait(5.0);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 2);
  std::ifstream in(log);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("probe.tick_hz"), std::string::npos) << all;
  EXPECT_NE(all.find("[0.1, 1000]"), std::string::npos) << all;
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1) << all;
}

TEST(ProcessMain, UnknownArgumentAndMissingConfig) {
  ChildProcess p = ChildProcess::spawn({bin("bus-probe"), "--bogus"}, SpawnOptions{"/dev/null"});
  auto st = p.wait(5.0);
  ASSERT_TRUE(st && st->exited);
  EXPECT_NE(st->code, 0);
  ChildProcess q = ChildProcess::spawn({bin("bus-probe"), "--config", "/nope.yaml"}, SpawnOptions{"/dev/null"});
  st = q.wait(5.0);
  ASSERT_TRUE(st && st->exited);
  EXPECT_EQ(st->code, 2);
}

}  // namespace
}  // namespace detour
