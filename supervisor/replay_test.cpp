// Replay's LCM-free parts: channel ownership, the fingerprint refusal and the diff of two logs.
#include "supervisor/replay.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <detour/master_status_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "supervisor/inspect_test_util.hpp"

namespace detour::supervisor {
namespace {

using inspect::testing::encode;
using inspect::testing::write_event;
namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return (fs::temp_directory_path() / ("detour-replay-test-" + std::to_string(getpid()) + "-" + name)).string();
}

occupancy_grid_t grid(int64_t utime, int8_t fill) {
  occupancy_grid_t g{};
  g.utime = utime;
  g.resolution = 0.5;
  g.width = 4;
  g.height = 3;
  g.num_cells = 12;
  g.values.assign(12, fill);
  return g;
}

master_status_t status(int64_t utime, int8_t mode) {
  master_status_t s{};
  s.utime = utime;
  s.mode = mode;
  return s;
}

TEST(Replay, ComponentsAndTheirChannels) {
  EXPECT_EQ(parse_rerun("mapper,planner,mapper"), (std::vector<std::string>{"mapper", "planner"}));
  EXPECT_THROW(parse_rerun("mapper,sim"), std::invalid_argument);
  EXPECT_THROW(parse_rerun(""), std::invalid_argument);
  EXPECT_EQ(outputs_of("mapper"), (std::vector<std::string>{"LOCAL_MAP", "PROJECTED_MAP"}));
  for (const auto& c : replayable_components())
    for (const auto& ch : outputs_of(c)) EXPECT_TRUE(channel_types().count(ch)) << ch;
}

TEST(Replay, ForeignFingerprintIsNamedWithBothHashes) {
  const std::string path = tmp("foreign.lcmlog");
  {
    record::LogWriter log(path);
    vehicle_state_t v{};
    write_event(log, "VEHICLE_STATE", 1, encode(v));
    std::vector<uint8_t> foreign = encode(v);
    foreign[7] ^= 0x5a;  // as if vehicle_state_t had gained a field in another revision
    write_event(log, "VEHICLE_STATE", 2, foreign);
    write_event(log, "LOCAL_MAP", 3, encode(grid(1, 0)));
  }
  LogCheck c = check_log(path);
  ASSERT_EQ(c.mismatches.size(), 1u);
  const auto& m = c.mismatches[0];
  EXPECT_EQ(m.channel, "VEHICLE_STATE");
  EXPECT_EQ(m.index, 1);
  EXPECT_EQ(m.expected, vehicle_state_t::getHash());
  EXPECT_NE(m.found, m.expected);
  EXPECT_NE(m.message().find("VEHICLE_STATE"), std::string::npos);
  EXPECT_NE(m.message().find("expected fingerprint 0x"), std::string::npos);
  EXPECT_NE(m.message().find("found 0x"), std::string::npos);
  EXPECT_EQ(c.counts["VEHICLE_STATE"], 2);
  fs::remove(path);
}

TEST(Replay, DiffOfMapsPathsAndModes) {
  const std::string a = tmp("a.lcmlog"), b = tmp("b.lcmlog");
  path_t p{};
  p.utime = 2'500'000;
  p.num_points = 2;
  p.points = {{0, 0, 5}, {1, 0, 5}};
  {
    record::LogWriter la(a), lb(b);
    for (auto* l : {&la, &lb}) {
      write_event(*l, "LOCAL_MAP", 1, encode(grid(1'000'000, 0)));
      write_event(*l, "MASTER_STATUS", 1, encode(status(1'000'000, master_status_t::MODE_MISSION)));
    }
    write_event(la, "LOCAL_MAP", 2, encode(grid(2'000'000, 0)));
    occupancy_grid_t changed = grid(2'000'000, 0);
    changed.values[3] = 100;
    changed.values[4] = 100;
    write_event(lb, "LOCAL_MAP", 2, encode(changed));
    write_event(la, "SAFE_PATH", 3, encode(p));
    p.points[1][1] = 0.5;
    write_event(lb, "SAFE_PATH", 3, encode(p));
    write_event(la, "MASTER_STATUS", 4, encode(status(3'000'000, master_status_t::MODE_AVOIDING)));
    write_event(lb, "MASTER_STATUS", 4, encode(status(3'500'000, master_status_t::MODE_AVOIDING)));
  }
  ReplayDiff same = diff_logs(a, a, {"LOCAL_MAP", "SAFE_PATH"});
  EXPECT_TRUE(same.identical());
  EXPECT_EQ(same.channels[0].cells, 24);
  EXPECT_EQ(same.channels[0].cells_differing, 0);

  ReplayDiff d = diff_logs(a, b, {"LOCAL_MAP", "SAFE_PATH"});
  EXPECT_FALSE(d.identical());
  ASSERT_TRUE(d.first_divergence_utime);
  EXPECT_EQ(*d.first_divergence_utime, 2'000'000);  // the second map
  EXPECT_EQ(d.channels[0].differing, 1);
  EXPECT_EQ(d.channels[0].cells_differing, 2);
  EXPECT_EQ(d.channels[1].differing, 1);
  EXPECT_DOUBLE_EQ(d.channels[1].max_point_distance_m, 0.5);
  ASSERT_EQ(d.original_modes.size(), 2u);
  EXPECT_EQ(d.replayed_modes[1].utime, 3'500'000);
  EXPECT_NE(d.json().find("\"first_divergence_s\": 2.000"), std::string::npos) << d.json();
  EXPECT_NE(d.markdown().find("| LOCAL_MAP | 2 | 2 | 1 / 2 | 2.000 | 2 / 24 |"), std::string::npos) << d.markdown();
  fs::remove(a);
  fs::remove(b);
}

}  // namespace
}  // namespace detour::supervisor
