// Geotags of a run's photos: photos.csv, ODM's geo.txt, photos.geojson and, for a survey flown from a
// QGroundControl plan, missing.plan (the planned photos never taken, to re-fly only those).
#pragma once

#include <string>

#include "components/core/mission.hpp"
#include "supervisor/metrics.hpp"

namespace detour::supervisor {

inline constexpr const char* kPhotosCsv = "photos.csv";
inline constexpr const char* kGeoTxt = "geo.txt";
inline constexpr const char* kPhotosGeojson = "photos.geojson";
inline constexpr const char* kMissingPlan = "missing.plan";

// Image name of trigger k (0-based, flight order): IMG_0001.JPG, ...
std::string image_name(std::size_t k);

// Writes photos.csv, geo.txt, photos.geojson into run_dir (and missing.plan when mission.from_plan and
// some planned photos were never taken). Throws std::runtime_error when a file cannot be written.
void write_geotags(const std::string& run_dir, const RunTrace& trace, const Mission& mission);

}  // namespace detour::supervisor
