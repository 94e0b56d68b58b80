// A process's command line (--config, --set, --lcm-url, --run-id) and the scenario document it names:
// what every component and the supervisor read, without the LCM transport (components/runtime.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "components/bus.hpp"
#include "components/core/config.hpp"

namespace detour {

struct ProcessArgs {
  std::string config_file;
  std::vector<std::string> sets;
  std::string lcm_url = kDefaultLcmUrl;
  int64_t run_id = 0;
};

// Parses --config FILE, --set k=v (repeatable), --lcm-url URL, --run-id N, --help.
// DETOUR_LCM_URL and DETOUR_RUN_ID in the environment give the defaults.
// Throws config::Error on bad arguments; on --help prints usage and exits 0.
ProcessArgs parse_process_args(int argc, char** argv, const std::string& name, const std::string& usage);

// Loads the scenario named by the arguments (or an empty one) and applies the --set overrides.
// Top-level keys other than scenario_sections() are errors.
config::Document load_scenario(const ProcessArgs& args);
const std::vector<std::string>& scenario_sections();
// The scenario's top-level `seed` (default 1).
uint64_t scenario_seed(const config::Document& doc);
// sim.lockstep (default false), read without the simulator's options (which check it strictly).
bool scenario_lockstep(const config::Document& doc);

}  // namespace detour
