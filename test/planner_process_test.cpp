// detour-planner as a process: it plans only while a request is active, every path carries the
// current request's id (never a superseded one), and it asks for a larger map when it finds none.
#include <gtest/gtest.h>

#include <chrono>

#include <detour/map_request_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/grid_msg.hpp"
#include "components/runtime.hpp"
#include "test/flight_util.hpp"

namespace detour::test {
namespace {

class PlannerProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    planner_ = ChildProcess::spawn({bin_dir() + "/detour-planner", "--run-id", "9", "--set", "planner.max_rate_hz=200",
                                    "--set", "planner.max_failures_before_maximize=3"},
                                   SpawnOptions{fresh_dir("planner") + ".log"});
    bus_ = std::make_unique<Bus>(kDefaultLcmUrl, 9);
    bus_->subscribe<path_t>("SAFE_PATH", std::function<void(const path_t&)>([this](const path_t& p) { paths_.push_back(p); }));
    bus_->subscribe<map_request_t>("MAP_REQUEST", std::function<void(const map_request_t&)>(
                                                      [this](const map_request_t& m) { maximize_ += m.maximize_map; }));
  }
  // Advances the sim clock by dt and keeps the planner's inputs fresh.
  void tick(double seconds) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      sim_status_t s{};
      s.utime = (t_us_ += 5000);
      bus_->publish("SIM_STATUS", s);
      vehicle_state_t v{};
      v.utime = t_us_;
      v.position[0] = 1;
      v.position[1] = 10;
      bus_->publish("VEHICLE_STATE", v);
      bus_->handle(5);
    }
  }
  void publish_map(bool wall_across) {
    Grid2D g(0, 0, 0.2, 100, 100, cell::kFree);  // 20 x 20 m
    if (wall_across)
      for (int iy = 0; iy < 100; ++iy)
        for (int ix = 45; ix < 55; ++ix) g.at(ix, iy) = cell::kOccupied;
    else
      for (int iy = 30; iy < 70; ++iy)
        for (int ix = 45; ix < 55; ++ix) g.at(ix, iy) = cell::kOccupied;
    occupancy_grid_t m = to_message(g);
    m.utime = t_us_;
    bus_->publish("LOCAL_MAP", m);
  }
  void request(int64_t id, bool active) {
    plan_request_t r{};
    r.utime = t_us_;
    r.request_id = id;
    r.active = active;
    r.start[0] = 1;
    r.start[1] = 10;
    r.target[0] = 19;
    r.target[1] = 10;
    bus_->publish("PLAN_REQUEST", r);
  }
  ChildProcess planner_;
  std::unique_ptr<Bus> bus_;
  std::vector<path_t> paths_;
  int maximize_ = 0;
  int64_t t_us_ = 0;
};

TEST_F(PlannerProcess, PlansWhileActiveAndNeverForASupersededRequest) {
  tick(1.0);
  publish_map(false);
  tick(0.3);
  EXPECT_TRUE(paths_.empty()) << "planned without a request";
  request(1, true);
  tick(1.0);
  ASSERT_FALSE(paths_.empty());
  for (const auto& p : paths_) {
    EXPECT_EQ(p.request_id, 1);
    EXPECT_EQ(p.status, +path_t::STATUS_EXACT);
  }
  request(2, true);
  tick(0.5);
  // Once a path for request 2 is out, no path for request 1 may follow.
  std::size_t first2 = paths_.size();
  for (std::size_t i = 0; i < paths_.size(); ++i)
    if (paths_[i].request_id == 2) {
      first2 = i;
      break;
    }
  ASSERT_LT(first2, paths_.size());
  for (std::size_t i = first2; i < paths_.size(); ++i) EXPECT_EQ(paths_[i].request_id, 2);
  request(1, true);  // a stale, superseded request arriving late is ignored
  tick(0.5);
  for (std::size_t i = first2; i < paths_.size(); ++i) EXPECT_EQ(paths_[i].request_id, 2);
  request(2, false);
  tick(0.3);
  std::size_t n = paths_.size();
  tick(0.5);
  EXPECT_EQ(paths_.size(), n) << "still planning after the request went inactive";
}

TEST_F(PlannerProcess, AsksForALargerMapWhenThereIsNoPath) {
  tick(1.0);
  publish_map(true);  // a wall across the whole map
  request(1, true);
  tick(1.5);
  ASSERT_FALSE(paths_.empty());
  EXPECT_EQ(paths_.back().status, +path_t::STATUS_NO_SOLUTION);
  EXPECT_GE(maximize_, 1);
}

}  // namespace
}  // namespace detour::test
