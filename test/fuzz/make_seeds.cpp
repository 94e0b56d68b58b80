// Writes the seed corpora (test/fuzz/corpus/<target>/): real messages as lcm-gen encodes them,
// the repo's config files, and survey specs in fuzz_survey's byte format.
// Usage: fuzz_make_seeds SOURCE_DIR OUT_DIR   (tools/fuzz --seeds runs it)
#include <detour/camera_trigger_t.hpp>
#include <detour/depth_image_t.hpp>
#include <detour/heartbeat_t.hpp>
#include <detour/lockstep_ack_t.hpp>
#include <detour/map_request_t.hpp>
#include <detour/mapper_config_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/mission_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/setpoint_t.hpp>
#include <detour/sim_command_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "components/core/depth_codec.hpp"
#include "mapper/mapper_options.hpp"
#include "planner/master/master.hpp"
#include "components/core/mission.hpp"
#include "sim/world.hpp"
#include "lcmtypes/record_stream.hpp"
#include "test/fuzz/fuzz_input.hpp"

namespace fs = std::filesystem;
using namespace detour;

namespace {

fs::path g_out;

void write(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  fs::create_directories(g_out / target);
  std::ofstream f(g_out / target / name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
void write_text(const std::string& target, const std::string& name, const std::string& text) {
  write(target, name, std::vector<uint8_t>(text.begin(), text.end()));
}

// Every message written, for the log seeds: channel (the type name in capitals) and encoded bytes.
std::vector<std::pair<std::string, std::vector<uint8_t>>> g_events;

// The type index in fuzz_targets.cpp's list (high bit: the target prepends the fingerprint).
template <class Msg>
void write_message(int type_index, const std::string& name, const Msg& m) {
  const std::vector<uint8_t> buf = encode_message(m);
  std::vector<uint8_t> seed = {static_cast<uint8_t>(type_index | 0x80)};
  seed.insert(seed.end(), buf.begin() + 8, buf.end());  // without the fingerprint
  for (const char* t : {"lcm_decode", "bus_dispatch"}) write(t, name, seed);
  std::string channel = Msg::getTypeName();
  channel.resize(channel.size() - 2);  // without "_t"
  std::transform(channel.begin(), channel.end(), channel.begin(), ::toupper);
  g_events.emplace_back(channel, buf);
}

// LCM logs as lcm-logger writes them (byte for byte: the record stream's writer), whole and damaged.
std::vector<uint8_t> write_log(const std::vector<std::pair<std::string, std::vector<uint8_t>>>& events) {
  const fs::path tmp = fs::temp_directory_path() / "detour-make-seeds.lcm";
  {
    record::LogWriter log(tmp.string());
    int64_t t = 1'700'000'000'000'000;
    for (const auto& [channel, bytes] : events) log.write(channel, t += 10'000, bytes);
  }
  std::ifstream f(tmp, std::ios::binary);
  std::vector<uint8_t> out{std::istreambuf_iterator<char>(f), {}};
  fs::remove(tmp);
  return out;
}

void log_seeds() {
  write("inspect_log", "all_types.lcm", write_log(g_events));
  std::vector<std::pair<std::string, std::vector<uint8_t>>> states;
  for (const auto& e : g_events)
    if (e.first == "VEHICLE_STATE" || e.first == "SIM_STATUS") states.push_back(e), states.push_back(e);
  write("inspect_log", "states.lcm", write_log(states));
  std::vector<uint8_t> damaged = write_log(states);
  damaged.insert(damaged.begin() + static_cast<long>(damaged.size() / 2), {0xED, 0xA1, 0xDA, 0x01, 0, 0, 7});
  damaged.resize(damaged.size() - 9);  // cut inside the last event
  write("inspect_log", "damaged.lcm", damaged);
  write("inspect_log", "empty.lcm", {});
}

void set3(double* a, double x, double y, double z) { a[0] = x, a[1] = y, a[2] = z; }

void lcm_seeds() {
  camera_trigger_t ct{};
  ct.utime = 12'000'000, ct.run_id = 42, ct.index = 3, ct.reflown = 1;
  set3(ct.planned, 15, 0, 5), set3(ct.actual, 15.2, 0.1, 5.0);
  write_message(0, "camera_trigger", ct);

  depth_image_t di{};
  di.utime = 1'000'000, di.run_id = 42, di.frame_index = 7, di.width = 8, di.height = 6;
  di.fx = di.fy = 6.0, di.cx = 4, di.cy = 3, di.min_range = 0.2, di.max_range = 10;
  di.encoding = depth_image_t::ENCODING_UINT16_MM;
  set3(di.sensor_position, 0, 0, 5);
  di.sensor_orientation[0] = 0.5, di.sensor_orientation[1] = -0.5, di.sensor_orientation[2] = 0.5,
  di.sensor_orientation[3] = -0.5;
  di.data_size = di.width * di.height * 2;
  di.data.resize(static_cast<std::size_t>(di.data_size));
  for (std::size_t i = 0; i < di.data.size(); ++i) di.data[i] = static_cast<uint8_t>(i * 37);
  write_message(1, "depth_image", di);
  // The simulator's default encoding: millimetres as one zstd frame (components/core/depth_codec.hpp).
  std::vector<float> depth_m(static_cast<std::size_t>(di.width * di.height));
  for (std::size_t i = 0; i < depth_m.size(); ++i) depth_m[i] = i % 5 == 0 ? 0.0f : 1.0f + 0.25f * static_cast<float>(i % 7);
  di.encoding = depth_image_t::ENCODING_UINT16_MM_ZSTD;
  di.data = mapper::encode_depth(depth_m, mapper::DepthEncoding::kUint16MmZstd);
  di.data_size = static_cast<int32_t>(di.data.size());
  write_message(1, "depth_image_zstd", di);
  di.data[di.data.size() / 2] ^= 0x40;  // damaged: refused by the frame checksum
  write_message(1, "depth_image_zstd_damaged", di);
  di.encoding = depth_image_t::ENCODING_UINT16_MM;
  di.data_size = 0, di.data.clear();
  write_message(1, "depth_image_empty", di);

  heartbeat_t hb{};
  hb.utime = 3'000'000, hb.run_id = 42, hb.wall_utime = 1'700'000'000'000'000, hb.component = "detour-mapper";
  hb.pid = 1234, hb.state = heartbeat_t::STATE_READY, hb.detail = "ok";
  hb.counter_names = {"frames", "maps"}, hb.counter_values = {120, 30}, hb.num_counters = 2;
  write_message(2, "heartbeat", hb);
  hb.counter_names.clear(), hb.counter_values.clear(), hb.num_counters = 0, hb.detail = "";
  write_message(2, "heartbeat_empty", hb);

  map_request_t mr{};
  mr.utime = 5, mr.run_id = 42, mr.request_id = 2, mr.maximize_map = 1;
  write_message(3, "map_request", mr);

  mapper_config_t mc{};
  mc.run_id = 42, mc.band_min_z = 3.5, mc.band_max_z = 6.5;
  write_message(4, "mapper_config", mc);

  master_status_t ms{};
  ms.utime = 9, ms.run_id = 42, ms.mode = master_status_t::MODE_AVOIDING, ms.waypoint_index = 5, ms.num_waypoints = 17;
  set3(ms.target, 30, 2, 5), ms.deviation = 1.2, ms.path_cost = 33.5, ms.request_id = 2, ms.reason = "blocked ahead";
  write_message(5, "master_status", ms);

  mission_t mi{};
  mi.run_id = 42, mi.cruise_speed = 4;
  mi.waypoints = {{0, 0, 5}, {50, 0, 5}}, mi.num_waypoints = 2;
  mi.photo_positions = {{0, 0, 5}, {25, 0, 5}, {50, 0, 5}}, mi.num_photos = 3;
  write_message(6, "mission", mi);

  occupancy_grid_t og{};
  og.utime = 4, og.run_id = 42, og.origin_x = -1, og.origin_y = -1, og.resolution = 0.2, og.width = 5, og.height = 4;
  og.d_corner = 6, og.d_safe = 3, set3(og.target, 20, 0, 5), og.num_cells = 20;
  og.values.assign(20, 0);
  og.values[3] = 30, og.values[7] = 80, og.values[8] = 100, og.values[19] = -1;
  write_message(7, "occupancy_grid", og);

  path_t pa{};
  pa.utime = 8, pa.run_id = 42, pa.request_id = 2, pa.plan_id = 5;
  pa.points = {{10, 0, 5}, {14, 3, 5}, {20, 0, 5}}, pa.num_points = 3;
  pa.length = 11.0, pa.cost = 12.0, pa.iterations = 900, pa.planning_time_us = 1500;
  pa.status = path_t::STATUS_EXACT, pa.map_utime = 7;
  write_message(8, "path", pa);

  plan_request_t pr{};
  pr.run_id = 42, pr.request_id = 2, pr.active = 1;
  set3(pr.start, 10, 0, 5), set3(pr.target, 20, 0, 5);
  write_message(9, "plan_request", pr);

  run_event_t re{};
  re.utime = 1, re.run_id = 42, re.event = run_event_t::EVENT_COLLIDED, re.component = "detour-sim";
  re.detail = "obstacle 0 (box: pillar)";
  write_message(10, "run_event", re);

  setpoint_t sp{};
  sp.run_id = 42, set3(sp.position, 12, 0, 5), sp.has_velocity = 1, set3(sp.velocity, 4, 0, 0), sp.max_speed = 4;
  write_message(11, "setpoint", sp);

  sim_command_t sc{};
  sc.run_id = 42, sc.command = sim_command_t::COMMAND_GUST, set3(sc.gust_force, 3, 0, 0), sc.gust_duration = 1;
  write_message(12, "sim_command", sc);

  sim_status_t ss{};
  ss.utime = 2'000'000, ss.run_id = 42, ss.real_time_factor = 1, ss.achieved_rtf = 0.98, ss.ready = 1;
  ss.collided = 1, ss.collision_utime = 1'900'000, set3(ss.collision_point, 17, 0, 5);
  ss.collision_object = "obstacle 0 (box)", ss.steps = 500;
  write_message(13, "sim_status", ss);

  vehicle_state_t vs{};
  vs.utime = 2'000'000, vs.run_id = 42, set3(vs.position, 10, 0.5, 5), set3(vs.velocity, 4, 0, 0);
  vs.orientation[0] = 1, vs.yaw = 0.1;
  write_message(14, "vehicle_state", vs);

  lockstep_ack_t la{};
  la.utime = 2'010'000, la.run_id = 42, la.component = "mapper", la.progress = 1234, la.mission_started = 1;
  write_message(15, "lockstep_ack", la);
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string stem_of(const fs::path& config_dir, const fs::path& p) {
  std::string s = fs::relative(p, config_dir).replace_extension().string();
  std::replace(s.begin(), s.end(), '/', '_');
  return s;
}

void config_seeds(const fs::path& source) {
  const fs::path dir = source / "config";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const std::string name = stem_of(dir, p);
    write_text("config", name + ".yaml", read_file(p));
    if (p.parent_path().filename() == "worlds") write_text("world", name + ".yaml", read_file(p));
    if (p.parent_path().filename() == "scenarios") {  // includes resolved: every section at once
      const std::string merged = config::Document::load_file(p.string()).to_string();
      write_text("config", name + "_merged.yaml", merged);
    }
  }
  write_text("config", "sets.yaml",
             "# --set overrides travel as comments\n#set mission.type=survey\n"
             "#set mission.polygon=[[0, 0], [40, 0], [40, 30], [0, 30]]\n#set mission.altitude=12\n"
             "#set master.increment_m=2.5\n#set mapper.inflation=round\n#set world.obstacles=[{type: sphere, "
             "center: [5, 5, 5], radius: 2}]\n");
  write_text("world", "shapes.yaml",
             "world:\n  ground: false\n  obstacles:\n"
             "    - {type: box, center: [10, 0], size: [2, 1, 25], yaw_deg: 30}\n"
             "    - {type: cylinder, name: mast, center: [20, 5, 3], radius: 0.5, height: 12, yaw_deg: -90}\n"
             "    - {type: sphere, center: [30, -4, 6], radius: 2.5}\n");
}

// libFuzzer dictionaries: every declared key (last path part) and choice, plus YAML's own tokens.
template <class T>
void add_keys(T opts, std::vector<std::string>* words) {
  for (const auto& p : config::describe(opts)) {
    words->push_back(p.key.substr(p.key.find_last_of('.') + 1) + ":");
    if (p.type == "choice")  // "{a, b}"
      for (std::size_t i = 1; i < p.range.size();) {
        const std::size_t end = std::min(p.range.find(',', i), p.range.size() - 1);
        std::string w = p.range.substr(i, end - i);
        w.erase(0, w.find_first_not_of(' '));
        words->push_back(w);
        i = end + 1;
      }
  }
}
void write_dict(const std::string& name, std::vector<std::string> words) {
  for (const char* t : {"- ", ": ", "[", "]", "{", "}", ", ", "&a ", "*a", "? ", "!!str ", "~", "|\n", ">\n",
                        "\"", "'", "#set ", "\n  ", "\n    - ", ".nan", ".inf", "-.inf", "1e308", "4294967297",
                        "-2147483649", "0x7fffffff", "true", "false", "null"})
    words.push_back(t);
  std::sort(words.begin(), words.end());
  words.erase(std::unique(words.begin(), words.end()), words.end());
  std::ofstream f(g_out.parent_path() / (name + ".dict"));
  f << "# libFuzzer dictionary for fuzz_" << name << ", written by fuzz_make_seeds (tools/fuzz --seeds)\n";
  for (const auto& w : words) {
    std::string q;  // libFuzzer's escapes: \\, \" and \xAB
    for (char c : w) {
      if (c == '\\' || c == '"') q += '\\', q += c;
      else if (c == '\n') q += "\\x0A";
      else q += c;
    }
    f << "\"" << q << "\"\n";
  }
}

void dictionaries() {
  std::vector<std::string> world_words = {"world:", "obstacles:", "include:"};
  add_keys(sim::WorldSpec{}, &world_words);
  add_keys(sim::ObstacleSpec{}, &world_words);
  std::vector<std::string> words = world_words;
  for (const char* s : {"mission:", "master:", "mapper:", "waypoints:", "polygon:"}) words.push_back(s);
  add_keys(MissionSpec{}, &words);
  add_keys(MasterOptions{}, &words);
  add_keys(mapper::MapperOptions{}, &words);
  write_dict("world", world_words);
  write_dict("config", words);
}

// fuzz_survey's layout (spec_from_bytes in fuzz_targets.cpp).
std::vector<uint8_t> survey_seed(double altitude, double front, double side, double angle_deg, bool by_angle,
                                 const std::vector<std::pair<double, double>>& polygon) {
  fuzz::ByteWriter w;
  w.u8(by_angle ? 2 : 0);
  w.in(0.1, 30.0, 4.0);
  w.in(0.0, 10000.0, altitude);
  w.in(0.0, 100.0, front);
  w.in(0.0, 100.0, side);
  w.in(-360.0, 360.0, angle_deg);
  w.in(0.1, 100.0, 13.2), w.in(0.1, 100.0, 8.8), w.in(0.1, 1000.0, 8.8);
  w.in_int(1, 5472), w.in_int(1, 3648);
  w.u8(static_cast<uint8_t>(polygon.size() - 3));
  for (const auto& [x, y] : polygon) w.coordinate(x), w.coordinate(y);
  return w.out;
}

void survey_seeds() {
  write("survey", "field", survey_seed(20, 75, 60, 0, false, {{10, -20}, {70, -20}, {70, 20}, {10, 20}}));
  write("survey", "triangle_angle", survey_seed(30, 80, 70, 33, true, {{0, 0}, {100, 10}, {20, 80}}));
  write("survey", "concave_l", survey_seed(10, 60, 50, 0, false, {{0, 0}, {60, 0}, {60, 20}, {20, 20}, {20, 60}, {0, 60}}));
  write("survey", "comb_angle",
        survey_seed(8, 70, 65, 90, true, {{0, 0}, {50, 0}, {50, 40}, {40, 40}, {40, 10}, {30, 10}, {30, 40}, {0, 40}}));
  fuzz::ByteWriter w;  // the paper's line with photos every 5 m
  w.u8(1);
  w.in(0.1, 30.0, 4.0);
  w.u8(0);
  for (double v : {0.0, 0.0}) w.coordinate(v);
  w.in(0.0, 1000.0, 5.0);
  for (double v : {50.0, 0.0}) w.coordinate(v);
  w.in(0.0, 1000.0, 5.0);
  w.in(0.0, 10000.0, 5.0);
  write("survey", "line50", w.out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SOURCE_DIR OUT_DIR\n", argv[0]);
    return 2;
  }
  g_out = argv[2];
  lcm_seeds();
  log_seeds();
  config_seeds(argv[1]);
  survey_seeds();
  dictionaries();
  return 0;
}
