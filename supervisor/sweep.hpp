// Sweeps: a grid of runs (scenarios x speeds x seeds x any config key), each run isolated in its
// own network namespace, resumable, with a progress line, results.csv and the paper's table.
#pragma once

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "components/config.hpp"

namespace detour::supervisor {

// The `sweep` section of a sweep file.
struct SweepSpec {
  std::string name = "sweep";              // title of table.md
  std::vector<std::string> scenarios;      // scenario files (relative to the sweep file)
  std::vector<double> speeds{4.0};         // cruise speeds [m/s]: mission.cruise_speed and vehicle.MPC_XY_CRUISE
  int seeds = 10;                          // seeds 1..seeds
  int first_seed = 1;
  std::vector<std::string> set;            // "key=value" applied to every run
  std::vector<std::string> grid;           // "key=v1,v2,..." another axis of the grid
  int jobs = 1;                            // runs at once (each run uses ~1.5 cores at real time)

  template <class V>
  void visit(V& v) {
    v.param("name", name, "title of the sweep");
    v.strings("scenarios", scenarios, "scenario files, relative to the sweep file");
    v.vec("speeds", speeds, 1, 100, 0.1, 30.0, "m/s", "cruise speeds");
    v.param("seeds", seeds, 1, 10000, "", "runs per cell (seeds first_seed, first_seed+1, ...)");
    v.param("first_seed", first_seed, 0, 1000000, "", "first seed");
    v.strings("set", set, "key=value overrides applied to every run");
    v.strings("grid", grid, "key=v1,v2,... extra grid axes");
    v.param("jobs", jobs, 1, 64, "", "runs at the same time");
  }
  std::string check() const { return scenarios.empty() ? "a sweep needs at least one scenario" : ""; }
};

struct SweepRun {
  std::string scenario;             // absolute path
  std::string world;                // scenario stem, e.g. world1
  double speed = 0;
  int seed = 0;
  std::vector<std::string> sets;    // every --set of the run
  std::string label;                // e.g. world1 4 m/s seed 3 (grid values appended)
  std::string dir;                  // relative to the sweep folder
};

// Every run of the grid, in a stable order.
std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const std::string& sweep_file);

// True when the run folder holds a finished, complete run (so a resumed sweep skips it).
bool run_finished(const std::string& run_dir);

// `detour-supervisor sweep SWEEP.yaml [--jobs N] [--out DIR]`.
int sweep_main(int argc, char** argv, const std::atomic<bool>& stop);

}  // namespace detour::supervisor
