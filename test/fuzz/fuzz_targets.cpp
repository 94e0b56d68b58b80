// The fuzz targets' bodies (see fuzz_targets.hpp): LCM decoding, the bus's dispatch, the config
// loader, the world and the survey generator.
#include "test/fuzz/fuzz_targets.hpp"

#include <detour/registry.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include <unistd.h>

#include "components/bus.hpp"
#include "components/core/config.hpp"
#include "components/grid_msg.hpp"
#include "components/core/depth_codec.hpp"
#include "mapper/mapper_options.hpp"
#include "planner/master/master.hpp"
#include "components/core/mission.hpp"
#include "sim/world.hpp"
#include "supervisor/inspect.hpp"
#include "test/fuzz/fuzz_input.hpp"

namespace detour::fuzz {
namespace {

// Every type of the registry. The seeds' type bytes (corpus/, regressions/) index this order, so
// types added later come after these, by name.
constexpr std::string_view kSeedOrder[] = {
    "camera_trigger_t", "depth_image_t", "heartbeat_t", "map_request_t",   "mapper_config_t", "master_status_t",
    "mission_t",        "occupancy_grid_t", "path_t",  "plan_request_t", "run_event_t",     "setpoint_t",
    "sim_command_t",    "sim_status_t",  "vehicle_state_t", "lockstep_ack_t"};
constexpr std::size_t kNumTypes = std::tuple_size_v<registry::Types>;

const std::vector<std::string_view>& type_order() {
  static const std::vector<std::string_view> order = [] {
    std::vector<std::string_view> names;
    registry::for_each_type([&](const auto* tag) { names.push_back(registry::Type<std::remove_cvref_t<decltype(*tag)>>::name); });
    auto rank = [](std::string_view n) { return std::find(std::begin(kSeedOrder), std::end(kSeedOrder), n) - std::begin(kSeedOrder); };
    std::stable_sort(names.begin(), names.end(), [&](auto a, auto b) { return rank(a) < rank(b); });
    return names;
  }();
  return order;
}

// Calls f(static_cast<T*>(nullptr)) for the k-th type.
template <class F>
void with_type(std::size_t k, F&& f) {
  registry::for_each_type([&](const auto* tag) {
    using Msg = std::remove_cvref_t<decltype(*tag)>;
    if (registry::Type<Msg>::name == type_order()[k]) f(static_cast<Msg*>(nullptr));
  });
}

// The message bytes an input stands for: data[1..], after the type's fingerprint when data[0]'s
// high bit is set.
template <class Msg>
std::vector<uint8_t> message_bytes(const uint8_t* data, std::size_t size) {
  std::vector<uint8_t> out;
  if (data[0] & 0x80) {
    const auto h = static_cast<uint64_t>(Msg::getHash());
    for (int i = 7; i >= 0; --i) out.push_back(static_cast<uint8_t>(h >> (8 * i)));
  }
  out.insert(out.end(), data + 1, data + size);
  return out;
}

template <class Msg>
std::string describe(const char* what) {
  return std::string(Msg::getTypeName()) + ": " + what;
}

template <class Msg>
void check_decode(const std::vector<uint8_t>& bytes) {
  const int n = static_cast<int>(bytes.size());
  Msg m{};
  const bool ok = decode_message(bytes.data(), n, m);
  // detour-inspect's converters decode the same bytes and must agree on what is well-formed.
  const inspect::TypeInfo* type = inspect::find_type(Msg::getHash());
  if (type == nullptr) throw Violation(describe<Msg>("detour-inspect does not know the type"));
  std::string json, text, csv;
  const bool json_ok = inspect::to_json(*type, bytes.data(), n, json);
  const bool text_ok = inspect::to_text(*type, bytes.data(), n, text);
  const bool csv_ok = inspect::csv_row(*type, bytes.data(), n, csv);
  if (json_ok != ok || text_ok != ok || csv_ok != ok)
    throw Violation(describe<Msg>(ok ? "decodes, but detour-inspect rejects it" : "detour-inspect accepts what decode_message rejects"));
  if (!ok) return;
  // What decodes re-encodes to the very same bytes (nothing lost, nothing invented).
  if (m.getEncodedSize() != n) throw Violation(describe<Msg>("getEncodedSize differs from the decoded size"));
  std::vector<uint8_t> again(bytes.size());
  if (m.encode(again.data(), 0, n) != n) throw Violation(describe<Msg>("re-encoding failed"));
  if (again != bytes) throw Violation(describe<Msg>("re-encoded bytes differ"));
  Msg back{};
  if (!decode_message(again.data(), n, back)) throw Violation(describe<Msg>("re-encoded bytes do not decode"));
}

// What a subscriber typically does with a message, so bad contents show up as crashes here.
template <class Msg>
void use(const Msg&) {}
void use(const occupancy_grid_t& m) {
  if (!grid_problem(m).empty()) return;
  const Grid2D g = to_grid(m);
  if (g.cells.size() != static_cast<std::size_t>(g.width) * g.height)
    throw Violation("occupancy_grid_t: grid_problem() accepted a grid whose cells do not match");
  volatile int8_t v = g.value_at(g.origin_x + 0.5 * g.resolution, g.origin_y + 0.5 * g.resolution);
  v = g.at(g.width - 1, g.height - 1);
  (void)v;
}
void use(const depth_image_t& m) {
  if (m.data.size() != static_cast<std::size_t>(std::max(0, m.data_size)))
    throw Violation("depth_image_t: data does not hold data_size bytes");
  // The mapper's decoder (every encoding; zstd from arbitrary bytes): a reason or a whole frame.
  std::vector<float> depth;
  const std::string why = mapper::decode_depth(m.encoding, m.data.data(), m.data.size(), m.width, m.height, &depth);
  if (why.empty() && depth.size() != static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height))
    throw Violation("depth_image_t: decode_depth accepted a frame of the wrong size");
  if (why.empty() && m.encoding != depth_image_t::ENCODING_FLOAT32_M)
    for (float d : depth)
      if (!(d >= 0.0f && d <= 65.535f)) throw Violation("depth_image_t: a millimetre frame decoded outside [0, 65.535] m");
}
void use(const heartbeat_t& m) {
  if (m.counter_names.size() != static_cast<std::size_t>(m.num_counters) ||
      m.counter_values.size() != static_cast<std::size_t>(m.num_counters))
    throw Violation("heartbeat_t: counters do not hold num_counters entries");
}
void use(const mission_t& m) {
  if (m.waypoints.size() != static_cast<std::size_t>(m.num_waypoints) ||
      m.photo_positions.size() != static_cast<std::size_t>(m.num_photos))
    throw Violation("mission_t: arrays do not hold their counts");
  for (const auto& w : m.waypoints)
    if (w.size() != 3) throw Violation("mission_t: a waypoint is not 3 numbers");
}
void use(const path_t& m) {
  if (m.points.size() != static_cast<std::size_t>(m.num_points)) throw Violation("path_t: points do not hold num_points");
  for (const auto& p : m.points)
    if (p.size() != 3) throw Violation("path_t: a point is not 3 numbers");
}

struct BusFixture {
  Bus bus{"memq://"};
  int64_t handled = 0;
  BusFixture() {
    for (std::size_t k = 0; k < kNumTypes; ++k)
      with_type(k, [&](auto* tag) {
        using Msg = std::remove_pointer_t<decltype(tag)>;
        bus.subscribe<Msg>(Msg::getTypeName(), std::function<void(const Msg&)>([this](const Msg& m) {
                             use(m);
                             ++handled;
                           }));
      });
  }
};

// ---- config ----

template <class T>
void load_strictly(const config::Document& doc, const char* section) {
  try {
    T opts = config::load<T>(doc, section);
    (void)config::dump(opts);
  } catch (const config::Error&) {
  }
}

void check_mission_output(const MissionSpec& spec, const Mission& m);

}  // namespace

int fuzz_lcm_decode(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  with_type((data[0] & 0x7f) % kNumTypes, [&](auto* tag) {
    using Msg = std::remove_pointer_t<decltype(tag)>;
    check_decode<Msg>(message_bytes<Msg>(data, size));
  });
  return 0;
}

int fuzz_bus_dispatch(const uint8_t* data, std::size_t size) {
  static BusFixture* fixture = new BusFixture();  // one LCM instance for the whole run
  if (size == 0) return 0;
  Bus& bus = fixture->bus;
  const int64_t before = bus.received() + bus.decode_errors() + bus.foreign_run();
  const int64_t handled_before = fixture->handled, received_before = bus.received();
  with_type((data[0] & 0x7f) % kNumTypes, [&](auto* tag) {
    using Msg = std::remove_pointer_t<decltype(tag)>;
    const std::vector<uint8_t> bytes = message_bytes<Msg>(data, size);
    bus.publish_bytes(Msg::getTypeName(), bytes.data(), static_cast<int>(bytes.size()));
  });
  int dispatched = 0;
  for (int i = 0; i < 10 && dispatched == 0; ++i) dispatched += bus.handle(0);
  if (dispatched != 1) throw Violation("bus: published once, dispatched " + std::to_string(dispatched) + " times");
  const int64_t after = bus.received() + bus.decode_errors() + bus.foreign_run();
  if (after != before + 1) throw Violation("bus: a dispatched message was neither received nor counted as an error");
  if (fixture->handled - handled_before != bus.received() - received_before)
    throw Violation("bus: a received message did not reach its handler");
  return 0;
}

int fuzz_config(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  config::Document doc;
  try {
    doc = config::Document::from_string(text, "fuzz.yaml");
  } catch (const config::Error&) {
    return 0;
  }
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("#set ", 0) != 0) continue;
    try {
      doc.apply_set(line.substr(5));
    } catch (const config::Error&) {
    }
  }
  (void)doc.to_string();
  (void)doc.source_of("world.obstacles[0].center");
  load_strictly<sim::WorldSpec>(doc, "world");
  load_strictly<MasterOptions>(doc, "master");
  load_strictly<mapper::MapperOptions>(doc, "mapper");
  try {
    const MissionSpec spec = load_mission(doc);
    (void)dump_mission(spec);
    const Mission m = build_mission(spec);
    check_mission_output(spec, m);
  } catch (const config::Error&) {
  }
  return 0;
}

int fuzz_world(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::WorldSpec spec;
  try {
    // As load_world_file(), without touching the file system.
    const config::Document doc = config::Document::from_string(text, "world.yaml");
    const config::Section s = doc.section("world");
    if (!s.exists()) return 0;
    config::load(s, spec);
  } catch (const config::Error&) {
    return 0;
  }
  std::unique_ptr<sim::World> world;
  try {
    world = std::make_unique<sim::World>(spec);
  } catch (const config::Error&) {
    throw Violation("world: World() rejects a spec that config::load accepted");
  }
  std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {0, 0, 5}, {50, 0, 5}, {-3, 7, 1e4}};
  for (const auto& o : world->obstacles()) {
    points.push_back(o.center);
    points.push_back(o.center + Eigen::Vector3d(o.half_extents.x() + 1.0, 0, 0));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    int nearest = -3;
    const double c = world->clearance(p, &nearest);
    if (std::isnan(c)) throw Violation("world: clearance is NaN");
    if (world->obstacles().empty() ? (c != sim::kInf || nearest != -1)
                                   : (nearest < 0 || nearest >= static_cast<int>(world->obstacles().size())))
      throw Violation("world: clearance names no obstacle");
    // An obstacle's centre is inside it.
    if (i >= 4 && (i - 4) % 2 == 0 && c > 1e-9 * (1.0 + p.norm()))
      throw Violation("world: clearance at an obstacle's centre is " + std::to_string(c));
    (void)world->clearance_2d(p.x(), p.y(), p.z());
    int hit = -3;
    const double t = world->raycast(Eigen::Vector3d(0, 0, 5), p - Eigen::Vector3d(0, 0, 5), 1e3, &hit);
    if (std::isnan(t) || (std::isfinite(t) && !(t > 0 && t <= 1e3))) throw Violation("world: ray distance out of range");
  }
  return 0;
}

namespace {

MissionSpec spec_from_bytes(ByteReader& r) {
  MissionSpec spec;
  const uint8_t flags = r.u8();
  spec.type = (flags & 1) ? "waypoints" : "survey";
  spec.stripe_direction = (flags & 2) ? "angle" : "longest_edge";
  spec.cruise_speed = r.in(0.1, 30.0);
  if (spec.type == "waypoints") {
    spec.waypoints.clear();
    const int n = 2 + r.u8() % 5;
    for (int i = 0; i < n; ++i) spec.waypoints.emplace_back(r.coordinate(), r.coordinate(), r.in(0.0, 1000.0));
    spec.photo_spacing_m = r.in(0.0, 10000.0);
    return spec;
  }
  spec.altitude = r.in(0.0, 10000.0);
  spec.front_overlap_pct = r.in(0.0, 100.0);
  spec.side_overlap_pct = r.in(0.0, 100.0);
  spec.stripe_angle_deg = r.in(-360.0, 360.0);
  spec.camera.sensor_width_mm = r.in(0.1, 100.0);
  spec.camera.sensor_height_mm = r.in(0.1, 100.0);
  spec.camera.focal_length_mm = r.in(0.1, 1000.0);
  spec.camera.image_width_px = r.in_int(1, 100000);
  spec.camera.image_height_px = r.in_int(1, 100000);
  const int n = 3 + r.u8() % 10;
  for (int i = 0; i < n; ++i) spec.polygon.emplace_back(r.coordinate(), r.coordinate());
  return spec;
}

void check_mission_output(const MissionSpec& spec, const Mission& m) {
  // Bounded output: build_mission() is called on every start; a few hundred thousand points at most.
  if (m.waypoints.size() > 1'000'000 || m.photos.size() > 1'000'000)
    throw Violation("mission: " + std::to_string(m.waypoints.size()) + " waypoints, " +
                    std::to_string(m.photos.size()) + " photos");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  if (spec.type == "survey") {
    for (const auto& p : spec.polygon) {
      lo.head<2>() = lo.head<2>().cwiseMin(p);
      hi.head<2>() = hi.head<2>().cwiseMax(p);
    }
    lo.z() = hi.z() = spec.altitude;
    if (spec.cover_edges) {  // stripes and photos reach past the polygon, less than half a footprint each way
      const SurveyGeometry g = survey_geometry(spec);
      const double grow = g.footprint_front_m + g.footprint_side_m;
      lo.head<2>().array() -= grow;
      hi.head<2>().array() += grow;
    }
  } else {
    for (const auto& p : spec.waypoints) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  const double tol = 1e-6 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
  for (const auto* list : {&m.waypoints, &m.photos})
    for (const auto& p : *list) {
      if (!p.allFinite()) throw Violation("mission: a point is not finite");
      if ((p.array() < lo.array() - tol).any() || (p.array() > hi.array() + tol).any())
        throw Violation("mission: a point lies outside the polygon's (or waypoints') bounding box (a survey's grown by its footprint)");
    }
}

}  // namespace

int fuzz_survey(const uint8_t* data, std::size_t size) {
  ByteReader r(data, size);
  const MissionSpec spec = spec_from_bytes(r);
  try {
    const Mission m = build_mission(spec);
    check_mission_output(spec, m);
  } catch (const config::Error&) {
  }
  return 0;
}

int fuzz_inspect_log(const uint8_t* data, std::size_t size) {
  // One file per process, rewritten for every input (read_log takes a path).
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("detour-fuzz-log-" + std::to_string(::getpid()) + ".lcm")).string();
  static const struct Cleanup {
    ~Cleanup() { std::remove(path.c_str()); }
  } cleanup;
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    inspect::Traffic traffic(size % 2 ? inspect::TimeBase::kSim : inspect::TimeBase::kReceive);
    int64_t events = 0;
    std::string first_channel;
    const inspect::LogSummary sum = inspect::read_log(path, [&](const inspect::LogEvent& e) {
      if (e.index != events) throw Violation("inspect: events out of order");
      if (e.size < 0 || (e.size > 0 && e.data == nullptr)) throw Violation("inspect: an event without its data");
      if (events++ == 0) first_channel = e.channel;
      traffic.add(e.channel, e.timestamp, e.data, e.size);
      return true;
    });
    if (sum.events != events || sum.file_bytes != static_cast<int64_t>(size) || sum.good_bytes > sum.file_bytes ||
        sum.skipped_bytes > sum.file_bytes)
      throw Violation("inspect: summary does not add up");
    (void)sum.problem();
    (void)inspect::format_table(traffic.rows());
    (void)inspect::format_summary("fuzz", traffic);
    if (events == 0) return 0;
    std::ostringstream out;
    inspect::DumpOptions opt;
    opt.json = size % 3 == 0;
    opt.convert.full_bytes = size % 5 == 0;
    (void)inspect::dump(path, opt, out);
    std::ostringstream csv;
    (void)inspect::write_csv(path, first_channel, [&]() -> std::ostream& { return csv; });
  } catch (const inspect::InputError&) {
  }
  return 0;
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {{"lcm_decode", fuzz_lcm_decode},
                                          {"bus_dispatch", fuzz_bus_dispatch},
                                          {"config", fuzz_config},
                                          {"world", fuzz_world},
                                          {"survey", fuzz_survey},
                                          {"inspect_log", fuzz_inspect_log}};
  return all;
}

}  // namespace detour::fuzz
