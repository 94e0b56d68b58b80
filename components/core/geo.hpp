// Geodetic <-> local ENU conversions around a mission's origin (GeographicLib's LocalCartesian on
// WGS84), for QGroundControl plans in and geotags out.
#pragma once

#include <Eigen/Core>

namespace detour {

// WGS84 latitude/longitude [deg] and altitude above mean sea level [m] of the local frame's origin.
// The default (PX4 SITL's home, Zurich) is what missions without a plan are geotagged around.
struct GeoOrigin {
  double lat_deg = 47.397742;
  double lon_deg = 8.545594;
  double alt_m = 488.0;
};

// (lat [deg], lon [deg], height [m] relative to the origin's altitude) -> ENU [m]. Height is kept as z
// (the plans' relative altitudes), east/north from LocalCartesian at the origin's altitude.
Eigen::Vector3d geo_to_enu(const GeoOrigin& o, double lat_deg, double lon_deg, double rel_alt_m);
// ENU [m] -> (lat [deg], lon [deg], altitude above mean sea level [m] = origin alt + z).
Eigen::Vector3d enu_to_geo(const GeoOrigin& o, const Eigen::Vector3d& enu);

}  // namespace detour
