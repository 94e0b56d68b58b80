// Tests for detour-inspect: statistics of a log with known traffic, JSON/text/CSV for every type
// (checked against lcmtypes/*.lcm), damaged and wrong input, and the executable's behaviour.
#include "supervisor/inspect.hpp"
#include "supervisor/temp_dir_test.hpp"

#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/vehicle_state_t.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <unistd.h>

#include "components/core/depth_codec.hpp"
#include "supervisor/inspect_test_util.hpp"

namespace detour::inspect {
namespace {

using testing::encode;
using testing::Json;
namespace fs = std::filesystem;

constexpr int64_t kT0 = 1'700'000'000'000'000;  // receive time of the first event [us]
constexpr int64_t kForeign = 0x0123456789abcdefLL;

std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : DETOUR_SOURCE_DIR_FALLBACK;
}

std::vector<uint8_t> foreign_message(int payload) {
  std::vector<uint8_t> b(8 + static_cast<std::size_t>(payload), 0x5A);
  for (int i = 0; i < 8; ++i) b[static_cast<std::size_t>(i)] = static_cast<uint8_t>(uint64_t(kForeign) >> (56 - 8 * i));
  return b;
}

vehicle_state_t vehicle_state(int i) {
  vehicle_state_t m{};
  m.utime = 5'000 * i;  // sim runs at twice the receive rate
  m.run_id = 7;
  m.position[0] = i, m.position[1] = 2.0 * i, m.position[2] = 3.25;
  m.orientation[0] = 1;
  m.yaw = 0.1 * i;
  m.holding = i % 2;
  return m;
}

heartbeat_t heartbeat(int i) {
  heartbeat_t m{};
  m.utime = 1000 * i;
  m.component = "mapper \"main\"\n\xc3\xa9";  // quote, newline and a non-ASCII character
  m.pid = 4242;
  m.state = heartbeat_t::STATE_READY;
  m.num_counters = 2;
  m.counter_names = {"frames", "decode_errors"};
  m.counter_values = {10.0 * i, 0.5};
  return m;
}

// A log with known traffic on seven channels.
class InspectLog : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    path_ = (dir_ / "run.lcm").string();
    struct Ev {
      int64_t t;
      std::string ch;
      std::vector<uint8_t> data;
    };
    std::vector<Ev> evs;
    for (int i = 0; i < 100; ++i) evs.push_back({kT0 + 10'000 * i, "VEHICLE_STATE", encode(vehicle_state(i))});
    for (int i = 100; i < 102; ++i) {  // right fingerprint, cut short
      auto b = encode(vehicle_state(i));
      b.resize(20);
      evs.push_back({kT0 + 10'000 * i, "VEHICLE_STATE", b});
    }
    const int64_t hb_ms[] = {0, 400, 1000, 1400, 2000};
    for (int i = 0; i < 5; ++i) evs.push_back({kT0 + 1000 * hb_ms[i] + 1, "HEARTBEAT", encode(heartbeat(i))});
    mission_t mission{};
    mission.num_waypoints = 3;
    mission.waypoints = {{0, 0, 10}, {50, 0, 10}, {50, 10, 10}};
    mission.cruise_speed = 4;
    evs.push_back({kT0 + 2, "MISSION", encode(mission)});
    for (int i = 0; i < 3; ++i) {
      depth_image_t d{};
      d.utime = 100'000 * i;
      d.width = 25, d.height = 20, d.data_size = 1000;
      d.data.assign(1000, static_cast<uint8_t>(i));
      evs.push_back({kT0 + 100'000 * i + 3, "DEPTH_IMAGE", encode(d)});
    }
    for (int i = 0; i < 3; ++i) evs.push_back({kT0 + 300'000 * i + 4, "GARBAGE", {1, 2, 3, 4, 5}});
    for (int i = 0; i < 4; ++i) evs.push_back({kT0 + 250'000 * i + 5, "FOREIGN", foreign_message(32)});
    setpoint_t sp{};
    evs.push_back({kT0 + 6, "MIXED", encode(sp)});
    evs.push_back({kT0 + 500'006, "MIXED", foreign_message(4)});
    std::stable_sort(evs.begin(), evs.end(), [](const Ev& a, const Ev& b) { return a.t < b.t; });
    record::LogWriter log(path_);
    for (const Ev& e : evs) testing::write_event(log, e.ch, e.t, e.data);
    total_ = static_cast<int64_t>(evs.size());
  }

  static const ChannelRow& row(const std::vector<ChannelRow>& rows, const std::string& ch) {
    for (const ChannelRow& r : rows)
      if (r.channel == ch) return r;
    throw std::runtime_error("no row " + ch);
  }
  std::string copy_with(const std::string& name, const std::function<void(std::string&)>& edit) {
    std::ifstream in(path_, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    edit(bytes);
    std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

  std::string path_;
  int64_t total_ = 0;
};

TEST_F(InspectLog, CountsRatesAndUndecodable) {
  LogSummary sum;
  Traffic t = log_traffic(path_, TimeBase::kReceive, &sum);
  EXPECT_EQ(sum.problem(), "");
  EXPECT_EQ(sum.events, total_);
  EXPECT_EQ(t.messages(), total_);
  auto rows = t.rows();
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end(),
                             [](const ChannelRow& a, const ChannelRow& b) { return a.channel < b.channel; }));

  const ChannelRow& vs = row(rows, "VEHICLE_STATE");
  EXPECT_EQ(vs.type, "vehicle_state_t");
  EXPECT_EQ(vs.count, 102);
  EXPECT_EQ(vs.undecodable, 2);
  EXPECT_NEAR(vs.hz, 100.0, 1e-9);
  EXPECT_NEAR(vs.jitter_ms, 0.0, 1e-9);
  int64_t vs_size = static_cast<int64_t>(encode(vehicle_state(0)).size());
  EXPECT_EQ(vs.bytes, 100 * vs_size + 2 * 20);
  EXPECT_NEAR(vs.kib_per_s, 100.0 * static_cast<double>(vs.bytes) / 102 / 1024, 1e-9);

  const ChannelRow& hb = row(rows, "HEARTBEAT");
  EXPECT_EQ(hb.count, 5);
  EXPECT_NEAR(hb.hz, 2.0, 1e-9);
  EXPECT_NEAR(hb.jitter_ms, 100.0, 1e-9);  // gaps 400, 600, 400, 600 ms

  const ChannelRow& mission = row(rows, "MISSION");
  EXPECT_EQ(mission.count, 1);
  EXPECT_EQ(mission.hz, 0.0);  // one message has no rate
  EXPECT_EQ(row(rows, "DEPTH_IMAGE").type, "depth_image_t");
  EXPECT_NEAR(row(rows, "DEPTH_IMAGE").hz, 10.0, 1e-9);

  EXPECT_EQ(row(rows, "GARBAGE").type, "?");
  EXPECT_EQ(row(rows, "GARBAGE").undecodable, 3);
  EXPECT_EQ(row(rows, "FOREIGN").type, "?");
  EXPECT_EQ(row(rows, "FOREIGN").undecodable, 4);
  EXPECT_NEAR(row(rows, "FOREIGN").hz, 4.0, 1e-9);
  EXPECT_EQ(row(rows, "MIXED").type, "setpoint_t|?");
  EXPECT_EQ(row(rows, "MIXED").undecodable, 1);
}

TEST_F(InspectLog, SimTimeRatesUseUtimeOfDecodableMessages) {
  auto rows = log_traffic(path_, TimeBase::kSim).rows();
  const ChannelRow& vs = row(rows, "VEHICLE_STATE");
  EXPECT_EQ(vs.count, 102);
  EXPECT_EQ(vs.timed, 100);
  EXPECT_NEAR(vs.hz, 200.0, 1e-9);
  EXPECT_EQ(row(rows, "FOREIGN").timed, 0);
  EXPECT_EQ(row(rows, "FOREIGN").hz, 0.0);
}

TEST_F(InspectLog, TableIsAlignedMarkdown) {
  Traffic t = log_traffic(path_, TimeBase::kReceive);
  std::string table = format_table(t.rows());
  std::istringstream in(table);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 2u + 7u);
  for (const std::string& l : lines) {
    EXPECT_EQ(l.size(), lines[0].size()) << l;
    EXPECT_EQ(l.front(), '|');
    EXPECT_EQ(l.back(), '|');
  }
  EXPECT_TRUE(std::regex_search(lines[0], std::regex(R"(^\| channel +\| type +\| count \|\s+Hz \| jitter ms \|\s+KB/s \| undecodable \|$)")))
      << lines[0];
  EXPECT_TRUE(std::regex_match(lines[1], std::regex(R"(\|:-+\|:-+(\|-+:)+\|)"))) << lines[1];
  // Rows follow the channel order; numbers are right-aligned, a rate that is unknown is "-".
  EXPECT_TRUE(std::regex_search(table, std::regex(R"(\| MISSION +\| mission_t +\| +1 \| +- \| +- \| +- \| +0 \|)")));
  EXPECT_TRUE(std::regex_search(table, std::regex(R"(\| VEHICLE_STATE \| vehicle_state_t \| +102 \| +100\.00 \| +0\.000 \|)")));
  std::string summary = format_summary("run.lcm", t);
  EXPECT_EQ(summary.rfind("run.lcm: " + std::to_string(total_) + " messages on 7 channels over 2.000 s (receive time), ", 0), 0u)
      << summary;
}

TEST_F(InspectLog, DumpJsonParsesBackTheFields) {
  std::ostringstream out;
  DumpOptions opt;
  opt.channel = "VEHICLE_STATE";
  opt.json = true;
  ExtractResult r = dump(path_, opt, out);
  EXPECT_EQ(r.written, 102);
  EXPECT_EQ(r.skipped, 2);
  std::istringstream in(out.str());
  std::vector<Json> msgs;
  for (std::string l; std::getline(in, l);) msgs.push_back(Json::parse(l));
  ASSERT_EQ(msgs.size(), 102u);
  const Json& m17 = msgs[17];
  EXPECT_EQ(m17["channel"].str, "VEHICLE_STATE");
  EXPECT_EQ(m17["type"].str, "vehicle_state_t");
  EXPECT_EQ(m17["timestamp"].num, static_cast<double>(kT0 + 170'000));
  EXPECT_EQ(m17["msg"]["utime"].num, 85'000);
  EXPECT_EQ(m17["msg"]["run_id"].num, 7);
  ASSERT_EQ(m17["msg"]["position"].arr.size(), 3u);
  EXPECT_EQ(m17["msg"]["position"][1].num, 34.0);
  EXPECT_EQ(m17["msg"]["position"][2].num, 3.25);
  EXPECT_DOUBLE_EQ(m17["msg"]["yaw"].num, 0.1 * 17);  // shortest round-trip text
  EXPECT_EQ(m17["msg"]["holding"].kind, Json::kBool);
  EXPECT_TRUE(m17["msg"]["holding"].b);
  EXPECT_EQ(msgs[101]["msg"].kind, Json::kNull);
  EXPECT_EQ(msgs[101]["error"].str, "decode failed");

  opt.limit = 2;
  opt.channel = "";
  std::ostringstream few;
  EXPECT_EQ(dump(path_, opt, few).written, 2);
}

TEST_F(InspectLog, JsonStringsArraysAndBytes) {
  auto hb = encode(heartbeat(3));
  const TypeInfo* t = decodable_type(hb.data(), hb.size());
  ASSERT_NE(t, nullptr);
  std::string s;
  ASSERT_TRUE(to_json(*t, hb.data(), static_cast<int>(hb.size()), s));
  Json j = Json::parse(s);
  EXPECT_EQ(j["component"].str, heartbeat(3).component);
  ASSERT_EQ(j["counter_names"].arr.size(), 2u);
  EXPECT_EQ(j["counter_names"][1].str, "decode_errors");
  EXPECT_EQ(j["counter_values"][0].num, 30.0);

  depth_image_t d{};
  d.data_size = 5;
  d.data = {0, 1, 2, 250, 255};
  auto db = encode(d);
  const TypeInfo& dt = *find_type(depth_image_t::getHash());
  s.clear();
  ASSERT_TRUE(to_json(dt, db.data(), static_cast<int>(db.size()), s));
  EXPECT_EQ(Json::parse(s)["data"]["length"].num, 5);
  ConvertOptions full;
  full.full_bytes = true;
  s.clear();
  ASSERT_TRUE(to_json(dt, db.data(), static_cast<int>(db.size()), s, full));
  EXPECT_EQ(Json::parse(s)["data"].arr.size(), 5u);
  EXPECT_EQ(Json::parse(s)["data"][3].num, 250);

  vehicle_state_t v = vehicle_state(1);
  v.yaw = std::nan("");
  auto vb = encode(v);
  s.clear();
  ASSERT_TRUE(to_json(*find_type(vehicle_state_t::getHash()), vb.data(), static_cast<int>(vb.size()), s));
  EXPECT_EQ(Json::parse(s)["yaw"].kind, Json::kNull);
  EXPECT_EQ(json_escape("a\x01\xff"), "\"a\\u0001\\ufffd\"");
}

// A frame of whole millimetres: no return at the top, a ramp below, the range cap in one pixel.
std::vector<float> depth_frame(int w, int h) {
  std::vector<float> d(static_cast<std::size_t>(w) * h, 0.0f);
  for (int v = h / 2; v < h; ++v)
    for (int u = 0; u < w; ++u) d[static_cast<std::size_t>(v) * w + u] = static_cast<float>(1500 + 37 * u + 11 * v) * 0.001f;
  d.back() = 10.0f;
  return d;
}

depth_image_t depth_message(const std::vector<float>& d, int w, int h, mapper::DepthEncoding e) {
  depth_image_t m{};
  m.utime = 1'000'000, m.width = w, m.height = h, m.fx = m.fy = 20, m.cx = w / 2.0, m.cy = h / 2.0;
  m.min_range = 0.2, m.max_range = 10, m.sensor_orientation[0] = 1;
  m.encoding = static_cast<int8_t>(e);
  m.data = mapper::encode_depth(d, e);
  m.data_size = static_cast<int32_t>(m.data.size());
  return m;
}

// Logs written before the zstd default carry float (or raw millimetre) frames under the same type
// fingerprint: detour-inspect and the mapper's decoder read them as they read the new frames.
TEST(InspectDepth, OldFloatDepthLogStillReads) {
  // The fingerprint of depth_image_t in every log so far: a changed one would make old logs foreign.
  EXPECT_EQ(depth_image_t::getHash(), static_cast<int64_t>(0x815272f6e283e53cULL));
  const int w = 40, h = 30;
  const std::vector<float> d = depth_frame(w, h);
  const fs::path dir = fs::path(::testing::TempDir()) / ("inspect_depth_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "old_and_new.lcm").string();
  const std::vector<mapper::DepthEncoding> encodings = {mapper::DepthEncoding::kFloat32M, mapper::DepthEncoding::kUint16Mm,
                                                        mapper::DepthEncoding::kUint16MmZstd};
  {
    record::LogWriter log(path);
    int64_t t = kT0;
    for (auto e : encodings) testing::write_event(log, "DEPTH_IMAGE", t += 33'000, encode(depth_message(d, w, h, e)));
    depth_image_t bad = depth_message(d, w, h, mapper::DepthEncoding::kUint16MmZstd);
    bad.data[bad.data.size() / 2] ^= 0x5a;  // damaged in the log: the message decodes, the frame does not
    testing::write_event(log, "DEPTH_IMAGE", t += 33'000, encode(bad));
  }
  // The mapper's path: every message back to the same millimetres.
  std::vector<std::vector<uint8_t>> logged;
  read_log(path, [&](const LogEvent& ev) { return logged.emplace_back(ev.data, ev.data + ev.size), true; });
  int n = 0;
  for (const auto& bytes : logged) {
    const int k = n++;
    depth_image_t m{};
    ASSERT_GE(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
    std::vector<float> out;
    const std::string why = mapper::decode_depth(m.encoding, m.data.data(), m.data.size(), m.width, m.height, &out);
    if (k == 3) {
      EXPECT_NE(why.find("zstd frame is damaged"), std::string::npos) << why;
      continue;
    }
    ASSERT_EQ(why, "") << "frame " << k;
    for (std::size_t i = 0; i < d.size(); ++i) ASSERT_EQ(std::lround(out[i] * 1000.0), std::lround(d[i] * 1000.0)) << i;
  }
  EXPECT_EQ(n, 4);

  // detour-inspect: the decoded frame in JSON (--bytes: every depth), the same for all three encodings.
  auto r = testing::run(std::string(DETOUR_INSPECT_EXE) + " dump " + path + " --channel DEPTH_IMAGE --json --bytes");
  ASSERT_EQ(r.code, 0) << r.out;
  std::istringstream lines(r.out);
  std::vector<Json> msgs;
  for (std::string line; std::getline(lines, line);) msgs.push_back(Json::parse(line)["msg"]);
  ASSERT_EQ(msgs.size(), 4u);
  const int returns = w * (h - h / 2);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(mapper::encoding_name(encodings[i]));
    EXPECT_EQ(msgs[i]["encoding"].num, static_cast<int>(encodings[i]));
    EXPECT_EQ(msgs[i]["depth_error"].str, "");
    EXPECT_EQ(msgs[i]["depth_returns"].num, returns);
    EXPECT_NEAR(msgs[i]["depth_min_m"].num, 1.5 + 0.011 * (h / 2), 1e-6);
    EXPECT_NEAR(msgs[i]["depth_max_m"].num, 10.0, 1e-6);
    ASSERT_EQ(msgs[i]["depth_m"].arr.size(), d.size());
    for (std::size_t k = 0; k < d.size(); ++k) ASSERT_EQ(msgs[i]["depth_m"][k].num, msgs[0]["depth_m"][k].num) << k;
  }
  EXPECT_NE(msgs[3]["depth_error"].str.find("zstd frame is damaged"), std::string::npos);
  EXPECT_EQ(msgs[3]["depth_returns"].num, 0);
  EXPECT_EQ(msgs[3]["depth_min_m"].kind, Json::kNull);
  EXPECT_EQ(msgs[3]["depth_m"].arr.size(), 0u);

  // CSV: the decoded summary as columns, whatever the encoding.
  const std::string csv = (dir / "depth.csv").string();
  ASSERT_EQ(testing::run(std::string(DETOUR_INSPECT_EXE) + " csv " + path + " --channel DEPTH_IMAGE --out " + csv).code, 0);
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  EXPECT_NE(header.find(",depth_error,depth_returns,depth_min_m,depth_max_m"), std::string::npos) << header;
  std::vector<std::string> tails;
  while (std::getline(in, row)) tails.push_back(row);
  ASSERT_EQ(tails.size(), 4u);
  auto summary = [](const std::string& line) {  // the last four columns
    std::size_t p = line.size();
    for (int k = 0; k < 4; ++k) p = line.rfind(',', p - 1);
    return line.substr(p + 1);
  };
  const std::string want = "," + std::to_string(returns) + ",1.665,10";
  for (int i = 0; i < 3; ++i) EXPECT_EQ(summary(tails[i]), want) << tails[i];
  fs::remove_all(dir);
}

TEST_F(InspectLog, TextFormShortensLongArrays) {
  occupancy_grid_t g{};
  g.width = 10, g.height = 5, g.num_cells = 50;
  g.values.assign(50, 80);
  auto b = encode(g);
  std::string s;
  ASSERT_TRUE(to_text(*find_type(occupancy_grid_t::getHash()), b.data(), static_cast<int>(b.size()), s));
  EXPECT_NE(s.find("  num_cells: 50\n"), std::string::npos) << s;
  EXPECT_NE(s.find("  values: [80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80, …] (50)"), std::string::npos) << s;
  EXPECT_NE(s.find("  target: [0, 0, 0]\n"), std::string::npos) << s;

  std::ostringstream out;
  DumpOptions opt;
  opt.channel = "MISSION";
  dump(path_, opt, out);
  EXPECT_NE(out.str().find("MISSION  +0.000002 s  mission_t"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("  waypoints: [[0, 0, 10], [50, 0, 10], [50, 10, 10]]\n"), std::string::npos) << out.str();
}

TEST_F(InspectLog, CsvHeaderAndRows) {
  const TypeInfo& vt = *find_type(vehicle_state_t::getHash());
  EXPECT_EQ(csv_header(vt),
            "utime,run_id,position_0,position_1,position_2,velocity_0,velocity_1,velocity_2,"
            "acceleration_0,acceleration_1,acceleration_2,orientation_0,orientation_1,orientation_2,"
            "orientation_3,angular_velocity_0,angular_velocity_1,angular_velocity_2,yaw,holding");
  EXPECT_EQ(csv_header(*find_type(mission_t::getHash())), "utime,run_id,num_waypoints,cruise_speed,num_photos");
  EXPECT_EQ(csv_header(*find_type(heartbeat_t::getHash())),
            "utime,run_id,wall_utime,component,pid,state,detail,num_counters");

  std::ostringstream out;
  int opened = 0;
  ExtractResult r = write_csv(path_, "VEHICLE_STATE", [&]() -> std::ostream& { return ++opened, out; });
  EXPECT_EQ(opened, 1);
  EXPECT_EQ(r.written, 100);
  EXPECT_EQ(r.skipped, 2);
  std::istringstream in(out.str());
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 101u);
  EXPECT_EQ(lines[0], csv_header(vt));
  for (const std::string& l : lines) EXPECT_EQ(std::count(l.begin(), l.end(), ','), 19) << l;
  EXPECT_EQ(lines[4], "15000,7,3,6,3.25,0,0,0,0,0,0,1,0,0,0,0,0,0,0.30000000000000004,1");

  // Strings with separators are quoted.
  std::ostringstream hb;
  write_csv(path_, "HEARTBEAT", [&]() -> std::ostream& { return hb; });
  EXPECT_NE(hb.str().find(",\"mapper \"\"main\"\"\n\xc3\xa9\",4242,"), std::string::npos) << hb.str();
}

// The field lists must match lcmtypes/*.lcm exactly: names, order, kind and array shape.
struct ShapeSink : FieldSink {
  std::vector<std::string> fields;  // "name:kind" at the top level
  int depth = 0;
  void add(std::string_view n, const char* kind) {
    if (depth == 0) fields.push_back(std::string(n) + ":" + kind);
  }
  void integer(std::string_view n, int64_t) override { add(n, "int"); }
  void real(std::string_view n, double) override { add(n, "real"); }
  void boolean(std::string_view n, bool) override { add(n, "bool"); }
  void text(std::string_view n, const std::string&) override { add(n, "string"); }
  void bytes(std::string_view n, const std::vector<uint8_t>&) override { add(n, "bytes"); }
  void begin_array(std::string_view n, std::size_t, bool fixed) override {
    if (depth++ == 0) fields.push_back(std::string(n) + (fixed ? ":fixed" : ":variable"));
  }
  void end_array() override { --depth; }
};

TEST(InspectTypes, EveryLcmTypeIsListedWithAllItsFields) {
  std::map<std::string, std::vector<std::string>> expected;
  std::regex field(R"(^\s*(\w+)\s+(\w+)\s*((\[[^\]]+\])*)\s*;)");
  for (const auto& f : fs::directory_iterator(fs::path(source_dir()) / "lcmtypes")) {
    if (f.path().extension() != ".lcm") continue;
    std::ifstream in(f.path());
    std::vector<std::string>& v = expected[f.path().stem().string()];
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (line.find("const ") != std::string::npos || !std::regex_search(line, m, field)) continue;
      std::string type = m[1], dims = m[3];
      if (type == "package" || type == "struct") continue;
      std::string kind = type == "double" || type == "float" ? "real"
                         : type == "boolean"                 ? "bool"
                         : type == "string"                  ? "string"
                         : type == "byte"                    ? "bytes"
                                                             : "int";
      if (!dims.empty() && type != "byte")
        kind = std::regex_match(dims.substr(1, dims.find(']') - 1), std::regex("[0-9]+")) ? "fixed" : "variable";
      v.push_back(std::string(m[2]) + ":" + kind);
    }
  }
  // What detour-inspect adds after the fields: the depth frame decoded (see list(depth_image_t)).
  for (const char* f : {"depth_error:string", "depth_returns:int", "depth_min_m:real", "depth_max_m:real"})
    expected["depth_image_t"].push_back(f);
  ASSERT_EQ(expected.size(), 16u);
  ASSERT_EQ(known_types().size(), expected.size());
  for (const TypeInfo& t : known_types()) {
    SCOPED_TRACE(std::string(t.name));
    ASSERT_TRUE(expected.count(std::string(t.name)));
    ShapeSink shape;
    t.visit_zero(shape);
    EXPECT_EQ(shape.fields, expected[std::string(t.name)]);
    EXPECT_EQ(shape.fields.at(0), "utime:int");  // sim-time rates rely on it
  }
}

TEST(InspectTypes, EveryTypeConvertsAZeroMessage) {
  for (const TypeInfo& t : known_types()) {
    SCOPED_TRACE(std::string(t.name));
    // Encode a zero message through the generated code by way of its fingerprint.
    std::vector<uint8_t> data(8);
    for (int i = 0; i < 8; ++i) data[static_cast<std::size_t>(i)] = static_cast<uint8_t>(uint64_t(t.hash) >> (56 - 8 * i));
    EXPECT_EQ(find_type(*fingerprint(data.data(), data.size())), &t);
    EXPECT_EQ(decodable_type(data.data(), data.size()), nullptr);  // the fingerprint alone is too short
    std::string h = csv_header(t);
    EXPECT_EQ(h.rfind("utime,run_id,", 0), 0u) << h;
  }
  auto b = encode(setpoint_t{});
  std::string s, row;
  const TypeInfo& st = *find_type(setpoint_t::getHash());
  ASSERT_TRUE(to_json(st, b.data(), static_cast<int>(b.size()), s));
  EXPECT_EQ(s, "{\"utime\":0,\"run_id\":0,\"position\":[0,0,0],\"has_velocity\":false,\"velocity\":[0,0,0],"
               "\"yaw\":0,\"max_speed\":0}");
  ASSERT_TRUE(csv_row(st, b.data(), static_cast<int>(b.size()), row));
  std::string header = csv_header(st);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(header.begin(), header.end(), ','));
  b.push_back(0);  // leftover bytes are not a well-formed message
  EXPECT_FALSE(to_json(st, b.data(), static_cast<int>(b.size()), s));
}

TEST(InspectTypes, HostileLengthFieldsAreUndecodableNotACrash) {
  mission_t m{};
  auto b = encode(m);
  for (int i = 0; i < 4; ++i) b[24 + static_cast<std::size_t>(i)] = 0xFF;  // num_waypoints = -1
  EXPECT_EQ(decodable_type(b.data(), b.size()), nullptr);
  occupancy_grid_t g{};
  auto gb = encode(g);
  for (int i = 0; i < 4; ++i) gb[gb.size() - 4 + static_cast<std::size_t>(i)] = 0xFF;  // num_cells = -1
  EXPECT_EQ(decodable_type(gb.data(), gb.size()), nullptr);
  Traffic t;
  t.add("X", 0, gb.data(), static_cast<int>(gb.size()));
  EXPECT_EQ(t.rows().at(0).undecodable, 1);
}

TEST_F(InspectLog, BadInputIsAClearError) {
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto ignore = [](const LogEvent&) { return true; };
  std::string missing = (dir_ / "nope.lcm").string();
  EXPECT_EQ(message([&] { read_log(missing, ignore); }), missing + ": cannot open (No such file or directory)");
  std::string garbage = (dir_ / "garbage.lcm").string();
  std::ofstream(garbage) << "this is not an LCM log at all\n";
  EXPECT_EQ(message([&] { read_log(garbage, ignore); }), garbage + ": not an LCM log (no event sync word at the start)");
  EXPECT_NE(message([&] { read_log(dir_.string(), ignore); }).find("is a directory"), std::string::npos);
  std::string empty = (dir_ / "empty.lcm").string();
  std::ofstream{empty};
  EXPECT_EQ(read_log(empty, ignore).events, 0);

  DumpOptions opt;
  opt.channel = "NOPE";
  std::ostringstream out;
  EXPECT_EQ(message([&] { dump(path_, opt, out); }),
            path_ + ": no channel 'NOPE' (channels: DEPTH_IMAGE, FOREIGN, GARBAGE, HEARTBEAT, MISSION, MIXED, VEHICLE_STATE)");
  EXPECT_EQ(message([&] { write_csv(path_, "FOREIGN", [&]() -> std::ostream& { return out; }); }),
            path_ + ": channel 'FOREIGN' has 4 messages but none of a known type");
  EXPECT_EQ(out.str(), "");
}

TEST_F(InspectLog, TruncatedAndCorruptedLogs) {
  std::string cut = copy_with("cut.lcm", [](std::string& b) { b.resize(b.size() - 10); });
  LogSummary s = read_log(cut, [](const LogEvent&) { return true; });
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(s.events, total_ - 1);
  EXPECT_EQ(s.problem().rfind("truncated: the last ", 0), 0u) << s.problem();

  std::string header_cut = copy_with("header_cut.lcm", [](std::string& b) {
    b += std::string("\xED\xA1\xDA\x01\x00\x00", 6);  // a new event that stops inside its header
  });
  s = read_log(header_cut, [](const LogEvent&) { return true; });
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(s.events, total_);
  EXPECT_EQ(s.file_bytes - s.good_bytes, 6);

  // Junk spliced in after the first event: skipped, and every event is still read.
  int64_t first_end = 28 + static_cast<int64_t>(std::string("VEHICLE_STATE").size() + encode(vehicle_state(0)).size());
  std::string spliced = copy_with("spliced.lcm", [&](std::string& b) {
    b.insert(static_cast<std::size_t>(first_end), std::string(37, 'x'));
  });
  s = read_log(spliced, [](const LogEvent&) { return true; });
  EXPECT_FALSE(s.truncated);
  EXPECT_EQ(s.skipped_bytes, 37);
  EXPECT_EQ(s.events, total_);
  EXPECT_NE(s.problem().find("skipped 37 bytes"), std::string::npos);
}

// ---- the executable ----

std::string exe() { return DETOUR_INSPECT_EXE; }

TEST_F(InspectLog, ExecutableTableDumpCsvAndExitCodes) {
  auto r = testing::run(exe() + " " + path_);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| VEHICLE_STATE | vehicle_state_t |   102 | 100.00 |"), std::string::npos) << r.out;
  r = testing::run(exe() + " --sim-time " + path_);
  EXPECT_NE(r.out.find("(sim time)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\| VEHICLE_STATE \| vehicle_state_t \| +102 \| +200\.00 \|)"))) << r.out;

  r = testing::run(exe() + " dump " + path_ + " --channel HEARTBEAT --json --limit 3");
  EXPECT_EQ(r.code, 0) << r.out;
  std::istringstream in(r.out);
  int lines = 0;
  for (std::string l; std::getline(in, l); ++lines) EXPECT_EQ(Json::parse(l)["msg"]["pid"].num, 4242);
  EXPECT_EQ(lines, 3);

  std::string csv = (dir_ / "vs.csv").string();
  r = testing::run(exe() + " csv " + path_ + " --channel=VEHICLE_STATE --out " + csv);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, csv + ": 100 rows\ndetour-inspect: skipped 2 undecodable messages on VEHICLE_STATE\n");
  std::ifstream f(csv);
  int rows = 0;
  for (std::string l; std::getline(f, l);) ++rows;
  EXPECT_EQ(rows, 101);

  EXPECT_EQ(testing::run(exe() + " --help").code, 0);
  EXPECT_EQ(testing::run(exe()).out, "detour-inspect: missing LOG (see --help)\n");
  EXPECT_EQ(testing::run(exe()).code, 2);
  EXPECT_EQ(testing::run(exe() + " --frobnicate " + path_).code, 2);
  EXPECT_EQ(testing::run(exe() + " --json " + path_).out, "detour-inspect: --json does not apply to the channel table\n");
  EXPECT_EQ(testing::run(exe() + " csv " + path_).code, 2);
  EXPECT_EQ(testing::run(exe() + " dump " + path_ + " --limit -3").code, 2);

  r = testing::run(exe() + " " + (dir_ / "missing.lcm").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  r = testing::run(exe() + " dump " + path_ + " --channel NOPE");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out.rfind("detour-inspect: " + path_ + ": no channel 'NOPE'", 0), 0u) << r.out;

  std::string cut = copy_with("cut.lcm", [](std::string& b) { b.resize(b.size() - 10); });
  r = testing::run(exe() + " " + cut);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("| VEHICLE_STATE |"), std::string::npos);  // what was readable is still shown
  EXPECT_NE(r.out.find("detour-inspect: " + cut + ": truncated: the last "), std::string::npos) << r.out;
}

TEST(InspectSpy, RefusesClearlyWithoutADisplay) {
  std::string spy = source_dir() + "/tools/spy";
  auto r = testing::run("env -u DISPLAY " + spy);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out.rfind("spy: no display: DISPLAY is unset", 0), 0u) << r.out;
  r = testing::run("env DISPLAY=localhost:10.0 " + spy);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("reached over TCP"), std::string::npos) << r.out;
  EXPECT_EQ(testing::run(spy + " --help").code, 0);
  EXPECT_EQ(testing::run(spy + " --frobnicate").code, 2);
}

}  // namespace
}  // namespace detour::inspect
