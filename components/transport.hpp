// The transport under the bus, as Drake's DrakeLcmInterface: publish bytes on a channel, subscribe a
// handler to channels, handle what has arrived within a timeout. LcmTransport (components/
// lcm_transport.hpp) is the one the processes use; MemoryTransport is the in-process one for tests.
// Decoding, run ids and the message faults the runtime injects sit above this, in Bus (bus.hpp),
// so they behave the same on either transport.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

namespace detour {

// One received message: the bytes (valid during the handler call) and when it arrived.
struct RawMessage {
  const void* data;
  uint32_t data_size;  // bytes
  int64_t recv_utime;  // wall clock [us] when the transport received it
};

class Transport {
 public:
  using Handler = std::function<void(const RawMessage&, const std::string& channel)>;
  virtual ~Transport() = default;

  // Sends size bytes on channel; false when the transport refused them.
  virtual bool publish(const std::string& channel, const void* data, int size) = 0;
  // Calls handler for every message on the channels the regex matches as a whole (LCM syntax:
  // ".*" is every channel, a plain name is that channel). Returns the subscription's id.
  virtual int subscribe(const std::string& channel_regex, Handler handler) = 0;
  virtual void unsubscribe(int id) = 0;
  // Waits up to timeout_ms for traffic, then dispatches everything that has arrived; returns the
  // number of messages dispatched (0 on timeout).
  virtual int handle(int timeout_ms) = 0;
  virtual std::string url() const = 0;
  // Lockstep: from now on publish the channels of on_lockstep_bus (bus.hpp) on a side bus, if the
  // transport has one; subscriptions to them listen there either way.
  virtual void use_lockstep_bus() {}
};

// Opens a transport on a bus URL (throws std::runtime_error when it cannot): how a library that runs a
// bus of its own (the supervisor's run, the replay player) gets one without depending on LCM; the
// program's main passes LcmTransport's (components/lcm_transport.hpp: open_lcm_transport).
using TransportFactory = std::function<std::unique_ptr<Transport>(const std::string& url)>;

// In-process transport: every subscriber of the one instance hears every publish, the publisher's
// own handlers included (as on LCM's multicast). Queued (the default): publish() only enqueues and
// handle() delivers in publish order, so handlers never run inside publish(). Synchronous: publish()
// calls the handlers at once. publish() may come from any thread (it wakes a waiting handle());
// subscribe() and handle() belong to one thread.
class MemoryTransport final : public Transport {
 public:
  enum class Delivery { kQueued, kSynchronous };
  explicit MemoryTransport(Delivery delivery = Delivery::kQueued) : delivery_(delivery) {}

  bool publish(const std::string& channel, const void* data, int size) override;
  int subscribe(const std::string& channel_regex, Handler handler) override;
  void unsubscribe(int id) override;
  // Queued: delivers the messages queued when it starts (those published meanwhile wait for the
  // next call, so two handlers that answer each other cannot keep it busy forever).
  int handle(int timeout_ms) override;
  std::string url() const override { return "memory://"; }

  std::size_t pending() const;  // queued, not yet delivered
  int64_t published() const;

 private:
  struct Subscription {
    std::string regex_text;
    std::regex regex;
    Handler handler;  // empty once unsubscribed
  };
  struct Queued {
    std::string channel;
    std::vector<uint8_t> data;
    int64_t recv_utime;
  };
  void deliver(const Queued& m);

  Delivery delivery_;
  std::vector<Subscription> subs_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Queued> queue_;
  int64_t published_ = 0;
};

}  // namespace detour
