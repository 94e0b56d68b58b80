// Fast insertion of a depth frame into the altitude band of an OctoMap: the same free/occupied
// update as OcTree::insertPointCloud (rays from the sensor origin, maxrange truncation, occupied
// wins), computed per octree cube from the depth image instead of per ray.
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <vector>

#include "mapper/depth_frame.hpp"
#include "mapper/projected_map.hpp"

namespace detour::mapper {

// An OcTree whose root can be created without inserting a voxel, so a frame is applied in one
// descent of the tree (octomap keeps `root` protected).
class BandOcTree : public octomap::OcTree {
 public:
  explicit BandOcTree(double resolution_m) : octomap::OcTree(resolution_m) {}
  octomap::OcTreeNode* ensure_root();
  void mark_changed() { size_changed = true; }
};

struct IntegrationCounts {
  int returns = 0;          // pixels with a return within range
  int in_band = 0;          // ... whose endpoint lies in the band (inserted as occupied)
  int out_of_band = 0;      // ... whose endpoint lies outside the band (only their ray clears)
  int beyond_range = 0;     // returns beyond max range (ray cleared up to it)
  int no_return = 0;        // pixels reading 0
  int invalid = 0;          // NaN, negative or closer than min_range: ignored
  int endpoint_voxels = 0;  // distinct occupied voxels of this frame
  long cubes = 0;           // octree cubes examined
  long leaf_tests = 0;      // voxels decided pixel by pixel
  long tie_replays = 0;     // ray ends on a voxel face: OctoMap's DDA arithmetic replayed
  long updates = 0;         // node values changed (a pruned block counts once)
};

// Applies frames to a BandOcTree and reports every voxel state change of the band to a
// ProjectedMap. Keeps its per-frame buffers between frames.
class BandIntegrator {
 public:
  BandIntegrator(BandOcTree* tree, ProjectedMap* projection) : tree_(tree), projection_(projection) {}
  // The frame must pass validate(). Band: voxels with z key in [band_z0, band_z1].
  IntegrationCounts integrate(const DepthFrame& f, int band_z0, int band_z1, double max_range_m,
                              bool clear_no_return);

  struct Ray {
    float x, y, z;  // unit direction, world frame
    float len;      // how far the ray clears: min(range, max range); 0 = contributes nothing
  };
  // Min/max of the per-pixel ray length over power-of-two blocks of the image.
  struct Pyramid {
    std::vector<int> w, h;
    std::vector<std::vector<float>> lo, hi;
    void build(const std::vector<Ray>& rays, int width, int height);
    // Over a superset of pixels u0..u1 × v0..v1 (inclusive, non-empty).
    void query(int u0, int u1, int v0, int v1, float* min_len, float* max_len) const;
  };

 private:
  BandOcTree* tree_;
  ProjectedMap* projection_;
  std::vector<Ray> rays_;
  std::vector<uint64_t> ends_, scratch_;  // sorted Morton codes of this frame's endpoint voxels
  Pyramid pyramid_;
};

}  // namespace detour::mapper
