// QGroundControl .plan reading: the example plans against QGC's own Items, hand-computed transects,
// broken plans (one clear line each) and the GeographicLib ENU round trip.
#include "components/core/qgc_plan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "components/core/mission.hpp"

namespace detour {
namespace {

using ::testing::HasSubstr;

std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : DETOUR_TEST_SOURCE_DIR;
}

Mission scenario_mission(const std::string& scenario) {
  return build_mission(load_mission(config::Document::load_file(source_dir() + "/config/scenarios/" + scenario)));
}

TEST(QgcPlan, SurveyExampleMatchesQgcItemsWithinHalfAMetre) {
  const QgcPlan plan = read_qgc_plan(source_dir() + "/config/missions/qgc_survey_pillars.plan");
  ASSERT_EQ(plan.items.size(), 1u);
  const QgcSurvey& s = plan.items[0].survey;
  EXPECT_DOUBLE_EQ(s.spacing_m, 12.0);
  EXPECT_DOUBLE_EQ(s.trigger_m, 5.0);
  // The polygon was drawn at ENU (8, -14), (52, -13), (51, 13), (9, 12) around plannedHomePosition.
  EXPECT_NEAR(s.polygon[0].x(), 8.0, 0.01);
  EXPECT_NEAR(s.polygon[2].y(), 13.0, 0.01);
  const Mission m = scenario_mission("qgc_survey.yaml");
  // QGC's Items: per transect turnaround, entry, exit, turnaround (NAV_WAYPOINTs) — the mission's waypoints.
  ASSERT_EQ(m.waypoints.size(), s.qgc_waypoints.size());
  for (std::size_t i = 0; i < m.waypoints.size(); ++i)
    EXPECT_LT((m.waypoints[i] - s.qgc_waypoints[i]).norm(), 0.5) << "waypoint " << i;
  // Photos: every trigger distance from each QGC entry toward its exit, and one at the exit.
  std::size_t k = 0;
  for (std::size_t t = 0; t + 3 < s.qgc_waypoints.size(); t += 4) {
    const Eigen::Vector3d a = s.qgc_waypoints[t + 1], b = s.qgc_waypoints[t + 2];
    const double len = (b - a).norm();
    for (double d = 0; d <= len + 1e-6; d += s.trigger_m, ++k) {
      ASSERT_LT(k, m.photos.size());
      EXPECT_LT((m.photos[k] - (a + (b - a) * (d / len))).norm(), 0.5) << "photo " << k;
    }
    ASSERT_LT(k, m.photos.size());
    EXPECT_LT((m.photos[k++] - b).norm(), 0.5) << "exit photo " << k - 1;
  }
  EXPECT_EQ(k, m.photos.size());
  EXPECT_TRUE(m.from_plan);
  EXPECT_DOUBLE_EQ(m.geo_origin.lat_deg, plan.home.lat_deg);
  EXPECT_NEAR(m.footprint_side_per_m * 20.0, 30.0, 1e-9);
  EXPECT_NEAR(m.footprint_front_per_m * 20.0, 20.0, 1e-9);
  EXPECT_EQ(m.coverage_area.size(), 1u);
}

TEST(QgcPlan, WaypointExampleIsTheLineOverWorld1) {
  const Mission m = scenario_mission("qgc_line.yaml");
  ASSERT_EQ(m.waypoints.size(), 3u);
  EXPECT_LT((m.waypoints[0] - Eigen::Vector3d(0, 0, 5)).norm(), 0.01);
  EXPECT_LT((m.waypoints[1] - Eigen::Vector3d(25, -2, 5)).norm(), 0.01);
  EXPECT_LT((m.waypoints[2] - Eigen::Vector3d(50, 0, 5)).norm(), 0.01);
  EXPECT_EQ(m.photos.size(), 12u);  // 50.16 m every 5 m, plus the end
  EXPECT_EQ(m.coverage_area.size(), 2u);  // a corridor rectangle per leg
}

QgcSurvey square(double angle) {
  QgcSurvey s;
  s.polygon = {{0, 0}, {30, 0}, {30, 30}, {0, 30}};
  s.angle_deg = angle;
  s.spacing_m = 7.0;
  return s;
}

TEST(QgcPlan, AngleZeroIsNorthSouthTransectsAtQgcOffsets) {
  // Centre 15, half width (30 + 2000) / 2 = 1015; lines at 15 - 1015 + 7k = -1000 + 7k: x ≡ 1 (mod 7)
  // -> 1, 8, 15, 22, 29 (not centred on the polygon: QGC's own offsets).
  const auto t = qgc_transects(square(0));
  ASSERT_EQ(t.size(), 5u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(t[i][0].x(), 1.0 + 7.0 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(t[i][1].x(), t[i][0].x(), 1e-9);
    EXPECT_NEAR(std::abs(t[i][1].y() - t[i][0].y()), 30.0, 1e-9);
  }
  EXPECT_LT((t[0][1].y() - t[0][0].y()) * (t[1][1].y() - t[1][0].y()), 0.0);  // lawnmower
  // Angle 90: east-west transects.
  for (const auto& l : qgc_transects(square(90))) EXPECT_NEAR(l[0].y(), l[1].y(), 1e-9);
  // Angle 45: along north-east.
  const auto d = qgc_transects(square(45));
  ASSERT_FALSE(d.empty());
  const Eigen::Vector2d dir = (d[0][1] - d[0][0]).normalized();
  EXPECT_NEAR(std::abs(dir.x()), std::abs(dir.y()), 1e-9);
  EXPECT_GT(dir.x() * dir.y(), 0.0);
}

std::string error_of(const std::string& json) {
  try {
    parse_qgc_plan(json, "bad.plan");
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

const std::string kHead = R"({"fileType": "Plan", "mission": {"plannedHomePosition": [47.4, 8.5, 400], "items": [)";
const std::string kWaypoint =
    R"({"type": "SimpleItem", "command": 16, "frame": 3, "params": [0, 0, 0, null, 47.4001, 8.5, 10]})";

TEST(QgcPlan, BrokenPlansAreOneClearLine) {
  EXPECT_EQ(error_of(kHead + kWaypoint + "]}}"), "");
  const std::string missing = error_of(kHead + R"({"type": "SimpleItem", "command": 16, "params": [0,0,0,0,47.4,8.5,10]})" + "]}}");
  EXPECT_EQ(missing, "bad.plan: mission.items[0] (SimpleItem): frame: missing");
  EXPECT_EQ(error_of(kHead + R"({"type": "FenceItem"})" + "]}}"),
            "bad.plan: mission.items[0]: type: \"FenceItem\" is not supported (SimpleItem or ComplexItem)");
  EXPECT_EQ(error_of(kHead + kWaypoint + R"(, {"type": "ComplexItem", "complexItemType": "CorridorScan"})" + "]}}"),
            "bad.plan: mission.items[1] (ComplexItem): complexItemType: \"CorridorScan\" is not supported (only \"survey\")");
  EXPECT_EQ(error_of(kHead + R"({"type": "SimpleItem", "command": 16, "frame": 0, "params": [0,0,0,0,47.4,8.5,10]})" + "]}}"),
            "bad.plan: mission.items[0] (SimpleItem): frame: 0 is not supported (only 3, MAV_FRAME_GLOBAL_RELATIVE_ALT)");
  EXPECT_EQ(error_of(kHead + R"({"type": "SimpleItem", "command": 16, "frame": 3, "AltitudeMode": 2, "params": [0,0,0,0,47.4,8.5,10]})" + "]}}"),
            "bad.plan: mission.items[0] (SimpleItem): AltitudeMode: 2 is not supported (only 1, relative to home)");
  EXPECT_THAT(error_of(kHead + R"({"type": "SimpleItem", "command": 22, "frame": 3, "params": [0,0,0,0,47.4,8.5,10]})" + "]}}"),
              HasSubstr("mission.items[0] (SimpleItem): command: 22 is not supported"));
  EXPECT_EQ(error_of(R"({"fileType": "Plan", "mission": {"items": []}})"), "bad.plan: plan: mission.plannedHomePosition: missing");
  EXPECT_THAT(error_of("{nope"), HasSubstr("bad.plan: not valid JSON"));
  for (const std::string& e : {missing}) EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(QgcPlan, SurveyWithoutDistanceToSurfaceOrWithTerrainModeFails) {
  std::string text = R"({"fileType": "Plan", "mission": {"plannedHomePosition": [47.4, 8.5, 400], "items": [
    {"type": "ComplexItem", "complexItemType": "survey", "angle": 0,
     "polygon": [[47.4, 8.5], [47.4003, 8.5], [47.4003, 8.5004]],
     "TransectStyleComplexItem": {"TurnAroundDistance": 0,
        "CameraCalc": {"AdjustedFootprintFrontal": 5, "AdjustedFootprintSide": 10, "DistanceMode": 1}}}]}})";
  EXPECT_EQ(error_of(text), "bad.plan: mission.items[0] (ComplexItem survey): TransectStyleComplexItem.CameraCalc."
                            "DistanceToSurface: missing");
  const std::string terrain = std::string(text).replace(text.find("\"DistanceMode\": 1"), 17, "\"DistanceMode\": 3");
  EXPECT_EQ(error_of(terrain), "bad.plan: mission.items[0] (ComplexItem survey): TransectStyleComplexItem.CameraCalc."
                               "DistanceMode: 3 is not supported (only 1, relative to home)");
}

TEST(Geo, EnuRoundTripThroughGeographicLib) {
  const GeoOrigin o{47.397742, 8.545594, 488.0};
  for (const Eigen::Vector3d p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(120.5, -80.25, 20), Eigen::Vector3d(-900, 700, 55)}) {
    const Eigen::Vector3d g = enu_to_geo(o, p);
    EXPECT_NEAR(g.z(), 488.0 + p.z(), 1e-9);
    const Eigen::Vector3d back = geo_to_enu(o, g.x(), g.y(), g.z() - o.alt_m);
    EXPECT_LT((back - p).norm(), 0.01) << p.transpose();
  }
  // 1e-5 degrees of latitude is about 1.11 m at 47°N.
  EXPECT_NEAR(geo_to_enu(o, o.lat_deg + 1e-5, o.lon_deg, 0).y(), 1.112, 0.002);
}

TEST(QgcPlan, MissingPlanWritesReadableWaypointsWithCaptures) {
  const GeoOrigin o;
  const std::string text = qgc_waypoint_plan(o, {{10, 5, 20}, {30, -5, 20}});
  const QgcPlan p = parse_qgc_plan(text, "missing.plan");
  ASSERT_EQ(p.items.size(), 4u);
  EXPECT_EQ(p.items[1].kind, QgcItem::Kind::kCapture);
  EXPECT_LT((p.items[2].waypoint - Eigen::Vector3d(30, -5, 20)).norm(), 0.01);
}

}  // namespace
}  // namespace detour
