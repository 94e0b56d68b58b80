// Band integration by octree cubes (see band_integrator.hpp).
//
// OctoMap's insertPointCloud marks free every voxel a ray leaves before its end (DDA, the end
// voxel excluded), occupied every in-range endpoint voxel, occupied winning. Equivalently a
// voxel V is free iff some pixel ray crosses V and exits it within the ray's length. Instead of
// walking 10^5 rays through 10^6 voxel steps, we descend the octree over the band and decide
// whole cubes from the image:
//  - no pixel in the cube's image footprint reaches the cube (max length < nearest distance):
//    nothing happens inside;
//  - the footprint lies inside the image, every pixel in it passes beyond the cube's far
//    corner, no endpoint is inside, and each voxel's inscribed ball is wide enough on the
//    image to contain a pixel centre: every voxel is crossed, so the whole cube gets a miss
//    (one node update when the cube is a pruned or unknown block);
//  - a pruned block already clamped free with no endpoint inside stays as it is;
//  - otherwise split, and at voxel level test the footprint's pixels one by one.
// Per-voxel results equal the DDA's up to floating-point ties on voxel faces.
#include "mapper/band_integrator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace detour::mapper {

octomap::OcTreeNode* BandOcTree::ensure_root() {
  if (!root) {
    root = new octomap::OcTreeNode();
    ++tree_size;
  }
  size_changed = true;
  return root;
}

namespace {

constexpr int kDepth = 16;
constexpr int kKeyCenter = 32768;
// [m] distances this close to a decision count as ties: far above float rounding at 10 m
// (1e-6 m), far below a voxel.
constexpr double kTie = 1e-5;

uint64_t spread3(uint64_t x) {
  x &= 0xffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// Bit order matches octomap's child index (x = 1, y = 2, z = 4), so an aligned cube of level k
// is the contiguous code range [code(corner), code(corner) + 8^k).
uint64_t morton(int kx, int ky, int kz) { return spread3(kx) | spread3(ky) << 1 | spread3(kz) << 2; }

void radix_sort(std::vector<uint64_t>& v, std::vector<uint64_t>& tmp) {
  tmp.resize(v.size());
  for (int shift = 0; shift < 48; shift += 8) {
    std::size_t count[257] = {};
    for (uint64_t x : v) ++count[((x >> shift) & 0xff) + 1];
    if (count[((v.empty() ? 0 : (v[0] >> shift) & 0xff)) + 1] == v.size()) continue;  // one digit only
    for (int i = 0; i < 256; ++i) count[i + 1] += count[i];
    for (uint64_t x : v) tmp[count[(x >> shift) & 0xff]++] = x;
    v.swap(tmp);
  }
}

// One octree cube during the descent: the node covering exactly this cube if it exists yet, or
// how the cube reads without one (inside a pruned block: that block's value; else unknown).
struct Slot {
  octomap::OcTreeNode* node = nullptr;
  Slot* parent = nullptr;
  int idx = 0;
  bool known = false;   // the cube has a value (a node here or a pruned ancestor)
  bool pruned = false;  // the value holds for the whole cube (a leaf above voxel level)
  float value = 0;      // log-odds when known and uniform
};

class Descent {
 public:
  Descent(BandOcTree* tree, ProjectedMap* proj, const DepthFrame& f, const Deprojector& deproj, double cap, const std::vector<BandIntegrator::Ray>& rays,
          const BandIntegrator::Pyramid& pyr, const std::vector<uint64_t>& ends, int z0, int z1, float max_len,
          IntegrationCounts* counts)
      : tree_(tree), proj_(proj), deproj_(deproj), cap_(cap), rays_(rays), pyr_(pyr), ends_(ends), z0_(z0), z1_(z1),
        max_len_(max_len), counts_(counts), w_(f.width), h_(f.height), fx_(f.fx), fy_(f.fy), cx_(f.cx), cy_(f.cy) {
    res_ = tree->getResolution();
    origin_f_ = f.position.cast<float>();
    origin_ = origin_f_.cast<double>();
    r_ = f.orientation.normalized().toRotationMatrix();
    rt_ = r_.transpose();
    lattice_r_ = 0.95 * std::min(fx_, fy_) * res_ / std::sqrt(2.0);
    dz_min_ = 1.0;
    for (int u : {0, w_ - 1})
      for (int v : {0, h_ - 1}) dz_min_ = std::min(dz_min_, 1.0 / Eigen::Vector3d((u - cx_) / fx_, (v - cy_) / fy_, 1.0).norm());
    planes_[0] = {fx_, 0, cx_};
    planes_[1] = {-fx_, 0, (w_ - 1) - cx_};
    planes_[2] = {0, fy_, cy_};
    planes_[3] = {0, -fy_, (h_ - 1) - cy_};
    hit_ = tree->getProbHitLog();
    miss_ = tree->getProbMissLog();
    cmin_ = tree->getClampingThresMinLog();
    cmax_ = tree->getClampingThresMaxLog();
    occ_ = tree->getOccupancyThresLog();
  }

  void run() {
    Slot root;
    root.node = tree_->getRoot();
    if (root.node) {
      root.known = true;
      root.pruned = !tree_->nodeHasChildren(root.node);
      root.value = root.node->getLogOdds();
    }
    if (visit(root, kDepth, 0, 0, 0)) tree_->mark_changed();
  }

 private:
  struct Geom {
    bool straddle = false;  // some corner is not in front of the camera
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
    double r_near = 0, r_far = 0;
    int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // pixel rect (clipped), empty when u0 > u1
  };

  VoxelState state_of(float v) const { return v >= occ_ ? VoxelState::kOccupied : VoxelState::kFree; }
  static bool uniform(const Slot& s, int level) { return s.known && (s.pruned || level == 0); }

  // Returns false when the cube can be skipped outright.
  bool geometry(int level, int kx, int ky, int kz, Geom* g) const {
    const double s = res_ * (1 << level);
    const Eigen::Vector3d lo((kx - kKeyCenter) * res_, (ky - kKeyCenter) * res_, (kz - kKeyCenter) * res_);
    double near2 = 0, far2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d0 = lo[a] - origin_[a], d1 = d0 + s;
      const double dn = d0 > 0 ? d0 : (d1 < 0 ? -d1 : 0.0);
      const double df = std::max(std::abs(d0), std::abs(d1));
      near2 += dn * dn;
      far2 += df * df;
    }
    g->r_near = std::sqrt(near2);
    if (g->r_near > max_len_) return false;
    g->r_far = std::sqrt(far2);
    const Eigen::Vector3d c0 = rt_ * (lo - origin_);
    const Eigen::Vector3d e[3] = {rt_.col(0) * s, rt_.col(1) * s, rt_.col(2) * s};
    // Outside a frustum side plane (through the origin, pixel-centre extremes) when even the
    // corner farthest along its normal is behind it.
    for (const Eigen::Vector3d& n : planes_) {
      double best = n.dot(c0);
      for (const Eigen::Vector3d& ea : e) best += std::max(0.0, n.dot(ea));
      if (best < -1e-9) return false;
    }
    double min_z = c0.z();
    for (const Eigen::Vector3d& ea : e) min_z += std::min(0.0, ea.z());
    // Points of the cube a ray can reach lie at least r_near from the origin, hence at camera
    // depth >= r_near * dz_min: clip the cube there (only matters when it reaches behind).
    const double clip_z = min_z > 1e-6 ? 0.0 : g->r_near * dz_min_ * (1.0 - 1e-9);
    g->straddle = min_z <= 1e-6;
    if (g->straddle && clip_z <= 1e-9) {  // the origin is in (or on) the cube: any pixel
      g->u0 = 0, g->u1 = w_ - 1, g->v0 = 0, g->v1 = h_ - 1;
      return true;
    }
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    auto add = [&](const Eigen::Vector3d& c) {
      const double iz = 1.0 / c.z();
      const double u = fx_ * c.x() * iz + cx_, v = fy_ * c.y() * iz + cy_;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    };
    Eigen::Vector3d corner[8];
    for (int i = 0; i < 8; ++i) {
      corner[i] = c0;
      if (i & 1) corner[i] += e[0];
      if (i & 2) corner[i] += e[1];
      if (i & 4) corner[i] += e[2];
      if (corner[i].z() >= clip_z) add(corner[i]);
    }
    if (g->straddle) {
      for (int i = 0; i < 8; ++i)
        for (int bit = 1; bit < 8; bit <<= 1) {
          if (i & bit) continue;
          const Eigen::Vector3d& a = corner[i];
          const Eigen::Vector3d& b = corner[i | bit];
          if ((a.z() - clip_z) * (b.z() - clip_z) < 0) {
            Eigen::Vector3d c = a + (b - a) * ((clip_z - a.z()) / (b.z() - a.z()));
            c.z() = clip_z;
            add(c);
          }
        }
      if (umin > umax) return false;  // nothing of the cube that deep
    }
    g->umin = umin, g->umax = umax, g->vmin = vmin, g->vmax = vmax;
    g->u0 = std::max(0, static_cast<int>(std::ceil(umin)));
    g->u1 = std::min(w_ - 1, static_cast<int>(std::floor(umax)));
    g->v0 = std::max(0, static_cast<int>(std::ceil(vmin)));
    g->v1 = std::min(h_ - 1, static_cast<int>(std::floor(vmax)));
    if (g->u0 > g->u1 || g->v0 > g->v1) return false;
    return true;
  }

  bool has_endpoint(int level, int kx, int ky, int kz) const {
    const uint64_t lo = morton(kx, ky, kz), hi = lo + (uint64_t{1} << (3 * level));
    auto it = std::lower_bound(ends_.begin(), ends_.end(), lo);
    return it != ends_.end() && *it < hi;
  }

  // Does pixel i's ray cross voxel k = [lo, lo + res) and leave it within its length?
  bool ray_exits(std::size_t i, const Eigen::Vector3d& lo, const int k[3]) const {
    const BandIntegrator::Ray& r = rays_[i];
    const double d[3] = {r.x, r.y, r.z};
    double tin = -1e300, tout = 1e300;
    for (int a = 0; a < 3; ++a) {
      const double b0 = lo[a], b1 = lo[a] + res_;
      if (d[a] == 0.0) {
        if (origin_[a] < b0 || origin_[a] >= b1) return false;
        continue;
      }
      double t0 = (b0 - origin_[a]) / d[a], t1 = (b1 - origin_[a]) / d[a];
      if (t0 > t1) std::swap(t0, t1);
      tin = std::max(tin, t0);
      tout = std::min(tout, t1);
    }
    if (!(tin < tout) || tout <= 0) return false;
    // The ray ends on (or within rounding of) the voxel's exit face, as when an obstacle face
    // lies on a voxel boundary: let OctoMap's own arithmetic decide.
    if (std::abs(tout - r.len) <= kTie && tout - tin > kTie) return dda_includes(i, k);
    return tout <= r.len;
  }

  // Whether computeRayKeys(origin, end) of pixel i's insertPointCloud ray lists voxel k, for a
  // voxel the ray is known to cross: replays the DDA's accumulation of tMax along each axis.
  bool dda_includes(std::size_t i, const int k[3]) const {
    ++counts_->tie_replays;
    const PixelRay p = deproj_.at(static_cast<int>(i % w_), static_cast<int>(i / w_));
    if (p.kind == PixelRay::kInvalid) return false;
    const Eigen::Vector3f q = p.kind == PixelRay::kReturn ? p.point : no_return_point(origin_f_, p, cap_);
    const octomap::point3d o(origin_f_.x(), origin_f_.y(), origin_f_.z());
    octomap::point3d end(q.x(), q.y(), q.z());
    if (!((end - o).norm() <= cap_)) end = o + (end - o).normalized() * static_cast<float>(cap_);
    octomap::OcTreeKey ko, ke;
    if (!tree_->coordToKeyChecked(o, ko) || !tree_->coordToKeyChecked(end, ke) || ko == ke) return false;
    const octomap::OcTreeKey kv(k[0], k[1], k[2]);
    if (kv == ke) return false;
    if (kv == ko) return true;
    octomap::point3d direction = end - o;
    const float length = static_cast<float>(direction.norm());
    direction /= length;
    double t_exit = std::numeric_limits<double>::max();
    for (int a = 0; a < 3; ++a) {
      const int step = direction(a) > 0.0 ? 1 : (direction(a) < 0.0 ? -1 : 0);
      if (step == 0) {
        if (kv[a] != ko[a]) return false;
        continue;
      }
      const int n = (static_cast<int>(kv[a]) - static_cast<int>(ko[a])) * step;
      if (n < 0) return false;
      double border = tree_->keyToCoord(ko[a]);
      border += static_cast<float>(step * res_ * 0.5);
      double t = (border - o(a)) / direction(a);
      const double delta = res_ / std::fabs(direction(a));
      for (int j = 0; j < n; ++j) t += delta;
      t_exit = std::min(t_exit, t);
    }
    return !(t_exit > length);
  }

  bool voxel_free(int kx, int ky, int kz, const Geom& g) {
    ++counts_->leaf_tests;
    const int k[3] = {kx, ky, kz};
    const Eigen::Vector3d lo((kx - kKeyCenter) * res_, (ky - kKeyCenter) * res_, (kz - kKeyCenter) * res_);
    // The pixel at the voxel centre crosses it whenever the voxel covers a pixel: try it first.
    const Eigen::Vector3d c = rt_ * (lo + Eigen::Vector3d::Constant(0.5 * res_) - origin_);
    if (c.z() > 1e-9) {
      const long u = std::lround(fx_ * c.x() / c.z() + cx_), v = std::lround(fy_ * c.y() / c.z() + cy_);
      if (u >= 0 && v >= 0 && u < w_ && v < h_ && ray_exits(static_cast<std::size_t>(v) * w_ + u, lo, k)) return true;
    }
    const float near = static_cast<float>(g.r_near - kTie);
    for (int v = g.v0; v <= g.v1; ++v) {
      std::size_t i = static_cast<std::size_t>(v) * w_ + g.u0;
      for (int u = g.u0; u <= g.u1; ++u, ++i)
        if (rays_[i].len >= near && ray_exits(i, lo, k)) return true;
    }
    return false;
  }

  // The node of slot s, created (or its pruned parent expanded) on first need.
  octomap::OcTreeNode* materialize(Slot& s) {
    if (s.node) return s.node;
    if (!s.parent) return s.node = tree_->ensure_root();
    octomap::OcTreeNode* p = materialize(*s.parent);
    if (s.parent->pruned) {
      tree_->expandNode(p);
      s.parent->pruned = false;
    }
    if (!tree_->nodeChildExists(p, s.idx)) tree_->createNodeChild(p, s.idx);
    return s.node = tree_->getNodeChild(p, s.idx);
  }

  Slot child_of(Slot& s, int idx, int child_level) const {
    Slot c;
    c.parent = &s;
    c.idx = idx;
    if (s.node && !s.pruned) {
      if (tree_->nodeChildExists(s.node, idx)) {
        c.node = tree_->getNodeChild(s.node, idx);
        c.known = true;
        c.value = c.node->getLogOdds();
        c.pruned = child_level > 0 && !tree_->nodeHasChildren(c.node);
      }
    } else if (s.known) {  // inside a pruned block
      c.known = true;
      c.value = s.value;
      c.pruned = child_level > 0;
    }
    return c;
  }

  void report(int level, int kx, int ky, int kz, VoxelState before, VoxelState after) {
    const int n = 1 << level;
    const int dz = std::min(kz + n - 1, z1_) - std::max(kz, z0_) + 1;
    proj_->change(level, kx, ky, dz, before, after);
  }

  // Applies `update` to the whole (uniform or unknown) cube of slot s.
  bool update_uniform(Slot& s, int level, int kx, int ky, int kz, float update) {
    if (s.known && (update >= 0 ? s.value >= cmax_ : s.value <= cmin_)) return false;
    const VoxelState before = s.known ? state_of(s.value) : VoxelState::kUnknown;
    octomap::OcTreeNode* n = materialize(s);
    tree_->updateNodeLogOdds(n, update);
    s.known = true;
    s.pruned = level > 0;
    s.value = n->getLogOdds();
    ++counts_->updates;
    report(level, kx, ky, kz, before, state_of(s.value));
    return true;
  }

  // Every voxel of the cube (entirely in the band) gets a miss.
  bool miss_all(Slot& s, int level, int kx, int ky, int kz) {
    if (!(s.node && !s.pruned && level > 0)) return update_uniform(s, level, kx, ky, kz, miss_);
    bool changed = false;
    const int half = 1 << (level - 1);
    for (int i = 0; i < 8; ++i) {
      Slot c = child_of(s, i, level - 1);
      changed |= miss_all(c, level - 1, kx + (i & 1 ? half : 0), ky + (i & 2 ? half : 0), kz + (i & 4 ? half : 0));
    }
    if (changed) finish(s, level);
    return changed;
  }

  // Inner values as OctoMap's non-lazy update leaves them: pruned when the children agree,
  // else the maximum child log-odds.
  void finish(Slot& s, int level) {
    if (!s.node || !tree_->nodeHasChildren(s.node)) return;
    if (tree_->pruneNode(s.node)) {
      s.pruned = level > 0;
      s.known = true;
      s.value = s.node->getLogOdds();
    } else {
      s.node->updateOccupancyChildren();
    }
  }

  bool visit(Slot& s, int level, int kx, int ky, int kz) {
    const int n = 1 << level;
    if (kz > z1_ || kz + n - 1 < z0_) return false;
    Geom g;
    ++counts_->cubes;
    if (!geometry(level, kx, ky, kz, &g)) return false;
    float min_len, max_len;
    pyr_.query(g.u0, g.u1, g.v0, g.v1, &min_len, &max_len);
    if (max_len < g.r_near - kTie) return false;
    const bool ends = has_endpoint(level, kx, ky, kz);
    if (!ends && uniform(s, level) && s.value <= cmin_) return false;  // clamped free stays so
    const bool in_band = kz >= z0_ && kz + n - 1 <= z1_;
    if (in_band && !ends && !g.straddle && g.umin >= 0 && g.vmin >= 0 && g.umax <= w_ - 1 && g.vmax <= h_ - 1 &&
        min_len >= g.r_far + kTie && g.r_far <= lattice_r_)
      return miss_all(s, level, kx, ky, kz);
    if (level == 0) {
      if (ends) return update_uniform(s, 0, kx, ky, kz, hit_);
      if (voxel_free(kx, ky, kz, g)) return update_uniform(s, 0, kx, ky, kz, miss_);
      return false;
    }
    bool changed = false;
    const int half = n >> 1;
    for (int i = 0; i < 8; ++i) {
      Slot c = child_of(s, i, level - 1);
      changed |= visit(c, level - 1, kx + (i & 1 ? half : 0), ky + (i & 2 ? half : 0), kz + (i & 4 ? half : 0));
    }
    if (changed) finish(s, level);
    return changed;
  }

  BandOcTree* tree_;
  ProjectedMap* proj_;
  const Deprojector& deproj_;
  double cap_;
  const std::vector<BandIntegrator::Ray>& rays_;
  const BandIntegrator::Pyramid& pyr_;
  const std::vector<uint64_t>& ends_;
  int z0_, z1_;
  float max_len_;
  IntegrationCounts* counts_;
  int w_, h_;
  double fx_, fy_, cx_, cy_;
  double res_, lattice_r_;
  double dz_min_;  // smallest optical-axis component of a unit pixel ray
  Eigen::Vector3f origin_f_;
  Eigen::Vector3d origin_;
  Eigen::Matrix3d r_, rt_;
  Eigen::Vector3d planes_[4];  // frustum side planes, camera frame, normals inward
  float hit_, miss_, cmin_, cmax_, occ_;
};

}  // namespace

void BandIntegrator::Pyramid::build(const std::vector<Ray>& rays, int width, int height) {
  w.assign(1, width);
  h.assign(1, height);
  lo.resize(1);
  hi.resize(1);
  lo[0].resize(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) lo[0][i] = rays[i].len;
  hi[0] = lo[0];
  while (w.back() > 1 || h.back() > 1) {
    const int pw = w.back(), ph = h.back();
    const int nw = (pw + 1) / 2, nh = (ph + 1) / 2;
    const std::size_t l = w.size() - 1;
    std::vector<float> nlo(static_cast<std::size_t>(nw) * nh), nhi(nlo.size());
    for (int y = 0; y < nh; ++y) {
      const int y0 = 2 * y, y1 = std::min(2 * y + 1, ph - 1);
      for (int x = 0; x < nw; ++x) {
        const int x0 = 2 * x, x1 = std::min(2 * x + 1, pw - 1);
        const std::size_t a = static_cast<std::size_t>(y0) * pw, b = static_cast<std::size_t>(y1) * pw;
        nlo[static_cast<std::size_t>(y) * nw + x] =
            std::min(std::min(lo[l][a + x0], lo[l][a + x1]), std::min(lo[l][b + x0], lo[l][b + x1]));
        nhi[static_cast<std::size_t>(y) * nw + x] =
            std::max(std::max(hi[l][a + x0], hi[l][a + x1]), std::max(hi[l][b + x0], hi[l][b + x1]));
      }
    }
    w.push_back(nw);
    h.push_back(nh);
    lo.push_back(std::move(nlo));
    hi.push_back(std::move(nhi));
  }
}

void BandIntegrator::Pyramid::query(int u0, int u1, int v0, int v1, float* min_len, float* max_len) const {
  std::size_t l = 0;
  while ((u1 >> l) - (u0 >> l) > 1 || (v1 >> l) - (v0 >> l) > 1) ++l;
  const int x0 = u0 >> l, x1 = u1 >> l, y0 = v0 >> l, y1 = v1 >> l;
  float mn = 1e30f, mx = 0.0f;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w[l] + x;
      mn = std::min(mn, lo[l][i]);
      mx = std::max(mx, hi[l][i]);
    }
  *min_len = mn;
  *max_len = mx;
}

IntegrationCounts BandIntegrator::integrate(const DepthFrame& f, int band_z0, int band_z1, double max_range_m,
                                            bool clear_no_return) {
  IntegrationCounts counts;
  const double cap = std::min(max_range_m, f.max_range);
  const float cap_f = static_cast<float>(cap);
  const Deprojector dp(f);
  const Eigen::Vector3f origin = dp.origin();
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  rays_.resize(n);
  ends_.clear();
  float max_len = 0;
  uint64_t last = ~uint64_t{0};
  for (int v = 0; v < f.height; ++v) {
    const Eigen::Vector3d row = dp.row(v);
    for (int u = 0; u < f.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
      const PixelRay p = dp.at(u, v, row);
      Ray& ray = rays_[i];
      ray = {p.dir.x(), p.dir.y(), p.dir.z(), 0.0f};
      if (p.kind == PixelRay::kInvalid) {
        ++counts.invalid;
      } else if (p.kind == PixelRay::kNoReturn) {
        ++counts.no_return;
        if (clear_no_return) ray.len = cap_f;
      } else if (!(p.range <= cap)) {  // insertPointCloud's maxrange test, to the last bit
        ++counts.beyond_range;
        ray.len = cap_f;
      } else {
        ++counts.returns;
        ray.len = static_cast<float>(p.range);
        octomap::OcTreeKey key;
        if (tree_->coordToKeyChecked(octomap::point3d(p.point.x(), p.point.y(), p.point.z()), key) &&
            key[2] >= band_z0 && key[2] <= band_z1) {
          ++counts.in_band;
          const uint64_t code = morton(key[0], key[1], key[2]);
          if (code != last) ends_.push_back(code);  // neighbouring pixels often share a voxel
          last = code;
        } else {
          ++counts.out_of_band;
        }
      }
      max_len = std::max(max_len, ray.len);
    }
  }
  radix_sort(ends_, scratch_);
  ends_.erase(std::unique(ends_.begin(), ends_.end()), ends_.end());
  counts.endpoint_voxels = static_cast<int>(ends_.size());
  if (max_len <= 0) return counts;
  pyramid_.build(rays_, f.width, f.height);

  // Every voxel that can change lies within max_len of the origin: cover those columns.
  const double res = tree_->getResolution();
  const int reach = static_cast<int>(std::ceil(max_len / res)) + 2;
  const octomap::OcTreeKey ko = tree_->coordToKey(octomap::point3d(origin.x(), origin.y(), origin.z()));
  projection_->ensure(std::max(0, ko[0] - reach), std::min(2 * kKeyCenter - 1, ko[0] + reach),
                      std::max(0, ko[1] - reach), std::min(2 * kKeyCenter - 1, ko[1] + reach));
  Descent d(tree_, projection_, f, dp, cap, rays_, pyramid_, ends_, band_z0, band_z1, max_len, &counts);
  d.run();
  return counts;
}

}  // namespace detour::mapper
