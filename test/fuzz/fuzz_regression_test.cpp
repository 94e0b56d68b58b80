// Replays every input kept under test/fuzz/regressions/<target>/ (crashes found and fixed) and the
// seed corpora test/fuzz/corpus/<target>/ through the fuzz targets' bodies, in the ordinary build.
#include <gtest/gtest.h>

#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <fstream>
#include <string>
#include <vector>

#include "components/bus.hpp"
#include "components/core/config.hpp"
#include "planner/master/master.hpp"
#include "components/core/mission.hpp"
#include "supervisor/inspect.hpp"
#include "test/fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fuzz_dir() {
  const char* env = std::getenv("DETOUR_SOURCE_DIR");
  return fs::path(env && *env ? env : DETOUR_TEST_SOURCE_DIR) / "test" / "fuzz";
}

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

class Replay : public testing::TestWithParam<detour::fuzz::Target> {};

void replay(const detour::fuzz::Target& t, const std::string& folder, std::size_t* count) {
  for (const auto& p : files_in(fuzz_dir() / folder / t.name)) {
    const std::vector<uint8_t> bytes = read_bytes(p);
    // A crash ends the whole test binary; a violated property or a stray exception fails here.
    try {
      t.run(bytes.data(), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << p << ": " << e.what();
    }
    ++*count;
  }
}

TEST_P(Replay, Regressions) {
  std::size_t n = 0;
  replay(GetParam(), "regressions", &n);
  RecordProperty("inputs", static_cast<int>(n));
}

TEST_P(Replay, Corpus) {
  std::size_t n = 0;
  replay(GetParam(), "corpus", &n);
  EXPECT_GT(n, 0u) << "no seeds in corpus/" << GetParam().name;
  EXPECT_LE(n, 50u) << "corpus/" << GetParam().name << " should stay small";
}

// ---- the fixes, one case each (the inputs above cover them too, but a crash there ends the binary) ----

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
void put_be32(std::vector<uint8_t>& b, std::size_t at, int32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(static_cast<uint32_t>(v) >> (24 - 8 * i));
}

// The layout walk (registry::Type<Msg>::well_formed) against what lcm-gen encodes: every populated message passes.
TEST(DecodeMessage, AcceptsWhatLcmGenEncodes) {
  detour::heartbeat_t hb{};
  hb.component = "detour-mapper", hb.detail = "", hb.num_counters = 2, hb.counter_names = {"a", "frames"};
  hb.counter_values = {1, 2};
  detour::mission_t mi{};
  mi.num_waypoints = 2, mi.waypoints = {{0, 0, 5}, {50, 0, 5}}, mi.num_photos = 1, mi.photo_positions = {{1, 2, 3}};
  detour::depth_image_t di{};
  di.data_size = 5, di.data = {1, 2, 3, 4, 5};
  detour::occupancy_grid_t og{};
  og.width = 2, og.height = 1, og.num_cells = 2, og.values = {0, 100};
  detour::path_t pa{};
  pa.num_points = 1, pa.points = {{1, 2, 3}}, pa.target_moved = 1;
  detour::run_event_t re{};
  re.component = "x", re.detail = "obstacle 0 (box)";
  detour::master_status_t ms{};
  ms.reason = "blocked";
  detour::sim_status_t ss{};
  ss.collision_object = "ground";
  detour::vehicle_state_t vs{};
  auto ok = [](const auto& m) {
    auto copy = m;
    const auto b = encode(m);
    return detour::decode_message(b.data(), static_cast<int>(b.size()), copy) && encode(copy) == b;
  };
  EXPECT_TRUE(ok(hb));
  EXPECT_TRUE(ok(mi));
  EXPECT_TRUE(ok(di));
  EXPECT_TRUE(ok(og));
  EXPECT_TRUE(ok(pa));
  EXPECT_TRUE(ok(re));
  EXPECT_TRUE(ok(ms));
  EXPECT_TRUE(ok(ss));
  EXPECT_TRUE(ok(vs));
  EXPECT_TRUE(ok(detour::heartbeat_t{})) << "empty strings and arrays";
}

TEST(DecodeMessage, RejectsLengthsThatDoNotFit) {
  detour::occupancy_grid_t og{};
  og.width = 2, og.height = 1, og.num_cells = 2, og.values = {0, 100};
  std::vector<uint8_t> b = encode(og);
  const std::size_t count_at = b.size() - 2 - 4;  // num_cells sits just before the values
  detour::occupancy_grid_t out{};
  for (int32_t bad : {3, 0x7fffffff, -1, -2147483647 - 1}) {
    put_be32(b, count_at, bad);
    EXPECT_FALSE(detour::decode_message(b.data(), static_cast<int>(b.size()), out)) << bad;
  }
  put_be32(b, count_at, 2);
  EXPECT_TRUE(detour::decode_message(b.data(), static_cast<int>(b.size()), out));
  b.push_back(0);
  EXPECT_FALSE(detour::decode_message(b.data(), static_cast<int>(b.size()), out)) << "trailing byte";
}

TEST(DecodeMessage, RejectsStringsLcmCouldNotHaveWritten) {
  detour::run_event_t re{};
  re.component = "abc", re.detail = "d";
  const std::vector<uint8_t> good = encode(re);
  const std::size_t chars = 8 + 8 + 8 + 1 + 4;  // fingerprint, utime, run_id, event, length
  detour::run_event_t out{};
  std::vector<uint8_t> b = good;
  b[chars + 3] = 'x';  // the terminating NUL
  EXPECT_FALSE(detour::decode_message(b.data(), static_cast<int>(b.size()), out));
  b = good;
  b[chars + 1] = 0;  // a NUL inside: lcm's encoder would write "a" back
  EXPECT_FALSE(detour::decode_message(b.data(), static_cast<int>(b.size()), out));
  b = good;
  put_be32(b, chars - 4, 0);  // zero length: the decoder would throw std::length_error
  EXPECT_FALSE(detour::decode_message(b.data(), static_cast<int>(b.size()), out));
}

TEST(Bus, CountsImpossibleArraysAsDecodeErrors) {
  detour::Bus bus("memq://");
  int got = 0;
  bus.subscribe<detour::heartbeat_t>("HEARTBEAT", std::function<void(const detour::heartbeat_t&)>([&](const auto&) { ++got; }));
  detour::heartbeat_t hb{};
  hb.component = "c", hb.detail = "d";
  std::vector<uint8_t> b = encode(hb);
  put_be32(b, b.size() - 4, 0x7fffffff);  // num_counters: 2^31 - 1 strings in 4 bytes
  bus.publish_bytes("HEARTBEAT", b.data(), static_cast<int>(b.size()));
  put_be32(b, b.size() - 4, -5);
  bus.publish_bytes("HEARTBEAT", b.data(), static_cast<int>(b.size()));
  put_be32(b, b.size() - 4, 0);
  bus.publish_bytes("HEARTBEAT", b.data(), static_cast<int>(b.size()));
  int dispatched = 0;
  for (int i = 0; i < 10 && dispatched < 3; ++i) dispatched += bus.handle(10);
  EXPECT_EQ(dispatched, 3);
  EXPECT_EQ(bus.decode_errors(), 2);
  EXPECT_EQ(got, 1);
}

detour::config::Document doc(const std::string& yaml) { return detour::config::Document::from_string(yaml, "t.yaml"); }

TEST(Config, OnlyConfigErrorsEscape) {
  using detour::config::Error;
  EXPECT_THROW(doc("? [a, b]\n: 1\n"), Error);
  EXPECT_THROW(doc("mission:\n  ? {x: 1}\n  : 2\n"), Error);
  std::string deep = "a: ";
  for (int i = 0; i < 100; ++i) deep += "[";
  EXPECT_THROW(doc(deep + std::string(100, ']')), Error);
  // Aliases that expand to 10^9 values: refused, not walked.
  std::string bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 0; i < 8; ++i) {
    const std::string prev = i == 0 ? "a" : "b" + std::to_string(i - 1), name = "b" + std::to_string(i);
    bomb += name + ": &" + name + " [*" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" +
            prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + "]\n";
  }
  EXPECT_THROW(doc(bomb), Error);
  detour::config::Document d;
  EXPECT_THROW(d.apply_set("a.b={[1]: 2}"), Error);
}

TEST(Config, IntegersOutOfRangeAreErrorsNotWrapped) {
  using detour::config::Error;
  for (const char* v : {"1e300", "-1e300", "4294967376", "-4294967216", "9223372036854775808", ".inf"})
    EXPECT_THROW(detour::config::load<detour::MasterOptions>(doc(std::string("master:\n  blocked_value: ") + v), "master"),
                 Error)
        << v;
  EXPECT_EQ(detour::config::load<detour::MasterOptions>(doc("master:\n  blocked_value: 90"), "master").blocked_value, 90);
}

TEST(Mission, WorkIsBounded) {
  auto problem = [](const std::string& yaml) {
    try {
      (void)detour::build_mission(detour::load_mission(doc(yaml)));
      return std::string();
    } catch (const detour::config::Error& e) {
      return std::string(e.what());
    }
  };
  EXPECT_NE(problem("mission: {type: waypoints, waypoints: [[0, 0, 5], [50, 0, 5]], photo_spacing_m: 1e-6}"), "");
  EXPECT_NE(problem("mission: {type: waypoints, waypoints: [[0, 0, 5], [5e9, 0, 5]]}"), "");
  EXPECT_NE(problem("mission: {type: survey, polygon: [[10, -20], [70, -2e7], [70, 20], [10, 20]], altitude: 20}"), "");
  EXPECT_NE(problem("mission: {type: survey, polygon: [[0, 0], [60, 0], [60, 40]], altitude: 1e-300}"), "");
  EXPECT_NE(problem("mission: {type: survey, polygon: [[0, 0], [60, 0], [60, 40]], front_overlap_pct: 99.999999}"), "");
  // A large but real survey still passes: 2 x 2 km at 50 m.
  EXPECT_EQ(problem("mission: {type: survey, polygon: [[0, 0], [2000, 0], [2000, 2000], [0, 2000]], altitude: 50}"), "");
  EXPECT_EQ(problem("mission: {type: waypoints, waypoints: [[0, 0, 5], [50, 0, 5]], photo_spacing_m: 5}"), "");
}

TEST(Inspect, ExtremeTimestampsDoNotOverflow) {
  detour::inspect::Traffic t;
  t.add("A", std::numeric_limits<int64_t>::min() + 1, nullptr, 0);
  t.add("A", std::numeric_limits<int64_t>::max(), nullptr, 0);
  EXPECT_GT(t.duration_s(), 1e13);  // about 2^64 us, not a wrapped-around negative span
  const auto rows = t.rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_GT(rows[0].hz, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Fuzz, Replay, testing::ValuesIn(detour::fuzz::targets()),
                         [](const testing::TestParamInfo<detour::fuzz::Target>& i) { return std::string(i.param.name); });

}  // namespace
