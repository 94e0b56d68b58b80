// The mapper process's policy, as a node on the bus (components/node_host.hpp):
//   in:  DEPTH_IMAGE (integrated into the band), VEHICLE_STATE (the drone, the band's altitude),
//        PLAN_REQUEST and MASTER_STATUS (the target), MAP_REQUEST (maximize_map, clear, reset),
//        MAPPER_CONFIG (a fixed band)
//   out: LOCAL_MAP after every integrated frame, PROJECTED_MAP with every 10th
// The local map is cut between the drone and a target: the active request's, else the master's
// current one, else the drone's own position (local_map_target). Free-running it integrates the
// newest frame only; in lockstep every frame, in its handler.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include <detour/depth_image_t.hpp>
#include <detour/map_request_t.hpp>
#include <detour/mapper_config_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/node_host.hpp"
#include "mapper/mapper.hpp"

namespace detour {

class MapperNode {
 public:
  // Subscribes on host.bus(); throws config::Error when mapper.restore_map cannot be read. The
  // host outlives the node.
  MapperNode(NodeHost& host, const mapper::MapperOptions& opts);

  // Where the next local map is cut towards; none before the drone's position is known (or, for
  // a mapper restored from a map, before any target is).
  std::optional<Eigen::Vector2d> local_map_target() const;

 private:
  void on_depth(const depth_image_t& m);
  void on_vehicle(const vehicle_state_t& m);
  void on_plan_request(const plan_request_t& m);
  void on_map_request(const map_request_t& m);
  void restore_once();
  void on_frame(const depth_image_t& m);
  void publish_local_map(int64_t source_utime);
  void publish_projected(int64_t source_utime);

  // PROJECTED_MAP goes out with every 10th frame (3 Hz at 30 frames/s): it is for viewers and the
  // log, the planner works on LOCAL_MAP, which follows every frame.
  static constexpr int64_t kProjectedEvery = 10;
  NodeHost& host_;
  double debug_delay_ms_ = 0;
  std::unique_ptr<mapper::Mapper> mapper_;
  std::optional<Grid2D> restore_;        // mapper.restore_map, until restored
  bool restoring_ = false;                // started from mapper.restore_map
  std::optional<depth_image_t> pending_;  // free-running: the newest frame not yet integrated
  double superseded_ = 0;                 // frames replaced by a newer one before their turn
  mapper::DepthFrame frame_;
  std::optional<Eigen::Vector2d> drone_, request_target_, master_target_;
  int64_t request_id_ = 0;
  bool request_active_ = false, whole_map_ = false;
  int64_t frames_ = 0, last_frame_utime_ = 0;
  double rejected_frames_ = 0, maximize_requests_ = 0, rejected_configs_ = 0, band_changes_ = 0;
};

}  // namespace detour
