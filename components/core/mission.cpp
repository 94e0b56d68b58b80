// Mission loading, checks and survey generation (see mission.hpp).
#include "components/core/mission.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace detour {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Orientation of c relative to a->b: +1 left, -1 right, 0 collinear.
int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = cross(b - a, c - a);
  return v > kEps ? 1 : (v < -kEps ? -1 : 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return p.x() >= std::min(a.x(), b.x()) - kEps && p.x() <= std::max(a.x(), b.x()) + kEps &&
         p.y() >= std::min(a.y(), b.y()) - kEps && p.y() <= std::max(a.y(), b.y()) + kEps;
}

bool segments_touch(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

std::string check_polygon(const std::vector<Eigen::Vector2d>& p) {
  const std::size_t n = p.size();
  if (n < 3) return "polygon: needs at least 3 vertices, got " + std::to_string(n);
  for (std::size_t i = 0; i < n; ++i)
    if ((p[i] - p[(i + 1) % n]).norm() < kEps)
      return "polygon: vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) + " coincide";
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Neighbours share a vertex; they are only wrong when they fold back onto each other.
        const std::size_t shared = j == i + 1 ? j : i;
        const Eigen::Vector2d& s = p[shared];
        const Eigen::Vector2d& u = p[(shared + n - 1) % n];
        const Eigen::Vector2d& w = p[(shared + 1) % n];
        if (orient(u, s, w) == 0 && (u - s).dot(w - s) > 0)
          return "polygon: edges at vertex " + std::to_string(shared) + " fold back onto each other";
        continue;
      }
      if (segments_touch(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        return "polygon is self-intersecting: edge " + std::to_string(i) + "-" + std::to_string((i + 1) % n) +
               " crosses edge " + std::to_string(j) + "-" + std::to_string((j + 1) % n);
    }
  }
  if (std::abs(signed_area(p)) < kEps) return "polygon has zero area";
  return "";
}

template <int N>
std::vector<Eigen::Matrix<double, N, 1>> read_points(const config::Section& s, const std::string& key) {
  const config::Section list = s.child(key);
  if (!list.node().IsSequence()) s.fail(key, "must be a list of [" + std::string(N == 3 ? "x, y, z" : "x, y") + "] points");
  std::vector<Eigen::Matrix<double, N, 1>> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const config::Section e = list.element(i);
    if (!e.node().IsSequence() || e.size() != N)
      e.fail("", "must be a point of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> p;
    for (int k = 0; k < N; ++k) {
      try {
        p[k] = e.node()[k].template as<double>();
      } catch (const YAML::Exception&) {
        e.fail("", "element " + std::to_string(k) + " is not a number");
      }
      if (!std::isfinite(p[k])) e.fail("", "element " + std::to_string(k) + " is not finite");
    }
    out.push_back(p);
  }
  return out;
}

double longest_edge_angle(const std::vector<Eigen::Vector2d>& p) {
  double best = -1.0, angle = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d e = p[(i + 1) % p.size()] - p[i];
    if (e.norm() > best + kEps) {
      best = e.norm();
      angle = std::atan2(e.y(), e.x());
    }
  }
  return angle;
}

// Limits that keep build_mission() quick and its output small (found by fuzzing: a tiny spacing or a
// far-away vertex asked for billions of photos or stripes).
constexpr double kMaxCoordinate = 1e6;  // [m] any waypoint or polygon vertex coordinate
constexpr double kMaxStripes = 10000;
constexpr double kMaxPoints = 100000;  // photos, and waypoints of a survey

template <class P>
std::string check_coordinates(const std::vector<P>& points, const char* key) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!(points[i].cwiseAbs().maxCoeff() <= kMaxCoordinate))
      return std::string(key) + "[" + std::to_string(i) + "]: coordinates must be within ±" + fmt(kMaxCoordinate) + " m";
  return "";
}

// Photos along a line of `length` every `spacing` (photos_along); NaN-safe: false when too many.
bool photos_fit(double length, double spacing) { return length / spacing + 2.0 <= kMaxPoints; }

// `file` of section s, absolute: relative to the file that set the key (a --set or a string document:
// to the working directory).
std::string resolved_plan_path(const config::Section& s) {
  namespace fs = std::filesystem;
  const fs::path f(s.child("file").node().Scalar());
  if (f.is_absolute()) return f.string();
  const fs::path from(s.source("file").file);
  const fs::path base = fs::exists(from) && fs::is_regular_file(from) ? fs::absolute(from).parent_path() : fs::current_path();
  return (base / f).lexically_normal().string();
}

// Footprint ratios of a camera (QGC's landscape formulas; see SurveyGeometry).
void set_camera(Mission& m, double sensor_w_mm, double focal_mm, int image_w_px, int image_h_px) {
  m.footprint_side_per_m = sensor_w_mm / focal_mm;
  m.footprint_front_per_m = sensor_w_mm * image_h_px / (static_cast<double>(image_w_px) * focal_mm);
}

// A line's coverage area: one rectangle per leg, as wide as the footprint at the leg's height, and the
// front overlap the photo spacing gives.
void set_line_coverage(Mission& m, double spacing_m) {
  if (m.photos.empty() || !(spacing_m > 0.0)) return;
  double front_sum = 0.0;
  for (std::size_t i = 0; i + 1 < m.waypoints.size(); ++i) {
    const Eigen::Vector2d a = m.waypoints[i].head<2>(), b = m.waypoints[i + 1].head<2>();
    const double h = 0.5 * (m.waypoints[i].z() + m.waypoints[i + 1].z());
    if ((b - a).norm() < kEps) continue;
    const Eigen::Vector2d u = (b - a).normalized(), n(-u.y(), u.x());
    const double w = 0.5 * m.footprint_side_per_m * h;
    m.coverage_area.push_back({a - n * w, b - n * w, b + n * w, a + n * w});
    front_sum += m.footprint_front_per_m * h;
  }
  if (m.coverage_area.empty()) return;
  const double front = front_sum / static_cast<double>(m.coverage_area.size());
  m.front_overlap_pct = std::max(0.0, 100.0 * (1.0 - spacing_m / front));
}

void build_plan(const MissionSpec& spec, Mission& m) {
  const QgcPlan& plan = *spec.plan;
  bool survey = false, camera_set = false;
  for (const QgcItem& item : plan.items) {
    if (item.kind == QgcItem::Kind::kWaypoint) {
      m.waypoints.push_back(item.waypoint);
      continue;
    }
    if (item.kind == QgcItem::Kind::kCapture) {
      m.photos.push_back(item.waypoint);
      continue;
    }
    const QgcSurvey& s = item.survey;
    survey = true;
    const auto transects = qgc_transects(s);
    if (transects.empty()) throw config::Error(plan.file + ": " + item.where + ": polygon: no transect crosses it");
    for (const auto& t : transects) {
      const Eigen::Vector3d a(t[0].x(), t[0].y(), s.altitude_m), b(t[1].x(), t[1].y(), s.altitude_m);
      const Eigen::Vector3d u = (b - a).normalized();
      if (s.turnaround_m > 0) m.waypoints.push_back(a - u * s.turnaround_m);
      m.waypoints.push_back(a);
      m.waypoints.push_back(b);
      if (s.turnaround_m > 0) m.waypoints.push_back(b + u * s.turnaround_m);
      const auto shots = photos_along({a, b}, s.trigger_m);
      m.photos.insert(m.photos.end(), shots.begin(), shots.end());
    }
    m.coverage_area.push_back(s.polygon);
    if (camera_set) continue;
    camera_set = true;
    if (s.camera_known) {
      set_camera(m, s.sensor_width_mm, s.focal_length_mm, s.image_width_px, s.image_height_px);
      m.front_overlap_pct = s.front_overlap_pct;
      m.side_overlap_pct = s.side_overlap_pct;
    } else {  // a manual camera: the footprint is taken as the spacing itself (no overlap known)
      m.footprint_side_per_m = s.spacing_m / s.altitude_m;
      m.footprint_front_per_m = s.trigger_m / s.altitude_m;
    }
  }
  for (std::size_t i = 1; i < m.waypoints.size(); ++i)
    if ((m.waypoints[i] - m.waypoints[i - 1]).norm() < kEps)
      throw config::Error(plan.file + ": waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) +
                          " of the plan are the same point");
  if (m.waypoints.size() < 2)
    throw config::Error(plan.file + ": mission.items: the plan has " + std::to_string(m.waypoints.size()) +
                        " waypoints, a mission needs at least 2");
  if (!survey) {
    set_camera(m, spec.camera.sensor_width_mm, spec.camera.focal_length_mm, spec.camera.image_width_px,
               spec.camera.image_height_px);
    // Image-capture items give the photos; without any, photo_spacing_m does.
    double spacing = spec.photo_spacing_m;
    if (m.photos.empty()) {
      m.photos = photos_along(m.waypoints, spec.photo_spacing_m);
    } else if (m.photos.size() > 1) {
      double length = 0.0;
      for (std::size_t i = 1; i < m.photos.size(); ++i) length += (m.photos[i] - m.photos[i - 1]).norm();
      spacing = length / static_cast<double>(m.photos.size() - 1);
    }
    set_line_coverage(m, spacing);
  }
}


// The pieces of the line n.p = offset inside the polygon, as [from, to] along u, ascending. Crossings of
// the edges are half-open so that a vertex counts once.
std::vector<std::pair<double, double>> crossings(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& u,
                                                 const Eigen::Vector2d& n, double offset) {
  std::vector<double> along;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector2d& a = poly[k];
    const Eigen::Vector2d& b = poly[(k + 1) % poly.size()];
    const double da = n.dot(a) - offset, db = n.dot(b) - offset;
    if ((da < 0.0) == (db < 0.0)) continue;
    along.push_back(u.dot(a + (b - a) * (da / (da - db))));
  }
  std::sort(along.begin(), along.end());
  std::vector<std::pair<double, double>> pieces;
  for (std::size_t k = 0; k + 1 < along.size(); k += 2)
    if (along[k + 1] - along[k] > 1e-6) pieces.emplace_back(along[k], along[k + 1]);
  return pieces;
}

// Sorted intervals with the overlapping (or touching) ones joined.
std::vector<std::pair<double, double>> merged(std::vector<std::pair<double, double>> v) {
  std::sort(v.begin(), v.end());
  std::vector<std::pair<double, double>> out;
  for (const auto& iv : v) {
    if (!out.empty() && iv.first <= out.back().second + 1e-9) out.back().second = std::max(out.back().second, iv.second);
    else out.push_back(iv);
  }
  return out;
}

// The polygon's extent along u within the band lo <= n.p <= hi, as disjoint intervals: between two
// consecutive vertex offsets the edges crossing the band keep their order and move linearly, so each
// piece there spans the least and the most of its two bounding edges at the slab's two sides.
std::vector<std::pair<double, double>> band_extent(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& u,
                                                   const Eigen::Vector2d& n, double lo, double hi) {
  std::vector<double> cuts{lo, hi};
  for (const auto& p : poly)
    if (n.dot(p) > lo && n.dot(p) < hi) cuts.push_back(n.dot(p));
  std::sort(cuts.begin(), cuts.end());
  std::vector<std::pair<double, double>> pieces;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double c0 = cuts[c], c1 = cuts[c + 1], mid = 0.5 * (c0 + c1);
    if (c1 - c0 < 1e-9) continue;
    struct Crossing {
      double at_mid, at0, at1;
    };
    std::vector<Crossing> xs;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Eigen::Vector2d& a = poly[k];
      const Eigen::Vector2d& b = poly[(k + 1) % poly.size()];
      const double na = n.dot(a), nb = n.dot(b);
      if ((na < mid) == (nb < mid)) continue;
      auto along_at = [&](double o) { return u.dot(a + (b - a) * std::clamp((o - na) / (nb - na), 0.0, 1.0)); };
      xs.push_back({along_at(mid), along_at(c0), along_at(c1)});
    }
    std::sort(xs.begin(), xs.end(), [](const Crossing& x, const Crossing& y) { return x.at_mid < y.at_mid; });
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2)
      pieces.emplace_back(std::min(xs[k].at0, xs[k].at1), std::max(xs[k + 1].at0, xs[k + 1].at1));
  }
  // The band's edges on the polygon's lines themselves (a band thinner than nothing is not asked for).
  for (double o : {lo, hi})
    for (const auto& pc : crossings(poly, u, n, o)) pieces.push_back(pc);
  return merged(std::move(pieces));
}

}  // namespace

std::string MissionSpec::check() const {
  if (!(std::abs(geo_origin.lat_deg) <= 90.0 && std::abs(geo_origin.lon_deg) <= 180.0 &&
        std::abs(geo_origin.alt_m) <= 10000.0))
    return "geo_origin: [lat, lon, alt] must be within ±90°, ±180° and ±10000 m";
  if (type == "qgc_plan") {
    if (file.empty()) return "file: type qgc_plan needs the .plan file";
    if (!plan) return "file: the plan '" + file + "' was not read (load_mission reads it)";
    return "";
  }
  if (type == "waypoints") {
    if (waypoints.size() < 2)
      return "waypoints: a mission needs at least 2 waypoints, got " + std::to_string(waypoints.size());
    if (std::string p = check_coordinates(waypoints, "waypoints"); !p.empty()) return p;
    double length = 0.0;
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      if (!(waypoints[i].z() > 0.0))
        return "waypoints[" + std::to_string(i) + "]: altitude " + fmt(waypoints[i].z()) + " m must be > 0";
      if (i > 0 && (waypoints[i] - waypoints[i - 1]).norm() < kEps)
        return "waypoints[" + std::to_string(i - 1) + "] and [" + std::to_string(i) + "] are the same point";
      if (i > 0) length += (waypoints[i] - waypoints[i - 1]).norm();
    }
    if (photo_spacing_m > 0.0 && !photos_fit(length, photo_spacing_m))
      return "photo_spacing_m: " + fmt(photo_spacing_m) + " m along " + fmt(length) + " m gives more than " +
             fmt(kMaxPoints) + " photos";
    return "";
  }
  if (!(altitude > 0.0)) return "altitude: " + fmt(altitude) + " m must be > 0";
  if (front_overlap_pct >= 100.0)
    return "front_overlap_pct: " + fmt(front_overlap_pct) + " % must be below 100 % (trigger distance would be 0)";
  if (side_overlap_pct >= 100.0)
    return "side_overlap_pct: " + fmt(side_overlap_pct) + " % must be below 100 % (stripe spacing would be 0)";
  if (std::string p = check_coordinates(polygon, "polygon"); !p.empty()) return p;
  if (std::string p = check_polygon(polygon); !p.empty()) return p;
  // The stripes and photos build_mission() would make, bounded from the polygon's extent.
  const SurveyGeometry g = survey_geometry(*this);
  const Eigen::Vector2d u(std::cos(g.stripe_angle_rad), std::sin(g.stripe_angle_rad)), n(-u.y(), u.x());
  double across_lo = 1e300, across_hi = -1e300, along_lo = 1e300, along_hi = -1e300;
  for (const auto& p : polygon) {
    across_lo = std::min(across_lo, n.dot(p)), across_hi = std::max(across_hi, n.dot(p));
    along_lo = std::min(along_lo, u.dot(p)), along_hi = std::max(along_hi, u.dot(p));
  }
  // With cover_edges the stripes reach up to half a footprint past the polygon on every side.
  const double grow_side = cover_edges ? g.footprint_side_m : 0.0, grow_front = cover_edges ? g.footprint_front_m : 0.0;
  const double shrink = cover_edges ? 0.5 : 1.0;  // robust_spacing_m: at most halves a spacing
  const double stripes = std::ceil((across_hi - across_lo + grow_side) / (shrink * g.stripe_spacing_m)) + 1.0;
  if (!(stripes <= kMaxStripes))
    return "side_overlap_pct/altitude: stripes " + fmt(g.stripe_spacing_m) + " m apart across " +
           fmt(across_hi - across_lo) + " m are more than " + fmt(kMaxStripes);
  // Each stripe has at most one piece per two polygon edges, each piece a photo at either end.
  const double pieces = (stripes + 1.0) * std::ceil(0.5 * static_cast<double>(polygon.size()));
  if (!((stripes + 1.0) * (along_hi - along_lo + grow_front) / (shrink * g.trigger_distance_m) + 2.0 * pieces <= kMaxPoints))
    return "front_overlap_pct/altitude: photos every " + fmt(g.trigger_distance_m) + " m over this polygon are more than " +
           fmt(kMaxPoints);
  return "";
}

MissionSpec load_mission(const config::Document& doc, const std::string& section) {
  MissionSpec spec;
  const config::Section s = doc.section(section);
  if (s.exists() && !s.node().IsMap()) s.fail("", "must be a map of keys");
  YAML::Node rest = s.exists() ? YAML::Clone(s.node()) : YAML::Node(YAML::NodeType::Map);
  if (s.has("waypoints")) {
    spec.waypoints = read_points<3>(s, "waypoints");
    rest.remove("waypoints");
  }
  if (s.has("polygon")) {
    spec.polygon = read_points<2>(s, "polygon");
    rest.remove("polygon");
  }
  if (s.has("geo_origin")) {
    const config::Section g = s.child("geo_origin");
    if (!g.node().IsSequence() || g.size() != 3) s.fail("geo_origin", "must be [lat_deg, lon_deg, alt_m]");
    double v[3];
    for (int k = 0; k < 3; ++k) {
      try {
        v[k] = g.node()[k].as<double>();
      } catch (const YAML::Exception&) {
        s.fail("geo_origin", "element " + std::to_string(k) + " is not a number");
      }
    }
    spec.geo_origin = {v[0], v[1], v[2]};
    rest.remove("geo_origin");
  }
  // The plan is read before the keys are checked: check() wants it.
  if (rest["type"] && rest["type"].IsScalar() && rest["type"].Scalar() == "qgc_plan" && s.has("file") &&
      s.child("file").node().IsScalar())
    spec.plan = std::make_shared<const QgcPlan>(read_qgc_plan(resolved_plan_path(s)));
  config::load(config::Section(rest, s.path(), &doc), spec);
  if (spec.plan) spec.file = spec.plan->file;
  return spec;
}

void resolve_mission_file(config::Document& doc, const std::string& section) {
  const config::Section s = doc.section(section);
  if (!s.exists() || !s.has("file") || !s.child("file").node().IsScalar()) return;
  doc.apply_set(section + ".file=" + resolved_plan_path(s));
}

YAML::Node dump_mission(const MissionSpec& spec) {
  MissionSpec copy = spec;
  YAML::Node n = config::dump(copy);
  auto points = [](const auto& pts) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& p : pts) {
      YAML::Node q(YAML::NodeType::Sequence);
      for (int k = 0; k < p.size(); ++k) q.push_back(p[k]);
      q.SetStyle(YAML::EmitterStyle::Flow);
      seq.push_back(q);
    }
    return seq;
  };
  n["waypoints"] = points(spec.waypoints);
  n["polygon"] = points(spec.polygon);
  return n;
}

SurveyGeometry survey_geometry(const MissionSpec& spec) {
  SurveyGeometry g;
  const CameraSpec& c = spec.camera;
  g.gsd_m = spec.altitude * c.sensor_width_mm / (c.image_width_px * c.focal_length_mm);
  g.footprint_side_m = g.gsd_m * c.image_width_px;
  g.footprint_front_m = g.gsd_m * c.image_height_px;
  g.stripe_spacing_m = g.footprint_side_m * (1.0 - spec.side_overlap_pct / 100.0);
  g.trigger_distance_m = g.footprint_front_m * (1.0 - spec.front_overlap_pct / 100.0);
  g.stripe_angle_rad = spec.stripe_direction == "angle" ? spec.stripe_angle_deg * kPi / 180.0
                                                        : longest_edge_angle(spec.polygon);
  return g;
}

double robust_spacing_m(double footprint_m, double spacing_m, double margin_m) {
  const double views = std::max(1.0, std::floor(footprint_m / spacing_m + 1e-9));
  const double robust = (footprint_m - 2.0 * margin_m) / views;
  return robust >= 0.5 * spacing_m ? std::min(spacing_m, robust) : spacing_m;
}

double edge_reach_m(double footprint_m, double spacing_m, double margin_m, int views_wanted) {
  const double views =
      views_wanted > 0 ? views_wanted : std::max(1.0, std::floor(footprint_m / spacing_m + 1e-9));
  const double least = (views - 1.0) * spacing_m - 0.5 * footprint_m;
  const double slack = 0.5 * footprint_m - least;  // the reach may grow to half the footprint
  return least + std::min(0.5 * slack, margin_m);
}

std::vector<Eigen::Vector3d> photos_along(const std::vector<Eigen::Vector3d>& line, double spacing) {
  std::vector<Eigen::Vector3d> out;
  if (line.empty() || !(spacing > 0.0)) return out;
  out.push_back(line.front());
  double next = spacing, s = 0.0;  // arc length of the next photo, and of the current vertex
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double len = (line[i + 1] - line[i]).norm();
    if (len < kEps) continue;
    while (next <= s + len + kEps * spacing) {
      out.push_back(line[i] + (line[i + 1] - line[i]) * std::min(1.0, (next - s) / len));
      next += spacing;
    }
    s += len;
  }
  if ((out.back() - line.back()).norm() > 0.01 * spacing) out.push_back(line.back());
  return out;
}

Mission build_mission(const MissionSpec& spec) {
  if (std::string problem = spec.check(); !problem.empty()) throw config::Error("mission: " + problem);
  Mission m;
  m.cruise_speed = spec.cruise_speed;
  m.geo_origin = spec.geo_origin;
  if (spec.type == "qgc_plan") {
    m.geo_origin = spec.plan->home;
    m.from_plan = true;
    build_plan(spec, m);
    return m;
  }
  set_camera(m, spec.camera.sensor_width_mm, spec.camera.focal_length_mm, spec.camera.image_width_px,
             spec.camera.image_height_px);
  if (spec.type == "waypoints") {
    m.waypoints = spec.waypoints;
    m.photos = photos_along(m.waypoints, spec.photo_spacing_m);
    set_line_coverage(m, spec.photo_spacing_m);
    return m;
  }
  m.coverage_area = {spec.polygon};
  m.front_overlap_pct = spec.front_overlap_pct;
  m.side_overlap_pct = spec.side_overlap_pct;
  const SurveyGeometry geo = survey_geometry(spec);
  m.footprint_m = std::min(geo.footprint_side_m, geo.footprint_front_m);
  const Eigen::Vector2d u(std::cos(geo.stripe_angle_rad), std::sin(geo.stripe_angle_rad));
  const Eigen::Vector2d n(-u.y(), u.x());
  double bmin = 1e300, bmax = -1e300;
  for (const auto& p : spec.polygon) {
    bmin = std::min(bmin, n.dot(p));
    bmax = std::max(bmax, n.dot(p));
  }
  const double width = bmax - bmin;
  // With cover_edges: spacings that keep the views for photos overlap_margin_m off, and the reach past the edges.
  auto views = [](double footprint, double spacing) { return static_cast<int>(std::max(1.0, std::floor(footprint / spacing + 1e-9))); };
  const double e = spec.overlap_margin_m;
  const double spacing = spec.cover_edges ? robust_spacing_m(geo.footprint_side_m, geo.stripe_spacing_m, e) : geo.stripe_spacing_m;
  const double trigger = spec.cover_edges ? robust_spacing_m(geo.footprint_front_m, geo.trigger_distance_m, e) : geo.trigger_distance_m;
  const double side_reach =
      spec.cover_edges ? edge_reach_m(geo.footprint_side_m, spacing, e, views(geo.footprint_side_m, geo.stripe_spacing_m)) : 0.0;
  const double front_reach =
      spec.cover_edges ? edge_reach_m(geo.footprint_front_m, trigger, e, views(geo.footprint_front_m, geo.trigger_distance_m)) : 0.0;
  const int stripes =
      spec.cover_edges
          ? (width + 2.0 * side_reach <= 0.0 ? 1 : static_cast<int>(std::ceil((width + 2.0 * side_reach) / spacing - 1e-9)) + 1)
          : std::max(1, static_cast<int>(std::ceil(width / spacing - 1e-9)));
  const auto& poly = spec.polygon;
  struct Stripe {
    double offset;
    std::vector<std::pair<double, double>> pieces;  // along u, ascending
  };
  std::vector<Stripe> rows;
  for (int i = 0; i < stripes; ++i) {
    Stripe row{0.5 * (bmin + bmax) + (i - 0.5 * (stripes - 1)) * spacing, {}};
    if (spec.cover_edges) {
      row.pieces = band_extent(poly, u, n, row.offset - 0.5 * geo.footprint_side_m, row.offset + 0.5 * geo.footprint_side_m);
      for (auto& pc : row.pieces) pc.first -= front_reach, pc.second += front_reach;
      row.pieces = merged(std::move(row.pieces));
    } else {
      row.pieces = crossings(poly, u, n, row.offset);
    }
    if (!row.pieces.empty()) rows.push_back(std::move(row));
  }
  if (rows.empty()) return m;
  // Start at the stripe end nearest the polygon's first vertex, then fly the stripes alternately.
  const Eigen::Vector2d v0 = poly.front();
  if (std::abs(n.dot(v0) - rows.back().offset) < std::abs(n.dot(v0) - rows.front().offset))
    std::reverse(rows.begin(), rows.end());
  auto at = [&](double s, double offset) {
    const Eigen::Vector2d p = u * s + n * offset;
    return Eigen::Vector3d(p.x(), p.y(), spec.altitude);
  };
  const auto& first = rows.front();
  bool backwards = (at(first.pieces.back().second, first.offset).head<2>() - v0).norm() <
                   (at(first.pieces.front().first, first.offset).head<2>() - v0).norm();
  for (auto& row : rows) {
    if (backwards) {
      std::reverse(row.pieces.begin(), row.pieces.end());
      for (auto& pc : row.pieces) std::swap(pc.first, pc.second);
    }
    for (const auto& [s0, s1] : row.pieces) {
      const std::vector<Eigen::Vector3d> piece = {at(s0, row.offset), at(s1, row.offset)};
      m.waypoints.insert(m.waypoints.end(), piece.begin(), piece.end());
      const auto shots = photos_along(piece, trigger);
      m.photos.insert(m.photos.end(), shots.begin(), shots.end());
    }
    backwards = !backwards;
  }
  return m;
}

}  // namespace detour
