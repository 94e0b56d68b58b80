// The recorder (detour-recorder): records every message on the bus into an LCM log file, as
// lcm-logger does (the same file format, through the record stream's writer; events stamped with
// the wall-clock receive time), and in lockstep is one of the components the simulator waits for:
// it acknowledges SIM_STATUS(T) on LOCKSTEP once it has written everything that arrived before it
// and every message the others' acknowledgements count (LockstepDelivery: none late or lost).
// The simulator then never runs ahead of the recording, so a loaded machine slows a lockstep run
// down instead of losing messages from its log (lcm-logger drops what its socket buffer cannot hold
// while it waits for a core). It reads LCM itself, not through LcmTransport: its subscriptions
// queue far more (100000 messages) than a component's.
#pragma once

#include <chrono>
#include <csignal>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "components/lockstep.hpp"

namespace lcm {
class LCM;
class ReceiveBuffer;
}  // namespace lcm

namespace detour {
namespace record {
class LogWriter;
}

struct RecorderArgs {
  std::string out, url;
  int64_t run_id = 0;
  std::set<std::string> exclude;
  bool lockstep = false;
};

extern const char* const kRecorderUsage;
// --out FILE [--lcm-url URL] [--run-id N] [--exclude CHANNEL]... [--lockstep]; the URL defaults to
// kDefaultLcmUrl. Throws std::runtime_error on a bad command line; --help prints the usage, exits 0.
RecorderArgs parse_recorder_args(int argc, char** argv);

class Recorder {
 public:
  // Opens the main bus, the lockstep side bus and the log file; throws std::runtime_error when one
  // cannot be opened (or multicast is asked for outside a private network namespace).
  explicit Recorder(RecorderArgs args);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Records until stop turns non-zero, then writes what is already queued and flushes the file.
  void run(const volatile std::sig_atomic_t& stop);
  int64_t events() const { return events_; }

  // One received message (LCM's handler); public for lcm::LCM::subscribe.
  void handleMessage(const lcm::ReceiveBuffer* rb, const std::string& channel);

 private:
  RecorderArgs a_;
  std::unique_ptr<lcm::LCM> lcm_, side_;  // side: LOCKSTEP's and SETPOINT's bus; null on one-bus URLs
  std::unique_ptr<record::LogWriter> log_;
  void try_ack();  // the pending step's acknowledgement, once what it needs has arrived (or is lost)
  void publish_ack(int64_t utime);
  int64_t events_ = 0;
  bool clock_valid_ = false, mission_started_ = false;
  LockstepDelivery delivery_{"recorder"};
  std::map<std::string, int64_t> arrived_;
  int64_t last_step_ = -1, pending_ = -1, pending_prev_ = -1;  // SIM_STATUS utimes (-1: none)
  std::chrono::steady_clock::time_point pending_since_;
};

}  // namespace detour
