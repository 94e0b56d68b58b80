// Sweeps: a grid of runs (scenarios x speeds x seeds x any config key), each run isolated in its
// own network namespace, resumable, with a progress line, results.csv and the paper's table.
#pragma once

#include <atomic>
#include <functional>
#include <cmath>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include <filesystem>

#include "components/core/config.hpp"
#include "supervisor/child_process.hpp"
#include "supervisor/report.hpp"

namespace detour::supervisor {

// One entry of `sweep.generated`: worlds made by supervisor/world_gen.hpp, one per kind × world
// seed × altitude, each flown at every speed × seed of the sweep.
struct GeneratedGroup {
  std::vector<std::string> kinds;    // generator kinds (world_kinds(): forest, walls, buildings, ...)
  std::string mission = "line";      // line | survey
  std::vector<double> world_seeds{1};   // generator seeds (integers)
  std::vector<double> altitudes;     // [m] flight altitudes; empty: the generator's default
  std::vector<double> speeds;        // [m/s] cruise speeds; empty: sweep.speeds
  std::vector<std::string> options;  // "key=value" generator knobs (WorldGenOptions keys)
  std::vector<std::string> set;      // "key=value" applied to these runs (after sweep.set)

  template <class V>
  void visit(V& v) {
    v.strings("kinds", kinds, "generator kinds (forest, walls, buildings, utrap, poles, mixed, field)");
    v.choice("mission", mission, {"line", "survey"}, "mission of the generated worlds");
    v.vec("world_seeds", world_seeds, 1, 1000, 0.0, 1e6, "", "generator seeds, one world per seed (integers)");
    v.vec("altitudes", altitudes, 0, 100, 0.5, 500.0, "m", "flight altitudes, one world each (empty: generator default)");
    v.vec("speeds", speeds, 0, 100, 0.1, 30.0, "m/s", "cruise speeds of these runs (empty: sweep.speeds)");
    v.strings("options", options, "key=value generator options (see supervisor/world_gen.hpp)");
    v.strings("set", set, "key=value overrides applied to these runs");
  }
  std::string check() const {
    if (kinds.empty()) return "a generated entry needs at least one kind";
    for (double s : world_seeds)
      if (s != std::floor(s)) return "world_seeds must be integers";
    return "";
  }
};

// The `sweep` section of a sweep file.
struct SweepSpec {
  std::string name = "sweep";              // title of table.md
  std::vector<std::string> scenarios;      // scenario files (relative to the sweep file)
  std::vector<GeneratedGroup> generated;   // generated worlds (written into <sweep folder>/worlds/)
  std::vector<double> speeds{4.0};         // cruise speeds [m/s]: mission.cruise_speed (vehicle.MPC_XY_CRUISE follows)
  int seeds = 10;                          // seeds 1..seeds
  int first_seed = 1;
  std::vector<std::string> set;            // "key=value" applied to every run
  std::vector<std::string> grid;           // "key=v1,v2,..." another axis of the grid
  int jobs = 1;                            // runs at once (each run uses ~1.5 cores at real time)

  template <class V>
  void visit(V& v) {
    v.param("name", name, "title of the sweep");
    v.strings("scenarios", scenarios, "scenario files, relative to the sweep file");
    v.list("generated", generated);
    v.vec("speeds", speeds, 1, 100, 0.1, 30.0, "m/s", "cruise speeds");
    v.param("seeds", seeds, 1, 10000, "", "runs per cell (seeds first_seed, first_seed+1, ...)");
    v.param("first_seed", first_seed, 0, 1000000, "", "first seed");
    v.strings("set", set, "key=value overrides applied to every run");
    v.strings("grid", grid, "key=v1,v2,... extra grid axes");
    v.param("jobs", jobs, 1, 64, "", "runs at the same time (`auto`: one per core, as nproc)");
  }
  std::string check() const {
    return scenarios.empty() && generated.empty() ? "a sweep needs at least one scenario or generated entry" : "";
  }
};

struct SweepRun : RunIdentity {
  std::string scenario;             // absolute path
  double speed = 0;
  std::vector<std::string> sets;    // every --set of the run
};

// Every run of the grid, in a stable order. Generated worlds are generated (deterministically) and
// written into SWEEP_DIR/worlds/ as <kind>-<mission>-w<seed>[-a<altitude>].yaml; a spec with
// `generated` entries needs sweep_dir.
std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const std::string& sweep_file,
                                   const std::string& sweep_dir = "");

// The sweep's runs as table rows: outcome and detail from each manifest, metrics.json when there
// is one ("failed" when the manifest is there but metrics.json is not, "missing" without either).
std::vector<RunRow> sweep_rows(const std::vector<SweepRun>& runs, const std::string& sweep_dir);

// "model name" of /proc/cpuinfo ("" when unknown).
std::string cpu_model();

// True when the run folder holds a finished, complete run (so a resumed sweep skips it).
bool run_finished(const std::string& run_dir);

// The git revision of the source tree (HEAD of DETOUR_SOURCE_DIR, asked once per process; "" outside git): a run
// manifest's git_revision.
const std::string& source_git_revision();

// Of the finished runs in `run_dirs` (kept by a resumed sweep or fault suite), those whose manifest names another
// git revision than `revision` (this source's): "K of N runs kept from before were made by other code (commit
// abc1234 ×K): ..." naming the revisions, else "" (none, or no revision known on either side).
std::string other_code_note(const std::vector<std::string>& run_dirs, const std::string& revision);

// The runs a sweep starts at once for `jobs: auto` / `--jobs auto`: the cores this process may use (nproc).
int auto_jobs();
// `jobs: auto` for a sweep whose every run is in lockstep: one more than auto_jobs(). A lockstep run
// uses under a core (its processes mostly wait for one another at the step barrier, and start-up and
// report leave its core idle), so one run per core leaves a share of the machine unused; lockstep
// flights do not depend on timing, so the extra run changes no result.
int auto_jobs_lockstep();
// Every run of the list has sim.lockstep: true (its scenario with its --set values applied).
bool all_lockstep(const std::vector<SweepRun>& runs);
// The `sweep` section of a sweep file, strictly; `jobs: auto` becomes auto_jobs().
SweepSpec load_sweep_spec(config::Document doc);

// Starts run R of a sweep into ROOT/R.dir: SUPERVISOR's `run`, in its own network namespace, its log in
// supervisor.log there; NICE is added to the niceness of the run and all its processes.
ChildProcess spawn_run(const SweepRun& r, const std::filesystem::path& root, const std::string& supervisor, int nice = 0);
// How a run that has ended ended: the manifest's outcome, else "failed (exit code N)".
std::string run_outcome(const std::filesystem::path& dir, const ChildProcess& proc);

// A wall time as 45s, 3m07s or 1h02m.
std::string fmt_duration(double s);

// The command an engine (GNU parallel, a Slurm array task, a shell loop) runs to make run INDEX of
// the sweep into its folder: `SUPERVISOR sweep SWEEP_FILE --out SWEEP_DIR [--set K=V]... --only INDEX`,
// shell-quoted; SETS are the sweep command line's --set values.
std::string sweep_only_command(const std::string& supervisor, const std::string& sweep_file,
                               const std::string& sweep_dir, std::size_t index,
                               const std::vector<std::string>& sets = {});

// `--only LIST`: run indices, comma-separated, each a number or a range A-B ("0,20", "3-5,9"), in
// increasing order without repeats; a clear error for anything else.
std::vector<std::size_t> parse_run_indices(const std::string& list);

// What the runs cost, so that a user can size a machine or a cluster: per (world, cruise) and in
// total, CPU-seconds of all the run's processes per simulated second (mean over the runs that have
// both), per process, and the largest peak RSS of each process.
std::string resources_table(const std::vector<RunRow>& rows);

// results.csv, table.md and the trajectory figures in SWEEP_DIR, from the run folders alone (made
// on this machine or elsewhere); `note` ends the table (how the runs were made). Prints the table.
void write_sweep_results(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& sweep_dir,
                         const std::string& note);

// Checks one run's scenario with its --set values as `run` would (throws config::Error); the
// program passes the supervisor's check, so that a bad `--set` stops the sweep before any run.
using RunCheck = std::function<void(const std::string& scenario, const std::vector<std::string>& sets)>;

// `detour-supervisor sweep SWEEP.yaml [--jobs N|auto] [--out DIR] [--set K=V]... [--list | --only LIST |
// --collect]`: without a mode, every pending run here (`--jobs` at a time) and then the results; `--list`
// prints the pending runs as `INDEX<TAB>FOLDER<TAB>COMMAND` lines; `--only I` makes run I (isolated, as
// every run), `--only 0,20` or `--only 3-5` those runs (`--jobs` at a time; `--collect` then writes the
// table); `--collect` writes the results from the run folders without running anything. `--set` adds an
// override to every run, after the sweep file's; the first command that gives them records them in the
// folder (SWEEP_DIR/sweep_set.txt), later commands without --set take them from there, and other ones are
// an error. CHECK, when given, checks each run before anything starts.
int sweep_main(int argc, char** argv, const std::atomic<bool>& stop, const RunCheck& check = {});

}  // namespace detour::supervisor
