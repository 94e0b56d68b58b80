// Metrics from a synthetic log with hand-computed values; partial logs; null for missing data.
#include "supervisor/metrics.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "components/core/config.hpp"
#include "supervisor/synthetic_run.hpp"
#include "supervisor/temp_dir_test.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;
using testing::Expected;

class MetricsTest : public TempDirTest {
 protected:
  std::string log(const std::string& name, const testing::SyntheticOptions& o = {}) {
    std::string p = (dir_ / name).string();
    testing::write_synthetic_log(p, o);
    return p;
  }
  sim::World world_{testing::synthetic_world()};
  MetricsOptions opts_;
};

TEST_F(MetricsTest, PaperColumnsMatchHandComputedValues) {
  RunMetrics m = compute_metrics(log("run.lcmlog"), world_, opts_);
  EXPECT_FALSE(m.partial);
  EXPECT_TRUE(m.completed);
  EXPECT_FALSE(m.collided);
  ASSERT_TRUE(m.v_max && m.v_mean_rrt && m.rrt_rate_hz && m.distance_m && m.mission_time_s);
  // The climb (5 m/s vertical) and the landing lie outside the window / are not horizontal.
  EXPECT_NEAR(*m.v_max, Expected::kVMax, 1e-9);
  EXPECT_NEAR(*m.v_mean_rrt, Expected::kVMeanRrt, 1e-9);
  EXPECT_NEAR(*m.avoiding_time_s, Expected::kAvoidingTime, 1e-9);
  EXPECT_EQ(m.safe_paths, Expected::kSafePaths);
  EXPECT_EQ(m.safe_paths_avoiding, Expected::kSafePathsAvoiding);
  // The paper's f_RRT*: found paths per second while planning (AVOIDING + RETURNING), failures out.
  EXPECT_EQ(m.safe_paths_planning, Expected::kSafePaths);
  EXPECT_EQ(m.paths_found_planning, Expected::kPathsFound);
  EXPECT_NEAR(*m.planning_time_s, Expected::kPlanningTime, 1e-9);
  EXPECT_NEAR(*m.rrt_rate_hz, Expected::kPathsFound / Expected::kPlanningTime, 1e-9);
  EXPECT_NEAR(*m.safe_path_rate_hz, Expected::kSafePaths / Expected::kPlanningTime, 1e-9);
  EXPECT_NEAR(*m.plan_failure_pct, 100.0 / Expected::kSafePaths, 1e-9);
  EXPECT_NEAR(*m.distance_m, Expected::kDistance, 1e-6);
  EXPECT_NEAR(*m.mission_time_s, Expected::kMissionTime, 1e-9);
  ASSERT_TRUE(m.cruise_speed);
  EXPECT_DOUBLE_EQ(*m.cruise_speed, 4.0);
}

TEST_F(MetricsTest, ClearanceAgainstTrueGeometry) {
  RunMetrics m = compute_metrics(log("run.lcmlog"), world_, opts_);
  ASSERT_TRUE(m.min_clearance_m && m.min_clearance_airframe_m && m.time_inside_dsafe_s);
  EXPECT_NEAR(*m.min_clearance_m, Expected::kMinClearance, 1e-9);
  EXPECT_NEAR(*m.min_clearance_airframe_m, Expected::kMinClearance - opts_.airframe_radius_m, 1e-9);
  // At y = 3 the box corner (x = 19 or 21, y = 0.5) is within 3 m for |dx| < sqrt(3² − 2.5²),
  // passed at 3 m/s; the 10 ms sampling rounds it down by up to two samples.
  double inside = (2.0 + 2.0 * std::sqrt(9.0 - 6.25)) / 3.0;
  EXPECT_NEAR(*m.time_inside_dsafe_s, inside, 0.02);
  // A smaller d_safe never gets close: the vehicle stays 2.5 m away.
  opts_.d_safe_m = 2.4;
  EXPECT_DOUBLE_EQ(*compute_metrics(log("run2.lcmlog"), world_, opts_).time_inside_dsafe_s, 0.0);
}

TEST_F(MetricsTest, PhotosReactionPlannerAndProcesses) {
  RunMetrics m = compute_metrics(log("run.lcmlog"), world_, opts_);
  EXPECT_EQ(m.photos_planned, Expected::kPhotosPlanned);
  EXPECT_EQ(m.photos_taken, Expected::kPhotosTaken);
  EXPECT_EQ(m.photos_missed, 1);
  EXPECT_EQ(m.photos_reflown, Expected::kReflown);
  EXPECT_EQ(m.camera_triggers, 5);
  ASSERT_TRUE(m.photo_error_max_m);
  EXPECT_NEAR(*m.photo_error_max_m, Expected::kPhotoErrorMax, 1e-9);

  const ReactionLatency& rl = m.reaction_latency;
  ASSERT_TRUE(rl.obstacle && rl.seen_s && rl.to_path_ms && rl.to_turn_ms);
  EXPECT_NE(rl.obstacle->find("box 20/0"), std::string::npos) << *rl.obstacle;
  EXPECT_NEAR(*rl.seen_s, Expected::kSeenS, 1e-9);
  EXPECT_NEAR(*rl.to_path_ms, Expected::kToPathMs, 1e-6);
  EXPECT_NEAR(*rl.to_turn_ms, Expected::kToTurnMs, 1e-6);

  // planning_time_us is 1 … 33 ms: p50 = 17, p95 at rank 30.4 → 31.4.
  EXPECT_NEAR(*m.planner_time_p50_ms, 17.0, 1e-9);
  EXPECT_NEAR(*m.planner_time_p95_ms, 31.35, 1e-9);

  EXPECT_DOUBLE_EQ(m.cpu_s.at("sim"), Expected::kCpuSim);
  EXPECT_DOUBLE_EQ(m.cpu_s.at("planner"), Expected::kCpuPlanner);
  EXPECT_DOUBLE_EQ(m.peak_rss_mb.at("planner"), Expected::kPeakRssPlannerMb);
  EXPECT_DOUBLE_EQ(m.peak_rss_mb.at("sim"), 20.0);
  EXPECT_EQ(m.messages.at("VEHICLE_STATE"), Expected::kStates + 1);
  EXPECT_EQ(m.messages.at("SAFE_PATH"), Expected::kSafePaths);
  EXPECT_EQ(m.messages.at("SOMETHING_ELSE"), 1);
  EXPECT_EQ(m.decode_errors.at("VEHICLE_STATE"), 1);
  EXPECT_EQ(m.decode_errors.count("SOMETHING_ELSE"), 0u);
  EXPECT_EQ(m.decode_errors_total, 1);
  EXPECT_NEAR(*m.sim_duration_s, 18.5, 1e-9);
}

TEST_F(MetricsTest, TraceHoldsWhatThePlotsDraw) {
  RunAnalysis a = analyse_log(log("run.lcmlog"), world_, opts_);
  EXPECT_EQ(a.trace.samples.size(), static_cast<std::size_t>(Expected::kStates));
  EXPECT_EQ(a.trace.mission_positions().size(), 1651u);  // 1.0 … 17.5 s
  EXPECT_EQ(a.trace.paths.size(), static_cast<std::size_t>(Expected::kSafePaths));
  EXPECT_EQ(a.trace.local_maps.size(), 1u);  // both maps share one target: the newer is kept
  EXPECT_EQ(a.trace.photo_positions.size(), 6u);
  EXPECT_EQ(a.trace.mission_waypoints.size(), 2u);
}

TEST_F(MetricsTest, CollisionEndsTheWindowAndFailsTheRun) {
  testing::SyntheticOptions o;
  o.collide = true;
  RunMetrics m = compute_metrics(log("crash.lcmlog", o), world_, opts_);
  EXPECT_TRUE(m.collided);
  EXPECT_FALSE(m.completed);  // although the master reached DONE
  ASSERT_TRUE(m.collision_object && m.collision_point);
  EXPECT_EQ(*m.collision_object, "box 20/0");
  EXPECT_DOUBLE_EQ(m.collision_point->y(), 0.5);
  // Distance up to 8 s: 10 + 5 + 6 m (two seconds at 3 m/s).
  EXPECT_NEAR(*m.distance_m, 21.0, 1e-6);
  // AVOIDING counts only up to the collision: 3.5 → 8 s, SAFE_PATHs at 3.6 … 8.0 s (inclusive).
  EXPECT_NEAR(*m.avoiding_time_s, 4.5, 1e-9);
  EXPECT_EQ(m.safe_paths_avoiding, 23);
  EXPECT_NEAR(*m.rrt_rate_hz, 23 / 4.5, 1e-9);
}

TEST_F(MetricsTest, TruncatedLogIsReadAsPartial) {
  std::string full = log("full.lcmlog");
  auto size = fs::file_size(full);
  std::string cut = (dir_ / "cut.lcmlog").string();
  {
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes(size * 2 / 3 + 7);  // almost certainly mid-event
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  RunMetrics m = compute_metrics(cut, world_, opts_);
  EXPECT_TRUE(m.partial);
  EXPECT_GT(m.messages.at("VEHICLE_STATE"), 100);
  EXPECT_LT(m.messages.at("VEHICLE_STATE"), Expected::kStates);
  EXPECT_EQ(m.decode_errors_total, 1);  // the deliberate one; the cut event is not counted
  EXPECT_FALSE(m.completed);
  EXPECT_FALSE(m.mission_time_s);
  EXPECT_TRUE(m.distance_m);
  EXPECT_NE(metrics_json(m).find("\"partial\": true"), std::string::npos);
}

TEST_F(MetricsTest, GarbageInTheMiddleStopsTheReadAsPartial) {
  std::string full = log("full.lcmlog");
  std::string bad = (dir_ / "bad.lcmlog").string();
  std::ifstream in(full, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Overwrite the sync word of an event in the middle: the reader must not skip past it.
  const char sync[] = {'\xED', '\xA1', '\xDA', '\x01'};
  auto at = std::search(bytes.begin() + bytes.size() / 2, bytes.end(), sync, sync + 4);
  ASSERT_NE(at, bytes.end());
  std::fill(at, at + 4, 0);
  std::ofstream(bad, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  RunMetrics m = compute_metrics(bad, world_, opts_);
  EXPECT_TRUE(m.partial);
  EXPECT_LT(m.messages.at("VEHICLE_STATE"), Expected::kStates);
}

TEST_F(MetricsTest, MissingDataIsNullInJson) {
  testing::SyntheticOptions o;
  o.master = false;
  o.garbage = false;
  RunMetrics m = compute_metrics(log("bare.lcmlog", o), world_, opts_);
  EXPECT_FALSE(m.completed);
  EXPECT_FALSE(m.v_mean_rrt);
  EXPECT_FALSE(m.rrt_rate_hz);
  EXPECT_FALSE(m.mission_time_s);
  EXPECT_FALSE(m.photos_planned);
  EXPECT_FALSE(m.planner_time_p50_ms);
  EXPECT_TRUE(m.v_max);  // the whole log is the window without a master
  YAML::Node j = YAML::Load(metrics_json(m));
  for (const char* key : {"completed", "collided", "v_max", "v_mean_rrt", "rrt_rate_hz", "distance_m",
                          "mission_time_s", "min_clearance_m", "time_inside_dsafe_s", "photos_planned",
                          "photos_taken", "reaction_latency_ms"})
    EXPECT_TRUE(j[key].IsDefined()) << key;
  EXPECT_TRUE(j["v_mean_rrt"].IsNull());
  EXPECT_TRUE(j["rrt_rate_hz"].IsNull());
  EXPECT_TRUE(j["mission_time_s"].IsNull());
  EXPECT_TRUE(j["photos_planned"].IsNull());
  EXPECT_TRUE(j["photos_missed"].IsNull());
  EXPECT_TRUE(j["reaction_latency_ms"]["to_path"].IsNull());
  EXPECT_EQ(j["photos_taken"].as<int>(), 0);
  EXPECT_FALSE(j["completed"].as<bool>());
  EXPECT_EQ(metrics_json(m).find("nan"), std::string::npos);
}

TEST_F(MetricsTest, JsonRoundTripsTheValues) {
  std::string path = (dir_ / "metrics.json").string();
  write_metrics_json(compute_metrics(log("run.lcmlog"), world_, opts_), path);
  YAML::Node j = YAML::LoadFile(path);
  EXPECT_TRUE(j["completed"].as<bool>());
  EXPECT_NEAR(j["v_mean_rrt"].as<double>(), Expected::kVMeanRrt, 1e-8);
  EXPECT_NEAR(j["distance_m"].as<double>(), Expected::kDistance, 1e-6);
  EXPECT_NEAR(j["reaction_latency_ms"]["to_turn"].as<double>(), Expected::kToTurnMs, 1e-6);
  EXPECT_NE(j["reaction_latency_ms"]["obstacle"].as<std::string>().find("box 20/0"), std::string::npos);
  EXPECT_DOUBLE_EQ(j["cpu_s"]["planner"].as<double>(), Expected::kCpuPlanner);
  EXPECT_DOUBLE_EQ(j["peak_rss_mb"]["planner"].as<double>(), Expected::kPeakRssPlannerMb);
  EXPECT_EQ(j["decode_errors"]["VEHICLE_STATE"].as<int>(), 1);
}

TEST_F(MetricsTest, ReadBackGivesTheSameJson) {
  testing::SyntheticOptions crash;
  crash.collide = true;
  for (const auto& o : {testing::SyntheticOptions{}, crash}) {
    RunMetrics m = compute_metrics(log("run.lcmlog", o), world_, opts_);
    std::string path = (dir_ / "metrics.json").string();
    write_metrics_json(m, path);
    EXPECT_EQ(metrics_json(read_metrics_json(path)), metrics_json(m));
  }
  std::ofstream(dir_ / "broken.json") << "{\"v_max\": [";
  EXPECT_THROW(read_metrics_json((dir_ / "broken.json").string()), std::runtime_error);
}

TEST_F(MetricsTest, UnopenableLogThrows) {
  EXPECT_THROW(compute_metrics((dir_ / "missing.lcmlog").string(), world_, opts_), std::runtime_error);
}

TEST(MetricsHelpers, PercentileAndPolylineDistance) {
  EXPECT_FALSE(percentile({}, 0.5));
  EXPECT_DOUBLE_EQ(*percentile({3, 1, 2, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(*percentile({5}, 0.95), 5);
  std::vector<Eigen::Vector3d> line{{0, 0, 5}, {10, 0, 5}, {10, 10, 5}};
  EXPECT_DOUBLE_EQ(distance_to_polyline_xy({5, 2, 0}, line), 2.0);
  EXPECT_DOUBLE_EQ(distance_to_polyline_xy({12, 5, 5}, line), 2.0);
  EXPECT_DOUBLE_EQ(distance_to_polyline_xy({-3, 4, 5}, line), 5.0);
}

TEST(MetricsOptionsTest, DefaultsAreValidAndLoad) {
  MetricsOptions o;
  EXPECT_NO_THROW(config::validate(o));
  // d_safe has one key, mapper.d_safe_m; the metrics read it from there.
  auto doc = config::Document::from_string("mapper: {d_safe_m: 2.5}\nmetrics: {airframe_radius_m: 0.4}\n");
  o = load_metrics_options(doc);
  EXPECT_DOUBLE_EQ(o.d_safe_m, 2.5);
  EXPECT_DOUBLE_EQ(o.airframe_radius_m, 0.4);
  EXPECT_DOUBLE_EQ(load_metrics_options(config::Document::from_string("metrics: {}\n")).d_safe_m, 3.0);
  auto bad = config::Document::from_string("metrics: {d_safe_m: 2.5}\n");
  EXPECT_THROW(load_metrics_options(bad), config::Error);
}

}  // namespace
}  // namespace detour::supervisor
