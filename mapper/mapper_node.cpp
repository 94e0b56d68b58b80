// The mapper process's policy (see mapper_node.hpp).
#include "mapper/mapper_node.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <thread>

#include "components/core/config.hpp"
#include "components/grid_msg.hpp"
#include "components/vec_msg.hpp"
#include "components/core/depth_codec.hpp"

namespace detour {
namespace {

static_assert(static_cast<int>(mapper::DepthEncoding::kUint16Mm) == depth_image_t::ENCODING_UINT16_MM &&
              static_cast<int>(mapper::DepthEncoding::kFloat32M) == depth_image_t::ENCODING_FLOAT32_M &&
              static_cast<int>(mapper::DepthEncoding::kUint16MmZstd) == depth_image_t::ENCODING_UINT16_MM_ZSTD);

// "" and the frame filled, or why the message cannot be a frame (any encoding, see depth_codec.hpp).
std::string to_frame(const depth_image_t& m, mapper::DepthFrame* f) {
  std::string why = mapper::decode_depth(m.encoding, m.data.data(), m.data.size(), m.width, m.height, &f->depth_m);
  if (!why.empty()) return why;
  mapper::copy_pinhole(m, *f);
  f->min_range = m.min_range;
  f->max_range = m.max_range;
  f->position = from_array(m.sensor_position);
  f->orientation = quaternion_from_array(m.sensor_orientation);
  if (std::abs(f->orientation.norm() - 1.0) > 1e-3) return "orientation is not a unit quaternion";
  f->stamp_s = m.utime * 1e-6;
  return mapper::validate(*f);
}

// The map a respawned mapper starts from (mapper.restore_map): one encoded occupancy_grid_t.
Grid2D load_restore_map(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw config::Error("mapper.restore_map: cannot read '" + file + "'");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  occupancy_grid_t m;
  if (!decode_message(bytes.data(), static_cast<int>(bytes.size()), m) || !grid_problem(m).empty())
    throw config::Error("mapper.restore_map: '" + file + "' is not one well-formed occupancy_grid_t");
  return to_grid(m);
}

}  // namespace

MapperNode::MapperNode(NodeHost& host, const mapper::MapperOptions& opts) : host_(host), debug_delay_ms_(opts.debug_delay_ms) {
  mapper_ = std::make_unique<mapper::Mapper>(opts);
  if (!opts.restore_map.empty()) restore_ = load_restore_map(opts.restore_map);
  restoring_ = restore_.has_value();
  Bus& bus = host.bus();
  bus.subscribe<depth_image_t>(channel::kDepthImage, std::function<void(const depth_image_t&)>(
                                                         [this](const depth_image_t& m) { on_depth(m); }));
  host.loop().set_idle([this] {
    if (pending_) {
      depth_image_t m = std::move(*pending_);
      pending_.reset();
      on_frame(m);
    }
    return 50;
  });
  bus.subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>(
                                                             [this](const vehicle_state_t& m) { on_vehicle(m); }));
  bus.subscribe<plan_request_t>(channel::kPlanRequest, std::function<void(const plan_request_t&)>(
                                                           [this](const plan_request_t& m) { on_plan_request(m); }));
  bus.subscribe<master_status_t>(channel::kMasterStatus, std::function<void(const master_status_t&)>(
                                                             [this](const master_status_t& m) {
                                                               Eigen::Vector2d t(m.target[0], m.target[1]);
                                                               if (t.allFinite()) master_target_ = t;
                                                             }));
  bus.subscribe<map_request_t>(channel::kMapRequest, std::function<void(const map_request_t&)>(
                                                         [this](const map_request_t& m) { on_map_request(m); }));
  bus.subscribe<mapper_config_t>(channel::kMapperConfig, std::function<void(const mapper_config_t&)>(
                                                             [this](const mapper_config_t& m) {
                                                               std::string why = mapper_->fix_band(m.band_min_z, m.band_max_z);
                                                               if (!why.empty()) host_.set_counter("rejected_configs", ++rejected_configs_);
                                                             }));
  host.set_state(NodeState::kReady);
}

// Free-running, a mapper that falls behind works on the newest frame, never through a queue of old
// ones: the handler keeps the last frame, the loop integrates it between two drains of the bus. In
// lockstep every frame is integrated in its handler (the step waits for it).
void MapperNode::on_depth(const depth_image_t& m) {
  if (host_.lockstep()) return on_frame(m);
  if (pending_) host_.set_counter("frames_superseded", ++superseded_);
  pending_ = m;
}

void MapperNode::on_vehicle(const vehicle_state_t& m) {
  Eigen::Vector2d p(m.position[0], m.position[1]);
  if (p.allFinite()) drone_ = p;
  if (mapper_->follow_altitude(m.position[2])) {
    host_.set_counter("band_changes", ++band_changes_);
    host_.set_counter("band_min_z", mapper_->band_min_z());
  }
  restore_once();  // into the band flown now
}

void MapperNode::on_plan_request(const plan_request_t& m) {
  Eigen::Vector2d t(m.target[0], m.target[1]);
  if (!t.allFinite() || m.request_id < request_id_) return;
  request_id_ = m.request_id;
  request_active_ = m.active;
  // The master's no-path ladder: the largest crop, then all that was seen.
  whole_map_ = m.active && m.escalation >= plan_request_t::ESCALATION_WHOLE_MAP;
  if (m.active && m.escalation >= plan_request_t::ESCALATION_GROW_MAP) mapper_->grow_fully(t);
  if (m.active) request_target_ = t;
}

void MapperNode::on_map_request(const map_request_t& m) {
  if (m.clear_map) mapper_->clear();
  if (m.reset) mapper_->reset_growth();
  if (m.maximize_map) {
    mapper_->maximize_map();
    host_.set_counter("maximize_requests", ++maximize_requests_);
    host_.set_counter("d_corner_m", mapper_->d_corner());
  }
}

std::optional<Eigen::Vector2d> MapperNode::local_map_target() const {
  if (!drone_) return std::nullopt;
  // A respawned mapper: its first map is the one the master waits for, so cut it for the master's
  // target (MASTER_STATUS, 10 Hz), not around the drone alone.
  if (restoring_ && !master_target_ && !request_target_) return std::nullopt;
  return request_active_ && request_target_ ? *request_target_ : master_target_ ? *master_target_ : *drone_;
}

// The predecessor's map, once the band is known (the first vehicle state or frame).
void MapperNode::restore_once() {
  if (!restore_) return;
  const Grid2D g = std::move(*restore_);
  restore_.reset();
  int occupied = 0;
  for (int8_t v : g.cells) occupied += v >= cell::kOccupied;
  const std::string why = mapper_->restore(g);
  host_.set_counter("restored_cells", why.empty() ? occupied : 0);
  if (!why.empty()) std::cerr << "mapper: restore_map not used: " << why << std::endl;
  else publish_projected(host_.clock().now_us());  // the recovered map is on the bus at once
}

void MapperNode::on_frame(const depth_image_t& m) {
  restore_once();
  if (debug_delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(debug_delay_ms_));
  host_.add_progress();  // a frame handled, integrated or not
  std::string why = to_frame(m, &frame_);
  mapper::IntegrateResult r;
  if (why.empty()) {
    r = mapper_->integrate(frame_);
    why = r.reason;
  }
  if (!why.empty()) {
    host_.set_counter("rejected_frames", ++rejected_frames_);
    // The reason of the first few (and then every 1000th), not one line per frame at 30 Hz.
    if (rejected_frames_ <= 5 || std::fmod(rejected_frames_, 1000.0) == 0)
      std::cerr << "mapper: DEPTH_IMAGE " << m.frame_index << " dropped (" << rejected_frames_ << " so far): " << why
                << std::endl;
    return;
  }
  ++frames_;
  last_frame_utime_ = m.utime;
  host_.set_counter("frames", static_cast<double>(frames_));
  host_.set_counter("integrate_ms", r.time_ms);
  publish_local_map(m.utime);
  if (frames_ % kProjectedEvery == 1) publish_projected(m.utime);
  // OcTree::memoryUsage walks the whole tree (twice): every 10 s of frames is plenty for the
  // heartbeat (peak RSS is measured apart); once a second it was ~2 % of a world 2 mapper's CPU.
  if (frames_ % 300 == 1) host_.set_counter("octree_bytes", static_cast<double>(mapper_->memory_bytes()));
}

void MapperNode::publish_local_map(int64_t source_utime) {
  const std::optional<Eigen::Vector2d> chosen = local_map_target();
  if (!chosen) return;
  const Eigen::Vector2d target = *chosen;
  auto t0 = std::chrono::steady_clock::now();
  Grid2D g = whole_map_ ? mapper_->whole_map(*drone_, target) : mapper_->local_map(*drone_, target);
  occupancy_grid_t msg = to_message(g);
  msg.utime = host_.clock().now_us();
  msg.source_utime = source_utime;
  msg.d_corner = mapper_->d_corner();
  msg.d_safe = mapper_->options().d_safe_m;
  msg.target[0] = target.x();
  msg.target[1] = target.y();
  host_.bus().publish(channel::kLocalMap, msg);
  host_.set_counter("local_map_ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

void MapperNode::publish_projected(int64_t source_utime) {
  occupancy_grid_t msg = to_message(mapper_->projected());
  msg.utime = host_.clock().now_us();
  msg.source_utime = source_utime;
  host_.bus().publish(channel::kProjectedMap, msg);
}

}  // namespace detour
