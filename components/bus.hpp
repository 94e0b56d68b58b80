// Typed publish/subscribe over a Transport (transport.hpp: LCM for the processes, in-memory for
// tests). Decodes by itself, so a wrong fingerprint, truncated bytes or a message from another run
// are counted per channel and dropped, never a crash; injects the message faults (drop, delay) and
// holds messages for lockstep, the same on every transport.
#pragma once

#include <detour/registry.hpp>

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "components/transport.hpp"
#include "lcmtypes/record_stream.hpp"

namespace detour {

// The default bus: multicast that never leaves the host (ttl=0), with a socket buffer large enough
// for the biggest message (a 848x480 depth frame is ~800 KB).
constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

// In lockstep (sim.lockstep) the channels that only the pacer (detour-sim, or the replay player)
// reads live, LOCKSTEP (four acknowledgements per simulator step) and SETPOINT, travel on a side bus
// of their own (LcmTransport: the next udpm port): multicast hands every datagram to every socket of
// its group, so on the main bus each acknowledgement woke every process. Both channels share the
// side bus because LCM reads each bus in a thread of its own: with the setpoint on the main bus, the
// simulator could see a component's acknowledgement before the setpoint sent ahead of it.
inline constexpr const char* kLockstepBusChannels[] = {channel::kLockstep, channel::kSetpoint};
bool on_lockstep_bus(const std::string& channel);

struct ChannelStats {
  int64_t received = 0;       // handed to a handler
  int64_t decode_errors = 0;  // wrong fingerprint, truncated or trailing bytes
  int64_t foreign_run = 0;    // decoded fine, but carried another run's id
  int64_t dropped = 0;        // dropped on purpose (fault injection)
  int64_t delayed = 0;        // held back on purpose (fault injection), then handed over
  int64_t published = 0;
  int64_t bytes_in = 0;
  int64_t arrived = 0;        // came from the transport (once per message, however many handlers)
};

struct ReceiveInfo {
  const std::string& channel;
  int64_t recv_utime;  // wall clock [us] when the transport received it
  int size;            // bytes
};

// decode_message (a checked decode of exactly one message): lcmtypes/record_stream.hpp.

namespace bus_detail {
template <class F>
struct first_arg : first_arg<decltype(&F::operator())> {};
template <class C, class R, class A, class... As>
struct first_arg<R (C::*)(A, As...) const> {
  using type = A;
};
}  // namespace bus_detail

class Bus {
 public:
  // On LCM at url (defined in lcm_transport.cpp: link detour_runtime). Throws std::runtime_error
  // when LCM cannot start (e.g. a bad URL).
  explicit Bus(const std::string& url = kDefaultLcmUrl, int64_t run_id = 0);
  // On a transport the bus owns, or on one it shares with other buses (it must outlive the bus;
  // the bus's subscriptions end with it).
  explicit Bus(std::unique_ptr<Transport> transport, int64_t run_id = 0);
  explicit Bus(Transport& transport, int64_t run_id = 0);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Publishes msg on channel; stamps msg.run_id with this bus's run id when it has one.
  template <class Msg>
  void publish(const std::string& channel, Msg& msg) {
    if (run_id_ != 0) msg.run_id = run_id_;
    int size = msg.getEncodedSize();
    buffer_.resize(static_cast<std::size_t>(size));
    msg.encode(buffer_.data(), 0, size);
    publish_bytes(channel, buffer_.data(), size);
  }
  void publish_bytes(const std::string& channel, const void* data, int size);

  // Calls handler for every well-formed message of type Msg on channel (exact name).
  template <class Msg>
  void subscribe(const std::string& channel, std::function<void(const Msg&, const ReceiveInfo&)> handler) {
    add_raw(channel, [this, handler = std::move(handler)](const RawMessage* rb, const std::string& ch) {
      ChannelStats& st = stats_[ch];
      Msg msg;
      if (!decode_message(rb->data, static_cast<int>(rb->data_size), msg)) {
        ++st.decode_errors;
        ++decode_errors_;
        return;
      }
      if (run_id_ != 0 && msg.run_id != run_id_) {
        ++st.foreign_run;
        ++foreign_run_;
        return;
      }
      ++st.received;
      ++received_;
      handler(msg, ReceiveInfo{ch, rb->recv_utime, static_cast<int>(rb->data_size)});
    });
  }
  template <class Msg>
  void subscribe(const std::string& channel, std::function<void(const Msg&)> handler) {
    subscribe<Msg>(channel, std::function<void(const Msg&, const ReceiveInfo&)>(
                                [h = std::move(handler)](const Msg& m, const ReceiveInfo&) { h(m); }));
  }

  // Raw bytes of every message on channels matching the regex (LCM syntax, e.g. ".*").
  using RawHandler = std::function<void(const RawMessage*, const std::string&)>;
  void subscribe_raw(const std::string& channel_regex, RawHandler handler);
  // A handler written against lcm::ReceiveBuffer (the same three fields) until its callers move to
  // RawMessage: the buffer type is the handler's own, so this header needs no LCM.
  template <class F>
    requires(!std::is_convertible_v<F, RawHandler>)
  void subscribe_raw(const std::string& channel_regex, F handler) {
    using Buffer = std::remove_cv_t<std::remove_pointer_t<typename bus_detail::first_arg<F>::type>>;
    subscribe_raw(channel_regex, RawHandler([h = std::move(handler)](const RawMessage* m, const std::string& ch) {
      Buffer b{const_cast<void*>(m->data), m->data_size, m->recv_utime};
      h(&b, ch);
    }));
  }

  // Waits up to timeout_ms for traffic, then dispatches everything that has arrived.
  // Returns the number of messages dispatched (0 on timeout).
  int handle(int timeout_ms);

  // Fault injection for tests: drop this fraction of the messages received on channel.
  void set_drop_fraction(const std::string& channel, double fraction, uint32_t seed = 1);
  // Fault injection for tests: hand the messages of channel to their handlers delay_s (wall) late,
  // in arrival order; 0 turns it off (messages already held back are still delivered).
  void set_delay(const std::string& channel, double delay_s);

  // Lockstep: publish the lockstep-bus channels (on_lockstep_bus) on the transport's side bus from
  // now on (a transport without one keeps them with the rest).
  void use_lockstep_bus() { transport_->use_lockstep_bus(); }

  // Lockstep (sim.lockstep): from now on, messages of every channel but `immediate` are held until
  // flush_deferred(), which hands them to their handlers in lockstep_order() (`sim_channels` last,
  // in arrival order; see components/lockstep.hpp). Returns how many were handed over.
  void defer(std::vector<std::string> immediate, std::vector<std::string> sim_channels);
  // `limits`: per channel, hand over only the messages up to this arrival count (ChannelStats::
  // arrived); those beyond stay held for the next flush.
  int flush_deferred(const std::map<std::string, int64_t>& limits = {});
  // Called after each handle() that held a message back (lockstep: a step may now be complete).
  void on_held(std::function<void()> fn) { on_held_ = std::move(fn); }
  // Called for each message a drop fault discards: the component handled that input (by
  // discarding it), so its progress counter counts it (else the supervisor, seeing inputs arrive
  // and progress stand still, takes a component whose few inputs were all dropped for stuck).
  void on_dropped(std::function<void()> fn) { on_dropped_ = std::move(fn); }
  // Lockstep acknowledgements (lockstep_ack_t.published): what this bus published so far on each
  // counted channel (lockstep_counted), and what arrived on each channel.
  void counted_published(std::vector<std::string>& channels, std::vector<int64_t>& published) const;
  std::map<std::string, int64_t> arrived() const;
  // This bus has a handler for channel (an exact name, or a regex subscription that matches it).
  bool reads(const std::string& channel);

  int64_t run_id() const { return run_id_; }
  const std::string& url() const { return url_; }
  const std::map<std::string, ChannelStats>& stats() const { return stats_; }
  int64_t received() const { return received_; }
  int64_t published() const { return published_; }
  int64_t decode_errors() const { return decode_errors_; }
  int64_t foreign_run() const { return foreign_run_; }
  Transport& transport() { return *transport_; }

 private:
  struct Handler {
    RawHandler fn;
    Bus* bus;
    std::string regex;  // LCM's channel syntax
    void on_message(const RawMessage& m, const std::string& ch);
  };
  struct Delayed {
    std::chrono::steady_clock::time_point due;
    Handler* handler;
    std::string channel;
    std::vector<uint8_t> data;
    int64_t recv_utime;
  };
  struct Held {
    Handler* handler;
    std::string channel;
    std::vector<uint8_t> data;
    int64_t recv_utime;
    int64_t arrival;  // ChannelStats::arrived when it came
  };
  void add_raw(const std::string& channel, RawHandler fn);
  bool should_drop(const std::string& channel);
  int release_delayed();  // hands over the held-back messages that are due; returns how many
  int next_delayed_ms(int cap_ms) const;

  std::unique_ptr<Transport> owned_;
  Transport* transport_;
  std::string url_;
  int64_t run_id_;
  std::vector<std::unique_ptr<Handler>> handlers_;
  std::vector<int> subscriptions_;  // the transport's ids, ended by ~Bus
  std::map<std::string, ChannelStats> stats_;
  std::map<std::string, double> drop_fraction_;
  std::map<std::string, double> delay_s_;
  std::deque<Delayed> delayed_;
  bool deferring_ = false;
  std::vector<std::string> immediate_, sim_channels_;
  std::vector<Held> held_;
  bool held_new_ = false;
  std::function<void()> on_held_;
  std::function<void()> on_dropped_;
  std::map<std::string, const Handler*> first_handler_;  // per channel: the one that counts arrivals
  std::map<std::string, bool> reads_;                    // reads(), cached
  std::mt19937 drop_rng_{1};
  std::vector<uint8_t> buffer_;
  int64_t received_ = 0, published_ = 0, decode_errors_ = 0, foreign_run_ = 0;
};

// True when this process runs in a network namespace whose only interface is loopback
// (tools/isolate makes one). Multicast is refused outside such a namespace.
bool in_isolated_network();
// Throws unless `url` is safe here: a udpm:// URL only inside a private network namespace.
void require_isolated_for(const std::string& url);

}  // namespace detour
