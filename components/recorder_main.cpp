// detour-recorder: records every message on the bus into an LCM log file, and in lockstep is one of
// the components the simulator waits for (components/recorder.hpp). The supervisor starts it
// instead of lcm-logger for lockstep runs (sim.lockstep: true).
//
//   detour-recorder --out FILE [--lcm-url URL] [--run-id N] [--exclude CHANNEL]... [--lockstep]
#include <csignal>
#include <iostream>

#include "components/recorder.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  detour::RecorderArgs a;
  try {
    a = detour::parse_recorder_args(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "detour-recorder: error: " << e.what() << "\n" << detour::kRecorderUsage;
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    detour::Recorder rec(a);
    rec.run(g_stop);
    std::cerr << "detour-recorder: " << rec.events() << " events in " << a.out << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "detour-recorder: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
