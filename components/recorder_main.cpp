// detour-recorder: records every message on the bus into an LCM log file, as lcm-logger does (the
// same file format, events stamped with the wall-clock receive time), and in lockstep is one of the
// components the simulator waits for: it acknowledges SIM_STATUS(T) on LOCKSTEP once it has
// written everything that arrived before it. The simulator then never runs ahead of the recording,
// so a loaded machine slows a lockstep run down instead of losing messages from its log (lcm-logger
// drops what its socket buffer cannot hold while it waits for a core).
//
//   detour-recorder --out FILE [--lcm-url URL] [--run-id N] [--exclude CHANNEL]... [--lockstep]
//
// The supervisor starts it instead of lcm-logger for lockstep runs (sim.lockstep: true).
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>
#include <set>
#include <string>

#include <detour/lockstep_ack_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/sim_status_t.hpp>

#include "components/bus.hpp"
#include "components/lcm_transport.hpp"
#include "components/lockstep.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

constexpr const char* kUsage =
    "usage: detour-recorder --out FILE [--lcm-url URL] [--run-id N] [--exclude CHANNEL]... [--lockstep]\n";

struct Args {
  std::string out, url = detour::kDefaultLcmUrl;
  int64_t run_id = 0;
  std::set<std::string> exclude;
  bool lockstep = false;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(k + " needs a value");
      return argv[++i];
    };
    if (k == "--out") a.out = value();
    else if (k == "--lcm-url") a.url = value();
    else if (k == "--run-id") a.run_id = std::stoll(value());
    else if (k == "--exclude") a.exclude.insert(value());
    else if (k == "--lockstep") a.lockstep = true;
    else if (k == "-h" || k == "--help") std::cout << kUsage, std::exit(0);
    else throw std::runtime_error("unknown argument '" + k + "'");
  }
  if (a.out.empty()) throw std::runtime_error("--out FILE is required");
  return a;
}

class Recorder {
 public:
  // lcm: the side bus the acknowledgements go on (detour::lockstep_url).
  Recorder(const Args& a, lcm::LCM& lcm, lcm::LogFile& log) : a_(a), lcm_(lcm), log_(log) {}

  void handleMessage(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (!a_.exclude.count(channel)) {
      lcm::LogEvent e{};
      e.eventnum = events_;
      e.timestamp = rb->recv_utime;
      e.channel = channel;
      e.datalen = static_cast<int32_t>(rb->data_size);
      e.data = rb->data;
      if (log_.writeEvent(&e) != 0) throw std::runtime_error("cannot write the log file '" + a_.out + "'");
      ++events_;
    }
    if (!a_.lockstep) return;
    // Everything that arrived before SIM_STATUS(T) is in the file: acknowledge T. The mission start
    // counts only with a clock, as for the other lockstep components.
    if (channel == detour::channel::kRunEvent) {
      detour::run_event_t ev{};
      if (ev.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && ev.run_id == a_.run_id &&
          ev.event == detour::run_event_t::EVENT_START_MISSION && clock_valid_)
        mission_started_ = true;
    } else if (channel == detour::channel::kSimStatus) {
      detour::sim_status_t st{};
      if (st.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0 || st.run_id != a_.run_id) return;
      clock_valid_ = true;
      detour::lockstep_ack_t ack{};
      ack.utime = st.utime;
      ack.run_id = a_.run_id;
      ack.component = "recorder";
      ack.progress = events_;
      ack.mission_started = mission_started_;
      lcm_.publish(detour::channel::kLockstep, &ack);
    }
  }

  int64_t events() const { return events_; }

 private:
  const Args& a_;
  lcm::LCM& lcm_;
  lcm::LogFile& log_;
  int64_t events_ = 0;
  bool clock_valid_ = false, mission_started_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    a = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "detour-recorder: error: " << e.what() << "\n" << kUsage;
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    // The same refusal as every component: multicast only inside a private network namespace.
    detour::require_isolated_for(a.url);
    lcm::LCM lcm(a.url);
    if (!lcm.good()) throw std::runtime_error("cannot start LCM on '" + a.url + "'");
    // LOCKSTEP has a bus of its own (detour::lockstep_url): record it too, and acknowledge on it.
    const std::unique_ptr<lcm::LCM> side = detour::open_lockstep_bus(a.url);
    lcm::LogFile log(a.out, "w");
    if (!log.good()) throw std::runtime_error("cannot open the log file '" + a.out + "'");
    Recorder rec(a, side ? *side : lcm, log);
    for (lcm::LCM* l : {&lcm, side.get()}) {
      if (l == nullptr) continue;
      lcm::Subscription* sub = l->subscribe(".*", &Recorder::handleMessage, &rec);
      // LCM queues 30 messages per subscription by default and drops what comes on top. Recorders
      // starved of CPU for seconds (load ~30 on 2 cores) lost a VEHICLE_STATE or a SAFE_PATH
      // (manifest: lost_by_recorder), most likely so, while resends and heartbeats kept arriving.
      if (sub == nullptr) throw std::runtime_error("cannot subscribe to every channel");
      sub->setQueueCapacity(100000);
    }
    while (!g_stop)
      if (detour::handle_pair(lcm, side.get(), 100) < 0 && !g_stop) throw std::runtime_error("LCM receive failed");
    // Stopping: write what is already queued, then close.
    while (detour::handle_pair(lcm, side.get(), 0) > 0) {
    }
    std::cerr << "detour-recorder: " << rec.events() << " events in " << a.out << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "detour-recorder: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
