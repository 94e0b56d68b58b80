// detour-supervisor run: one supervised run of a scenario into a run folder (bus.lcmlog,
// manifest.json, metrics.json, summary.md, plots). The class Run lives in run.cpp.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "components/transport.hpp"

namespace detour::supervisor {

// `detour-supervisor run SCENARIO [--set k=v]... [--out DIR]` (argv[1] is "run"); stop is set by
// SIGINT / SIGTERM; --help prints usage. Returns the exit code: 0 completed, 3 other outcomes, 130 interrupted.
// OPEN_TRANSPORT opens the run's bus (the program passes open_lcm_transport).
int run_main(int argc, char** argv, const std::atomic<bool>& stop, const char* usage, const TransportFactory& open_transport);

// Loads SCENARIO with SETS applied and every section of it strictly, as `run` does before it starts
// anything: throws config::Error naming the bad key or value.
void check_scenario(const std::string& scenario, const std::vector<std::string>& sets);

}  // namespace detour::supervisor
