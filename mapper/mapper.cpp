// Mapper: frame validation, band bookkeeping, growth of the local map (see mapper.hpp).
#include "mapper/mapper.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "components/core/config.hpp"
#include "mapper/local_map.hpp"

namespace detour::mapper {

namespace {

std::unique_ptr<BandOcTree> make_tree(const MapperOptions& o) {
  auto t = std::make_unique<BandOcTree>(o.resolution_m);
  t->setProbHit(o.prob_hit);
  t->setProbMiss(o.prob_miss);
  t->setClampingThresMin(o.clamp_min);
  t->setClampingThresMax(o.clamp_max);
  t->setOccupancyThres(o.occupancy_threshold);
  return t;
}

MapperOptions checked(MapperOptions o) {
  try {
    config::validate(o, "mapper");
  } catch (const config::Error& e) {
    throw std::invalid_argument(e.what());
  }
  return o;
}

}  // namespace

Mapper::Mapper(const MapperOptions& options)
    : options_(checked(options)),
      tree_(make_tree(options_)),
      projection_(options_.resolution_m),
      integrator_(tree_.get(), &projection_) {
  const std::string problem = set_band(options_.band_min_z, options_.band_max_z);
  if (!problem.empty()) throw std::invalid_argument("mapper: " + problem);
  following_ = options_.band_follow == "altitude";
}

bool Mapper::follow_altitude(double z) {
  if (!following_ || !std::isfinite(z)) return false;
  const double centre = options_.band_min_z + 0.5 * (options_.band_max_z - options_.band_min_z);
  const double want = z + 0.5 * (options_.band_above_m - options_.band_below_m);
  if (std::abs(want - centre) < options_.band_follow_step_m) return false;
  const int z0 = band_z0_, z1 = band_z1_;
  if (!set_band(z - options_.band_below_m, z + options_.band_above_m).empty()) return false;
  return z0 != band_z0_ || z1 != band_z1_;
}

std::string Mapper::fix_band(double min_z, double max_z) {
  std::string why = set_band(min_z, max_z);
  if (why.empty()) following_ = false;
  return why;
}

std::string Mapper::set_band(double min_z, double max_z) {
  if (!(std::isfinite(min_z) && std::isfinite(max_z) && min_z < max_z))
    return "band [" + std::to_string(min_z) + ", " + std::to_string(max_z) + "] is not an interval";
  octomap::OcTreeKey k0, k1;
  if (!tree_->coordToKeyChecked(octomap::point3d(0, 0, static_cast<float>(min_z)), k0) ||
      !tree_->coordToKeyChecked(octomap::point3d(0, 0, static_cast<float>(max_z)), k1))
    return "band [" + std::to_string(min_z) + ", " + std::to_string(max_z) + "] is outside the map's extent";
  options_.band_min_z = min_z;
  options_.band_max_z = max_z;
  if (k0[2] == band_z0_ && k1[2] == band_z1_) return "";
  band_z0_ = k0[2];
  band_z1_ = k1[2];
  rebuild_projection();
  return "";
}

void Mapper::rebuild_projection() {
  projection_.clear();
  if (!tree_->getRoot()) return;
  const int depth = static_cast<int>(tree_->getTreeDepth());
  octomap::OcTreeKey kmin(0, 0, static_cast<octomap::key_type>(band_z0_));
  octomap::OcTreeKey kmax(65535, 65535, static_cast<octomap::key_type>(band_z1_));
  for (auto it = tree_->begin_leafs_bbx(kmin, kmax), end = tree_->end_leafs_bbx(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getIndexKey();
    const int level = depth - static_cast<int>(it.getDepth());
    const int n = 1 << level;
    const int dz = std::min<int>(k[2] + n - 1, band_z1_) - std::max<int>(k[2], band_z0_) + 1;
    projection_.ensure(k[0], k[0] + n - 1, k[1], k[1] + n - 1);
    projection_.change(level, k[0], k[1], dz, VoxelState::kUnknown,
                       tree_->isNodeOccupied(*it) ? VoxelState::kOccupied : VoxelState::kFree);
  }
}

IntegrateResult Mapper::integrate(const DepthFrame& frame) {
  IntegrateResult r;
  r.reason = validate(frame);
  if (r.reason.empty()) {
    // Every voxel the frame can touch must have a key.
    const double reach = std::min(options_.max_range_m, frame.max_range) + options_.resolution_m;
    octomap::OcTreeKey k;
    for (int a = 0; a < 3 && r.reason.empty(); ++a)
      for (double s : {-reach, reach}) {
        Eigen::Vector3d p = frame.position;
        p[a] += s;
        if (!tree_->coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), k)) {
          r.reason = "sensor position is too close to the edge of the map's extent";
          break;
        }
      }
  }
  if (!r.reason.empty()) return r;
  const auto t0 = std::chrono::steady_clock::now();
  r.counts = integrator_.integrate(frame, band_z0_, band_z1_, options_.max_range_m, options_.clear_no_return);
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.accepted = true;
  return r;
}

Grid2D Mapper::local_map(const Eigen::Vector2d& drone, const Eigen::Vector2d& target) {
  if (last_target_ && (target - *last_target_).norm() > options_.target_tolerance_m) growths_ = 0;
  last_target_ = target;
  return make_local_map(projection_.grid(), drone, target, d_corner(), local_params());
}

LocalMapParams Mapper::local_params() const {
  LocalMapParams p;
  p.d_safe_m = options_.d_safe_m;
  p.rim_width_m = options_.rim_width_m;
  p.round = options_.inflation == "round";
  p.unknown = options_.unknown_as == "occupied" ? LocalMapParams::Unknown::kOccupied
              : options_.unknown_as == "unknown" ? LocalMapParams::Unknown::kUnknown
                                                 : LocalMapParams::Unknown::kFree;
  return p;
}

Grid2D Mapper::whole_map(const Eigen::Vector2d& drone, const Eigen::Vector2d& target) {
  last_target_ = target;
  const Eigen::Vector2d c(d_corner(), d_corner());
  Eigen::Vector2d lo = drone.cwiseMin(target) - c, hi = drone.cwiseMax(target) + c;
  const Grid2D& g = projection_.grid();
  if (g.width > 0 && g.height > 0) {
    lo = lo.cwiseMin(Eigen::Vector2d(g.origin_x, g.origin_y));
    hi = hi.cwiseMax(Eigen::Vector2d(g.max_x(), g.max_y()));
  }
  return make_local_map_box(g, lo, hi, local_params());
}

bool Mapper::maximize_map() {
  if (growths_ >= options_.max_growths) return false;
  ++growths_;
  return true;
}

std::string Mapper::restore(const Grid2D& g) {
  if (std::abs(g.resolution - options_.resolution_m) > 1e-9)
    return "resolution " + std::to_string(g.resolution) + " m is not the map's " + std::to_string(options_.resolution_m) + " m";
  if (g.cells.size() != static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height) || g.width <= 0 || g.height <= 0)
    return "cells do not match width x height";
  octomap::OcTreeKey k0;
  const double half = 0.5 * options_.resolution_m;
  if (!tree_->coordToKeyChecked(octomap::point3d(static_cast<float>(g.origin_x + half), static_cast<float>(g.origin_y + half), 0.f), k0))
    return "origin outside the map's extent";
  // Cell centres must be voxel centres: the origin lies on a voxel boundary.
  const octomap::point3d c0 = tree_->keyToCoord(k0);
  if (std::abs(c0.x() - (g.origin_x + half)) > 1e-3 || std::abs(c0.y() - (g.origin_y + half)) > 1e-3)
    return "origin is not on the voxel grid";
  if (static_cast<long>(k0[0]) + g.width > 65535 || static_cast<long>(k0[1]) + g.height > 65535) return "grid beyond the map's extent";
  const float hit = octomap::logodds(options_.prob_hit), miss = octomap::logodds(options_.prob_miss);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int8_t v = g.at(ix, iy);
      if (v < 0) continue;
      const bool occupied = v >= cell::kOccupied;
      octomap::OcTreeKey k(static_cast<octomap::key_type>(k0[0] + ix), static_cast<octomap::key_type>(k0[1] + iy), 0);
      for (int z = band_z0_; z <= band_z1_; ++z) {
        k[2] = static_cast<octomap::key_type>(z);
        tree_->setNodeValue(k, occupied ? hit : miss, true);
      }
    }
  tree_->updateInnerOccupancy();
  tree_->prune();
  rebuild_projection();
  return "";
}

void Mapper::clear() {
  tree_->clear();
  projection_.clear();
  growths_ = 0;
  last_target_.reset();
}

}  // namespace detour::mapper
