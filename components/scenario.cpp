// Process arguments and the scenario document (see scenario.hpp).
#include "components/scenario.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>

namespace detour {

static std::string usage_text(const std::string& name, const std::string& usage) {
  return "usage: " + name + " [--config FILE] [--set key.path=value]... [--lcm-url URL] [--run-id N]\n" + usage +
         "\n  --config FILE    scenario YAML (may include other files)\n"
         "  --set k=v        override any configuration value (repeatable)\n"
         "  --lcm-url URL    LCM bus (default $DETOUR_LCM_URL or " +
         kDefaultLcmUrl +
         ")\n"
         "  --run-id N       run identity; messages of other runs are ignored (default $DETOUR_RUN_ID or 0)\n"
         "SIGINT/SIGTERM stop the process cleanly.\n";
}

ProcessArgs parse_process_args(int argc, char** argv, const std::string& name, const std::string& usage) {
  ProcessArgs a;
  if (const char* u = std::getenv("DETOUR_LCM_URL"); u && *u) a.lcm_url = u;
  if (const char* r = std::getenv("DETOUR_RUN_ID"); r && *r) a.run_id = std::atoll(r);
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    auto value = [&](const std::string& flag) -> std::string {
      auto eq = arg.find('=');
      if (eq != std::string::npos && arg.compare(0, eq, flag) == 0) return arg.substr(eq + 1);
      if (i + 1 >= argc) throw config::Error(flag + " needs a value (see --help)");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << usage_text(name, usage);
      std::exit(0);
    } else if (arg.rfind("--config", 0) == 0) {
      a.config_file = value("--config");
    } else if (arg.rfind("--set", 0) == 0) {
      a.sets.push_back(value("--set"));
    } else if (arg.rfind("--lcm-url", 0) == 0) {
      a.lcm_url = value("--lcm-url");
    } else if (arg.rfind("--run-id", 0) == 0) {
      std::string v = value("--run-id");
      char* end = nullptr;
      a.run_id = std::strtoll(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0') throw config::Error("--run-id '" + v + "' is not an integer");
    } else {
      throw config::Error("unknown argument '" + arg + "' (see --help)");
    }
  }
  return a;
}

const std::vector<std::string>& scenario_sections() {
  static const std::vector<std::string> names = {"name", "seed", "sim", "world", "vehicle", "camera", "mapper",
                                                 "planner", "master", "mission", "supervisor", "metrics", "faults", "probe"};
  return names;
}

config::Document load_scenario(const ProcessArgs& args) {
  config::Document doc = args.config_file.empty() ? config::Document() : config::Document::load_file(args.config_file);
  for (const auto& s : args.sets) doc.apply_set(s);
  const auto& known = scenario_sections();
  config::Section root = doc.root();
  for (const auto& k : root.keys()) {
    if (std::find(known.begin(), known.end(), k) != known.end()) continue;
    std::string list;
    for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
    root.fail(k, "unknown section (known: " + list + ")");
  }
  if (root.has("seed")) {
    const YAML::Node& n = root.node()["seed"];
    int64_t v = -1;
    try {
      v = n.as<int64_t>();
    } catch (const YAML::Exception&) {
    }
    if (v < 0) root.fail("seed", "must be an integer >= 0");
  }
  return doc;
}

uint64_t scenario_seed(const config::Document& doc) {
  config::Section root = doc.root();
  return root.has("seed") ? root.node()["seed"].as<uint64_t>() : 1;
}

bool scenario_lockstep(const config::Document& doc) {
  const config::Section sim = doc.section("sim");
  return sim.has("lockstep") && sim.node()["lockstep"].as<bool>();
}

}  // namespace detour
