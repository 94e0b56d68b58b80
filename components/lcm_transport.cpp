// The LCM transport (see lcm_transport.hpp), and the Bus on it.
#include "components/lcm_transport.hpp"

#include <poll.h>

#include <stdexcept>

#include "components/bus.hpp"

namespace detour {

LcmTransport::LcmTransport(const std::string& url) : url_(url) {
  require_isolated_for(url);
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw std::runtime_error("cannot start LCM on '" + url + "'");
}

LcmTransport::~LcmTransport() = default;

bool LcmTransport::publish(const std::string& channel, const void* data, int size) {
  return lcm_->publish(channel, data, static_cast<unsigned int>(size)) == 0;
}

void LcmTransport::Sub::handleMessage(const lcm::ReceiveBuffer* rb, const std::string& ch) {
  fn(RawMessage{rb->data, rb->data_size, rb->recv_utime}, ch);
}

int LcmTransport::subscribe(const std::string& channel_regex, Handler handler) {
  auto s = std::make_unique<Sub>(Sub{std::move(handler)});
  s->sub = lcm_->subscribe(channel_regex, &Sub::handleMessage, s.get());
  if (s->sub == nullptr) throw std::runtime_error("cannot subscribe to '" + channel_regex + "'");
  s->sub->setQueueCapacity(200);
  subs_.push_back(std::move(s));
  return static_cast<int>(subs_.size()) - 1;
}

void LcmTransport::unsubscribe(int id) {
  if (id < 0 || id >= static_cast<int>(subs_.size())) return;
  Sub& s = *subs_[static_cast<std::size_t>(id)];
  if (s.sub != nullptr) lcm_->unsubscribe(s.sub);
  s.sub = nullptr;
}

int LcmTransport::handle(int timeout_ms) {
  pollfd p{lcm_->getFileno(), POLLIN, 0};
  int dispatched = 0;
  int r = ::poll(&p, 1, timeout_ms);
  while (r > 0 && (p.revents & POLLIN)) {
    if (lcm_->handle() != 0) break;
    ++dispatched;
    p.revents = 0;
    r = ::poll(&p, 1, 0);
  }
  return dispatched;
}

// Here rather than in bus.cpp, so that a Bus on another transport needs no LCM.
Bus::Bus(const std::string& url, int64_t run_id) : Bus(std::make_unique<LcmTransport>(url), run_id) {}

}  // namespace detour
