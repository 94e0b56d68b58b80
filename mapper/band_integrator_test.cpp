// The band integration must give OctoMap's own insertPointCloud result on every band voxel.
#include "mapper/band_integrator.hpp"

#include <gtest/gtest.h>

#include <random>

#include "mapper/mapper.hpp"
#include "mapper/synthetic_scene.hpp"

namespace detour::mapper {
namespace {

using synthetic::Camera;
using synthetic::Scene;

struct Pose {
  Eigen::Vector3d position;
  double yaw, pitch;
};

// Runs the same frames through the Mapper and through OcTree::insertPointCloud.
synthetic::Disagreement agreement(const MapperOptions& o, const Scene& scene, const Camera& cam,
                                  const std::vector<Pose>& poses) {
  Mapper m(o);
  octomap::OcTree peer(o.resolution_m);
  peer.setProbHit(o.prob_hit);
  peer.setProbMiss(o.prob_miss);
  peer.setClampingThresMin(o.clamp_min);
  peer.setClampingThresMax(o.clamp_max);
  peer.setOccupancyThres(o.occupancy_threshold);
  std::vector<Eigen::Vector3d> centres;
  for (const Pose& p : poses) {
    DepthFrame f = synthetic::render(scene, cam, p.position, forward_camera_orientation(p.yaw, p.pitch));
    EXPECT_TRUE(m.integrate(f).accepted);
    peer.insertPointCloud(synthetic::peer_cloud(f, o.max_range_m), octomap::point3d(f.position.x(), f.position.y(), f.position.z()),
                          o.max_range_m);
    centres.push_back(p.position);
  }
  return synthetic::compare_band(m.tree(), peer, m.band_key_min(), m.band_key_max(), centres, o.max_range_m + 1);
}

TEST(BandIntegrator, MatchesInsertPointCloudOnPillars) {
  MapperOptions o;
  Camera cam;
  cam.width = 106;
  cam.height = 60;
  std::vector<Pose> poses;
  for (int i = 0; i < 6; ++i) poses.push_back({{0.3 * i, 0.1 * i, 5.0}, 0.05 * i, 0.0});
  const auto d = agreement(o, synthetic::pillars_and_wall(), cam, poses);
  EXPECT_GT(d.compared, 10000);
  EXPECT_LE(d.differ, d.compared / 20000) << "free/unknown " << d.free_vs_unknown << " occ/free " << d.occupied_vs_free
                                          << " occ/unknown " << d.occupied_vs_unknown;
  // Poses and pillar faces on voxel boundaries make exact ties, which float rounding settles
  // either way; the class still agrees.
  EXPECT_LE(d.log_odds_differ, d.compared / 5000);
}

TEST(BandIntegrator, MatchesWithTiltAndOriginOutsideBand) {
  MapperOptions o;
  o.resolution_m = 0.25;
  o.band_min_z = 1.0;
  o.band_max_z = 3.0;
  Camera cam;
  cam.width = 80;
  cam.height = 48;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Pose> poses;
  for (int i = 0; i < 8; ++i)
    poses.push_back({{2.0 * uni(rng), 2.0 * uni(rng), 3.5 + 1.5 * uni(rng)}, 3.0 * uni(rng), 0.4 + 0.3 * uni(rng)});
  const auto d = agreement(o, synthetic::pillars_and_wall(), cam, poses);
  EXPECT_GT(d.compared, 10000);
  EXPECT_LE(d.differ, d.compared / 20000) << "free/unknown " << d.free_vs_unknown << " occ/free " << d.occupied_vs_free
                                          << " occ/unknown " << d.occupied_vs_unknown;
}

TEST(BandIntegrator, FineResolutionAgrees) {
  MapperOptions o;
  o.resolution_m = 0.1;
  Camera cam;
  cam.width = 212;
  cam.height = 120;
  std::vector<Pose> poses = {{{0, 0, 5.0}, 0.0, 0.0}, {{0.5, -0.2, 5.1}, -0.1, 0.05}};
  const auto d = agreement(o, synthetic::pillars_and_wall(), cam, poses);
  EXPECT_LE(d.differ, d.compared / 20000) << "free/unknown " << d.free_vs_unknown << " occ/free " << d.occupied_vs_free
                                          << " occ/unknown " << d.occupied_vs_unknown;
}

TEST(BandIntegrator, PyramidBoundsAreConservative) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> len(0.0f, 10.0f);
  const int w = 37, h = 23;
  std::vector<BandIntegrator::Ray> rays(w * h);
  for (auto& r : rays) r = {0, 0, 1, len(rng)};
  BandIntegrator::Pyramid p;
  p.build(rays, w, h);
  std::uniform_int_distribution<int> ux(0, w - 1), uy(0, h - 1);
  for (int trial = 0; trial < 500; ++trial) {
    int u0 = ux(rng), u1 = ux(rng), v0 = uy(rng), v1 = uy(rng);
    if (u0 > u1) std::swap(u0, u1);
    if (v0 > v1) std::swap(v0, v1);
    float mn, mx, tmn = 1e30f, tmx = 0;
    p.query(u0, u1, v0, v1, &mn, &mx);
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        tmn = std::min(tmn, rays[v * w + u].len);
        tmx = std::max(tmx, rays[v * w + u].len);
      }
    ASSERT_LE(mn, tmn);
    ASSERT_GE(mx, tmx);
  }
}

}  // namespace
}  // namespace detour::mapper
