// Lockstep flights (sim.lockstep: true): the same scenario and seed fly the same trajectory and
// give the same metrics.json, bit for bit, with a core kept busy by another process; a slow
// component (50 ms per depth frame in the mapper) slows the run down without a hold or a fault.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "test/flight_util.hpp"

namespace detour::test {
namespace {

const std::vector<std::string> kLockstep{"sim.lockstep=true", "supervisor.record_depth_images=false",
                                         "supervisor.plots=false"};

std::vector<std::string> with(std::vector<std::string> sets, const std::vector<std::string>& more) {
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

// Flies the short scenario in lockstep into a fresh folder; returns the folder.
std::string fly(const std::string& name, const std::vector<std::string>& sets = {}) {
  const std::string out = fresh_dir(name);
  // 24 m instead of 12: past the first pillar, so that the planner and the master's detour logic
  // are part of what must repeat.
  ChildProcess run = start_run(scenario("short"), out,
                               with(with(kLockstep, {"mission.waypoints=[[0, 0, 5], [24, 0, 5]]"}), sets));
  auto st = run.wait(300.0);
  EXPECT_TRUE(st.has_value()) << "supervisor still running after 300 s\n" << read_file(out + ".log");
  if (st) {
    EXPECT_EQ(st->code, 0) << read_file(out + ".log");
  }
  return out;
}

TEST(LockstepFlight, SameSeedSameTrajectoryAndMetricsWithABusyCore) {
  const std::string a = fly("lockstep-a");
  std::string b;
  {
    // Another process spinning on a core all through the second run.
    ChildProcess busy = ChildProcess::spawn({"sh", "-c", "while :; do :; done"});
    b = fly("lockstep-b");
    busy.stop(0.5, 0.5);
  }
  const std::string ma = read_file(a + "/metrics.json"), mb = read_file(b + "/metrics.json");
  ASSERT_FALSE(ma.empty());
  EXPECT_EQ(ma, mb);
  YAML::Node m = read_json(a + "/metrics.json");
  EXPECT_TRUE(m["completed"].as<bool>()) << read_file(a + ".log");
  EXPECT_TRUE(m["lockstep"].as<bool>());
  EXPECT_TRUE(m["planner_time_p50_ms"].IsNull());  // wall clock: in metrics_wall.json
  EXPECT_GT(m["safe_paths"].as<int>(), 0);          // the planner took part
  YAML::Node w = read_json(a + "/metrics_wall.json");
  EXPECT_TRUE(w["cpu_s"].IsMap());
  EXPECT_TRUE(w["messages"]["HEARTBEAT"]);

  // The same vehicle states, step for step, over the whole mission (the logs end when the
  // supervisor stops them, so one may be longer).
  const FlightLog la = read_flight_log(a), lb = read_flight_log(b);
  const std::size_t n = std::min(la.states.size(), lb.states.size());
  ASSERT_GT(n, 100u);
  const double mission_s = m["mission_time_s"].as<double>();
  // (The log may end at the mission's last state: equal spans, computed two ways, may differ in the last bit.)
  EXPECT_GE((la.states[n - 1].utime - la.states[0].utime) * 1e-6 + 0.005 + 1e-9, mission_s);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto &sa = la.states[i], &sb = lb.states[i];
    const bool same = sa.utime == sb.utime && sa.position[0] == sb.position[0] && sa.position[1] == sb.position[1] &&
                      sa.position[2] == sb.position[2];
    if (!same && differ++ == 0)
      ADD_FAILURE() << "first difference at state " << i << ": t = " << sa.utime * 1e-6 << " s vs " << sb.utime * 1e-6
                    << " s, x = " << sa.position[0] << " vs " << sb.position[0];
  }
  EXPECT_EQ(differ, 0u);
  std::cout << "lockstep: " << n << " vehicle states identical; wall "
            << read_json(a + "/manifest.json")["wall_time_s"].as<double>() << " s and "
            << read_json(b + "/manifest.json")["wall_time_s"].as<double>() << " s (busy core) for a "
            << mission_s << " s mission" << std::endl;
}

TEST(LockstepFlight, SlowMapperCompletesWithoutHoldOrFault) {
  // 12 m (the first pillar not reached): the delay, not the detour, is what is tested here, and the slow flight
  // takes 1.5 times its sim time in wall time.
  const std::string twelve = "mission.waypoints=[[0, 0, 5], [12, 0, 5]]";
  const std::string out = fly("lockstep-slow-mapper", {"mapper.debug_delay_ms=50", twelve});
  // Slower, but the same flight as without the delay.
  const std::string ref = fly("lockstep-fast-mapper", {twelve});
  EXPECT_EQ(read_file(out + "/metrics.json"), read_file(ref + "/metrics.json"));
  YAML::Node m = read_json(out + "/metrics.json");
  EXPECT_TRUE(m["completed"].as<bool>()) << read_file(out + ".log");
  YAML::Node man = read_json(out + "/manifest.json");
  EXPECT_EQ(man["outcome"].as<std::string>(), "completed");
  EXPECT_EQ(man["events"].size(), 0u) << "faults or respawns: " << read_file(out + ".log");
  const FlightLog f = read_flight_log(out);
  int64_t start = -1, done = -1;
  for (const auto& s : f.status) {
    if (start < 0 && s.mode != master_status_t::MODE_IDLE) start = s.utime;
    if (done < 0 && s.mode == master_status_t::MODE_DONE) done = s.utime;
    // Every run starts so, until the first depth frame is in a local map.
    if (s.reason == "no local map received yet") continue;
    EXPECT_NE(static_cast<int>(s.mode), static_cast<int>(master_status_t::MODE_HOLDING))
        << "master held at t = " << s.utime * 1e-6 << " s: " << s.reason;
  }
  ASSERT_GE(start, 0);
  ASSERT_GE(done, 0);
  for (const auto& s : f.states) {
    if (s.utime > start + 1'000'000 && s.utime < done) {
      ASSERT_FALSE(s.holding) << "simulator held at " << s.utime * 1e-6;
    }
  }
  std::cout << "slow mapper: mission " << m["mission_time_s"].as<double>() << " s sim in "
            << man["wall_time_s"].as<double>() << " s wall" << std::endl;
}

}  // namespace
}  // namespace detour::test
