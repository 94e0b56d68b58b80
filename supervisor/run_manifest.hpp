// The run folder's manifest.json: what produced the run (git revision, host, seed, resolved config,
// message type hashes) and what happened (outcome, events, fault figures, message counts, latency).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace detour::supervisor {

struct Manifest {
  std::string scenario_file, outcome = "running", detail, lcm_url, started_at;
  int64_t run_id = 0;
  uint64_t seed = 1;
  bool partial = true;
  bool lockstep = false;  // sim.lockstep: a sweep's --collect tells lockstep runs from free-running ones
  std::string config_json;
  std::string faults_json = "null", messages_json = "null", latency_json = "null";
  std::string udp_json = "null";  // the network namespace's UDP counters at the end (udp_counters_json)
  double wall_s = 0;
  struct Event {
    double wall_s;  // wall clock, seconds since the epoch
    double run_s;   // seconds since the run started
    std::string kind, component, detail;  // kind: inject | fault | respawn
  };
  std::vector<Event> events;

  // manifest.json in dir, atomically: a killed run never leaves half a manifest (rewritten as the run goes).
  void write(const std::filesystem::path& dir) const;
};

// A YAML tree as JSON (numbers and booleans unquoted): the manifest's resolved config.
std::string yaml_to_json(const YAML::Node& n);

}  // namespace detour::supervisor
