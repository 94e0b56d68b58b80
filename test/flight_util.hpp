// Helpers for tests that fly whole scenarios through detour-supervisor inside the test's own
// network namespace (the test binary runs under tools/isolate).
#pragma once

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <detour/heartbeat_t.hpp>
#include <detour/master_status_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "supervisor/child_process.hpp"

namespace detour::test {

inline std::string source_dir() {
  const char* d = std::getenv("DETOUR_SOURCE_DIR");
  return d ? d : DETOUR_TEST_SOURCE_DIR;
}
inline std::string bin_dir() {
  const char* d = std::getenv("DETOUR_BIN_DIR");
  return d ? d : DETOUR_TEST_BIN_DIR;
}
inline std::string scenario(const std::string& name) { return source_dir() + "/config/scenarios/" + name + ".yaml"; }

// Removes the flight folders (and their DIR.log) a test made once that test has passed: a flight
// records its whole bus (100 MB and more), and a full test run flies dozens. A failed test keeps
// its folders for the diagnosis, and DETOUR_KEEP_TEST_DIRS=1 keeps every one.
class PassedTestDirCleaner : public ::testing::EmptyTestEventListener {
 public:
  static PassedTestDirCleaner& instance() {
    static PassedTestDirCleaner* c = [] {
      auto* l = new PassedTestDirCleaner;  // owned by gtest's listener list
      ::testing::UnitTest::GetInstance()->listeners().Append(l);
      return l;
    }();
    return *c;
  }
  void add(const std::string& dir) { dirs_.push_back(dir); }
  void OnTestEnd(const ::testing::TestInfo& info) override {
    const char* keep = std::getenv("DETOUR_KEEP_TEST_DIRS");
    if (info.result()->Passed() && !(keep && std::string(keep) == "1")) {
      std::error_code ec;  // best effort: a folder a test removed itself is fine
      for (const auto& d : dirs_) {
        std::filesystem::remove_all(d, ec);
        std::filesystem::remove(d + ".log", ec);
      }
    }
    dirs_.clear();
  }

 private:
  std::vector<std::string> dirs_;
};

inline std::string fresh_dir(const std::string& name) {
  namespace fs = std::filesystem;
  fs::path d = fs::temp_directory_path() / ("detour-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  PassedTestDirCleaner::instance().add(d.string());
  return d.string();
}

// Starts `detour-supervisor run SCENARIO --out DIR --set ...`; its output goes to DIR.log.
inline ChildProcess start_run(const std::string& scenario_file, const std::string& out,
                              const std::vector<std::string>& sets = {}) {
  std::vector<std::string> argv{bin_dir() + "/detour-supervisor", "run", scenario_file, "--out", out};
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  SpawnOptions so;
  so.log_file = out + ".log";
  return ChildProcess::spawn(argv, so);
}

// metrics.json and manifest.json are JSON, which yaml-cpp reads.
inline YAML::Node read_json(const std::string& file) { return YAML::LoadFile(file); }

inline std::string read_file(const std::string& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Pids of processes whose command line contains `needle` (not this one).
inline std::vector<pid_t> pids_with(const std::string& needle) {
  std::vector<pid_t> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = read_file(e.path().string() + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos && std::stoi(name) != ::getpid()) out.push_back(std::stoi(name));
  }
  return out;
}

inline bool wait_for_text(const std::string& file, const std::string& text, double timeout_s) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (read_file(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The messages a test judges a flight by, decoded from its bus.lcmlog.
struct FlightLog {
  std::vector<master_status_t> status;
  std::vector<sim_status_t> sim;
  std::vector<heartbeat_t> heartbeats;
  std::vector<vehicle_state_t> states;
};

template <class Msg>
inline void decode_into(const lcm::LogEvent* ev, std::vector<Msg>* out) {
  Msg m;
  if (m.decode(ev->data, 0, ev->datalen) == ev->datalen) out->push_back(m);
}

inline FlightLog read_flight_log(const std::string& dir) {
  FlightLog f;
  lcm::LogFile log(dir + "/bus.lcmlog", "r");
  EXPECT_TRUE(log.good()) << dir;
  if (!log.good()) return f;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == "MASTER_STATUS") decode_into(ev, &f.status);
    else if (ev->channel == "SIM_STATUS") decode_into(ev, &f.sim);
    else if (ev->channel == "HEARTBEAT") decode_into(ev, &f.heartbeats);
    else if (ev->channel == "VEHICLE_STATE") decode_into(ev, &f.states);
  }
  return f;
}

}  // namespace detour::test
