// Fault injection. Unit: the `faults` section, the schedule, the per-run figures, the suite table, the
// bus's drop and delay, a restarted master resuming. Flights (a representative subset of tools/faults):
// a frozen planner, a killed master, lost and late messages with a gust, a foreign run's setpoints,
// a SIGKILLed supervisor whose sweep is resumed.
#include <signal.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <detour/heartbeat_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/bus.hpp"
#include "components/runtime.hpp"
#include "planner/master.hpp"
#include "supervisor/faults.hpp"
#include "test/flight_util.hpp"

namespace fs = std::filesystem;

namespace detour::test {
namespace {

using faults::FaultAction;
using faults::FaultEvent;
using faults::FaultOptions;
using faults::FaultSchedule;
using faults::FaultStats;

FaultOptions load_faults(const std::string& yaml) {
  return config::load<FaultOptions>(config::Document::from_string(yaml), "faults");
}

TEST(FaultOptions, DefaultsAreValidAndAFullSectionLoads) {
  FaultOptions d;
  EXPECT_NO_THROW(config::validate(d));
  FaultEvent e;
  e.at_s = 3;
  EXPECT_NO_THROW(config::validate(e));
  FaultOptions f = load_faults(R"(faults:
  events:
    - {action: freeze, component: planner, when_mode: avoiding, after_s: 0.5, duration_s: 3}
    - {action: gust, at_s: 10, duration_s: 1, force_n: [0, 8, 0]}
  drop:
    - {component: master, channel: LOCAL_MAP, fraction: 0.3, from_s: 5, until_s: 20}
  delay:
    - {component: master, channel: SAFE_PATH, delay_s: 0.1}
)");
  ASSERT_EQ(f.events.size(), 2u);
  EXPECT_EQ(f.events[0].action, "freeze");
  EXPECT_EQ(f.events[0].when_mode, "avoiding");
  EXPECT_EQ(f.events[1].force_n[1], 8.0);
  ASSERT_EQ(f.drop.size(), 1u);
  EXPECT_EQ(f.drop[0].channel, "LOCAL_MAP");
  EXPECT_EQ(f.delay[0].delay_s, 0.1);
}

TEST(FaultOptions, BadEntriesAreErrorsNamingTheKey) {
  auto error_of = [](const std::string& yaml) {
    try {
      load_faults(yaml);
    } catch (const config::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("faults:\n  events: [{action: explode, at_s: 1}]\n").find("action"), std::string::npos);
  EXPECT_NE(error_of("faults:\n  events: [{action: kill, component: planner}]\n").find("exactly one of at_s or when_mode"),
            std::string::npos);
  EXPECT_NE(error_of("faults:\n  events: [{action: gust, at_s: 1}]\n").find("force_n"), std::string::npos);
  EXPECT_NE(error_of("faults:\n  drop: [{component: master, channel: X}]\n").find("fraction > 0"), std::string::npos);
  EXPECT_NE(error_of("faults:\n  drop: [{component: master, channel: X, fraction: 2}]\n").find("fraction"),
            std::string::npos);
}

TEST(FaultSchedule, FiresOnSimTimeOnceAndEndsAFreezeOnWallTime) {
  FaultEvent e;
  e.action = "freeze";
  e.at_s = 5.0;
  e.duration_s = 2.0;
  FaultSchedule s({e});
  EXPECT_TRUE(s.due(4.9, 100.0).empty());
  auto a = s.due(5.0, 100.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kStop);
  EXPECT_EQ(a[0].component, "planner");
  EXPECT_TRUE(s.due(50.0, 101.9).empty());  // sim time does not end it: a frozen sim stops the clock
  EXPECT_FALSE(s.finished());
  a = s.due(50.0, 102.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kContinue);
  EXPECT_TRUE(s.finished());
  EXPECT_TRUE(s.due(60.0, 200.0).empty());
}

TEST(FaultSchedule, FiresOnTheNthEntryIntoAModePlusADelay) {
  FaultEvent e;
  e.action = "kill";
  e.component = "master";
  e.when_mode = "avoiding";
  e.occurrence = 2;
  e.after_s = 0.5;
  FaultSchedule s({e});
  const int avoiding = faults::mode_index("avoiding"), mission = faults::mode_index("mission");
  EXPECT_EQ(avoiding, static_cast<int>(Mode::kAvoiding));
  s.on_master_mode(mission, 1.0);
  s.on_master_mode(avoiding, 2.0);
  s.on_master_mode(avoiding, 2.1);  // a repeat, not an entry
  EXPECT_TRUE(s.due(10.0, 10.0).empty());
  s.on_master_mode(mission, 11.0);
  s.on_master_mode(avoiding, 12.0);
  EXPECT_TRUE(s.due(12.4, 12.4).empty());
  auto a = s.due(12.5, 12.5);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kKill);
  EXPECT_EQ(a[0].component, "master");
  EXPECT_TRUE(s.finished());
}

TEST(FaultStats, DetectionRecoveryAndTimeHeld) {
  FaultStats st;
  st.sample(0.0, 0.0, false, false);
  st.detected(0.5);  // before any injection: not a detection of it
  st.injected(10.0);
  st.sample(10.0, 10.0, false, false);
  st.sample(10.5, 10.5, false, true);  // holding from here
  st.detected(10.8);
  st.sample(10.8, 10.8, true, true);
  st.sample(12.0, 12.0, true, true);
  st.sample(13.0, 13.0, false, false);  // healthy again
  st.sample(14.0, 14.0, false, false);
  ASSERT_TRUE(st.detection_s());
  EXPECT_NEAR(*st.detection_s(), 0.8, 1e-9);
  ASSERT_TRUE(st.recovery_s());
  EXPECT_NEAR(*st.recovery_s(), 3.0, 1e-9);
  EXPECT_NEAR(st.held_s(), 2.5, 1e-9);
  FaultStats never;
  never.injected(1.0);
  never.sample(2.0, 2.0, true, true);
  EXPECT_FALSE(never.recovery_s());
  EXPECT_TRUE(never.degraded_at_end());
  FaultStats clean;
  clean.injected(1.0);
  clean.sample(2.0, 2.0, false, false);
  EXPECT_EQ(clean.recovery_s(), 0.0);
}

TEST(FaultTable, OneRowPerFaultWithCountsAndFigures) {
  std::vector<faults::FaultRun> runs(3);
  runs[0] = {"kill_planner", "world1", 1, "completed", true, false, 0.01, 2.0, 1.0};
  runs[1] = {"kill_planner", "world2", 1, "collided", false, true, 0.03, std::nullopt, 3.0};
  runs[2] = {"gust", "world1", 1, "completed", true, false, std::nullopt, 0.0, 0.0};
  auto rows = faults::summarize(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].fault, "kill_planner");
  EXPECT_EQ(rows[0].runs, 2);
  EXPECT_EQ(rows[0].completed, 1);
  EXPECT_EQ(rows[0].collisions, 1);
  EXPECT_NEAR(*rows[0].detection_mean, 0.02, 1e-9);
  EXPECT_NEAR(*rows[0].detection_max, 0.03, 1e-9);
  EXPECT_NEAR(*rows[0].recovery_mean, 2.0, 1e-9);
  EXPECT_NEAR(rows[0].held_mean, 2.0, 1e-9);
  EXPECT_FALSE(rows[1].detection_mean);
  const std::string md = faults::faults_markdown(rows, "t");
  EXPECT_NE(md.find("| kill_planner | 2 | 1 (50 %) | 1 | 0.02 / 0.03 | 2.00 / 2.00 | 2.00 / 3.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| gust | 1 | 1 (100 %) | 0 | – |"), std::string::npos) << md;
  const std::string csv = faults::faults_csv(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "fault,runs,completed,collisions,detection_mean_s,detection_max_s,recovery_mean_s,recovery_max_s,held_mean_s,"
            "held_max_s");
  EXPECT_NE(csv.find("gust,1,1,0,,,0.000,0.000,0.000,0.000"), std::string::npos) << csv;
}

// ---- the bus: drop and delay ------------------------------------------------------------------

struct Echo {
  Bus bus{"memq://"};
  std::vector<std::pair<int64_t, std::chrono::steady_clock::time_point>> got;
  Echo() {
    bus.subscribe<run_event_t>("X", std::function<void(const run_event_t&)>([this](const run_event_t& m) {
      got.push_back({m.utime, std::chrono::steady_clock::now()});
    }));
  }
  void send(int64_t i) {
    run_event_t e{};
    e.utime = i;
    bus.publish("X", e);
  }
  void pump(double s) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    while (std::chrono::steady_clock::now() < end) bus.handle(5);
  }
};

TEST(BusFaults, DropsTheRequestedFractionAndCountsIt) {
  Echo e;
  e.bus.set_drop_fraction("X", 0.3, 7);
  for (int i = 0; i < 1000; ++i) {
    e.send(i);
    e.bus.handle(0);
  }
  e.pump(0.05);
  const auto& st = e.bus.stats().at("X");
  EXPECT_EQ(st.dropped + st.received, 1000);
  EXPECT_NEAR(st.dropped, 300, 60);
}

TEST(BusFaults, DelaysMessagesInOrderThenStops) {
  Echo e;
  e.bus.set_delay("X", 0.2);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 5; ++i) e.send(i);
  e.pump(0.1);
  EXPECT_TRUE(e.got.empty()) << "handed over before the delay";
  e.pump(0.25);
  ASSERT_EQ(e.got.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(e.got[i].first, i);
    EXPECT_GE(std::chrono::duration<double>(e.got[i].second - t0).count(), 0.2);
  }
  EXPECT_EQ(e.bus.stats().at("X").delayed, 5);
  e.bus.set_delay("X", 0.0);
  e.send(9);
  e.pump(0.02);
  ASSERT_EQ(e.got.size(), 6u);
  EXPECT_EQ(e.got.back().first, 9);
}

// ---- a restarted master resumes --------------------------------------------------------------

void block(Grid2D& g, double x, double y) {  // a pillar of radius 2 m
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (std::hypot(g.center_x(ix) - x, g.center_y(iy) - y) < 2.0) g.at(ix, iy) = 100;
}

TEST(MasterResume, SkipsWaypointsAndPhotosBehindTheDroneAndUsesHigherRequestIds) {
  Mission mission;
  mission.waypoints = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(50, 0, 5)};
  for (int i = 0; i <= 10; ++i) mission.photos.push_back(Eigen::Vector3d(5.0 * i, 0, 5));
  mission.cruise_speed = 4.0;
  MasterOptions o;
  Master m(o, mission);
  m.set_first_request_id(25001);
  m.resume(20.0);
  VehicleIn v;
  v.t = 20.0;
  v.position = Eigen::Vector3d(21.5, 0.4, 5.0);
  v.velocity = Eigen::Vector3d(0, 0, 0);
  m.on_vehicle(v);
  Grid2D g(-10, -20, 0.5, 160, 80, 0);  // free everywhere
  m.on_local_map(g, 20.0);
  auto out = m.step(20.0);
  ASSERT_TRUE(out.setpoint);
  EXPECT_EQ(m.mode(), Mode::kMission);
  EXPECT_NE(m.history().front().reason.find("resumed"), std::string::npos);
  // No lead-in, and flying on: the setpoint is ahead of the drone, never back at the start.
  EXPECT_GE(m.incremental_waypoints().front().s, 0.0);
  EXPECT_GT(out.setpoint->position.x(), 21.5);
  for (int i = 0; i <= 4; ++i) EXPECT_EQ(m.photos()[i].state, PhotoRecord::State::kSkipped) << i;
  for (int i = 5; i <= 10; ++i) EXPECT_EQ(m.photos()[i].state, PhotoRecord::State::kPending) << i;
  EXPECT_GE(out.status.waypoint_index, 7);  // 21 m / 3 m
  // An obstacle ahead: the plan request id is above the first id given.
  block(g, 25, 0);
  m.on_local_map(g, 20.05);
  v.t = 20.05;
  m.on_vehicle(v);
  out = m.step(20.05);
  ASSERT_FALSE(out.plan_requests.empty());
  EXPECT_GE(out.plan_requests.front().request_id, 25001);
}

TEST(MasterPlannerSilence, HoldsAndSaysWhyThenResumesWhenPathsFlowAgain) {
  Mission mission;
  mission.waypoints = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(50, 0, 5)};
  mission.cruise_speed = 4.0;
  MasterOptions o;
  Master m(o, mission);
  m.start(0.0);
  Grid2D g(-10, -20, 0.5, 160, 80, 0);
  block(g, 6, 0);
  VehicleIn v;
  v.position = Eigen::Vector3d(0, 0, 5);
  int64_t request = 0;
  for (double t = 0.0; t < 2.0; t += 0.05) {
    v.t = t;
    m.on_vehicle(v);
    m.on_local_map(g, t);
    auto out = m.step(t);
    for (const auto& r : out.plan_requests)
      if (r.active) request = r.request_id;
  }
  ASSERT_GT(request, 0);
  EXPECT_EQ(m.mode(), Mode::kHolding);
  EXPECT_NE(m.reason().find("planner silent"), std::string::npos) << m.reason();
  // The planner is back: a path arrives, the master flies it.
  PathMsg p;
  p.request_id = request;
  p.plan_id = 1;
  p.points = {Eigen::Vector2d(0, 0), Eigen::Vector2d(6, 4), Eigen::Vector2d(12, 0)};
  m.on_path(p);
  v.t = 2.0;
  m.on_vehicle(v);
  m.on_local_map(g, 2.0);
  m.step(2.0);
  EXPECT_EQ(m.mode(), Mode::kAvoiding) << m.reason();
}

}  // namespace
}  // namespace detour::test
