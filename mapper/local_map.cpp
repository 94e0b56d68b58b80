// Local map crop and inflation (see local_map.hpp).
#include "mapper/local_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace detour::mapper {

namespace {

// Exact Chebyshev distance (in cells) to the nearest obstacle: a two-pass chamfer with unit
// weights on the 8-neighbourhood is exact for the chessboard metric.
void chessboard_distance(std::vector<int>& d, int w, int h) {
  auto at = [&](int x, int y) -> int& { return d[static_cast<std::size_t>(y) * w + x]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int v = at(x, y);
      if (v == 0) continue;
      if (x > 0) v = std::min(v, at(x - 1, y) + 1);
      if (y > 0) {
        v = std::min(v, at(x, y - 1) + 1);
        if (x > 0) v = std::min(v, at(x - 1, y - 1) + 1);
        if (x + 1 < w) v = std::min(v, at(x + 1, y - 1) + 1);
      }
      at(x, y) = v;
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      int v = at(x, y);
      if (v == 0) continue;
      if (x + 1 < w) v = std::min(v, at(x + 1, y) + 1);
      if (y + 1 < h) {
        v = std::min(v, at(x, y + 1) + 1);
        if (x + 1 < w) v = std::min(v, at(x + 1, y + 1) + 1);
        if (x > 0) v = std::min(v, at(x - 1, y + 1) + 1);
      }
      at(x, y) = v;
    }
}

// Felzenszwalb–Huttenlocher 1-D squared distance transform of f (stride apart) in place.
void edt_1d(float* f, int n, std::size_t stride, std::vector<float>& buf, std::vector<int>& v, std::vector<float>& z) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  buf.resize(n);
  v.resize(n);
  z.resize(n + 1);
  for (int i = 0; i < n; ++i) buf[i] = f[i * stride];
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (buf[q] == kInf) continue;
    while (k >= 0) {
      const float s = ((buf[q] + q * q) - (buf[v[k]] + v[k] * v[k])) / (2.0f * (q - v[k]));
      if (s <= z[k]) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : ((buf[q] + q * q) - (buf[v[k - 1]] + v[k - 1] * v[k - 1])) / (2.0f * (q - v[k - 1]));
    z[k + 1] = kInf;
  }
  if (k < 0) return;  // no finite value: stays infinite
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const float dq = static_cast<float>(q - v[j]);
    f[q * stride] = dq * dq + buf[v[j]];
  }
}

}  // namespace

Grid2D make_local_map(const Grid2D& projected, const Eigen::Vector2d& drone, const Eigen::Vector2d& target,
                      double d_corner_m, const LocalMapParams& p) {
  const Eigen::Vector2d c(d_corner_m, d_corner_m);
  return make_local_map_box(projected, drone.cwiseMin(target) - c, drone.cwiseMax(target) + c, p);
}

Grid2D make_local_map_box(const Grid2D& projected, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                          const LocalMapParams& p) {
  const double res = projected.resolution;
  auto cell = [&](double x, double o) { return static_cast<int>(std::floor((x - o) / res)); };
  const int ix0 = cell(lo.x(), projected.origin_x);
  const int ix1 = cell(hi.x(), projected.origin_x);
  const int iy0 = cell(lo.y(), projected.origin_y);
  const int iy1 = cell(hi.y(), projected.origin_y);
  const int m = static_cast<int>(std::ceil(p.d_safe_m / res - 1e-9));
  const int ow = ix1 - ix0 + 1, oh = iy1 - iy0 + 1;
  const int w = ow + 2 * m, h = oh + 2 * m;
  const std::size_t n = static_cast<std::size_t>(w) * h;

  // Base values over the crop plus a d_safe margin, so obstacles just outside still inflate.
  std::vector<int8_t> base(n, cell::kUnknown);
  for (int y = 0; y < h; ++y) {
    const int py = iy0 - m + y;
    if (py < 0 || py >= projected.height) continue;
    const int px0 = std::max(0, ix0 - m), px1 = std::min(projected.width - 1, ix0 - m + w - 1);
    if (px0 > px1) continue;
    std::copy_n(projected.cells.begin() + projected.index(px0, py), px1 - px0 + 1,
                base.begin() + static_cast<std::size_t>(y) * w + (px0 - (ix0 - m)));
  }
  const bool unknown_blocks = p.unknown == LocalMapParams::Unknown::kOccupied;
  auto obstacle = [&](int8_t v) { return v == cell::kOccupied || (unknown_blocks && v == cell::kUnknown); };

  // inner(i) / rim(i): within d_safe − rim, within d_safe.
  std::vector<uint8_t> zone(n, 0);  // 0 none, 1 rim, 2 safety, 3 obstacle
  if (p.round) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    std::vector<float> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = obstacle(base[i]) ? 0.0f : kInf;
    std::vector<float> buf, z;
    std::vector<int> v;
    for (int x = 0; x < w; ++x) edt_1d(d.data() + x, h, w, buf, v, z);
    for (int y = 0; y < h; ++y) edt_1d(d.data() + static_cast<std::size_t>(y) * w, w, 1, buf, v, z);
    const double safe = p.d_safe_m / res, inner = (p.d_safe_m - p.rim_width_m) / res;
    const float safe2 = static_cast<float>(safe * safe + 1e-6), inner2 = static_cast<float>(inner * inner + 1e-6);
    for (std::size_t i = 0; i < n; ++i)
      zone[i] = d[i] == 0.0f ? 3 : d[i] <= inner2 ? 2 : d[i] <= safe2 ? 1 : 0;
  } else {
    const int big = w + h + 1;
    std::vector<int> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = obstacle(base[i]) ? 0 : big;
    chessboard_distance(d, w, h);
    const int safe = static_cast<int>(std::floor(p.d_safe_m / res + 1e-9));
    const int inner = static_cast<int>(std::floor((p.d_safe_m - p.rim_width_m) / res + 1e-9));
    for (std::size_t i = 0; i < n; ++i) zone[i] = d[i] == 0 ? 3 : d[i] <= inner ? 2 : d[i] <= safe ? 1 : 0;
  }

  const int8_t unknown_value = p.unknown == LocalMapParams::Unknown::kUnknown ? cell::kUnknown : cell::kFree;
  constexpr int8_t kZoneValue[4] = {0, cell::kOuterRim, cell::kSafety, cell::kOccupied};
  Grid2D out(projected.origin_x + ix0 * res, projected.origin_y + iy0 * res, res, ow, oh);
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      const std::size_t i = static_cast<std::size_t>(y + m) * w + (x + m);
      const int8_t b = base[i];
      out.at(x, y) = zone[i] ? kZoneValue[zone[i]] : (b == cell::kUnknown ? unknown_value : b);
    }
  return out;
}

}  // namespace detour::mapper
