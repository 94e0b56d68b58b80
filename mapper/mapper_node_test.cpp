// The mapper node in one process on the in-memory transport: which target the local map is cut
// towards (the active request's, else the master's, else the drone's own position), and that a
// frame it cannot use is counted, not integrated.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/depth_msg.hpp"
#include "components/node_test_host.hpp"
#include "mapper/mapper_node.hpp"
#include "mapper/synthetic_scene.hpp"

namespace detour {
namespace {

// A frame of the benchmark world from (0, 0, 5) looking along +x, as detour-sim publishes it.
depth_image_t frame_message(int64_t utime, int64_t index) {
  const mapper::DepthFrame f = mapper::synthetic::render(mapper::synthetic::pillars_and_wall(), mapper::synthetic::Camera{},
                                                         {0.0, 0.0, 5.0}, mapper::forward_camera_orientation(0.0));
  return to_depth_message(f, utime, index, mapper::DepthEncoding::kFloat32M);
}

class MapperNodeTest : public ::testing::Test {
 protected:
  // Lockstep: every frame is integrated in its handler, so one step is one local map.
  MapperNodeTest() : host_("mapper", true), out_(host_.transport()), node_(host_, mapper::MapperOptions{}) {
    out_.subscribe<occupancy_grid_t>(channel::kLocalMap, std::function<void(const occupancy_grid_t&)>(
                                                             [this](const occupancy_grid_t& m) { maps_.push_back(m); }));
    vehicle_state_t v{};
    v.position[2] = 5;
    out_.publish(channel::kVehicleState, v);
  }
  // A frame, delivered; returns the target of the local map it produced.
  Eigen::Vector2d frame() {
    depth_image_t m = frame_message(t_us_ += 33'000, index_++);
    out_.publish(channel::kDepthImage, m);
    host_.step_to(t_us_);
    host_.transport().handle(0);
    EXPECT_FALSE(maps_.empty());
    if (maps_.empty()) return {NAN, NAN};
    return {maps_.back().target[0], maps_.back().target[1]};
  }
  void master_target(double x, double y) {
    master_status_t s{};
    s.target[0] = x;
    s.target[1] = y;
    out_.publish(channel::kMasterStatus, s);
  }
  void request(int64_t id, bool active, double x, double y) {
    plan_request_t r{};
    r.request_id = id;
    r.active = active;
    r.target[0] = x;
    r.target[1] = y;
    out_.publish(channel::kPlanRequest, r);
  }
  NodeTestHost host_;
  Bus out_;
  MapperNode node_;
  std::vector<occupancy_grid_t> maps_;
  int64_t t_us_ = 1'000'000, index_ = 0;
};

TEST_F(MapperNodeTest, CutsTowardsTheRequestElseTheMastersTargetElseTheDrone) {
  EXPECT_EQ(host_.state(), NodeState::kReady);
  EXPECT_FALSE(node_.local_map_target()) << "no drone position yet";
  EXPECT_TRUE(frame().isApprox(Eigen::Vector2d(0, 0))) << "nothing but the drone";
  master_target(20, 3);
  EXPECT_TRUE(frame().isApprox(Eigen::Vector2d(20, 3)));
  request(4, true, 15, -4);
  EXPECT_TRUE(frame().isApprox(Eigen::Vector2d(15, -4))) << "the active request first";
  request(3, true, 1, 1);  // older: ignored
  EXPECT_TRUE(frame().isApprox(Eigen::Vector2d(15, -4)));
  request(4, false, 15, -4);  // over: back to the master's target
  EXPECT_TRUE(frame().isApprox(Eigen::Vector2d(20, 3)));
  EXPECT_EQ(host_.counter("frames"), 5);
  EXPECT_EQ(host_.progress(), 5);
}

TEST_F(MapperNodeTest, CountsAFrameItCannotUse) {
  depth_image_t m = frame_message(t_us_ += 33'000, 0);
  m.data.resize(10);
  m.data_size = 10;
  out_.publish(channel::kDepthImage, m);
  host_.step_to(t_us_);
  host_.transport().handle(0);
  EXPECT_TRUE(maps_.empty());
  EXPECT_EQ(host_.counter("rejected_frames"), 1);
}

}  // namespace
}  // namespace detour
