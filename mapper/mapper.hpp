// The mapper (octomap_server + parameter reconfigurator + local_map_publisher of the paper):
// integrates depth frames into the altitude band of an OctoMap, keeps the band's 2-D
// projection current, and cuts inflated local maps around drone and target.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

#include "mapper/band_integrator.hpp"
#include "mapper/depth_frame.hpp"
#include "components/core/grid2d.hpp"
#include "mapper/local_map.hpp"
#include "mapper/mapper_options.hpp"
#include "mapper/projected_map.hpp"

namespace detour::mapper {

struct IntegrateResult {
  bool accepted = false;
  std::string reason;  // why the frame was rejected ("" when accepted)
  IntegrationCounts counts;
  double time_ms = 0;  // wall clock of the integration (tree and projection)
};

class Mapper {
 public:
  // Throws std::invalid_argument when the options break their declared ranges or check().
  explicit Mapper(const MapperOptions& options = {});

  // Inserts the band part of one frame. A malformed frame is rejected with a reason, the map
  // unchanged. Semantics are those of OcTree::insertPointCloud(cloud, origin, max_range) on the
  // band's voxels, where the cloud holds every return, and a pixel without return counts as a
  // return beyond max range (so it clears its ray up to max range) when clear_no_return is set.
  // Returns whose endpoint is outside the band add no obstacle, but their ray still clears the
  // band voxels it crosses (octomap_server would drop such rays altogether).
  IntegrateResult integrate(const DepthFrame& frame);

  // PROJECTED_MAP: −1 never observed, 0 observed free, 100 some occupied band voxel.
  const Grid2D& projected() const { return projection_.grid(); }

  // LOCAL_MAP around drone and target (x, y). A target farther than target_tolerance_m from
  // the previous call's resets the maximize_map growth.
  Grid2D local_map(const Eigen::Vector2d& drone, const Eigen::Vector2d& target);
  // The local map over everything seen (the projected grid's extent, plus d_corner around drone and
  // target): the master's last resort before it skips a blocked part of the mission.
  Grid2D whole_map(const Eigen::Vector2d& drone, const Eigen::Vector2d& target);
  // Grows d_corner by d_corner_step_m; false (and no change) after max_growths requests.
  bool maximize_map();
  void reset_growth() { growths_ = 0; }
  // All max_growths at once, for the target given (the next local_map() for it keeps them).
  void grow_fully(const Eigen::Vector2d& target) {
    last_target_ = target;
    growths_ = options_.max_growths;
  }
  double d_corner() const { return options_.d_corner_m + growths_ * options_.d_corner_step_m; }
  int growths() const { return growths_; }

  // Changes the altitude band and re-projects the map onto it; "" or why it was refused.
  // Voxels outside the old band were never integrated, so they start unknown.
  std::string set_band(double min_z, double max_z);
  double band_min_z() const { return options_.band_min_z; }
  double band_max_z() const { return options_.band_max_z; }
  // band_follow altitude: re-centres the band on altitude z once z is band_follow_step_m off its
  // centre (a climb re-projects every step; what the new slices hold was never seen: unknown).
  // True when the band changed. No-op with band_follow fixed, or after fix_band().
  bool follow_altitude(double z);
  // A band set from outside (MAPPER_CONFIG): it stays until the next set_band; following stops.
  std::string fix_band(double min_z, double max_z);
  // z keys of the band's voxels (inclusive).
  int band_key_min() const { return band_z0_; }
  int band_key_max() const { return band_z1_; }

  // OctoMap's estimate of the tree's memory (nodes and child arrays), bytes. Walks the tree.
  std::size_t memory_bytes() const { return tree_->memoryUsage(); }
  const octomap::OcTree& tree() const { return *tree_; }
  const MapperOptions& options() const { return options_; }
  // Forgets everything observed (the growth too).
  void clear();
  // Starts from a map already published (a respawned mapper: its predecessor's last PROJECTED_MAP):
  // every column of the band under an occupied cell becomes occupied, under a free cell free, as if
  // seen once (OctoMap's prob_hit / prob_miss), so that new frames confirm or clear it at once; unknown
  // cells stay unknown. Cells must be voxel columns of this map (same resolution, aligned origin).
  // Returns "" or why the grid does not fit (the map is then unchanged).
  std::string restore(const Grid2D& projected);
  // Recomputes the projection from the tree (what set_band does; octomap_server does this per
  // update, here it is only needed when the band changes).
  void rebuild_projection();

 private:
  LocalMapParams local_params() const;
  MapperOptions options_;
  std::unique_ptr<BandOcTree> tree_;
  ProjectedMap projection_;
  BandIntegrator integrator_;
  int band_z0_ = -1, band_z1_ = -1;  // -1: not set yet
  bool following_ = true;            // band_follow altitude and no fix_band() yet
  int growths_ = 0;
  std::optional<Eigen::Vector2d> last_target_;
};

}  // namespace detour::mapper
