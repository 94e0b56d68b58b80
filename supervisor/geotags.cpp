// Geotag files (see geotags.hpp).
#include "supervisor/geotags.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

namespace detour::supervisor {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::ofstream open_out(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error("cannot write '" + p.string() + "'");
  return f;
}

// Compass heading [deg, 0 = north, clockwise] of an ENU yaw (0 = east, counter-clockwise).
double heading_deg(double yaw) {
  double h = 90.0 - yaw * 180.0 / kPi;
  h = std::fmod(h, 360.0);
  return h < 0 ? h + 360.0 : h;
}

std::string num(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::string image_name(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "IMG_%04zu.JPG", k + 1);
  return buf;
}

void write_geotags(const std::string& run_dir, const RunTrace& trace, const Mission& mission) {
  namespace fs = std::filesystem;
  const fs::path dir(run_dir);
  const int64_t t0 = trace.mission_start_utime;
  std::ofstream csv = open_out(dir / kPhotosCsv), geo = open_out(dir / kGeoTxt), gj = open_out(dir / kPhotosGeojson);
  csv << "image_name,lat,lon,alt,yaw,pitch,roll,time_s,planned_index,reflown\n";
  geo << "EPSG:4326\n";
  gj << "{\"type\": \"FeatureCollection\", \"features\": [";
  for (std::size_t k = 0; k < trace.shots.size(); ++k) {
    const auto& s = trace.shots[k];
    const Eigen::Vector3d g = enu_to_geo(mission.geo_origin, s.actual);
    const std::string name = image_name(k), lat = num(g.x(), 9), lon = num(g.y(), 9), alt = num(g.z(), 3);
    const std::string yaw = num(heading_deg(s.yaw), 2), time = num((s.utime - t0) * 1e-6, 3);
    // The camera points straight down: pitch -90 (ODM: camera pitch, 0 = horizon), roll 0.
    csv << name << ',' << lat << ',' << lon << ',' << alt << ',' << yaw << ",-90.00,0.00," << time << ',' << s.index
        << ',' << (s.reflown ? "yes" : "no") << '\n';
    geo << name << ' ' << lon << ' ' << lat << ' ' << alt << ' ' << yaw << " -90.00 0.00\n";
    gj << (k ? ",\n" : "\n") << "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [" << lon
       << ", " << lat << ", " << alt << "]}, \"properties\": {\"image_name\": \"" << name << "\", \"lat\": " << lat
       << ", \"lon\": " << lon << ", \"alt\": " << alt << ", \"yaw\": " << yaw
       << ", \"pitch\": -90.0, \"roll\": 0.0, \"time_s\": " << time << ", \"planned_index\": " << s.index
       << ", \"reflown\": " << (s.reflown ? "true" : "false") << "}}";
  }
  gj << "\n]}\n";
  for (auto* f : {&csv, &geo, &gj})
    if (!*f) throw std::runtime_error("error writing geotags in '" + run_dir + "'");
  if (!mission.from_plan) return;
  std::set<int> taken;
  for (const auto& s : trace.shots) taken.insert(s.index);
  std::vector<Eigen::Vector3d> missing;
  for (std::size_t i = 0; i < mission.photos.size(); ++i)
    if (!taken.count(static_cast<int>(i))) missing.push_back(mission.photos[i]);
  if (missing.empty()) return;
  std::ofstream plan = open_out(dir / kMissingPlan);
  plan << qgc_waypoint_plan(mission.geo_origin, missing);
}

}  // namespace detour::supervisor
