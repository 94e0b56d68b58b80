// Footprints and coverage against hand-computed rectangles; geotag files from a synthetic run.
#include "supervisor/coverage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "supervisor/geotags.hpp"
#include "supervisor/report.hpp"
#include "supervisor/synthetic_run.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
const std::vector<std::vector<Eigen::Vector2d>> kSquare = {{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};

TEST(Footprint, RectangleTurnedByYaw) {
  // At 10 m with 1.5 m across and 1.0 m along per metre of height: 15 m across, 10 m along the heading.
  const Quad q = footprint({5, 5, 10}, 0.0, 1.5, 1.0);
  EXPECT_TRUE(q[0].isApprox(Eigen::Vector2d(0, -2.5)));
  EXPECT_TRUE(q[2].isApprox(Eigen::Vector2d(10, 12.5)));
  const Quad r = footprint({5, 5, 10}, kPi / 2, 1.5, 1.0);  // heading north: 10 m north-south, 15 m east-west
  EXPECT_NEAR(r[0].x(), 12.5, 1e-9);
  EXPECT_NEAR(r[0].y(), 0.0, 1e-9);
  EXPECT_NEAR(r[2].x(), -2.5, 1e-9);
  EXPECT_NEAR(r[2].y(), 10.0, 1e-9);
}

TEST(Coverage, HalfCoveredSquareHasAFiveByTenGap) {
  // A 5 x 10 m photo over the left half of a 10 x 10 m square.
  const Coverage c = compute_coverage(kSquare, {footprint({2.5, 5, 10}, 0.0, 1.0, 0.5)}, 1);
  EXPECT_NEAR(c.coverage_pct, 50.0, 1e-9);
  EXPECT_NEAR(c.overlap_ok_pct, 50.0, 1e-9);
  EXPECT_NEAR(c.largest_gap_m2, 50.0, 1e-9);
}

TEST(Coverage, OverlapCountsViewsAndGapsAreConnectedRegions) {
  // Three 4 x 10 m strips at x 0-4, 3-7 and 8-12: 1 m overlaps at 3-4; gaps 7-8 (10 m²) only.
  std::vector<Quad> q = {footprint({2, 5, 10}, 0.0, 1.0, 0.4), footprint({5, 5, 10}, 0.0, 1.0, 0.4),
                         footprint({10, 5, 10}, 0.0, 1.0, 0.4)};
  const Coverage c = compute_coverage(kSquare, q, 2);
  EXPECT_NEAR(c.coverage_pct, 90.0, 1e-9);
  EXPECT_NEAR(c.overlap_ok_pct, 10.0, 1e-9);
  EXPECT_NEAR(c.largest_gap_m2, 10.0, 1e-9);
  // Two separate gaps: the largest counts, not their sum.
  const Coverage d = compute_coverage(kSquare, {footprint({5, 5, 10}, 0.0, 1.0, 0.6)}, 1);
  EXPECT_NEAR(d.coverage_pct, 60.0, 1e-9);
  EXPECT_NEAR(d.largest_gap_m2, 20.0, 1e-9);
}

TEST(Coverage, RequiredViewsOnAPerfectGrid) {
  EXPECT_EQ(required_views(75, 60), 4 * 2);
  EXPECT_EQ(required_views(80, 70), 5 * 3);
  EXPECT_EQ(required_views(0, 0), 1);
  EXPECT_EQ(required_views(50, 0), 2);
}

TEST(Coverage, AgainstThePlanOverTheObstacleFreeGround) {
  // Planned: two 5 x 10 m photos side by side cover the whole 10 x 10 m square. Taken: only the left one.
  const std::vector<Quad> plan_q = {footprint({2.5, 5, 10}, 0.0, 1.0, 0.5), footprint({7.5, 5, 10}, 0.0, 1.0, 0.5)};
  const std::vector<Quad> left = {plan_q[0]};
  const Coverage plan = compute_coverage(kSquare, plan_q, 1), actual = compute_coverage(kSquare, left, 1);
  auto everywhere = [](const Eigen::Vector2d&) { return true; };
  EXPECT_NEAR(*overlap_vs_plan_pct(actual, plan, everywhere), 50.0, 1e-9);
  // An obstacle stands on x 8-10: 80 m² of free ground the plan covers, 50 of them covered.
  auto free_ground = [](const Eigen::Vector2d& p) { return p.x() < 8.0; };
  EXPECT_NEAR(*overlap_vs_plan_pct(actual, plan, free_ground), 100.0 * 50.0 / 80.0, 1e-9);
  // Ground the plan itself leaves short of the overlap does not count: a plan of only the left photo.
  const Coverage plan_left = compute_coverage(kSquare, left, 1);
  EXPECT_NEAR(*overlap_vs_plan_pct(actual, plan_left, everywhere), 100.0, 1e-9);
  // Nothing planned: no figure. Different rasters: an error.
  EXPECT_FALSE(overlap_vs_plan_pct(actual, compute_coverage(kSquare, {}, 1), everywhere));
  const Coverage other = compute_coverage({{{0, 0}, {20, 0}, {20, 10}, {0, 10}}}, left, 1);
  EXPECT_THROW(overlap_vs_plan_pct(other, plan, everywhere), std::invalid_argument);
}

TEST(Coverage, ObstacleFreeAreaWithThePlannedOverlap) {
  // Two views required. A 6 x 10 m photo over x 0-6 and a 10 x 10 m one over the whole square: x 0-6 has
  // two views (60 m²), x 6-10 one (40 m²).
  const Coverage c = compute_coverage(kSquare, {footprint({3, 5, 10}, 0.0, 1.0, 0.6), footprint({5, 5, 10}, 0.0, 1.0, 1.0)}, 2);
  auto everywhere = [](const Eigen::Vector2d&) { return true; };
  EXPECT_NEAR(*obstacle_free_overlap_ok_pct(c, everywhere), 60.0, 1e-9);
  // An obstacle's ground on x 2-4 (20 m², all of it seen twice): 40 of the 80 free m² are ok.
  auto obstacle_on_ok = [](const Eigen::Vector2d& p) { return p.x() < 2.0 || p.x() > 4.0; };
  EXPECT_NEAR(*obstacle_free_overlap_ok_pct(c, obstacle_on_ok), 50.0, 1e-9);
  // On x 8-10 instead (seen once): 60 of 80.
  auto obstacle_on_thin = [](const Eigen::Vector2d& p) { return p.x() < 8.0; };
  EXPECT_NEAR(*obstacle_free_overlap_ok_pct(c, obstacle_on_thin), 75.0, 1e-9);
  // Ground outside the area never counts: the same photos over a 20 x 10 m area (x 10-20 unseen).
  const Coverage wide = compute_coverage({{{0, 0}, {20, 0}, {20, 10}, {0, 10}}}, {footprint({3, 5, 10}, 0.0, 1.0, 0.6),
                                         footprint({5, 5, 10}, 0.0, 1.0, 1.0)}, 2);
  EXPECT_NEAR(*obstacle_free_overlap_ok_pct(wide, everywhere), 30.0, 1e-9);
  EXPECT_NEAR(*obstacle_free_overlap_ok_pct(wide, obstacle_on_thin), 75.0, 1e-9);
  // No free ground, or no area: no figure.
  EXPECT_FALSE(obstacle_free_overlap_ok_pct(c, [](const Eigen::Vector2d&) { return false; }));
  EXPECT_FALSE(obstacle_free_overlap_ok_pct(compute_coverage({}, {}, 1), everywhere));
}

TEST(Coverage, GroundNoPhotoFromAFreePositionSeesIsTheCeiling) {
  // A 10 x 10 m corridor; ground free for x < 8 (an obstacle's ground beyond). Positions free only for x < 2.1
  // (lattice 0.25 m from the corner: the last free one at x = 2.0). A 4 m (along x) x 2 m footprint reaches 2 m
  // ahead along the heading (yaw 0), 1 m turned across: the ground up to x = 4 is seen, half of the 8 m.
  const Coverage c = compute_coverage(kSquare, {}, 1);
  auto ground = [](const Eigen::Vector2d& q) { return q.x() < 8.0; };
  auto pos = [](const Eigen::Vector2d& p) { return p.x() < 2.1; };
  auto yaw0 = [](const Eigen::Vector2d&) { return 0.0; };
  const auto pct = obstacle_free_seeable_pct(c, ground, pos, yaw0, 2.0, 1.0);
  ASSERT_TRUE(pct.has_value());
  EXPECT_NEAR(*pct, 50.0, 1e-9);
  // Heading north the photo turned across is the same footprint: the same ground.
  EXPECT_NEAR(*obstacle_free_seeable_pct(c, ground, pos, [](const Eigen::Vector2d&) { return kPi / 2; }, 2.0, 1.0), 50.0,
              1e-9);
  EXPECT_NEAR(*obstacle_free_seeable_pct(c, ground, [](const Eigen::Vector2d&) { return true; }, yaw0, 2.0, 1.0), 100.0,
              1e-9);
  EXPECT_FALSE(obstacle_free_seeable_pct(c, [](const Eigen::Vector2d&) { return false; }, pos, yaw0, 2.0, 1.0));
  EXPECT_FALSE(obstacle_free_seeable_pct(c, ground, pos, yaw0, 0.0, 1.0));  // no footprint: nothing to say
}

TEST(Coverage, APlannedPhotoFacesAlongItsLeg) {
  const std::vector<Eigen::Vector3d> w = {{0, 0, 20}, {40, 0, 20}, {40, 10, 20}, {0, 10, 20}};
  EXPECT_NEAR(nearest_leg_yaw(w, {20, 0.5, 20}), 0.0, 1e-9);
  EXPECT_NEAR(nearest_leg_yaw(w, {39.8, 5, 20}), kPi / 2, 1e-9);
  EXPECT_NEAR(std::abs(nearest_leg_yaw(w, {20, 9.5, 20})), kPi, 1e-9);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Geotags, PhotosCsvGeoTxtAndGeojsonFromASyntheticRun) {
  const fs::path dir = fs::temp_directory_path() / ("detour_geotags_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  testing::write_synthetic_log((dir / kLogFile).string());
  sim::World world(testing::synthetic_world());
  RunInfo info;
  info.title = "synthetic";
  MissionSpec spec;  // the synthetic line (0, 0) -> (50, 0) at 5 m, photos every 10 m
  spec.waypoints = {{0, 0, 5}, {50, 0, 5}};
  spec.photo_spacing_m = 10.0;
  info.mission = build_mission(spec);
  const RunAnalysis a = write_run_report(dir.string(), world, MetricsOptions{}, info);
  std::istringstream csv(slurp(dir / kPhotosCsv));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "image_name,lat,lon,alt,yaw,pitch,roll,time_s,planned_index,reflown");
  std::vector<std::string> rows;
  while (std::getline(csv, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u);
  // The first photo: at the origin (the default GeoOrigin), 5 m up, heading east (yaw 0 -> 90°), at 0 s.
  EXPECT_EQ(rows[0], "IMG_0001.JPG,47.397742000,8.545594000,493.000,90.00,-90.00,0.00,0.000,0,no");
  EXPECT_NE(rows[2].find(",3,yes"), std::string::npos) << rows[2];  // the reflown photo, planned index 3
  const std::string geo = slurp(dir / kGeoTxt);
  EXPECT_EQ(geo.substr(0, geo.find('\n')), "EPSG:4326");
  EXPECT_NE(geo.find("IMG_0001.JPG 8.545594000 47.397742000 493.000 90.00 -90.00 0.00\n"), std::string::npos);
  const YAML::Node gj = YAML::LoadFile((dir / kPhotosGeojson).string());
  EXPECT_EQ(gj["type"].as<std::string>(), "FeatureCollection");
  ASSERT_EQ(gj["features"].size(), 5u);
  EXPECT_EQ(gj["features"][2]["properties"]["reflown"].as<bool>(), true);
  EXPECT_NEAR(gj["features"][0]["geometry"]["coordinates"][0].as<double>(), 8.545594, 1e-9);
  EXPECT_FALSE(fs::exists(dir / kMissingPlan));  // not a plan mission
  // Coverage over the corridor: 50 m x 7.5 m (footprint side 1.5 per metre at 5 m).
  ASSERT_TRUE(a.metrics.coverage_pct);
  EXPECT_GT(*a.metrics.coverage_pct, 30.0);
  EXPECT_LT(*a.metrics.coverage_pct, 100.0);
  EXPECT_TRUE(fs::exists(dir / kCoveragePlot));
  const YAML::Node m = YAML::LoadFile((dir / kMetricsFile).string());
  for (const char* k : {"coverage_pct", "overlap_ok_pct", "largest_gap_m2", "photos_unreachable", "refly_extra_m",
                        "refly_extra_s", "obstacle_free_overlap_ok_pct", "obstacle_free_overlap_ok_plan_pct",
                        "obstacle_free_overlap_ok_taken_as_planned_pct"})
    EXPECT_TRUE(m[k]) << k;
  // Photos every 10 m with a 5 m footprint along the line: the plan itself sees half the corridor.
  EXPECT_NEAR(m["obstacle_free_overlap_ok_plan_pct"].as<double>(), 50.0, 1.0);
  EXPECT_LE(m["obstacle_free_overlap_ok_taken_as_planned_pct"].as<double>(),
            m["obstacle_free_overlap_ok_plan_pct"].as<double>());
  EXPECT_EQ(m["photos_unreachable"].as<int>(), 0);
  EXPECT_TRUE(m["refly_extra_m"].IsNull());  // the synthetic master never re-flies
  fs::remove_all(dir);
}

}  // namespace
}  // namespace detour::supervisor
