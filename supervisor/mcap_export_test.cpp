// detour-inspect mcap, checked by an independent reader: a log with known messages on every
// converted channel is exported and read back with @mcap/core under Node (test/js/check_mcap.js):
// records, chunk / data / summary CRCs, statistics, schemas, time order, and per-channel counts
// equal to the log's; the decoded Foxglove messages carry the logged values. Damaged logs give
// an MCAP of everything readable and say where reading stopped.
#include "supervisor/mcap_export.hpp"
#include "supervisor/temp_dir_test.hpp"
#include "components/core/depth_codec.hpp"

#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/vehicle_state_t.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "supervisor/inspect_test_util.hpp"

namespace detour::mcap {
namespace {

namespace fs = std::filesystem;
using inspect::testing::encode;
using inspect::testing::run;
using json = nlohmann::json;

const std::string kJsDir = std::string(DETOUR_TEST_SOURCE_DIR) + "/test/js";

// The reader's report, or a failure that says why it could not run.
struct Check {
  int code = -1;
  std::string out;
  json report;
};
Check check_mcap(const std::string& file) {
  Check c;
  auto setup = run(kJsDir + "/setup");
  if (setup.code != 0) {
    c.out = "test/js/setup failed (node/npm missing or the npm registry unreachable): " + setup.out;
    return c;
  }
  std::string report_file = file + ".report.json";
  auto r = run("(cd " + kJsDir + " && node check_mcap.js '" + file + "' > '" + report_file + "')");  // stderr to out
  c.code = r.code;
  c.out = r.out;
  std::ifstream in(report_file);
  try {
    in >> c.report;
  } catch (...) {
  }
  return c;
}

std::vector<uint8_t> b64decode(const std::string& s) {
  std::vector<uint8_t> out;
  uint32_t v = 0;
  int bits = 0;
  for (char ch : s) {
    int d = ch >= 'A' && ch <= 'Z' ? ch - 'A' : ch >= 'a' && ch <= 'z' ? ch - 'a' + 26 : ch >= '0' && ch <= '9' ? ch - '0' + 52
            : ch == '+' ? 62 : ch == '/' ? 63 : -1;
    if (d < 0) continue;
    v = (v << 6) | static_cast<uint32_t>(d), bits += 6;
    if (bits >= 8) out.push_back(static_cast<uint8_t>(v >> (bits - 8))), bits -= 8;
  }
  return out;
}

class McapExport : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::ofstream(dir_ / "scenario.yaml") << "world:\n  obstacles:\n"
                                            "    - {type: box, center: [10, 2], size: [2, 3, 8], yaw_deg: 30}\n"
                                            "    - {type: cylinder, center: [20, -1], radius: 1.5, height: 10}\n";
    record::LogWriter log((dir_ / "bus.lcmlog").string());
    int64_t t = 1'700'000'000'000'000;
    auto put = [&](const std::string& ch, const std::vector<uint8_t>& b) {
      inspect::testing::write_event(log, ch, t += 1000, b);
    };
    for (int i = 0; i < 40; ++i) {
      vehicle_state_t v{};
      v.utime = 1'000'000 + 10'000 * i;
      v.position[0] = 0.5 * i, v.position[1] = -1.25, v.position[2] = 5;
      v.orientation[0] = 1;
      put("VEHICLE_STATE", encode(v));
      if (i % 8 == 0) {
        occupancy_grid_t g{};
        g.utime = v.utime;
        g.origin_x = -3.5, g.origin_y = 2.25, g.resolution = 0.2, g.width = 4, g.height = 3;
        g.num_cells = 12;
        g.values = {-1, 0, 30, 80, 100, 0, 0, -1, 100, 100, 80, static_cast<int8_t>(i)};
        put("LOCAL_MAP", encode(g));
        if (i == 0) put("PROJECTED_MAP", encode(g));
      }
      if (i % 10 == 5) {
        path_t p{};
        p.utime = v.utime;
        p.plan_id = i;
        p.num_points = 3;
        p.points = {{0, 0, 5}, {4, 3, 5}, {9, 0, 5}};
        put("SAFE_PATH", encode(p));
        master_status_t s{};
        s.utime = v.utime;
        s.mode = i < 20 ? master_status_t::MODE_MISSION : master_status_t::MODE_AVOIDING;
        s.reason = i < 20 ? "mission started" : "blocked ahead";  // two distinct reasons over four messages
        put("MASTER_STATUS", encode(s));
      }
    }
    mission_t m{};
    m.utime = 1'000'000;
    m.num_waypoints = 2;
    m.waypoints = {{0, 0, 5}, {50, 0, 5}};
    put("MISSION", encode(m));
    run_event_t e{};
    e.utime = 1'200'000;
    e.event = run_event_t::EVENT_COLLIDED;
    e.component = "sim";
    e.detail = "obstacle 0";
    put("RUN_EVENT", encode(e));
    for (int8_t enc : {depth_image_t::ENCODING_UINT16_MM, depth_image_t::ENCODING_FLOAT32_M, int8_t{7},
                       depth_image_t::ENCODING_UINT16_MM_ZSTD}) {
      depth_image_t d{};
      d.utime = 1'100'000 + enc;
      d.width = 3, d.height = 2, d.encoding = enc;
      d.sensor_orientation[0] = 1;
      if (enc == depth_image_t::ENCODING_UINT16_MM_ZSTD) {  // the sim's default: 0 = no return, 1.234 m, 10 m
        d.data = mapper::encode_depth({0.0f, 1.234f, 10.0f, 2.0f, 3.0f, 4.0f}, mapper::DepthEncoding::kUint16MmZstd);
        d.data_size = static_cast<int32_t>(d.data.size());
      } else {
        d.data_size = enc == depth_image_t::ENCODING_UINT16_MM ? 12 : enc == depth_image_t::ENCODING_FLOAT32_M ? 24 : 5;
        d.data.assign(static_cast<std::size_t>(d.data_size), 0x11);
      }
      put("DEPTH_IMAGE", encode(d));
    }
    heartbeat_t h{};
    h.utime = 1'000'000;
    h.component = "mapper";
    put("HEARTBEAT", encode(h));
    put("JUNK", std::vector<uint8_t>(20, 0x5A));  // no detour type: counted and left out
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string log() const { return (dir_ / "bus.lcmlog").string(); }
  std::string out() const { return (dir_ / "run.mcap").string(); }
  // Decodable messages per channel, as the log reader sees the (possibly damaged) file.
  std::map<std::string, int64_t> log_counts(const std::string& path) const {
    std::map<std::string, int64_t> n;
    inspect::read_log(path, [&](const inspect::LogEvent& ev) {
      if (inspect::decodable_type(ev.data, static_cast<std::size_t>(ev.size))) ++n[ev.channel];
      return true;
    });
    return n;
  }
  void expect_counts_match(const Check& c, const std::map<std::string, int64_t>& expected) {
    for (const auto& [ch, n] : expected) {
      ASSERT_TRUE(c.report["topics"].contains(ch)) << ch;
      EXPECT_EQ(c.report["topics"][ch]["count"].get<int64_t>(), n) << ch;
    }
    EXPECT_FALSE(c.report["topics"].contains("JUNK"));
  }
  // detour-inspect mcap on the log: its exit code must be `code` and its output hold each of `said`;
  // then the file is read back by the independent reader.
  Check export_and_check(int code, std::initializer_list<const char*> said) {
    auto r = run(std::string(DETOUR_INSPECT_EXE) + " mcap " + log() + " -o " + out());
    EXPECT_EQ(r.code, code) << r.out;
    for (const char* s : said) EXPECT_NE(r.out.find(s), std::string::npos) << s << " in: " << r.out;
    return check_mcap(out());
  }
};

TEST_F(McapExport, IndependentReaderFindsEveryChannelWithItsValues) {
  Check c = export_and_check(0, {"left out 1 undecodable messages on JUNK", "1 depth frames of an encoding"});
  ASSERT_EQ(c.code, 0) << c.out;
  expect_counts_match(c, log_counts(log()));
  const json& t = c.report["topics"];
  EXPECT_EQ(t["VEHICLE_STATE"]["schema"], "detour.vehicle_state_t");
  EXPECT_EQ(t["VEHICLE_STATE"]["last"]["position"][0].get<double>(), 19.5);
  // foxglove topics: one per message they come from, holding its values.
  EXPECT_EQ(t["/tf"]["count"].get<int>(), 40 + 3);  // vehicle poses + the three drawable depth frames' camera poses
  EXPECT_EQ(t["/scene/vehicle"]["last"]["entities"][0]["cubes"][0]["pose"]["position"]["x"].get<double>(), 19.5);
  const json& grid = t["/local_map"];
  EXPECT_EQ(grid["schema"], "foxglove.Grid");
  EXPECT_EQ(grid["count"].get<int>(), 5);
  EXPECT_EQ(grid["last"]["column_count"].get<int>(), 4);
  EXPECT_EQ(grid["last"]["pose"]["position"]["x"].get<double>(), -3.5);
  std::vector<uint8_t> cells = b64decode(grid["last"]["data"].get<std::string>());
  ASSERT_EQ(cells.size(), 12u);
  EXPECT_EQ(static_cast<int8_t>(cells[0]), -1);
  EXPECT_EQ(static_cast<int8_t>(cells[4]), 100);
  EXPECT_EQ(static_cast<int8_t>(cells[11]), 32);  // the last map (i = 32)
  EXPECT_EQ(t["/projected_map"]["count"].get<int>(), 1);
  EXPECT_EQ(t["/scene/paths"]["count"].get<int>(), 4 + 1);  // SAFE_PATHs + the mission line
  EXPECT_EQ(t["/log"]["count"].get<int>(), 2 + 1);          // reason changes + the run event
  EXPECT_EQ(t["/log"]["last"]["level"].get<int>(), 2);
  EXPECT_EQ(t["/depth"]["count"].get<int>(), 3);
  EXPECT_EQ(t["/depth"]["first"]["encoding"], "16UC1");
  // The zstd frame (last in time) as its raw 16-bit millimetres, lossless.
  EXPECT_EQ(t["/depth"]["last"]["encoding"], "16UC1");
  std::vector<uint8_t> mm = b64decode(t["/depth"]["last"]["data"].get<std::string>());
  ASSERT_EQ(mm.size(), 12u);
  EXPECT_EQ(mm[0] | mm[1] << 8, 0);
  EXPECT_EQ(mm[2] | mm[3] << 8, 1234);
  EXPECT_EQ(mm[4] | mm[5] << 8, 10000);
  const json& obstacles = t["/scene/obstacles"]["first"]["entities"];
  ASSERT_EQ(obstacles.size(), 2u);
  EXPECT_EQ(obstacles[0]["cubes"].size(), 1u);
  EXPECT_EQ(obstacles[1]["cylinders"][0]["size"]["z"].get<double>(), 10.0);
  EXPECT_GE(c.report["chunks"].get<int>(), 1);
}

TEST_F(McapExport, SmallChunksStillReadInTimeOrder) {
  ExportOptions opt;
  opt.chunk_bytes = 512;  // many chunks: the index, not the file order, gives the order
  ExportResult r = export_log(log(), out(), opt, {});
  EXPECT_EQ(r.undecodable, 1);
  Check c = check_mcap(out());
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_GT(c.report["chunks"].get<int>(), 10);
  expect_counts_match(c, log_counts(log()));
}

TEST_F(McapExport, TruncatedLogGivesEverythingReadableAndSaysWhereItStopped) {
  const auto size = fs::file_size(log());
  fs::resize_file(log(), size - 7);  // inside the last event
  Check c = export_and_check(1, {"reading stopped at byte", "truncated"});
  ASSERT_EQ(c.code, 0) << c.out;
  auto expected = log_counts(log());
  EXPECT_EQ(expected.count("JUNK"), 0u);  // the cut-off event was the last one
  expect_counts_match(c, expected);
}

TEST_F(McapExport, GarbageInsideTheLogIsSkippedAndReported) {
  std::string bytes;
  {
    std::ifstream in(log(), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes.insert(bytes.size() / 2, std::string(333, '\x42'));
  std::ofstream(log(), std::ios::binary | std::ios::trunc) << bytes;
  Check c = export_and_check(1, {"garbage"});
  ASSERT_EQ(c.code, 0) << c.out;
  expect_counts_match(c, log_counts(log()));
}

TEST_F(McapExport, TheCheckerCatchesABrokenChunk) {
  ExportResult r = export_log(log(), out(), {}, {});
  ASSERT_GT(r.written, 0);
  std::fstream f(out(), std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(static_cast<std::streamoff>(fs::file_size(out()) / 3));  // inside a chunk's message JSON
  f.put('\x01');
  f.close();
  Check c = check_mcap(out());
  EXPECT_NE(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("CRC"), std::string::npos) << "[" << c.out << "]";
}

TEST_F(McapExport, NotALogOrUnwritableOutputIsOneClearError) {
  auto r = run(std::string(DETOUR_INSPECT_EXE) + " mcap " + (dir_ / "missing.lcmlog").string() + " -o " + out());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  r = run(std::string(DETOUR_INSPECT_EXE) + " mcap " + log() + " -o /nonexistent/dir/x.mcap");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot write"), std::string::npos) << r.out;
  r = run(std::string(DETOUR_INSPECT_EXE) + " mcap " + log());
  EXPECT_EQ(r.code, 2) << r.out;
}

}  // namespace
}  // namespace detour::mcap
