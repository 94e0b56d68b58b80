// QGroundControl .plan reading, survey transects and plan writing (see qgc_plan.hpp).
#include "components/core/qgc_plan.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "components/core/config.hpp"

namespace detour {
namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr int kCmdNavWaypoint = 16;
constexpr int kCmdImageStartCapture = 2000;
constexpr int kFrameGlobalRelativeAlt = 3;
constexpr int kAltitudeModeRelative = 1;

// A JSON value with the place it came from, so every problem names the file, the item and the field.
class Field {
 public:
  Field(const json& j, std::string file, std::string where, std::string path)
      : j_(j), file_(std::move(file)), where_(std::move(where)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw config::Error(file_ + ": " + where_ + (path_.empty() ? "" : ": " + path_) + ": " + what);
  }
  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key) && !j_.at(key).is_null(); }
  Field at(const std::string& key) const {
    if (!j_.is_object()) fail("must be an object");
    if (!has(key)) child_path(key).fail("missing");
    return Field(j_.at(key), file_, where_, join(key));
  }
  Field at(std::size_t i) const {
    if (!j_.is_array() || i >= j_.size()) fail("needs an element " + std::to_string(i));
    return Field(j_.at(i), file_, where_, path_ + "[" + std::to_string(i) + "]");
  }
  std::size_t size() const {
    if (!j_.is_array()) fail("must be a list");
    return j_.size();
  }
  double number() const {
    if (!j_.is_number()) fail("must be a number");
    const double v = j_.get<double>();
    if (!std::isfinite(v)) fail("must be finite");
    return v;
  }
  double number_in(double lo, double hi) const {
    const double v = number();
    if (v < lo || v > hi) {
      std::ostringstream o;
      o << v << " is out of range [" << lo << ", " << hi << "]";
      fail(o.str());
    }
    return v;
  }
  int integer() const {
    if (!j_.is_number_integer()) fail("must be an integer");
    return j_.get<int>();
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("must be true or false");
    return j_.get<bool>();
  }
  std::string text() const {
    if (!j_.is_string()) fail("must be a string");
    return j_.get<std::string>();
  }
  double number_or(const std::string& key, double dflt) const { return has(key) ? at(key).number() : dflt; }
  bool boolean_or(const std::string& key, bool dflt) const { return has(key) ? at(key).boolean() : dflt; }
  // A key that, when present, must hold `expected` (features this reader does not fly).
  void require_if_present(const std::string& key, bool expected, const std::string& why) const {
    if (has(key) && at(key).boolean() != expected) child_path(key).fail(why);
  }
  const json& raw() const { return j_; }

 private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  Field child_path(const std::string& key) const { return Field(j_, file_, where_, join(key)); }
  const json& j_;
  std::string file_, where_, path_;
};

// A SimpleItem NAV_WAYPOINT's position (relative altitude only).
Eigen::Vector3d simple_waypoint(const Field& item, const GeoOrigin& home) {
  const int command = item.at("command").integer();
  if (command != kCmdNavWaypoint)
    item.at("command").fail(std::to_string(command) +
                            " is not supported (only 16, MAV_CMD_NAV_WAYPOINT, and 2000 after one)");
  if (item.has("AltitudeMode") && item.at("AltitudeMode").integer() != kAltitudeModeRelative)
    item.at("AltitudeMode").fail(std::to_string(item.at("AltitudeMode").integer()) +
                                 " is not supported (only 1, relative to home)");
  const int frame = item.at("frame").integer();
  if (frame != kFrameGlobalRelativeAlt)
    item.at("frame").fail(std::to_string(frame) + " is not supported (only 3, MAV_FRAME_GLOBAL_RELATIVE_ALT)");
  const Field params = item.at("params");
  if (params.size() != 7) params.fail("must hold 7 values, got " + std::to_string(params.size()));
  const double lat = params.at(4).number_in(-90, 90), lon = params.at(5).number_in(-180, 180);
  const double alt = params.at(6).number_in(0.01, 10000);
  return geo_to_enu(home, lat, lon, alt);
}

QgcSurvey read_survey(const Field& item, const GeoOrigin& home) {
  QgcSurvey s;
  const Field poly = item.at("polygon");
  if (poly.size() < 3) poly.fail("needs at least 3 vertices, got " + std::to_string(poly.size()));
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Field v = poly.at(i);
    if (v.size() < 2) v.fail("must be [lat, lon]");
    s.polygon.push_back(geo_to_enu(home, v.at(0).number_in(-90, 90), v.at(1).number_in(-180, 180), 0).head<2>());
  }
  s.angle_deg = item.at("angle").number_in(-360, 360);
  if (item.has("entryLocation")) s.entry_location = static_cast<int>(item.at("entryLocation").number_in(0, 3));
  s.fly_alternate = item.boolean_or("flyAlternateTransects", false);
  item.require_if_present("splitConcavePolygons", false, "true is not supported (convex polygons only)");
  const Field ts = item.at("TransectStyleComplexItem");
  ts.require_if_present("Refly90Degrees", false, "true is not supported (one transect direction only)");
  ts.require_if_present("HoverAndCapture", false, "true is not supported (photos are taken in flight)");
  ts.require_if_present("FollowTerrain", false, "true is not supported (flat ground, relative altitude only)");
  s.turnaround_m = ts.at("TurnAroundDistance").number_in(0, 1000);
  const Field cam = ts.at("CameraCalc");
  cam.require_if_present("DistanceToSurfaceRelative", true, "false is not supported (only relative altitude)");
  if (cam.has("DistanceMode") && cam.at("DistanceMode").integer() != kAltitudeModeRelative)
    cam.at("DistanceMode").fail(std::to_string(cam.at("DistanceMode").integer()) +
                                " is not supported (only 1, relative to home)");
  cam.require_if_present("Landscape", true, "false is not supported (landscape camera only)");
  s.altitude_m = cam.at("DistanceToSurface").number_in(0.5, 10000);
  s.spacing_m = cam.at("AdjustedFootprintSide").number_in(0.01, 100000);
  s.trigger_m = cam.at("AdjustedFootprintFrontal").number_in(0.01, 100000);
  const bool manual = !cam.has("SensorWidth") ||
                      (cam.has("CameraName") && cam.at("CameraName").text().rfind("Manual", 0) == 0);
  if (!manual) {
    s.camera_known = true;
    s.sensor_width_mm = cam.at("SensorWidth").number_in(0.1, 100);
    s.sensor_height_mm = cam.at("SensorHeight").number_in(0.1, 100);
    s.focal_length_mm = cam.at("FocalLength").number_in(0.1, 1000);
    s.image_width_px = static_cast<int>(cam.at("ImageWidth").number_in(1, 100000));
    s.image_height_px = static_cast<int>(cam.at("ImageHeight").number_in(1, 100000));
    s.front_overlap_pct = cam.at("FrontalOverlap").number_in(0, 99);
    s.side_overlap_pct = cam.at("SideOverlap").number_in(0, 99);
  }
  if (ts.has("Items")) {
    const Field items = ts.at("Items");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Field it = items.at(i);
      // Camera commands (206 trigger distance, 2000 capture, ...) are QGC's own rendering of what
      // this reader rebuilds from the survey's fields; only the waypoints are kept, as a check.
      if (it.at("command").integer() == kCmdNavWaypoint) s.qgc_waypoints.push_back(simple_waypoint(it, home));
    }
  }
  return s;
}

}  // namespace

QgcPlan parse_qgc_plan(const std::string& json_text, const std::string& file_name) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw config::Error(file_name + ": not valid JSON: " + e.what());
  }
  const Field root(j, file_name, "plan", "");
  if (root.at("fileType").text() != "Plan") root.at("fileType").fail("must be \"Plan\"");
  const Field mission = root.at("mission");
  QgcPlan plan;
  plan.file = file_name;
  const Field home = mission.at("plannedHomePosition");
  if (home.size() != 3) home.fail("must be [lat, lon, alt]");
  plan.home = {home.at(0).number_in(-90, 90), home.at(1).number_in(-180, 180), home.at(2).number_in(-1000, 10000)};
  const Field items = mission.at("items");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const json& raw = items.raw().at(i);
    const std::string type = raw.is_object() && raw.contains("type") && raw["type"].is_string() ? raw["type"].get<std::string>() : "";
    std::string where = "mission.items[" + std::to_string(i) + "]";
    QgcItem out;
    if (type == "SimpleItem") {
      out.where = where + " (SimpleItem)";
      const Field item(raw, file_name, out.where, "");
      if (item.at("command").integer() == kCmdImageStartCapture) {
        if (plan.items.empty() || plan.items.back().kind != QgcItem::Kind::kWaypoint)
          item.at("command").fail("2000 (image capture) must follow a waypoint item");
        out.kind = QgcItem::Kind::kCapture;
        out.waypoint = plan.items.back().waypoint;
      } else {
        out.waypoint = simple_waypoint(item, plan.home);
      }
    } else if (type == "ComplexItem") {
      const Field item(raw, file_name, where + " (ComplexItem)", "");
      const std::string kind = item.at("complexItemType").text();
      if (kind != "survey") item.at("complexItemType").fail("\"" + kind + "\" is not supported (only \"survey\")");
      out.kind = QgcItem::Kind::kSurvey;
      out.where = where + " (ComplexItem survey)";
      out.survey = read_survey(Field(raw, file_name, out.where, ""), plan.home);
    } else {
      Field(raw, file_name, where, "type").fail(type.empty() ? "missing" : "\"" + type + "\" is not supported (SimpleItem or ComplexItem)");
    }
    plan.items.push_back(std::move(out));
  }
  if (plan.items.empty()) items.fail("has no items");
  return plan;
}

QgcPlan read_qgc_plan(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw config::Error(path + ": cannot open the QGroundControl plan");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_qgc_plan(ss.str(), path);
}

std::vector<std::array<Eigen::Vector2d, 2>> qgc_transects(const QgcSurvey& s) {
  using V = Eigen::Vector2d;
  V lo = s.polygon.front(), hi = lo;
  for (const V& p : s.polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const V centre = 0.5 * (lo + hi);
  double angle = s.angle_deg;  // clamped to [-90, 90] as QGC does; only the direction matters
  if (angle > 90.0) angle -= 180.0;
  if (angle < -90.0) angle += 180.0;
  const double a = -angle * kPi / 180.0;
  auto rotate = [&](const V& p) -> V {
    const V d = p - centre;
    return V(d.x() * std::cos(a) - d.y() * std::sin(a), d.x() * std::sin(a) + d.y() * std::cos(a)) + centre;
  };
  const double half = 0.5 * (std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 2000.0);
  std::vector<std::array<V, 2>> lines;
  const std::size_t n = s.polygon.size();
  for (double x = centre.x() - half; x < centre.x() + half; x += s.spacing_m) {
    const V p = rotate(V(x, centre.y() - half)), q = rotate(V(x, centre.y() + half));
    std::vector<V> hits;
    for (std::size_t k = 0; k < n; ++k) {
      const V& c = s.polygon[k];
      const V& d = s.polygon[(k + 1) % n];
      const V r = q - p, e = d - c;
      const double den = r.x() * e.y() - r.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const V w = c - p;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den, u = (w.x() * r.y() - w.y() * r.x()) / den;
      if (t < 0 || t > 1 || u < 0 || u > 1) continue;
      const V h = p + t * r;
      if (std::none_of(hits.begin(), hits.end(), [&](const V& o) { return (o - h).norm() < 1e-9; })) hits.push_back(h);
    }
    if (hits.size() < 2) continue;
    std::array<V, 2> best{hits[0], hits[1]};
    for (const V& h1 : hits)
      for (const V& h2 : hits)
        if ((h2 - h1).norm() > (best[1] - best[0]).norm()) best = {h1, h2};
    lines.push_back(best);
  }
  if (lines.empty()) return lines;
  // All lines in the first one's direction (QGC compares QLineF angles within 1 degree).
  const V first = lines.front()[1] - lines.front()[0];
  for (auto& l : lines)
    if ((l[1] - l[0]).dot(first) < 0) std::swap(l[0], l[1]);
  if (s.entry_location == 2 || s.entry_location == 3)
    for (auto& l : lines) std::swap(l[0], l[1]);
  if (s.entry_location == 1 || s.entry_location == 3) std::reverse(lines.begin(), lines.end());
  if (s.fly_alternate) {
    std::vector<std::array<V, 2>> alt;
    for (std::size_t i = 0; i < lines.size(); i += 2) alt.push_back(lines[i]);
    for (std::size_t i = lines.size() - 1; i > 0; --i)
      if (i & 1) alt.push_back(lines[i]);
    lines = alt;
  }
  for (std::size_t i = 1; i < lines.size(); i += 2) std::swap(lines[i][0], lines[i][1]);
  return lines;
}

std::string qgc_waypoint_plan(const GeoOrigin& home, const std::vector<Eigen::Vector3d>& points) {
  json items = json::array();
  int id = 1;
  for (const auto& p : points) {
    const Eigen::Vector3d g = enu_to_geo(home, p);
    items.push_back({{"type", "SimpleItem"}, {"command", kCmdNavWaypoint}, {"frame", kFrameGlobalRelativeAlt},
                     {"AltitudeMode", kAltitudeModeRelative}, {"Altitude", p.z()}, {"autoContinue", true},
                     {"doJumpId", id++}, {"params", {0, 0, 0, nullptr, g.x(), g.y(), p.z()}}});
    items.push_back({{"type", "SimpleItem"}, {"command", kCmdImageStartCapture}, {"frame", 2}, {"autoContinue", true},
                     {"doJumpId", id++}, {"params", {0, 0, 1, 0, 0, 0, 0}}});
  }
  json plan = {{"fileType", "Plan"}, {"groundStation", "detour"}, {"version", 1},
               {"geoFence", {{"circles", json::array()}, {"polygons", json::array()}, {"version", 2}}},
               {"rallyPoints", {{"points", json::array()}, {"version", 2}}},
               {"mission", {{"cruiseSpeed", 15}, {"firmwareType", 12}, {"hoverSpeed", 5}, {"vehicleType", 2},
                            {"version", 2}, {"items", items},
                            {"plannedHomePosition", {home.lat_deg, home.lon_deg, home.alt_m}}}}};
  return plan.dump(4) + "\n";
}

}  // namespace detour
