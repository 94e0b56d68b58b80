// LOCAL_MAP: the projected map cropped to the drone–target box grown by d_corner, obstacles
// inflated by d_safe (square as in the paper, or round) with a lower-valued outer rim.
#pragma once

#include <Eigen/Core>

#include "components/core/grid2d.hpp"

namespace detour::mapper {

struct LocalMapParams {
  double d_safe_m = 3.0;
  double rim_width_m = 1.0;  // the outer part of the inflation carries cell::kOuterRim
  bool round = false;        // Euclidean instead of Chebyshev (square) distance
  enum class Unknown { kFree, kOccupied, kUnknown } unknown = Unknown::kFree;
};

// Cells: 100 obstacle, 80 within d_safe − rim of one, 30 within d_safe, else the projected
// value (unknown per params.unknown). Obstacles up to d_safe outside the crop are inflated too.
// The crop is aligned with the projected grid's cells; outside the projected grid is unknown.
Grid2D make_local_map(const Grid2D& projected, const Eigen::Vector2d& drone, const Eigen::Vector2d& target,
                      double d_corner_m, const LocalMapParams& params);
// The same over the box [lo, hi] (world x-y), e.g. everything seen: the projected grid's extent.
Grid2D make_local_map_box(const Grid2D& projected, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                          const LocalMapParams& params);

}  // namespace detour::mapper
