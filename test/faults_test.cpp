// Fault injection. Unit: the `faults` section, the schedule, the per-run figures, the suite table, the
// bus's drop and delay, a restarted master resuming. Flights (a representative subset of tools/faults):
// a frozen planner, a killed master, lost and late messages with a gust, a foreign run's setpoints,
// a SIGKILLed supervisor whose sweep is resumed.
#include <signal.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <detour/heartbeat_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/bus.hpp"
#include "components/grid_msg.hpp"
#include "components/runtime.hpp"
#include "planner/master/master.hpp"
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

Mission line_50m() {
  Mission mission;
  mission.waypoints = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(50, 0, 5)};
  mission.cruise_speed = 4.0;
  return mission;
}

TEST(MasterPlannerSilence, HoldsAndSaysWhyThenResumesWhenPathsFlowAgain) {
  Master m(MasterOptions{}, line_50m());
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

TEST(MasterMapperRestart, HoldsUntilAMapPublishedAfterTheRestartArrivesAndSaysWhy) {
  Master m(MasterOptions{}, line_50m());
  m.start(0.0);
  const Grid2D g(-10, -20, 0.5, 160, 80, 0);
  VehicleIn v;
  v.position = Eigen::Vector3d(0, 0, 5);
  auto tick = [&](double t, std::optional<double> map_published) {
    v.t = t;
    m.on_vehicle(v);
    if (map_published) m.on_local_map(g, t, *map_published);
    return m.step(t);
  };
  for (double t = 0.0; t < 1.0; t += 0.05) tick(t, t);
  EXPECT_EQ(m.mode(), Mode::kMission);
  m.on_mapper_restarted(1.0);
  // The predecessor's last maps (published before the restart, delivered after it) do not end the hold.
  tick(1.05, 0.99);
  EXPECT_EQ(m.mode(), Mode::kHolding);
  EXPECT_EQ(m.reason(), "mapper restarted: waiting for its recovered map");
  for (double t = 1.1; t < 3.0; t += 0.05) tick(t, std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kHolding);
  EXPECT_TRUE(m.awaiting_recovered_map());
  // The successor's first map: flying on.
  tick(3.0, 3.0);
  EXPECT_FALSE(m.awaiting_recovered_map());
  EXPECT_EQ(m.mode(), Mode::kMission) << m.reason();
}

// ---- flights ----------------------------------------------------------------------------------

double counter(const heartbeat_t& h, const std::string& name) {
  for (int i = 0; i < h.num_counters; ++i)
    if (h.counter_names[i] == name) return h.counter_values[i];
  return 0.0;
}

// The largest value of a heartbeat counter of one component over the flight.
double max_counter(const FlightLog& f, const std::string& component, const std::string& name) {
  double v = 0.0;
  for (const auto& h : f.heartbeats)
    if (h.component == component) v = std::max(v, counter(h, name));
  return v;
}

struct Event {
  std::string kind, component, detail;
  double wall_s = 0.0;
};
std::vector<Event> events_of(const YAML::Node& man) {
  std::vector<Event> out;
  for (const auto& e : man["events"])
    out.push_back({e["kind"].as<std::string>(), e["component"].as<std::string>(), e["detail"].as<std::string>(),
                   e["wall_s"].as<double>()});
  return out;
}

// World 1's first 24 m, past the first pillar (x = 17.5) with one detour: the faults are injected in it, and
// the rest of world 1 (40 s more in real time, these flights run alone) adds nothing to what is tested.
const std::string kPastThePillar = "mission.waypoints=[[0, 0, 5], [24, 0, 5]]";

// Flies `scenario` with a fault section (flow YAML); returns the run folder after it ended.
std::string fly(const std::string& name, const std::string& scenario_name, const std::string& faults,
                std::vector<std::string> sets = {}) {
  const std::string out = fresh_dir(name);
  sets.push_back("supervisor.record_depth_images=false");
  sets.push_back("supervisor.plots=false");
  // The flights test detection and recovery; re-flying missed photos (off by default, but a user's
  // config may turn it on) would only make each flight ~2.5x longer (world 1: 112 s instead of 40 s).
  sets.push_back("master.refly_missed=false");
  if (!faults.empty()) sets.push_back("faults=" + faults);
  ChildProcess run = start_run(scenario(scenario_name), out, sets);
  auto st = run.wait(400.0);
  EXPECT_TRUE(st.has_value()) << "supervisor still running after 400 s\n" << read_file(out + ".log");
  EXPECT_TRUE(st && st->exited && st->code == 0) << read_file(out + ".log");
  return out;
}

void expect_completed_without_collision(const std::string& out) {
  YAML::Node m = read_json(out + "/metrics.json");
  EXPECT_TRUE(m["completed"].as<bool>()) << read_file(out + ".log");
  EXPECT_FALSE(m["collided"].as<bool>()) << read_file(out + ".log");
  EXPECT_EQ(read_json(out + "/manifest.json")["outcome"].as<std::string>(), "completed");
}

// Detected within 1 s (plus the supervisor's 10 ms poll), then respawned; returns the injection event.
Event expect_detected_and_respawned(const YAML::Node& man, const std::string& component) {
  std::optional<Event> inject, fault, respawn;
  for (const auto& e : events_of(man)) {
    if (e.component != component) continue;
    if (e.kind == "inject" && !inject) inject = e;
    if (e.kind == "fault" && inject && !fault) fault = e;
    if (e.kind == "respawn" && fault && !respawn) respawn = e;
  }
  EXPECT_TRUE(inject && fault && respawn) << "inject, fault and respawn events of " << component;
  if (!(inject && fault && respawn)) return {};
  EXPECT_LE(fault->wall_s - inject->wall_s, 1.05) << "detection took too long";
  EXPECT_GE(respawn->wall_s - fault->wall_s, 0.45) << "respawn before the backoff";
  EXPECT_NEAR(man["faults"]["detection_s"].as<double>(), fault->wall_s - inject->wall_s, 0.01);
  EXPECT_FALSE(man["faults"]["recovery_s"].IsNull());
  EXPECT_EQ(man["faults"]["respawns"][component].as<int>(), 1);
  return *inject;
}

TEST(FaultFlight, FrozenPlannerIsKilledAndRespawnedWhileTheMasterHoldsAndSaysWhy) {
  const std::string out = fly("freeze-planner", "short",
                              "{events: [{action: freeze, component: planner, when_mode: avoiding, after_s: 0.3, "
                              "duration_s: 3}]}",
                              {kPastThePillar});
  expect_completed_without_collision(out);
  YAML::Node man = read_json(out + "/manifest.json");
  const Event inject = expect_detected_and_respawned(man, "planner");
  // The frozen process was SIGKILLed, never continued: it is gone and no SIGCONT was sent.
  const pid_t frozen = std::stoi(inject.detail.substr(inject.detail.find("pid ") + 4));
  EXPECT_EQ(::kill(frozen, 0), -1);
  for (const auto& e : events_of(man)) EXPECT_NE(e.kind, "continue") << e.detail;
  const FlightLog f = read_flight_log(out);
  bool held = false;
  for (const auto& s : f.status)
    held = held || (s.mode == master_status_t::MODE_HOLDING && s.reason.find("planner silent") != std::string::npos);
  EXPECT_TRUE(held) << "the master never held for the silent planner";
  EXPECT_GT(man["faults"]["held_s"].as<double>(), 0.0);
}

TEST(FaultFlight, KilledMasterLetsTheSimHoldAndItsSuccessorResumesWhereTheDroneIs) {
  const std::string out =
      fly("kill-master", "short", "{events: [{action: kill, component: master, when_mode: avoiding, after_s: 0.3}]}",
          {kPastThePillar});
  expect_completed_without_collision(out);
  YAML::Node man = read_json(out + "/manifest.json");
  expect_detected_and_respawned(man, "master");
  const FlightLog f = read_flight_log(out);
  // The kill: the last status of the first master. After it the simulator holds (stale setpoints).
  int64_t kill_utime = 0;
  int32_t first_pid = 0;
  for (const auto& h : f.heartbeats)
    if (h.component == "master" && !first_pid) first_pid = h.pid;
  for (const auto& h : f.heartbeats)
    if (h.component == "master" && h.pid == first_pid) kill_utime = std::max(kill_utime, h.utime);
  ASSERT_GT(kill_utime, 0);
  bool sim_held = false;
  for (const auto& s : f.sim) sim_held = sim_held || (s.utime > kill_utime && s.holding);
  EXPECT_TRUE(sim_held) << "the simulator did not hold on stale setpoints";
  // The successor resumed (no lead-in back to the first waypoint): the drone never went back.
  double x_kill = 0.0, x_min_after = 1e9;
  for (const auto& v : f.states) {
    if (v.utime <= kill_utime) x_kill = v.position[0];
    else x_min_after = std::min(x_min_after, v.position[0]);
  }
  EXPECT_GT(x_kill, 5.0);
  EXPECT_GT(x_min_after, x_kill - 1.5) << "the restarted master flew back toward the start";
  bool resumed = false;
  for (const auto& h : f.heartbeats) resumed = resumed || (h.component == "master" && h.pid != first_pid && counter(h, "resumed") == 1);
  EXPECT_TRUE(resumed);
}

TEST(FaultFlight, LostAndLateMessagesAndAGustStillCompleteWithoutCollision) {
  const std::string out = fly("lossy", "world1",
                              "{drop: [{component: master, channel: LOCAL_MAP, fraction: 0.3}, "
                              "{component: master, channel: VEHICLE_STATE, fraction: 0.3}, "
                              "{component: sim, channel: SETPOINT, fraction: 0.3}], "
                              "delay: [{component: master, channel: SAFE_PATH, delay_s: 0.2}], "
                              "events: [{action: gust, when_mode: mission, occurrence: 1, after_s: 1.0, duration_s: 1.5, "
                              "force_n: [0, 12, 0]}]}",
                              {kPastThePillar});
  expect_completed_without_collision(out);
  const FlightLog f = read_flight_log(out);
  EXPECT_GT(max_counter(f, "master", "drop.LOCAL_MAP"), 50);
  EXPECT_GT(max_counter(f, "master", "drop.VEHICLE_STATE"), 200);
  EXPECT_GT(max_counter(f, "sim", "drop.SETPOINT"), 50);
  EXPECT_GT(max_counter(f, "master", "delay.SAFE_PATH"), 10);
  YAML::Node man = read_json(out + "/manifest.json");
  EXPECT_GT(man["messages"]["LOCAL_MAP"]["dropped_on_purpose"]["master"].as<int>(), 50);
  bool gust = false;
  for (const auto& e : events_of(man)) gust = gust || (e.kind == "inject" && e.detail.find("gust") == 0);
  EXPECT_TRUE(gust);
  bool pushed = false;
  for (const auto& s : f.sim) pushed = pushed || std::abs(s.wind_force[1]) > 11.0;
  EXPECT_TRUE(pushed) << "the gust never blew";
}

// A mapper whose every frame blocks its loop for 1.5 s (longer than the 1 s heartbeat timeout): its
// heartbeats still come on time from their own thread and its progress moves, so it is slow, not
// dead. (Before the heartbeat thread, the first frame made it silent and the supervisor killed it.)
TEST(FaultFlight, AMapperSlowedByABacklogIsNotKilled) {
  const std::string out = fresh_dir("slow-mapper");
  // No mission worth completing at one map per 1.5 s: 8 s of sim time, then the run times out.
  ChildProcess run = start_run(scenario("short"), out,
                               {"mapper.debug_delay_ms=1500", "supervisor.timeout_s=8", "supervisor.record_depth_images=false",
                                "supervisor.plots=false"});
  auto st = run.wait(120.0);
  ASSERT_TRUE(st.has_value()) << read_file(out + ".log");
  YAML::Node man = read_json(out + "/manifest.json");
  EXPECT_EQ(man["outcome"].as<std::string>(), "timed_out") << read_file(out + ".log");
  for (const auto& e : events_of(man)) EXPECT_NE(e.kind, "fault") << e.component << ": " << e.detail;
  EXPECT_EQ(man["faults"]["respawns"]["mapper"].as<int>(), 0);
  const FlightLog f = read_flight_log(out);
  double last = -1.0, gap = 0.0, loop_age = 0.0, progress = 0.0, superseded = 0.0;
  int32_t pid = 0;
  for (const auto& h : f.heartbeats) {
    if (h.component != "mapper") continue;
    if (!pid) pid = h.pid;
    EXPECT_EQ(h.pid, pid) << "a second mapper";
    const double t = h.wall_utime * 1e-6;
    if (last > 0 && counter(h, "progress") > 0) gap = std::max(gap, t - last);
    last = t;
    loop_age = std::max(loop_age, counter(h, "loop_age_s"));
    progress = std::max(progress, counter(h, "progress"));
    superseded = std::max(superseded, counter(h, "frames_superseded"));
  }
  EXPECT_GT(loop_age, 1.2) << "the loop was never blocked longer than the heartbeat timeout";
  EXPECT_LT(gap, 0.6) << "heartbeats were late while the loop was blocked";
  EXPECT_GE(progress, 5.0);
  EXPECT_GT(superseded, 50.0) << "the newest frame is integrated, the ones it replaced are not queued";
}

// The supervisor hands a respawned mapper its predecessor's last PROJECTED_MAP; the master holds
// from the mapper's death until the successor's first LOCAL_MAP, which already has the obstacles.
TEST(FaultFlight, AKilledMappersSuccessorHasTheMapBackBeforeTheMasterFliesOn) {
  // 24 m: past the first pillar, with a detour.
  const std::string out =
      fly("kill-mapper", "short", "{events: [{action: kill, component: mapper, when_mode: avoiding, after_s: 0.3}]}",
          {kPastThePillar});
  expect_completed_without_collision(out);
  YAML::Node man = read_json(out + "/manifest.json");
  expect_detected_and_respawned(man, "mapper");
  bool restore = false;
  for (const auto& e : events_of(man)) restore = restore || (e.kind == "restore" && e.component == "mapper");
  EXPECT_TRUE(restore);
  // In log order: the predecessor's last PROJECTED_MAP, the respawn, the successor's restored map,
  // the master's statuses until the successor's first LOCAL_MAP.
  lcm::LogFile log(out + "/bus.lcmlog", "r");
  ASSERT_TRUE(log.good());
  std::optional<occupancy_grid_t> before, restored, first_local;
  bool respawned = false, flew_blind = false, held_for_it = false;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == "RUN_EVENT") {
      run_event_t e;
      if (e.decode(ev->data, 0, ev->datalen) == ev->datalen && e.component == "mapper" && e.detail == "respawned")
        respawned = true;
    } else if (ev->channel == "PROJECTED_MAP") {
      occupancy_grid_t g;
      if (g.decode(ev->data, 0, ev->datalen) != ev->datalen) continue;
      if (!respawned) before = g;
      else if (!restored) restored = g;
    } else if (ev->channel == "LOCAL_MAP" && respawned && !first_local) {
      occupancy_grid_t g;
      if (g.decode(ev->data, 0, ev->datalen) == ev->datalen) first_local = g;
    } else if (ev->channel == "MASTER_STATUS" && respawned && !first_local) {
      master_status_t s;
      if (s.decode(ev->data, 0, ev->datalen) != ev->datalen) continue;
      flew_blind = flew_blind || s.mode != master_status_t::MODE_HOLDING;
      held_for_it = held_for_it || s.reason == "mapper restarted: waiting for its recovered map";
    }
  }
  ASSERT_TRUE(before && restored && first_local) << "maps before and after the respawn";
  // Every obstacle cell of the predecessor's last map is in the successor's first one.
  const Grid2D a = to_grid(*before), b = to_grid(*restored);
  int occupied = 0, kept = 0;
  for (int iy = 0; iy < a.height; ++iy)
    for (int ix = 0; ix < a.width; ++ix)
      if (a.at(ix, iy) == cell::kOccupied) {
        ++occupied;
        kept += b.value_at(a.center_x(ix), a.center_y(iy), cell::kUnknown) == cell::kOccupied;
      }
  EXPECT_GE(occupied, 5);  // the pillar's face: 1 m
  EXPECT_EQ(kept, occupied);
  int blocked = 0;
  for (int8_t v : first_local->values) blocked += v >= cell::kSafety;
  EXPECT_GT(blocked, 300) << "the successor's first local map is blind";  // the face inflated by d_safe
  EXPECT_FALSE(flew_blind) << "the master flew on before the recovered map was back";
  EXPECT_TRUE(held_for_it) << "no hold reason for the recovered map in MASTER_STATUS";
  const FlightLog f = read_flight_log(out);
  EXPECT_GE(max_counter(f, "mapper", "restored_cells"), occupied);
}

TEST(FaultFlight, AnotherRunsSetpointsDoNotSteerTheDrone) {
  const std::string out = fresh_dir("foreign");
  ChildProcess run = start_run(scenario("short"), out, {"supervisor.record_depth_images=false", "supervisor.plots=false"});
  // A stranger on the same bus (same namespace), with another run id, commanding a point far off the line.
  std::atomic<bool> done{false};
  std::thread stranger([&] {
    Bus bus(kDefaultLcmUrl, 4242);
    while (!done.load()) {
      setpoint_t sp{};
      sp.position[0] = 0.0;
      sp.position[1] = 30.0;
      sp.position[2] = 12.0;
      sp.max_speed = 8.0;
      bus.publish("SETPOINT", sp);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  auto st = run.wait(300.0);
  done = true;
  stranger.join();
  ASSERT_TRUE(st && st->exited && st->code == 0) << read_file(out + ".log");
  expect_completed_without_collision(out);
  const FlightLog f = read_flight_log(out);
  EXPECT_GT(max_counter(f, "sim", "foreign_run"), 100);
  EXPECT_GT(max_counter(f, "sim", "foreign.SETPOINT"), 100);
  double y_max = 0.0, z_max = 0.0;
  for (const auto& v : f.states) {
    y_max = std::max(y_max, std::abs(v.position[1]));
    z_max = std::max(z_max, v.position[2]);
  }
  EXPECT_LT(y_max, 8.0);
  EXPECT_LT(z_max, 7.0);
}

TEST(FaultFlight, SigkilledSupervisorLeavesNoChildAndTheSweepRedoesItsRun) {
  const std::string dir = fresh_dir("sweep-kill");
  fs::create_directories(dir);
  const std::string file = dir + "/two.yaml";
  std::ofstream(file) << "sweep:\n  name: two short runs\n  scenarios: [" << scenario("short")
                      << "]\n  speeds: [4]\n  seeds: 2\n  set: [supervisor.record_depth_images=false, supervisor.plots=false]\n";
  auto start_sweep = [&](const std::string& log) {
    SpawnOptions so;
    so.log_file = log;
    return ChildProcess::spawn({bin_dir() + "/detour-supervisor", "sweep", file, "--out", dir + "/out"}, so);
  };
  ChildProcess sweep = start_sweep(dir + "/first.log");
  const std::string run1 = dir + "/out/short-v4/seed-001";
  ASSERT_TRUE(wait_for_text(run1 + "/supervisor.log", "mission started", 120.0)) << read_file(dir + "/first.log");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  auto supervisors = pids_with("detour-supervisor run " + scenario("short") + " --out " + run1);
  ASSERT_EQ(supervisors.size(), 1u);
  EXPECT_EQ(pids_with("--config " + run1).size(), 4u);  // sim, mapper, planner, master
  EXPECT_EQ(pids_with(run1 + "/bus.lcmlog").size(), 1u);  // the recorder
  ::kill(supervisors[0], SIGKILL);
  // PR_SET_PDEATHSIG: every child dies with it, the recorder too.
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < until &&
         !(pids_with("--config " + run1).empty() && pids_with(run1 + "/bus.lcmlog").empty()))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(pids_with("--config " + run1).empty());
  EXPECT_TRUE(pids_with(run1 + "/bus.lcmlog").empty());
  YAML::Node man = read_json(run1 + "/manifest.json");
  EXPECT_TRUE(man["partial"].as<bool>());
  EXPECT_EQ(man["outcome"].as<std::string>(), "running");
  auto st = sweep.wait(300.0);
  ASSERT_TRUE(st && st->exited && st->code == 0) << read_file(dir + "/first.log");
  // Again: the finished run is kept, the broken one flown again.
  ChildProcess again = start_sweep(dir + "/second.log");
  st = again.wait(300.0);
  ASSERT_TRUE(st && st->exited && st->code == 0) << read_file(dir + "/second.log");
  EXPECT_NE(read_file(dir + "/second.log").find("1 already done, 1 to run"), std::string::npos)
      << read_file(dir + "/second.log");
  man = read_json(run1 + "/manifest.json");
  EXPECT_FALSE(man["partial"].as<bool>());
  EXPECT_EQ(man["outcome"].as<std::string>(), "completed");
}

}  // namespace
}  // namespace detour::test
