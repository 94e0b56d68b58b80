// Depth camera: options, intrinsics, mount, the depth of known surfaces, range limits, noise,
// threads, and agreement of every backend with the exact reference.
#include "sim/camera.hpp"
#include "sim/camera_testkit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace detour::sim {
namespace {

using testkit::body_pose;

std::string source_dir() {
  const char* env = std::getenv("DETOUR_SOURCE_DIR");
  return env ? env : DETOUR_SOURCE_DIR_FALLBACK;
}

std::vector<std::string> backends() {
  std::vector<std::string> b{"exact", "bullet"};
  if (embree_available()) b.push_back("embree");
  return b;
}

WorldSpec world_of(const std::string& yaml) {
  WorldSpec spec;
  config::load(config::Document::from_string(yaml, "w.yaml").section("world"), spec);
  return spec;
}

// world1 pillars, world2 U-wall and the world1_full fountain in one scene.
WorldSpec bench_scene() {
  WorldSpec s = load_world_file(source_dir() + "/config/worlds/world1.yaml");
  for (const auto& o : load_world_file(source_dir() + "/config/worlds/world2.yaml").obstacles) s.obstacles.push_back(o);
  ObstacleSpec fountain;
  fountain.type = "cylinder";
  fountain.center = {7, 0};
  fountain.radius = 1.5;
  fountain.height = 2;
  s.obstacles.push_back(fountain);
  return s;
}

TEST(CameraOptions, DefaultsAreValidAndMatchTheConfigFile) {
  CameraOptions o;
  EXPECT_NO_THROW(config::validate(o));
  CameraOptions f;
  config::load(config::Document::load_file(source_dir() + "/config/camera.yaml").section("camera"), f);
  EXPECT_EQ(YAML::Dump(config::dump(o)), YAML::Dump(config::dump(f)));
}

TEST(CameraOptions, ErrorsNameTheKey) {
  auto error_of = [](const std::string& yaml) -> std::string {
    try {
      CameraOptions o;
      config::load(config::Document::from_string(yaml, "cam.yaml").section("camera"), o);
    } catch (const config::Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("camera: {backend: optix}").find("camera.backend"), std::string::npos);
  EXPECT_NE(error_of("camera: {min_range_m: 5, max_range_m: 4}").find("min_range_m"), std::string::npos);
  EXPECT_NE(error_of("camera: {threads: 0}").find("camera.threads"), std::string::npos);
  EXPECT_NE(error_of("camera: {mount_xyz_m: [1, 2]}").find("camera.mount_xyz_m"), std::string::npos);
  EXPECT_NE(error_of("camera: {noise: {sigma: 1}}").find("sigma"), std::string::npos);
  EXPECT_NE(error_of("camera: {encoding: png}").find("camera.encoding"), std::string::npos);
  // Millimetres in 16 bits hold 65.535 m: a longer range needs the float encoding.
  EXPECT_NE(error_of("camera: {max_range_m: 100}").find("beyond the 65.535 m of encoding uint16_mm_zstd"), std::string::npos);
  EXPECT_EQ(error_of("camera: {max_range_m: 100, encoding: float32_m}"), "");
  EXPECT_EQ(error_of("camera: {encoding: uint16_mm}"), "");
}

TEST(Intrinsics, FromFieldOfView) {
  Intrinsics k = intrinsics_from_fov(424, 240, 87, 58);
  EXPECT_NEAR(k.fx, 212 / std::tan(43.5 * M_PI / 180), 1e-9);
  EXPECT_NEAR(k.fy, 120 / std::tan(29 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 211.5);
  EXPECT_DOUBLE_EQ(k.cy, 119.5);
}

TEST(Mount, CameraLooksAlongBodyX) {
  World w(WorldSpec{});
  CameraOptions o;
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(1, 2, 3, 90), &f);
  // Body yawed 90°: forward is world +y; the 0.1 m mount offset is along it.
  EXPECT_TRUE(f.position.isApprox(Eigen::Vector3d(1, 2.1, 3), 1e-12));
  EXPECT_TRUE((f.orientation * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE((f.orientation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));  // right
  EXPECT_TRUE((f.orientation * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));  // down
}

class EachBackend : public ::testing::TestWithParam<std::string> {};

// Centre-ish pixel depth: the image has an even size, so average the four centre pixels.
double centre_depth(const DepthFrame& f) {
  int u = f.width / 2, v = f.height / 2;
  return (f.at(u - 1, v - 1) + f.at(u, v - 1) + f.at(u - 1, v) + f.at(u, v)) / 4.0;
}

TEST_P(EachBackend, SeesAPillarAtTheRightDepth) {
  World w(load_world_file(source_dir() + "/config/worlds/world1.yaml"));
  CameraOptions o;
  o.backend = GetParam();
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(10, 0, 5), &f);  // pillar face at x = 16.5, camera at x = 10.1
  ASSERT_EQ(f.depth_m.size(), 424u * 240u);
  EXPECT_NEAR(centre_depth(f), 6.4, 0.02);
  // Every pixel whose ray passes through the pillar's face reads the plane's depth.
  const double fx = f.fx;
  for (int u = 0; u < f.width; ++u) {
    double x = (u - f.cx) / fx * 6.4;  // lateral offset at the face
    if (std::abs(x) > 0.45) continue;
    EXPECT_NEAR(f.at(u, f.height / 2), 6.4, 0.02) << "u=" << u;
  }
  // Bottom row looks down at the ground: depth z = 5 / y.
  double y = (f.height - 1 - f.cy) / f.fy;
  EXPECT_NEAR(f.at(0, f.height - 1), 5.0 / y, 0.02);
  EXPECT_EQ(f.at(0, 0), 0.0f);  // sky
}

TEST_P(EachBackend, SeesACylinderAtTheRightDepth) {
  World w(world_of("world: {obstacles: [{type: cylinder, center: [7, 0], radius: 1.5, height: 2}]}"));
  CameraOptions o;
  o.backend = GetParam();
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(0, 0, 1), &f);
  EXPECT_NEAR(centre_depth(f), 5.4, 0.02);
}

TEST_P(EachBackend, RangeLimits) {
  World w(load_world_file(source_dir() + "/config/worlds/world1.yaml"));
  CameraOptions o;
  o.backend = GetParam();
  o.max_range_m = 6.0;
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(10, 0, 12), &f);
  EXPECT_EQ(centre_depth(f), 0.0);  // pillar at 6.4 m: beyond range
  cam.render(body_pose(16.3, 0, 12), &f);
  EXPECT_EQ(centre_depth(f), 0.0);  // 0.1 m ahead: closer than min_range
  cam.render(body_pose(16.0, 0, 12), &f);
  EXPECT_NEAR(centre_depth(f), 0.4, 0.02);
}

TEST_P(EachBackend, ThreadsGiveTheSameImage) {
  World w(bench_scene());
  CameraOptions o;
  o.backend = GetParam();
  o.width = 212, o.height = 120;
  DepthCamera one(o, w);
  o.threads = 2;
  DepthCamera two(o, w);
  DepthFrame a, b;
  for (const auto& pose : {body_pose(12, 1, 5, 5), body_pose(28, 15, 4, 60, 10)}) {
    one.render(pose, &a);
    two.render(pose, &b);
    EXPECT_EQ(a.depth_m, b.depth_m);
  }
}

INSTANTIATE_TEST_SUITE_P(Camera, EachBackend, ::testing::ValuesIn(backends()));

struct Agreement {
  double p99 = 0, max = 0;
  int both = 0, mismatched = 0;
};

// Compares a frame with the brute-force double-precision World::raycast of every pixel.
Agreement against_reference(const World& w, const DepthFrame& f) {
  std::vector<double> err;
  Agreement a;
  Eigen::Matrix3d r = f.orientation.toRotationMatrix();
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      double ref = testkit::reference_depth(w, f, r, u, v);
      double got = f.at(u, v);
      if ((ref > 0) != (got > 0)) {
        ++a.mismatched;
      } else if (ref > 0) {
        ++a.both;
        err.push_back(std::abs(got - ref));
      }
    }
  if (!err.empty()) {
    std::sort(err.begin(), err.end());
    a.p99 = err[static_cast<std::size_t>(0.99 * (err.size() - 1))];
    a.max = err.back();
  }
  return a;
}

TEST(Backends, AgreeWithExactIntersection) {
  World w(bench_scene());
  const std::vector<Eigen::Isometry3d> poses{body_pose(0, 0, 5), body_pose(12, 1, 5, 5), body_pose(22, 3, 5, 20),
                                             body_pose(28, 15, 4, 60, 10), body_pose(30, -12, 6, -45, 25)};
  for (const std::string& b : backends()) {
    CameraOptions o;
    o.backend = b;
    o.width = 212, o.height = 120;
    DepthCamera cam(o, w);
    DepthFrame f;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      cam.render(poses[i], &f);
      Agreement a = against_reference(w, f);
      SCOPED_TRACE(b + " pose " + std::to_string(i));
      EXPECT_GT(a.both, 1000);
      if (b == "bullet") {
        // Bullet's convex cast is approximate; it must still be near the surface.
        EXPECT_LT(a.p99, 0.10);
        EXPECT_LT(a.mismatched, 0.01 * f.width * f.height);
      } else {
        EXPECT_LT(a.max, b == "exact" ? 1e-5 : 2e-3);  // embree works in float
        EXPECT_LE(a.mismatched, 0.001 * f.width * f.height);
      }
    }
  }
}

TEST(Backends, EmbreeTriangulatedCylinderErrorIsBoundedBySagitta) {
  if (!embree_available()) GTEST_SKIP() << "built without Embree";
  World w(world_of("world: {ground: false, obstacles: [{type: cylinder, center: [7, 0], radius: 1.5, height: 2}]}"));
  CameraOptions o;
  o.backend = "embree";
  o.embree_cylinder_segments = 32;
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(0, 0, 1), &f);
  // The inscribed prism lies inside the circle by at most the sagitta; looking straight at a
  // vertex or a face, the depth is off by no more than that.
  double sagitta = 1.5 * (1 - std::cos(M_PI / 32));
  double d = centre_depth(f);
  EXPECT_GE(d, 5.4 - 1e-3);
  EXPECT_LE(d, 5.4 + sagitta + 1e-3);
}

TEST(Noise, FollowsTheStereoModelAndRepeatsWithTheSeed) {
  World w(world_of("world: {ground: false, obstacles: [{type: box, center: [6.1, 0, 0], size: [2, 100, 100]}]}"));
  CameraOptions o;
  o.noise.enabled = true;
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(0, 0, 0), &f);  // a wall 5 m ahead fills the image (noise rarely leaves the range)
  double sum = 0, sum2 = 0;
  int n = 0;
  for (float z : f.depth_m) {
    if (z <= 0) continue;
    sum += z - 5.0;
    sum2 += (z - 5.0) * (z - 5.0);
    ++n;
  }
  ASSERT_GT(n, 90000);
  double sigma = 25.0 * 0.08 / (f.fx * 0.05);
  EXPECT_NEAR(sum / n, 0.0, 0.02 * sigma);
  EXPECT_NEAR(std::sqrt(sum2 / n), sigma, 0.02 * sigma);

  DepthCamera again(o, w);
  DepthFrame g;
  again.render(body_pose(0, 0, 0), &g);
  EXPECT_EQ(f.depth_m, g.depth_m);
  o.noise.seed = 2;
  DepthCamera other(o, w);
  other.render(body_pose(0, 0, 0), &g);
  EXPECT_NE(f.depth_m, g.depth_m);
}

TEST(Mount, PitchedDownCameraSeesTheGroundAtAltitude) {
  World w(WorldSpec{});
  CameraOptions o;
  o.mount_pitch_deg = 90;
  o.mount_xyz_m = {0, 0, -0.1};
  DepthCamera cam(o, w);
  DepthFrame f;
  cam.render(body_pose(3, 4, 5), &f);
  EXPECT_NEAR(centre_depth(f), 4.9, 1e-4);
}

}  // namespace
}  // namespace detour::sim
