// The recorder (recorder.hpp).
#include "components/recorder.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cstdlib>
#include <iostream>
#include <stdexcept>

#include <detour/lockstep_ack_t.hpp>
#include <detour/run_event_t.hpp>
#include <detour/sim_status_t.hpp>

#include "components/bus.hpp"
#include "components/lcm_transport.hpp"
#include "lcmtypes/record_stream.hpp"

namespace detour {

const char* const kRecorderUsage =
    "usage: detour-recorder --out FILE [--lcm-url URL] [--run-id N] [--exclude CHANNEL]... [--lockstep]\n";

RecorderArgs parse_recorder_args(int argc, char** argv) {
  RecorderArgs a;
  a.url = kDefaultLcmUrl;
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
    else if (k == "-h" || k == "--help") std::cout << kRecorderUsage, std::exit(0);
    else throw std::runtime_error("unknown argument '" + k + "'");
  }
  if (a.out.empty()) throw std::runtime_error("--out FILE is required");
  return a;
}

Recorder::Recorder(RecorderArgs args) : a_(std::move(args)) {
  // The same refusal as every component: multicast only inside a private network namespace.
  require_isolated_for(a_.url);
  lcm_ = std::make_unique<lcm::LCM>(a_.url);
  if (!lcm_->good()) throw std::runtime_error("cannot start LCM on '" + a_.url + "'");
  // LOCKSTEP has a bus of its own (lockstep_url): record it too, and acknowledge on it.
  side_ = open_lockstep_bus(a_.url);
  try {
    log_ = std::make_unique<record::LogWriter>(a_.out);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("cannot open the log file '" + a_.out + "'");
  }
  for (lcm::LCM* l : {lcm_.get(), side_.get()}) {
    if (l == nullptr) continue;
    lcm::Subscription* sub = l->subscribe(".*", &Recorder::handleMessage, this);
    // LCM queues 30 messages per subscription by default and drops what comes on top. Recorders
    // starved of CPU for seconds (load ~30 on 2 cores) lost a VEHICLE_STATE or a SAFE_PATH
    // (manifest: lost_by_recorder), most likely so, while resends and heartbeats kept arriving.
    if (sub == nullptr) throw std::runtime_error("cannot subscribe to every channel");
    sub->setQueueCapacity(100000);
  }
}

Recorder::~Recorder() = default;

void Recorder::run(const volatile std::sig_atomic_t& stop) {
  while (!stop)
    if (handle_pair(*lcm_, side_.get(), 100) < 0 && !stop) throw std::runtime_error("LCM receive failed");
  // Stopping: write what is already queued, then close.
  while (handle_pair(*lcm_, side_.get(), 0) > 0) {
  }
  log_->flush();
}

void Recorder::handleMessage(const lcm::ReceiveBuffer* rb, const std::string& channel) {
  ++arrived_[channel];
  if (!a_.exclude.count(channel)) {
    try {
      log_->write(channel, rb->recv_utime, rb->data, rb->data_size);
    } catch (const std::runtime_error&) {
      throw std::runtime_error("cannot write the log file '" + a_.out + "'");
    }
    ++events_;
  }
  if (!a_.lockstep) return;
  // Everything that arrived before SIM_STATUS(T), and everything the acknowledgements of the step
  // before count, is in the file: acknowledge T. The mission start counts only with a clock, as
  // for the other lockstep components.
  if (channel == channel::kRunEvent) {
    run_event_t ev{};
    if (ev.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && ev.run_id == a_.run_id &&
        ev.event == run_event_t::EVENT_START_MISSION && clock_valid_)
      mission_started_ = true;
  } else if (channel == channel::kLockstep) {
    lockstep_ack_t ack{};
    if (ack.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && ack.run_id == a_.run_id)
      delivery_.on_ack(ack.component, ack.utime, ack.published_channels, ack.published);
  } else if (channel == channel::kSimStatus) {
    sim_status_t st{};
    if (st.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0 || st.run_id != a_.run_id) return;
    clock_valid_ = true;
    if (st.utime < last_step_ || st.utime == pending_) {
      // an old step, or the resend of the pending one
    } else if (st.paused || st.utime == last_step_) {
      pending_ = -1;
      publish_ack(st.utime);
    } else {
      pending_prev_ = last_step_;
      pending_ = st.utime;
      pending_since_ = std::chrono::steady_clock::now();
    }
    last_step_ = std::max(last_step_, st.utime);
  }
  if (pending_ >= 0) try_ack();
}

void Recorder::try_ack() {
  constexpr double kLostAfterS = 2.0;  // as the components' (Component::try_step)
  const auto check = delivery_.check(pending_prev_, pending_, arrived_,
                                     [this](const std::string& ch) { return !a_.exclude.count(ch); });
  if (!check.complete()) {
    if (std::chrono::steady_clock::now() - pending_since_ < std::chrono::duration<double>(kLostAfterS)) return;
    std::cerr << "recorder: lockstep: step t = " << pending_ * 1e-6 << " s acknowledged without";
    for (const auto& g : check.gaps) std::cerr << " " << g.expected - g.arrived << " lost " << g.channel << ";";
    for (const auto& w : check.waiting_for) std::cerr << " the acknowledgement of " << w << ";";
    std::cerr << " after waiting " << kLostAfterS << " s" << std::endl;
    delivery_.give_up(check);
  }
  const int64_t utime = pending_;
  pending_ = -1;
  publish_ack(utime);
}

void Recorder::publish_ack(int64_t utime) {
  lockstep_ack_t ack{};
  ack.utime = utime;
  ack.run_id = a_.run_id;
  ack.component = "recorder";
  ack.progress = events_;
  ack.mission_started = mission_started_;
  (side_ ? *side_ : *lcm_).publish(channel::kLockstep, &ack);
}

}  // namespace detour
