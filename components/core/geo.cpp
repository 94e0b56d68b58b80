// Geodetic conversions (see geo.hpp).
#include "components/core/geo.hpp"

#include <GeographicLib/LocalCartesian.hpp>

namespace detour {

Eigen::Vector3d geo_to_enu(const GeoOrigin& o, double lat_deg, double lon_deg, double rel_alt_m) {
  const GeographicLib::LocalCartesian lc(o.lat_deg, o.lon_deg, o.alt_m);
  double x = 0, y = 0, z = 0;
  lc.Forward(lat_deg, lon_deg, o.alt_m, x, y, z);
  return {x, y, rel_alt_m};
}

Eigen::Vector3d enu_to_geo(const GeoOrigin& o, const Eigen::Vector3d& enu) {
  const GeographicLib::LocalCartesian lc(o.lat_deg, o.lon_deg, o.alt_m);
  double lat = 0, lon = 0, h = 0;
  // z = 0 on the tangent plane; the curvature drop (d^2 / 2R, 2 cm at 500 m) is left in `h`, unused.
  lc.Reverse(enu.x(), enu.y(), 0.0, lat, lon, h);
  return {lat, lon, o.alt_m + enu.z()};
}

}  // namespace detour
