// Top-view PNG plots of runs, drawn with OpenCV: trajectory over the true obstacles and the
// local maps, trajectory coloured by speed (the paper's velocity figure), and sweep overlays.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

#include "sim/world.hpp"
#include "supervisor/coverage.hpp"
#include "supervisor/metrics.hpp"

namespace detour::supervisor {

// Every plot is this size, whatever the world (the scene is fitted with equal axis scales).
constexpr int kPlotWidthPx = 1400;
constexpr int kPlotHeightPx = 900;

using Trajectory = std::vector<Eigen::Vector3d>;

// Trajectory (mission window) over the obstacle footprints, the kept local maps semi-transparent
// underneath, the planned paths thin, start/goal, photo positions and the collision point.
// Throws std::runtime_error when the PNG cannot be written.
void plot_trajectory(const RunTrace& trace, const sim::World& world, const std::string& png_path,
                     const std::string& title);

// Trajectory coloured by horizontal speed, with a colour bar in m/s.
void plot_speed(const RunTrace& trace, const sim::World& world, const std::string& png_path,
                const std::string& title);

// All runs of each label (e.g. "4 m/s") over each other, one colour per label.
void plot_sweep(const std::map<std::string, std::vector<Trajectory>>& runs_by_label, const sim::World& world,
                const std::string& png_path, const std::string& title = "");

// A world without a run: obstacle footprints over `zone` (an inflated slice, e.g. true_inflated_slice), the
// mission line with its photo positions, and `route` (e.g. the shortest safe route) on top.
void plot_world_route(const sim::World& world, const Grid2D& zone, const Trajectory& mission, const Trajectory& photos,
                      const std::vector<Eigen::Vector2d>& route, const std::string& png_path, const std::string& title);

// coverage.png: the coverage raster (green: the planned overlap, yellow: seen by fewer photos, red:
// unseen, dark red: the largest gap), the photo footprints and the area's outline.
void plot_coverage(const Coverage& c, const std::vector<std::vector<Eigen::Vector2d>>& area,
                   const std::vector<Quad>& footprints, const std::string& png_path, const std::string& title);

}  // namespace detour::supervisor
