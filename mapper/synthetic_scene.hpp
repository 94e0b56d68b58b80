// Test and benchmark support: analytic depth frames of box worlds, and the OctoMap peer
// (insertPointCloud on the same points) with a voxel-by-voxel comparison over the band.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

#include "mapper/depth_frame.hpp"

namespace detour::mapper::synthetic {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct Scene {
  std::vector<Box> boxes;
  bool ground = true;  // the plane z = 0
};

struct Camera {
  int width = 424, height = 240;
  double hfov_deg = 87.0, vfov_deg = 58.0;
  double min_range = 0.2, max_range = 10.0;
};

// A pillar ("pencil" model): 2 m along x, 1 m along y, 25 m tall, centred at (x, y).
Box pillar(double x, double y);

// Exact ray casting: depth along the optical axis of the nearest surface within max range,
// else 0 (returns closer than min range read 0 too, like the simulated camera).
DepthFrame render(const Scene& scene, const Camera& camera, const Eigen::Vector3d& position,
                  const Eigen::Quaterniond& world_from_camera, double stamp_s = 0.0);

// The benchmark world: pillars 5–9 m ahead of a camera at the origin looking along +x, a wall
// at the right, ground; the camera flies at 5 m.
Scene pillars_and_wall();

// The cloud octomap_server would insert for the same frame: every return, and each pixel
// without return as a point beyond max range (so insertPointCloud clears its ray up to it).
octomap::Pointcloud peer_cloud(const DepthFrame& f, double max_range, bool clear_no_return = true);

struct Disagreement {
  long compared = 0;  // band voxels looked at
  long differ = 0;    // voxels whose class (unknown / free / occupied) differs
  long free_vs_unknown = 0, occupied_vs_free = 0, occupied_vs_unknown = 0;
  long log_odds_differ = 0;  // known in both, same class, log-odds apart by more than 1e-4
};

// Compares every voxel with z key in [z0, z1] and x, y within `radius_m` of each of `centres`
// (their union's bounding box).
Disagreement compare_band(const octomap::OcTree& a, const octomap::OcTree& b, int z0, int z1,
                          const std::vector<Eigen::Vector3d>& centres, double radius_m);

}  // namespace detour::mapper::synthetic
