// The transport the processes use: LCM (UDP multicast on a private network namespace, or memq://).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>
#include <vector>

#include "components/transport.hpp"

namespace detour {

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

 private:
  struct Sub {
    Handler fn;
    lcm::Subscription* sub = nullptr;
    void handleMessage(const lcm::ReceiveBuffer* rb, const std::string& ch);
  };
  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<std::unique_ptr<Sub>> subs_;
};

}  // namespace detour
