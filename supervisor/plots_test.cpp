// The plots write legible PNGs of the fixed size that show the trajectory and the obstacles.
#include "supervisor/plots.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "supervisor/synthetic_run.hpp"

namespace detour::supervisor {
namespace {

namespace fs = std::filesystem;

// Pixels within `tol` of a BGR colour.
int count_color(const cv::Mat& img, cv::Vec3b c, int tol = 12) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol) ++n;
    }
  return n;
}

class PlotsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("detour_plots_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    testing::write_synthetic_log((dir_ / "run.lcmlog").string());
    world_ = new sim::World(testing::synthetic_world());
    analysis_ = new RunAnalysis(analyse_log((dir_ / "run.lcmlog").string(), *world_, MetricsOptions{}));
  }
  static void TearDownTestSuite() {
    delete analysis_;
    delete world_;
    fs::remove_all(dir_);
  }
  static cv::Mat read(const std::string& name) {
    cv::Mat img = cv::imread((dir_ / name).string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, kPlotWidthPx);
    EXPECT_EQ(img.rows, kPlotHeightPx);
    return img;
  }
  static fs::path dir_;
  static sim::World* world_;
  static RunAnalysis* analysis_;
};
fs::path PlotsTest::dir_;
sim::World* PlotsTest::world_ = nullptr;
RunAnalysis* PlotsTest::analysis_ = nullptr;

TEST_F(PlotsTest, TrajectoryPlotShowsPathObstacleAndMaps) {
  plot_trajectory(analysis_->trace, *world_, (dir_ / "trajectory.png").string(), "synthetic — trajectory");
  EXPECT_GT(fs::file_size(dir_ / "trajectory.png"), 10'000u);
  cv::Mat img = read("trajectory.png");
  ASSERT_FALSE(img.empty());
  EXPECT_GE(img.cols, 1000);
  // 52 m of trajectory, 3 px wide, at ≥ 15 px/m; the 2 × 1 m box is dark grey.
  EXPECT_GT(count_color(img, {160, 60, 20}), 2000);
  EXPECT_GT(count_color(img, {70, 70, 70}, 4), 200);
  // Local-map cells blended over white are not white any more (the rim is pale yellow).
  cv::Scalar mean = cv::mean(img);
  EXPECT_LT(mean[0], 254);
}

TEST_F(PlotsTest, SpeedPlotHasColourBar) {
  plot_speed(analysis_->trace, *world_, (dir_ / "speed.png").string(), "synthetic — speed");
  cv::Mat img = read("speed.png");
  ASSERT_FALSE(img.empty());
  // The colour bar spans many distinct colours; the trajectory at 2, 3 and 4 m/s adds three.
  std::set<int> colors;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (!(p[0] == p[1] && p[1] == p[2])) colors.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
  EXPECT_GT(colors.size(), 100u);
}

TEST_F(PlotsTest, SweepOverlaysEveryRunPerLabel) {
  Trajectory a = analysis_->trace.mission_positions(), b = a;
  for (auto& p : b) p.y() = -p.y();
  std::map<std::string, std::vector<Trajectory>> runs{{"4 m/s", {a, b}}, {"6 m/s", {b}}};
  plot_sweep(runs, *world_, (dir_ / "sweep.png").string(), "synthetic: all runs");
  cv::Mat img = read("sweep.png");
  ASSERT_FALSE(img.empty());
  EXPECT_GT(count_color(img, {180, 110, 30}), 1000);  // first label's colour
  EXPECT_GT(count_color(img, {40, 130, 240}), 500);   // second label's colour
}

TEST_F(PlotsTest, UnwritablePathThrows) {
  EXPECT_THROW(plot_trajectory(analysis_->trace, *world_, (dir_ / "no/such/dir/x.png").string(), "x"),
               std::runtime_error);
}

TEST(PlotsEmpty, EmptyTraceStillDraws) {
  sim::World world(sim::WorldSpec{});
  fs::path p = fs::temp_directory_path() / ("detour_plots_empty_" + std::to_string(::getpid()) + ".png");
  plot_speed(RunTrace{}, world, p.string(), "empty");
  cv::Mat img = cv::imread(p.string());
  EXPECT_EQ(img.cols, kPlotWidthPx);
  fs::remove(p);
}

}  // namespace
}  // namespace detour::supervisor
