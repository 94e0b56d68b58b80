// The transport the processes use: LCM (UDP multicast on a private network namespace, or memq://).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>
#include <vector>

#include "components/transport.hpp"

namespace detour {

// The side bus of on_lockstep_bus (bus.hpp): the next udpm port, with the same options; "" when
// the URL has no port to shift (memq://: everything stays on one bus).
std::string lockstep_url(const std::string& url);
// LCM on lockstep_url(url); null when there is none. Throws std::runtime_error when LCM cannot start.
std::unique_ptr<lcm::LCM> open_lockstep_bus(const std::string& url);

// Waits up to timeout_ms for traffic on either LCM instance (side may be null), then handles all
// that has arrived: the side bus first, then the main bus, so that what a component published
// before its acknowledgement is handled in the same call. Returns the number handled, -1 on error.
int handle_pair(lcm::LCM& main, lcm::LCM* side, int timeout_ms);

// Throws std::runtime_error when LCM cannot start (a bad URL, or multicast outside a private
// network namespace: see require_isolated_for in bus.hpp).
class LcmTransport final : public Transport {
 public:
  explicit LcmTransport(const std::string& url);
  ~LcmTransport() override;

  bool publish(const std::string& channel, const void* data, int size) override;
  // Each subscription queues up to 200 messages (LCM's default is 30), so that a burst behind a
  // slow handler is not lost.
  int subscribe(const std::string& channel_regex, Handler handler) override;
  void unsubscribe(int id) override;
  int handle(int timeout_ms) override;
  std::string url() const override { return url_; }
  void use_lockstep_bus() override { route_side_ = side_ != nullptr; }

 private:
  struct Sub {
    Handler fn;
    lcm::Subscription* sub = nullptr;
    lcm::Subscription* side_sub = nullptr;  // the same regex on the side bus
    void handleMessage(const lcm::ReceiveBuffer* rb, const std::string& ch);
  };
  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<lcm::LCM> side_;  // lockstep_url; null on one-bus providers
  bool side_subscribed_ = false, route_side_ = false;
  std::vector<std::unique_ptr<Sub>> subs_;
};

// A TransportFactory (components/transport.hpp): an LcmTransport on URL.
std::unique_ptr<Transport> open_lcm_transport(const std::string& url);

}  // namespace detour
