// detour-sim as a process: the clock runs at the requested real-time factor and reports what it
// achieved, SIM_COMMAND pauses, resumes, resets and blows gusts, and without setpoints it holds.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <detour/sim_command_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/runtime.hpp"
#include "test/flight_util.hpp"

namespace detour::test {
namespace {

class SimProcess : public ::testing::Test {
 protected:
  void start(double rtf) {
    sim_ = ChildProcess::spawn({bin_dir() + "/detour-sim", "--config", scenario("world1"), "--run-id", "5", "--set",
                                "sim.real_time_factor=" + std::to_string(rtf), "--set", "camera.width=64", "--set",
                                "camera.height=36"},
                               SpawnOptions{fresh_dir("sim") + ".log"});
    bus_ = std::make_unique<Bus>(kDefaultLcmUrl, 5);
    bus_->subscribe<sim_status_t>("SIM_STATUS", std::function<void(const sim_status_t&)>(
                                                    [this](const sim_status_t& s) { status_ = s, ++statuses_; }));
    bus_->subscribe<vehicle_state_t>("VEHICLE_STATE", std::function<void(const vehicle_state_t&)>(
                                                          [this](const vehicle_state_t& v) { state_ = v; }));
    ASSERT_TRUE(spin(10.0, [&] { return status_.ready; })) << "the sim never got ready";
  }
  template <class Pred>
  bool spin(double seconds, Pred pred) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!pred() && std::chrono::steady_clock::now() < end) bus_->handle(10);
    return pred();
  }
  void spin_for(double seconds) {
    spin(seconds, [] { return false; });
  }
  // Sim seconds per wall second over `wall_s`.
  double measured_rtf(double wall_s) {
    spin_for(0.2);
    int64_t u0 = status_.utime;
    auto t0 = std::chrono::steady_clock::now();
    spin_for(wall_s);
    double dw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return (status_.utime - u0) * 1e-6 / dw;
  }
  void command(int8_t c, double fy = 0, double duration = 0) {
    sim_command_t m{};
    m.command = c;
    m.gust_force[1] = fy;
    m.gust_duration = duration;
    bus_->publish("SIM_COMMAND", m);
  }
  ChildProcess sim_;
  std::unique_ptr<Bus> bus_;
  sim_status_t status_{};
  vehicle_state_t state_{};
  int statuses_ = 0;
};

TEST_F(SimProcess, RunsAtTheRequestedRealTimeFactorAndReportsIt) {
  start(2.0);
  EXPECT_NEAR(measured_rtf(2.0), 2.0, 0.3);
  EXPECT_NEAR(status_.achieved_rtf, 2.0, 0.3);
  EXPECT_DOUBLE_EQ(status_.real_time_factor, 2.0);
}

TEST_F(SimProcess, ClockAtLeast100HzOfSimTime) {
  start(1.0);
  int n0 = statuses_;
  int64_t u0 = status_.utime;
  spin_for(1.0);
  double sim_s = (status_.utime - u0) * 1e-6;
  EXPECT_GE((statuses_ - n0) / sim_s, 99.0);
}

TEST_F(SimProcess, PauseResumeResetAndGust) {
  start(1.0);
  EXPECT_TRUE(status_.holding);  // no setpoint stream yet: holding position
  command(sim_command_t::COMMAND_PAUSE);
  ASSERT_TRUE(spin(2.0, [&] { return status_.paused; }));
  EXPECT_LT(measured_rtf(0.5), 0.05);
  command(sim_command_t::COMMAND_RESUME);
  ASSERT_TRUE(spin(2.0, [&] { return !status_.paused; }));
  EXPECT_GT(measured_rtf(0.5), 0.7);
  command(sim_command_t::COMMAND_GUST, 10.0, 1.0);
  double max_y = 0;
  spin(1.5, [&] {
    max_y = std::max(max_y, state_.position[1]);
    return false;
  });
  EXPECT_GT(max_y, 0.3);
  command(sim_command_t::COMMAND_RESET);
  spin_for(0.3);
  EXPECT_NEAR(state_.position[1], 0.0, 0.05);
}

}  // namespace
}  // namespace detour::test
