// Run reports: summary.md for one run, the paper's result table for a sweep (ours beside the
// paper's numbers), and the one call that turns a run folder's log into all its outputs.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "components/core/mission.hpp"
#include "sim/world.hpp"
#include "supervisor/metrics.hpp"

namespace detour::supervisor {

// What the summary names beside the metrics.
struct RunInfo {
  std::string title;               // heading, e.g. "world1, 4 m/s, seed 3"
  std::vector<std::string> plots;  // PNG file names relative to the summary
  // Length of the shortest safe route through the mission's planned waypoints (nullopt: none);
  // fills shortest_safe_m and dtrv_ratio. Unset: not computed (see supervisor/run_route.hpp).
  std::function<std::optional<double>(const std::vector<Eigen::Vector3d>& waypoints)> shortest_safe;
  // The mission as built from the scenario: coverage figures and coverage.png need its area and camera,
  // geotags its geodetic origin. Unset: no coverage figures, geotags around the default GeoOrigin.
  std::optional<Mission> mission;
};

// summary.md: outcome line, a table of every metric with its unit, links to the plots.
std::string summary_markdown(const RunMetrics& m, const RunInfo& info);

// One run of a sweep. Every run of the grid is a row: a run without metrics.json keeps default
// metrics (not completed, no figures) and says why in outcome and detail.
// Which run of a sweep it is: a sweep's run (SweepRun) and its table row share these.
struct RunIdentity {
  std::string world;                // scenario stem: "world1", "world2", ... ("1" and "2" also match the
                                    // paper), forest-line-w1
  std::string kind;                 // generator kind, or the scenario stem
  std::string mission;              // line | survey (generated), waypoints | survey (plain)
  std::optional<double> altitude;   // [m] survey altitude, or the first waypoint's height
  int seed = 0;
  std::string label;                // e.g. "forest-line-w1 4 m/s seed 1" (grid values appended)
  std::string dir;                  // run folder relative to the sweep folder
};

struct RunRow : RunIdentity {
  RunRow() = default;
  // A row of the paper's table by its key: world, cruise, seed, and the run's metrics.
  RunRow(std::string world_name, double cruise_mps, int seed_number, RunMetrics run_metrics)
      : cruise(cruise_mps), metrics(std::move(run_metrics)) {
    world = std::move(world_name);
    seed = seed_number;
  }

  double cruise = 0;   // [m/s]
  RunMetrics metrics;
  std::string outcome = "missing";  // manifest outcome (completed, completed_with_skips, aborted, collided,
                                    // timed_out, fault, ...), "failed" when the run left no metrics.json
  std::string detail;               // manifest detail, else the master's last reason
  std::string host, cpu_model;      // where it ran (manifest host.name, host.cpu_model)
  std::optional<bool> lockstep;     // sim.lockstep of the run (manifest)
};

// The paper's table (world, cruise, V_max, V̄ during RRT*, RRT* rate, D_trv, completed k/n)
// as mean ± σ (sample standard deviation) over the runs of each (world, cruise), with the
// paper's value beside each of ours. A metric some runs lack is averaged over the runs that
// have it, and the count is shown.
std::string paper_table(const std::vector<RunRow>& rows);

// The generalization table: one row per (kind, mission, altitude, cruise) and a total row, with
// runs, a count per outcome (completed, completed_with_skips, aborted, collided, timed_out always;
// a column for every other outcome seen), min clearance of the vehicle centre and the airframe
// (minimum over the runs), median and max D_trv / shortest safe path, median mission time.
std::string kind_table(const std::vector<RunRow>& rows);

// The photogrammetry table: one row per (kind, mission, cruise) over the runs that flew (photos_planned
// known) with photos taken / planned, photos within
// 1 m of their position or replaced by their whole substitute set (photos_substituted) / reachable ones
// (planned − reported unreachable − taken from beside an inflated zone), shifted (taken, neither), unreachable, re-flown (sums over the runs), coverage_pct, overlap_ok_pct and
// overlap_vs_plan_pct (mean, min), refly_extra_m / _s, D_trv and mission time (mean ± σ).
std::string photo_table(const std::vector<RunRow>& rows);

// Markdown list of the runs whose outcome is not `completed`: folder, label, outcome, detail.
std::string incomplete_runs(const std::vector<RunRow>& rows);

// Output names inside a run folder.
inline constexpr const char* kLogFile = "bus.lcmlog";
inline constexpr const char* kMetricsFile = "metrics.json";
inline constexpr const char* kSummaryFile = "summary.md";
inline constexpr const char* kTrajectoryPlot = "trajectory.png";
inline constexpr const char* kSpeedPlot = "speed.png";
inline constexpr const char* kCoveragePlot = "coverage.png";

// Reads RUN_DIR/bus.lcmlog and writes metrics.json, trajectory.png, speed.png, summary.md and the
// geotags (photos.csv, geo.txt, photos.geojson, missing.plan; see geotags.hpp) into RUN_DIR, and
// coverage.png with the coverage figures when info.mission has a coverage area (info.plots is filled in).
// Returns the analysis for sweeps.
RunAnalysis write_run_report(const std::string& run_dir, const sim::World& world, const MetricsOptions& options,
                             RunInfo info);

}  // namespace detour::supervisor
