// detour-supervisor: starts a scenario's processes, waits until each is ready, starts the mission,
// watches heartbeats and faults, records the bus, computes the metrics and stops everything cleanly.
//   detour-supervisor run SCENARIO [--set k=v]... [--out DIR]
//   detour-supervisor sweep SWEEP.yaml [--jobs N] [--out DIR]
//   detour-supervisor faults [--out DIR] [--seeds N] [--jobs N] [--only NAME,...] [--worlds W,...]
//   detour-supervisor busy CORE     (the `load` fault's busy loop; started by a run)
//   detour-supervisor replay RUN_DIR [--rerun ...]
// A thin shell: the run is supervisor/run.*, the fault suite supervisor/fault_suite.*, sweeps
// supervisor/sweep.*, the replay supervisor/replay_player.*.
#include <atomic>
#include <iostream>
#include <string>

#include "components/core/config.hpp"
#include "components/lcm_transport.hpp"
#include "components/stop_signals.hpp"
#include "supervisor/fault_suite.hpp"
#include "supervisor/replay_player.hpp"
#include "supervisor/run.hpp"
#include "supervisor/sweep.hpp"

namespace detour::supervisor {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

const char* kUsage =
    "usage: detour-supervisor run SCENARIO [--set key.path=value]... [--out DIR]\n"
    "       detour-supervisor sweep SWEEP.yaml [--jobs N|auto] [--out DIR] [--set key.path=value]... (auto: one run per core)\n"
    "         [--list | --only I[,J|-K]... | --collect]   --set: added to every run, after the sweep file's\n"
    "       detour-supervisor faults [--out DIR] [--seeds N] [--jobs N|auto] [--only NAME,...] [--worlds W,...] [--speed V]\n"
    "         every fault of config/faults/*.yaml x worlds x seeds as resumable sweeps; faults.md, faults.csv\n"
    "       detour-supervisor replay RUN_DIR [--rerun mapper,planner,master] [--out DIR] [--speed X]\n"
    "         plays a run's log through the named components live; report and diff.md against the original\n"
    "Runs must happen inside a private network namespace (tools/run and tools/sweep do that).\n";

}  // namespace
}  // namespace detour::supervisor

int main(int argc, char** argv) {
  using namespace detour::supervisor;
  detour::install_stop_signals(on_signal);
  try {
    std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "run") return run_main(argc, argv, g_stop, kUsage, detour::open_lcm_transport);
    if (cmd == "sweep") return sweep_main(argc, argv, g_stop, check_scenario);
    if (cmd == "faults") return faults_main(argc, argv, g_stop);
    if (cmd == "busy") return busy_main(argc, argv, g_stop);
    if (cmd == "replay") return replay_main(argc, argv, detour::open_lcm_transport);
    std::cout << kUsage;
    return cmd == "--help" || cmd == "-h" ? 0 : 2;
  } catch (const detour::config::Error& e) {
    std::cerr << "detour-supervisor: configuration error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "detour-supervisor: error: " << e.what() << std::endl;
    return 1;
  }
}
