// Mission loading and survey generation against hand-computed stripes and photo counts.
#include "components/core/mission.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

namespace detour {
namespace {

using ::testing::HasSubstr;

std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : ".";
}

MissionSpec from_yaml(const std::string& yaml) {
  return load_mission(config::Document::from_string(yaml, "test.yaml"));
}

std::string error_of(const std::string& yaml) {
  try {
    build_mission(from_yaml(yaml));
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

// Round numbers (stripes as they cross the polygon; the CoverEdges tests use the default): GSD = 50 * 10 / (1000 * 10) = 0.05 m/px, footprint 50 m x 25 m,
// 60 % side overlap -> 20 m stripes, 60 % front overlap -> 10 m trigger distance.
const char* kRoundCamera = R"(
  cover_edges: false
  altitude: 50
  camera: {sensor_width_mm: 10, sensor_height_mm: 5, focal_length_mm: 10, image_width_px: 1000, image_height_px: 500}
  front_overlap_pct: 60
  side_overlap_pct: 60
)";

bool inside_polygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& poly, double tol) {
  // On an edge (within tol) counts as inside; else even-odd rule.
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d a = poly[j], b = poly[i];
    const Eigen::Vector2d d = b - a;
    const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    if ((a + d * t - p).norm() < tol) return true;
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()))
      in = !in;
  }
  return in;
}

TEST(MissionTest, DefaultsAreValidAndArePapersLine) {
  MissionSpec spec;
  EXPECT_NO_THROW(config::validate(spec, "mission"));
  const Mission m = build_mission(spec);
  ASSERT_EQ(m.waypoints.size(), 2u);
  EXPECT_EQ(m.waypoints[1], Eigen::Vector3d(50, 0, 5));
  EXPECT_TRUE(m.photos.empty());
}

TEST(MissionTest, LoadsThePapersLineFile) {
  const auto doc = config::Document::load_file(source_dir() + "/config/missions/line50.yaml");
  const Mission m = build_mission(load_mission(doc));
  ASSERT_EQ(m.waypoints.size(), 2u);
  EXPECT_EQ(m.waypoints[0], Eigen::Vector3d(0, 0, 5));
  EXPECT_EQ(m.waypoints[1], Eigen::Vector3d(50, 0, 5));
  ASSERT_EQ(m.photos.size(), 11u);  // 0, 5, ..., 50
  for (std::size_t i = 0; i < m.photos.size(); ++i)
    EXPECT_NEAR((m.photos[i] - Eigen::Vector3d(5.0 * i, 0, 5)).norm(), 0.0, 1e-9);
}

TEST(MissionTest, SurveyFieldFileMatchesHandComputation) {
  const auto doc = config::Document::load_file(source_dir() + "/config/missions/survey_field.yaml");
  MissionSpec spec = load_mission(doc);
  spec.cover_edges = false;  // the stripes as they cross the polygon (CoverEdges* below: the default)
  const SurveyGeometry g = survey_geometry(spec);
  EXPECT_NEAR(g.footprint_side_m, 20.0 * 13.2 / 8.8, 1e-9);  // 30 m
  EXPECT_NEAR(g.stripe_spacing_m, 12.0, 1e-9);
  EXPECT_NEAR(g.trigger_distance_m, 5.0, 1e-9);  // GSD * 3648 px = 20 m, 75 % overlap
  const Mission m = build_mission(spec);
  // 40 m across at 12 m spacing: 4 stripes at y = -18, -6, 6, 18; 60 m long at 5 m: 13 photos each.
  ASSERT_EQ(m.waypoints.size(), 8u);
  EXPECT_EQ(m.photos.size(), 52u);
  const double ys[] = {-18, -6, 6, 18};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(m.waypoints[2 * i].y(), ys[i], 1e-9);
    EXPECT_NEAR(m.waypoints[2 * i].x(), i % 2 == 0 ? 10.0 : 70.0, 1e-9);
    EXPECT_NEAR(m.waypoints[2 * i + 1].x(), i % 2 == 0 ? 70.0 : 10.0, 1e-9);
    EXPECT_DOUBLE_EQ(m.waypoints[2 * i].z(), 20.0);
  }
}

TEST(MissionTest, RectangleAlongLongestEdge) {
  const Mission m = build_mission(from_yaml(std::string("mission:\n  type: survey\n  polygon: [[0,0],[100,0],[100,60],[0,60]]\n") +
                                            kRoundCamera));
  // 60 m across at 20 m: 3 stripes at y = 10, 30, 50; 100 m at 10 m: 11 photos each.
  const std::vector<Eigen::Vector3d> want = {{0, 10, 50}, {100, 10, 50}, {100, 30, 50},
                                             {0, 30, 50}, {0, 50, 50},   {100, 50, 50}};
  ASSERT_EQ(m.waypoints.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR((m.waypoints[i] - want[i]).norm(), 0.0, 1e-9) << i;
  ASSERT_EQ(m.photos.size(), 33u);
  EXPECT_NEAR((m.photos[11] - Eigen::Vector3d(100, 30, 50)).norm(), 0.0, 1e-9);  // second stripe flown back
  EXPECT_NEAR((m.photos[12] - Eigen::Vector3d(90, 30, 50)).norm(), 0.0, 1e-9);
}

TEST(MissionTest, RectangleAtGivenAngle) {
  const Mission m = build_mission(from_yaml(
      std::string("mission:\n  type: survey\n  stripe_direction: angle\n  stripe_angle_deg: 90\n"
                  "  polygon: [[0,0],[100,0],[100,60],[0,60]]\n") +
      kRoundCamera));
  // Stripes along y: 100 m across at 20 m -> 5 stripes at x = 10..90; 60 m at 10 m -> 7 photos each.
  ASSERT_EQ(m.waypoints.size(), 10u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(m.waypoints[2 * i].x(), 10.0 + 20.0 * i, 1e-9);
  EXPECT_NEAR(m.waypoints[0].y(), 0.0, 1e-9);
  EXPECT_NEAR(m.waypoints[1].y(), 60.0, 1e-9);
  EXPECT_EQ(m.photos.size(), 35u);
}

TEST(MissionTest, TriangleStripesParallelToHypotenuse) {
  const MissionSpec spec =
      from_yaml(std::string("mission:\n  type: survey\n  polygon: [[0,0],[40,0],[0,30]]\n") + kRoundCamera);
  const Mission m = build_mission(spec);
  // Hypotenuse 50 m, triangle height over it 24 m -> 2 stripes, 2 m and 22 m from it, of lengths
  // 50 * 22/24 = 45.83 m (5 photos every 10 m + its end) and 50 * 2/24 = 4.17 m (entry + end).
  // The short one is nearer the first vertex (0, 0), so it is flown first.
  ASSERT_EQ(m.waypoints.size(), 4u);
  EXPECT_NEAR((m.waypoints[1] - m.waypoints[0]).norm(), 50.0 * 2.0 / 24.0, 1e-6);
  EXPECT_NEAR((m.waypoints[3] - m.waypoints[2]).norm(), 50.0 * 22.0 / 24.0, 1e-6);
  EXPECT_EQ(m.photos.size(), 8u);
  const Eigen::Vector2d hyp = Eigen::Vector2d(-40, 30).normalized();
  EXPECT_NEAR(std::abs(hyp.dot((m.waypoints[3] - m.waypoints[2]).head<2>().normalized())), 1.0, 1e-9);
  for (const auto& p : m.photos) EXPECT_TRUE(inside_polygon(p.head<2>(), spec.polygon, 1e-6)) << p.transpose();
}

TEST(MissionTest, ConcavePolygonSplitsStripesAndStaysInside) {
  // A U open to +y: stripes along x cross both arms above y = 20.
  const MissionSpec spec = from_yaml(std::string("mission:\n  type: survey\n  polygon: "
                                                 "[[0,0],[100,0],[100,60],[70,60],[70,20],[30,20],[30,60],[0,60]]\n") +
                                     kRoundCamera);
  const Mission m = build_mission(spec);
  // Stripes at y = 10 (whole width), 30 and 50 (two arms each): 1 + 2 + 2 pieces.
  ASSERT_EQ(m.waypoints.size(), 10u);
  for (const auto& p : m.photos) EXPECT_TRUE(inside_polygon(p.head<2>(), spec.polygon, 1e-6)) << p.transpose();
  // Per piece: 100 m -> 11 photos, 30 m -> 4 photos.
  EXPECT_EQ(m.photos.size(), 11u + 4u * 4u);
}

// Views of point p from photos taken along stripes parallel to u (each footprint front x side, centred on it).
int views_at(const Mission& m, const Eigen::Vector2d& p, const Eigen::Vector2d& u, double front, double side) {
  const Eigen::Vector2d n(-u.y(), u.x());
  int v = 0;
  for (const auto& q : m.photos) {
    const Eigen::Vector2d d = p - q.head<2>();
    v += std::abs(u.dot(d)) <= 0.5 * front && std::abs(n.dot(d)) <= 0.5 * side;
  }
  return v;
}

TEST(MissionTest, EdgeReachIsTheLeastPlusAMargin) {
  // 75 % front: footprint 4 trigger distances, 4 views; the least reach (4 − 1) · t − 2 t = t, slack
  // 2 t − t = t, margin min(t / 2, 1 m).
  EXPECT_NEAR(edge_reach_m(20.0, 5.0), 5.0 + 1.0, 1e-9);
  EXPECT_NEAR(edge_reach_m(10.0, 2.5), 2.5 + 1.0, 1e-9);
  EXPECT_NEAR(edge_reach_m(4.0, 1.0), 1.0 + 0.5, 1e-9);
  // 60 % side: footprint 2.5 spacings, 2 views; least 12 − 15 = −3 m (stripes may stop inside), slack 18 m.
  EXPECT_NEAR(edge_reach_m(30.0, 12.0), -3.0 + 1.0, 1e-9);
  // No overlap: one view, the photo's centre may lie half a footprint inside less the margin.
  EXPECT_NEAR(edge_reach_m(5.0, 5.0), -2.5 + 1.0, 1e-9);
  // 4 views wanted of a 4.5 m grid under a 20 m footprint: least 3 · 4.5 − 10 = 3.5 m, slack 6.5 m.
  EXPECT_NEAR(edge_reach_m(20.0, 4.5, 1.0, 4), 3.5 + 1.0, 1e-9);
}

TEST(MissionTest, RobustSpacingKeepsTheViewsForPhotosOffTheirPlace) {
  EXPECT_NEAR(robust_spacing_m(20.0, 5.0, 1.0), 4.5, 1e-9);   // 75 %: (20 − 2) / 4
  EXPECT_NEAR(robust_spacing_m(10.0, 2.5, 1.0), 2.0, 1e-9);   // (10 − 2) / 4
  EXPECT_NEAR(robust_spacing_m(30.0, 12.0, 1.0), 12.0, 1e-9);  // 60 %: 2 views, (30 − 2) / 2 = 14 > 12 already
  EXPECT_NEAR(robust_spacing_m(20.0, 5.0, 0.0), 5.0, 1e-9);
  EXPECT_NEAR(robust_spacing_m(4.0, 1.0, 1.0), 0.5, 1e-9);    // (4 − 2) / 4: twice the photos, the most taken
  EXPECT_NEAR(robust_spacing_m(3.0, 0.75, 1.0), 0.75, 1e-9);  // (3 − 2) / 4 = 0.25: three times, not taken
}

TEST(MissionTest, CoverEdgesGivesEveryPointOfThePolygonThePlannedViews) {
  // The survey_field polygon at 10, 20 and 40 m, and a triangle and a U at 20 m: each point of the polygon
  // (a 0.5 m grid) is inside at least 4 x 2 = 8 footprints of the planned photos (75 % / 60 %).
  const std::vector<std::string> polygons = {"[[10,-20],[70,-20],[70,20],[10,20]]", "[[0,0],[40,0],[0,30]]",
                                             "[[0,0],[100,0],[100,60],[70,60],[70,20],[30,20],[30,60],[0,60]]"};
  for (const std::string& poly : polygons)
    for (double alt : {10.0, 20.0, 40.0}) {
      SCOPED_TRACE(poly + " at " + std::to_string(alt) + " m");
      const MissionSpec spec = from_yaml("mission:\n  type: survey\n  altitude: " + std::to_string(alt) +
                                         "\n  polygon: " + poly + "\n");
      const Mission m = build_mission(spec);
      const SurveyGeometry g = survey_geometry(spec);
      const Eigen::Vector2d u(std::cos(g.stripe_angle_rad), std::sin(g.stripe_angle_rad));
      Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
      for (const auto& p : spec.polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      // Grid points off the round numbers: on the photo grid's own lines, a point sees the photos 2
      // trigger distances away exactly at their footprint's edge (a boundary that rounding decides).
      int points = 0, short_of_views = 0;
      for (double x = lo.x() + 0.137; x < hi.x(); x += 0.5)
        for (double y = lo.y() + 0.137; y < hi.y(); y += 0.5) {
          if (!inside_polygon({x, y}, spec.polygon, 0.0)) continue;
          ++points;
          // Footprints less 1 m on every side: the views of photos up to 1 m off their place (overlap_margin_m).
          short_of_views += views_at(m, {x, y}, u, g.footprint_front_m - 2.0, g.footprint_side_m - 2.0) < 8;
        }
      EXPECT_GT(points, 100);
      EXPECT_EQ(short_of_views, 0);
      // Without it the edges fall short (what the generalization sweep's plans reached: 44-80 %), even with
      // the photos exactly in place.
      MissionSpec clipped = spec;
      clipped.cover_edges = false;
      const Mission c = build_mission(clipped);
      int clipped_short = 0;
      for (double x = lo.x() + 0.137; x < hi.x(); x += 0.5)
        for (double y = lo.y() + 0.137; y < hi.y(); y += 0.5)
          if (inside_polygon({x, y}, spec.polygon, 0.0))
            clipped_short += views_at(c, {x, y}, u, g.footprint_front_m, g.footprint_side_m) < 8;
      EXPECT_GT(clipped_short, 0);
    }
}

TEST(MissionTest, CoverEdgesReachesPastTheFieldByTheFootprintsNeeds) {
  // survey_field (60 x 40 m at 20 m; footprint 20 m along, 30 m across; QGC's 5 m trigger and 12 m stripes):
  // photos every (20 − 2 · 1) / 4 = 4.5 m, and the stripes reach 3 · 4.5 − 10 + 1 = 4.5 m past both ends;
  // 40 m across needs 40 − 2 · 2 = 36 m of stripes (12 m spacing kept: 2 views need only 2 · 12 = 24 of the
  // 30 − 2 m): 4 span 36 m, exactly: y = −18, −6, 6, 18 (the same 4 as without, here by the rule).
  const auto doc = config::Document::load_file(source_dir() + "/config/missions/survey_field.yaml");
  const Mission m = build_mission(load_mission(doc));
  ASSERT_EQ(m.waypoints.size(), 8u);
  EXPECT_NEAR(m.waypoints[0].x(), 10.0 - 4.5, 1e-9);
  EXPECT_NEAR(m.waypoints[1].x(), 70.0 + 4.5, 1e-9);
  EXPECT_NEAR(m.waypoints[0].y(), -18.0, 1e-9);
  EXPECT_NEAR(m.waypoints[7].y(), 18.0, 1e-9);
  EXPECT_EQ(m.photos.size(), 4u * 17u);  // 69 m at 4.5 m: 17 photos a stripe (0, 4.5, ..., 67.5, and the end at 69)
}

TEST(MissionTest, BadMissionsSayWhatIsWrong) {
  EXPECT_THAT(error_of("mission: {type: waypoints, waypoints: [[0,0,5]]}"), HasSubstr("at least 2 waypoints"));
  EXPECT_THAT(error_of("mission: {type: waypoints, waypoints: [[0,0,5],[10,0,0]]}"),
              HasSubstr("waypoints[1]: altitude 0 m must be > 0"));
  EXPECT_THAT(error_of("mission: {type: waypoints, waypoints: [[0,0,5],[10,0]]}"),
              HasSubstr("mission.waypoints[1]: must be a point of 3 numbers"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,10],[10,0],[0,10]]}"),
              HasSubstr("self-intersecting"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,0],[10,10]], front_overlap_pct: 100}"),
              HasSubstr("front_overlap_pct: 100 % must be below 100 %"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,0],[10,10]], side_overlap_pct: 120}"),
              HasSubstr("side_overlap_pct: 120 is out of range"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,0],[10,10]], altitude: 0}"),
              HasSubstr("altitude: 0 m must be > 0"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,0]]}"), HasSubstr("at least 3 vertices"));
  EXPECT_THAT(error_of("mission: {type: survey, polygon: [[0,0],[10,0],[20,0]]}"), HasSubstr("fold back"));
  EXPECT_THAT(error_of("mission: {type: waypoints, speed: 3}"), HasSubstr("unknown key"));
  // Errors name the file and line.
  EXPECT_THAT(error_of("mission:\n  type: survey\n  polygon: [[0,0],[10,10],[10,0],[0,10]]\n"), HasSubstr("test.yaml:"));
  // Specs built in code are checked too.
  MissionSpec bad;
  bad.waypoints.resize(1);
  EXPECT_THROW(build_mission(bad), config::Error);
}

TEST(MissionTest, DumpRoundTrips) {
  const MissionSpec spec =
      from_yaml(std::string("mission:\n  type: survey\n  polygon: [[0,0],[40,0],[0,30]]\n") + kRoundCamera);
  YAML::Node root;
  root["mission"] = dump_mission(spec);
  const MissionSpec back = load_mission(config::Document::from_string(YAML::Dump(root)));
  EXPECT_EQ(back.polygon.size(), 3u);
  EXPECT_EQ(build_mission(back).photos.size(), build_mission(spec).photos.size());
}

TEST(MissionTest, PhotosAlongPolylineKeepSpacingAcrossCorners) {
  const auto p = photos_along({{0, 0, 5}, {7, 0, 5}, {7, 7, 5}}, 5.0);
  // 0, 5, (7,3), (7,7) end: 14 m long -> 0, 5, 10, end at 14.
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR((p[2] - Eigen::Vector3d(7, 3, 5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p[3] - Eigen::Vector3d(7, 7, 5)).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace detour
