// The LCM transport (see lcm_transport.hpp), and the Bus on it.
#include "components/lcm_transport.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <regex>
#include <stdexcept>

#include "components/bus.hpp"

namespace detour {

std::string lockstep_url(const std::string& url) {
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return "";
  const std::size_t q = url.find('?', scheme.size());
  const std::string address = url.substr(scheme.size(), q == std::string::npos ? std::string::npos : q - scheme.size());
  const std::string options = q == std::string::npos ? "" : url.substr(q);
  const std::size_t colon = address.rfind(':');
  const std::string host = address.empty() ? "239.255.76.67" : address.substr(0, colon);
  int port = 7667;  // LCM's default
  if (colon != std::string::npos) {
    try {
      std::size_t used = 0;
      port = std::stoi(address.substr(colon + 1), &used);
      if (used != address.size() - colon - 1) return "";
    } catch (const std::exception&) {
      return "";  // LCM itself rejects the URL
    }
  }
  if (port < 1 || port >= 65535) return "";
  return scheme + host + ":" + std::to_string(port + 1) + options;
}

std::unique_ptr<lcm::LCM> open_lockstep_bus(const std::string& url) {
  const std::string side = lockstep_url(url);
  if (side.empty()) return nullptr;
  auto l = std::make_unique<lcm::LCM>(side);
  if (!l->good()) throw std::runtime_error("cannot start LCM on '" + side + "' (LOCKSTEP, SETPOINT)");
  return l;
}

namespace {

// Handles what is waiting on one instance without blocking; returns the number handled or -1.
int drain(lcm::LCM& l, pollfd& p) {
  int n = 0;
  for (;;) {
    p.revents = 0;
    const int r = ::poll(&p, 1, 0);
    if (r < 0) return errno == EINTR ? n : -1;
    if (r == 0 || !(p.revents & POLLIN)) return n;
    if (l.handle() != 0) return -1;
    ++n;
  }
}

}  // namespace

int handle_pair(lcm::LCM& main, lcm::LCM* side, int timeout_ms) {
  pollfd p[2] = {{main.getFileno(), POLLIN, 0}, {side ? side->getFileno() : -1, POLLIN, 0}};
  const int r = ::poll(p, side ? 2 : 1, timeout_ms);
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  int total = 0;
  for (;;) {  // side first, then main, until both are empty
    const int a = side ? drain(*side, p[1]) : 0;
    const int b = drain(main, p[0]);
    if (a < 0 || b < 0) return -1;
    total += a + b;
    if (a + b == 0) return total;
  }
}

LcmTransport::LcmTransport(const std::string& url) : url_(url) {
  require_isolated_for(url);
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw std::runtime_error("cannot start LCM on '" + url + "'");
  side_ = open_lockstep_bus(url);
}

LcmTransport::~LcmTransport() = default;

bool LcmTransport::publish(const std::string& channel, const void* data, int size) {
  lcm::LCM& l = route_side_ && on_lockstep_bus(channel) ? *side_ : *lcm_;
  return l.publish(channel, data, static_cast<unsigned int>(size)) == 0;
}

void LcmTransport::Sub::handleMessage(const lcm::ReceiveBuffer* rb, const std::string& ch) {
  fn(RawMessage{rb->data, rb->data_size, rb->recv_utime}, ch);
}

int LcmTransport::subscribe(const std::string& channel_regex, Handler handler) {
  auto s = std::make_unique<Sub>(Sub{std::move(handler)});
  s->sub = lcm_->subscribe(channel_regex, &Sub::handleMessage, s.get());
  if (s->sub == nullptr) throw std::runtime_error("cannot subscribe to '" + channel_regex + "'");
  s->sub->setQueueCapacity(200);
  bool side = false;
  try {  // LCM's channel syntax: a POSIX extended regex matched against the whole name
    const std::regex re(channel_regex, std::regex::extended);
    for (const char* ch : kLockstepBusChannels) side |= side_ && std::regex_match(ch, re);
  } catch (const std::regex_error&) {
    throw std::runtime_error("cannot subscribe to '" + channel_regex + "': not a channel regex");
  }
  if (side) {
    s->side_sub = side_->subscribe(channel_regex, &Sub::handleMessage, s.get());
    if (s->side_sub == nullptr) throw std::runtime_error("cannot subscribe to '" + channel_regex + "'");
    s->side_sub->setQueueCapacity(200);
    side_subscribed_ = true;
  }
  subs_.push_back(std::move(s));
  return static_cast<int>(subs_.size()) - 1;
}

void LcmTransport::unsubscribe(int id) {
  if (id < 0 || id >= static_cast<int>(subs_.size())) return;
  Sub& s = *subs_[static_cast<std::size_t>(id)];
  if (s.sub != nullptr) lcm_->unsubscribe(s.sub);
  if (s.side_sub != nullptr) side_->unsubscribe(s.side_sub);
  s.sub = s.side_sub = nullptr;
}

int LcmTransport::handle(int timeout_ms) {
  return std::max(0, handle_pair(*lcm_, side_subscribed_ ? side_.get() : nullptr, timeout_ms));
}

// Here rather than in bus.cpp, so that a Bus on another transport needs no LCM.
Bus::Bus(const std::string& url, int64_t run_id) : Bus(std::make_unique<LcmTransport>(url), run_id) {}

std::unique_ptr<Transport> open_lcm_transport(const std::string& url) { return std::make_unique<LcmTransport>(url); }

}  // namespace detour
