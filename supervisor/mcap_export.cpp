// Conversion of detour messages to Foxglove's JSON topics and the log-to-MCAP export (see
// mcap_export.hpp). The LCM JSON comes from inspect::to_json (one field list for every tool).
#include "supervisor/mcap_export.hpp"

#include "components/core/depth_codec.hpp"

#include <cctype>

#include <detour/lcm_json_schemas.hpp>
#include <detour/registry.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <stdexcept>

#include "components/bus.hpp"
#include "components/core/config.hpp"
#include "supervisor/mcap_writer.hpp"

namespace detour::mcap {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

json stamp(int64_t utime) {
  if (utime < 0) utime = 0;
  return {{"sec", utime / 1'000'000}, {"nsec", (utime % 1'000'000) * 1000}};
}
json vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json quat_wxyz(const double* q) { return {{"x", q[1]}, {"y", q[2]}, {"z", q[3]}, {"w", q[0]}}; }
json pose(const json& position, const json& orientation) { return {{"position", position}, {"orientation", orientation}}; }
json identity() { return {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}; }
json yaw_quat(double yaw) { return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}; }
json color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
json zero_duration() { return {{"sec", 0}, {"nsec", 0}}; }

// A foxglove.SceneEntity with every list the schema requires.
json entity(int64_t utime, const std::string& id, const std::string& frame) {
  json e = {{"timestamp", stamp(utime)}, {"frame_id", frame}, {"id", id}, {"lifetime", zero_duration()},
            {"frame_locked", false}, {"metadata", json::array()}};
  for (const char* k : {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"})
    e[k] = json::array();
  return e;
}
json scene(json entities) { return {{"deletions", json::array()}, {"entities", std::move(entities)}}; }

// An entity holding one line strip through points (x, y, z triples) in the world frame.
json line_entity(int64_t utime, const std::string& id, const std::vector<std::vector<double>>& points, const json& rgba,
                 double thickness) {
  json pts = json::array();
  for (const auto& p : points)
    if (p.size() == 3) pts.push_back(vec3(p[0], p[1], p[2]));
  json e = entity(utime, id, "world");
  e["lines"].push_back({{"type", 0}, {"pose", pose(vec3(0, 0, 0), identity())}, {"thickness", thickness},
                        {"scale_invariant", false}, {"points", std::move(pts)}, {"color", rgba},
                        {"colors", json::array()}, {"indices", json::array()}});
  return e;
}

json log_entry(int64_t utime, int level, const std::string& message, const std::string& name) {
  return {{"timestamp", stamp(utime)}, {"level", level}, {"message", message}, {"name", name}, {"file", ""}, {"line", 0}};
}

const char* mode_name(int8_t m) {
  static const char* names[] = {"IDLE", channel::kMission, "AVOIDING", "RETURNING", "HOLDING", "DONE", "ABORTED"};
  return m >= 0 && m <= 6 ? names[m] : "?";
}
const char* event_name(int8_t e) {
  static const char* names[] = {"STARTED", "COMPLETED", "COLLIDED", "TIMED_OUT", "FAULT", "START_MISSION", "STOPPED"};
  return e >= 0 && e <= 6 ? names[e] : "?";
}

template <class Msg>
bool decode(const uint8_t* data, int size, Msg& m) {
  return decode_message(data, size, m);
}

int64_t be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}

json grid(const occupancy_grid_t& g) {
  const auto* cells = reinterpret_cast<const uint8_t*>(g.values.data());
  return {{"timestamp", stamp(g.utime)},
          {"frame_id", "world"},
          {"pose", pose(vec3(g.origin_x, g.origin_y, 0.0), identity())},
          {"column_count", g.width},
          {"cell_size", {{"x", g.resolution}, {"y", g.resolution}}},
          {"row_stride", g.width},
          {"cell_stride", 1},
          {"fields", json::array({{{"name", "value"}, {"offset", 0}, {"type", 2}}})},  // INT8
          {"data", base64(cells, g.values.size())}};
}

}  // namespace

std::string base64(const uint8_t* d, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    uint32_t v = uint32_t(d[i]) << 16 | (i + 1 < n ? uint32_t(d[i + 1]) << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < n ? k[(v >> 6) & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}

const std::string_view* foxglove_schema(std::string_view name) {
  for (const auto& s : kFoxgloveSchemas)
    if (s.name == name) return &s.schema;
  return nullptr;
}
const std::string_view* lcm_schema(std::string_view type_name) {
  for (const auto& s : kLcmJsonSchemas)
    if (s.type_name == type_name) return &s.schema;
  return nullptr;
}

Converter::Converter(ConvertOptions opt, std::vector<sim::Obstacle> obstacles)
    : opt_(opt), obstacles_(std::move(obstacles)) {}

const Topic* Converter::foxglove_topic(const char* name, const char* schema_name) {
  auto [it, added] = topics_.try_emplace(std::string(name) + "\n" + schema_name);
  if (added) {
    const std::string_view* s = foxglove_schema(schema_name);
    if (!s) throw std::logic_error(std::string("no embedded schema ") + schema_name);
    it->second = Topic{name, schema_name, *s};
  }
  return &it->second;
}

const Topic* Converter::lcm_topic(const std::string& channel, const inspect::TypeInfo& type) {
  std::string schema_name = "detour." + std::string(type.name);
  auto [it, added] = topics_.try_emplace(channel + "\n" + schema_name);
  if (added) {
    const std::string_view* s = lcm_schema(type.name);
    if (!s) throw std::logic_error("no generated schema for " + schema_name);
    it->second = Topic{channel, schema_name, *s};
  }
  return &it->second;
}

std::vector<const Topic*> Converter::foxglove_topics() {
  std::vector<const Topic*> t = {foxglove_topic(kTopicLocalMap, "foxglove.Grid"),
                                 foxglove_topic(kTopicProjectedMap, "foxglove.Grid"),
                                 foxglove_topic(kTopicObstacles, "foxglove.SceneUpdate"),
                                 foxglove_topic(kTopicVehicle, "foxglove.SceneUpdate"),
                                 foxglove_topic(kTopicPaths, "foxglove.SceneUpdate"),
                                 foxglove_topic(kTopicTf, "foxglove.FrameTransform"),
                                 foxglove_topic(kTopicLog, "foxglove.Log")};
  if (opt_.depth_images) t.push_back(foxglove_topic(kTopicDepth, "foxglove.RawImage"));
  return t;
}

void Converter::maybe_obstacles(int64_t utime, std::vector<Converted>& out) {
  if (obstacles_.empty()) return;
  if (last_obstacles_ != INT64_MIN && utime - last_obstacles_ < static_cast<int64_t>(opt_.obstacles_every_s * 1e6) &&
      utime >= last_obstacles_)
    return;
  last_obstacles_ = utime;
  json entities = json::array();
  const json grey = color(0.55, 0.55, 0.6, 0.9);
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const sim::Obstacle& o = obstacles_[i];
    json e = entity(utime, "obstacle " + std::to_string(i) + (o.name.empty() ? "" : " " + o.name), "world");
    json p = pose(vec3(o.center.x(), o.center.y(), o.center.z()), yaw_quat(o.yaw_rad));
    json size = vec3(2 * o.half_extents.x(), 2 * o.half_extents.y(), 2 * o.half_extents.z());
    if (o.shape == sim::Obstacle::Shape::kBox)
      e["cubes"].push_back({{"pose", p}, {"size", size}, {"color", grey}});
    else if (o.shape == sim::Obstacle::Shape::kCylinder)
      e["cylinders"].push_back({{"pose", p}, {"size", size}, {"bottom_scale", 1.0}, {"top_scale", 1.0}, {"color", grey}});
    else
      e["spheres"].push_back({{"pose", p}, {"size", size}, {"color", grey}});
    entities.push_back(std::move(e));
  }
  out.push_back({foxglove_topic(kTopicObstacles, "foxglove.SceneUpdate"), utime, scene(std::move(entities)).dump()});
}

bool Converter::convert(const std::string& channel, const uint8_t* data, int size, std::vector<Converted>& out) {
  const inspect::TypeInfo* type = inspect::decodable_type(data, static_cast<std::size_t>(size));
  if (!type) return false;
  const int64_t utime = be64(data + 8);  // every detour type starts with int64_t utime (DESIGN.md)
  if (opt_.lcm_json) {
    std::string text;
    inspect::to_json(*type, data, size, text);
    out.push_back({lcm_topic(channel, *type), utime, std::move(text)});
  }
  if (!opt_.foxglove) return true;
  const std::string_view name = type->name;
  if (name == "vehicle_state_t") {
    vehicle_state_t m;
    decode(data, size, m);
    maybe_obstacles(m.utime, out);
    const json t = vec3(m.position[0], m.position[1], m.position[2]);
    out.push_back({foxglove_topic(kTopicTf, "foxglove.FrameTransform"), m.utime,
                   json{{"timestamp", stamp(m.utime)}, {"parent_frame_id", "world"}, {"child_frame_id", "vehicle"},
                        {"translation", t}, {"rotation", quat_wxyz(m.orientation)}}
                       .dump()});
    json e = entity(m.utime, "vehicle", "world");
    const double w = 2 * opt_.airframe_radius_m;
    e["cubes"].push_back({{"pose", pose(t, quat_wxyz(m.orientation))}, {"size", vec3(w, w, 0.2)},
                          {"color", m.holding ? color(1, 0.6, 0, 1) : color(0.1, 0.4, 1, 1)}});
    out.push_back({foxglove_topic(kTopicVehicle, "foxglove.SceneUpdate"), m.utime, scene(json::array({e})).dump()});
  } else if (name == "occupancy_grid_t") {
    occupancy_grid_t m;
    decode(data, size, m);
    const char* topic = channel == channel::kProjectedMap ? kTopicProjectedMap : channel == channel::kLocalMap ? kTopicLocalMap : nullptr;
    if (topic && m.num_cells == m.width * m.height)
      out.push_back({foxglove_topic(topic, "foxglove.Grid"), m.utime, grid(m).dump()});
  } else if (name == "path_t") {
    path_t m;
    decode(data, size, m);
    json e = line_entity(m.utime, "safe_path", m.points, color(0.1, 0.8, 0.2, 1), 0.1);
    e["metadata"].push_back({{"key", "plan_id"}, {"value", std::to_string(m.plan_id)}});
    out.push_back({foxglove_topic(kTopicPaths, "foxglove.SceneUpdate"), m.utime, scene(json::array({e})).dump()});
  } else if (name == "mission_t") {
    mission_t m;
    decode(data, size, m);
    json e = line_entity(m.utime, "mission", m.waypoints, color(1, 1, 1, 0.6), 0.05);
    out.push_back({foxglove_topic(kTopicPaths, "foxglove.SceneUpdate"), m.utime, scene(json::array({e})).dump()});
  } else if (name == "master_status_t") {
    master_status_t m;
    decode(data, size, m);
    if (m.reason != last_reason_) {  // the status repeats; its reason is news only when it changes
      last_reason_ = m.reason;
      int level = m.mode == master_status_t::MODE_ABORTED ? 4 : m.mode == master_status_t::MODE_HOLDING ? 3 : 2;
      out.push_back({foxglove_topic(kTopicLog, "foxglove.Log"), m.utime,
                     log_entry(m.utime, level, std::string(mode_name(m.mode)) + ": " + m.reason, "master").dump()});
    }
  } else if (name == "run_event_t") {
    run_event_t m;
    decode(data, size, m);
    bool bad = m.event == run_event_t::EVENT_COLLIDED || m.event == run_event_t::EVENT_FAULT ||
               m.event == run_event_t::EVENT_TIMED_OUT;
    std::string text = std::string(event_name(m.event)) + (m.detail.empty() ? "" : ": " + m.detail);
    out.push_back({foxglove_topic(kTopicLog, "foxglove.Log"), m.utime,
                   log_entry(m.utime, bad ? 4 : 2, text, m.component.empty() ? "run" : m.component).dump()});
  } else if (name == "depth_image_t" && opt_.depth_images) {
    depth_image_t m;
    decode(data, size, m);
    // RawImage holds raw pixels: a zstd frame is decompressed to its 16-bit millimetres (lossless).
    if (m.encoding == depth_image_t::ENCODING_UINT16_MM_ZSTD) {
      std::vector<float> depth;
      if (!mapper::decode_depth(m.encoding, m.data.data(), m.data.size(), m.width, m.height, &depth).empty()) {
        ++depth_skipped_;
        return true;
      }
      m.data = mapper::encode_depth(depth, mapper::DepthEncoding::kUint16Mm);
      m.data_size = static_cast<int32_t>(m.data.size());
      m.encoding = depth_image_t::ENCODING_UINT16_MM;
    }
    const char* enc = m.encoding == depth_image_t::ENCODING_UINT16_MM ? "16UC1"
                      : m.encoding == depth_image_t::ENCODING_FLOAT32_M ? "32FC1" : nullptr;
    const int bpp = m.encoding == depth_image_t::ENCODING_UINT16_MM ? 2 : 4;
    if (!enc || m.width <= 0 || m.height <= 0 || int64_t(m.width) * m.height * bpp != m.data_size) {
      ++depth_skipped_;  // an unknown encoding or a malformed frame
      return true;
    }
    out.push_back({foxglove_topic(kTopicTf, "foxglove.FrameTransform"), m.utime,
                   json{{"timestamp", stamp(m.utime)}, {"parent_frame_id", "world"}, {"child_frame_id", "camera"},
                        {"translation", vec3(m.sensor_position[0], m.sensor_position[1], m.sensor_position[2])},
                        {"rotation", quat_wxyz(m.sensor_orientation)}}
                       .dump()});
    out.push_back({foxglove_topic(kTopicDepth, "foxglove.RawImage"), m.utime,
                   json{{"timestamp", stamp(m.utime)}, {"frame_id", "camera"}, {"width", m.width}, {"height", m.height},
                        {"encoding", enc}, {"step", m.width * bpp}, {"data", base64(m.data.data(), m.data.size())}}
                       .dump()});
  }
  return true;
}

ExportResult export_log(const std::string& log_path, const std::string& mcap_path, const ExportOptions& opt,
                        const std::vector<sim::Obstacle>& obstacles) {
  ExportResult r;
  Converter conv(opt.convert, obstacles);
  std::unique_ptr<Writer> writer;
  try {
    WriterOptions wo;
    wo.chunk_bytes = opt.chunk_bytes;
    writer = std::make_unique<Writer>(mcap_path, wo);
  } catch (const std::exception& e) {
    throw inspect::InputError(e.what());
  }
  std::map<const Topic*, uint16_t> ids;
  std::map<std::string, uint16_t> schema_ids;
  std::vector<Converted> out;
  r.log = inspect::read_log(log_path, [&](const inspect::LogEvent& ev) {
    out.clear();
    if (!conv.convert(ev.channel, ev.data, ev.size, out)) {
      ++r.undecodable;
      ++r.undecodable_by_channel[ev.channel];
      return true;
    }
    for (const Converted& c : out) {
      auto it = ids.find(c.topic);
      if (it == ids.end()) {
        auto s = schema_ids.find(c.topic->schema_name);
        if (s == schema_ids.end())
          s = schema_ids.emplace(c.topic->schema_name, writer->add_schema(c.topic->schema_name, "jsonschema", c.topic->schema)).first;
        it = ids.emplace(c.topic, writer->add_channel(s->second, c.topic->name, "json")).first;
      }
      const uint64_t t = c.utime > 0 ? static_cast<uint64_t>(c.utime) * 1000 : 0;
      writer->write(it->second, t, t, c.json);
      ++r.written;
      if (c.topic->name == ev.channel) ++r.lcm_messages[ev.channel];
    }
    return true;
  });
  try {
    writer->close();
  } catch (const std::exception& e) {
    throw inspect::InputError(mcap_path + ": " + e.what());
  }
  r.depth_skipped = conv.depth_skipped();
  return r;
}

std::vector<sim::Obstacle> scenario_obstacles(const std::string& scenario_yaml) {
  sim::World world(sim::load_world_file(scenario_yaml));
  return world.obstacles();
}

std::vector<sim::Obstacle> run_obstacles(const std::string& run_dir, std::string* note) {
  const fs::path dir(run_dir);
  if (fs::exists(dir / "manifest.json")) {
    config::Document manifest = config::Document::load_file((dir / "manifest.json").string());
    if (manifest.section("config.world").exists()) {
      sim::WorldSpec spec;
      config::load(manifest.section("config.world"), spec);
      return sim::World(spec).obstacles();
    }
  }
  if (fs::exists(dir / "scenario.yaml")) return scenario_obstacles((dir / "scenario.yaml").string());
  if (note) *note = "no manifest.json or scenario.yaml beside the log: no obstacles in /scene/obstacles";
  return {};
}

}  // namespace detour::mcap
