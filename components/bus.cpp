// Typed publish/subscribe over LCM (see bus.hpp).
#include "bus.hpp"

#include <poll.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace detour {

bool in_isolated_network() {
  std::ifstream dev("/proc/net/dev");
  if (!dev) return false;
  std::string line;
  int interfaces = 0;
  bool only_lo = true;
  while (std::getline(dev, line)) {
    auto colon = line.find(':');
    if (colon == std::string::npos) continue;  // header lines
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    ++interfaces;
    if (name != "lo") only_lo = false;
  }
  return interfaces > 0 && only_lo;
}

Bus::Bus(const std::string& url, int64_t run_id) : url_(url), run_id_(run_id) {
  if (url.rfind("udpm://", 0) == 0 && !in_isolated_network())
    throw std::runtime_error("refusing to use multicast (" + url +
                             ") outside a private network namespace: run through tools/isolate");
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw std::runtime_error("cannot start LCM on '" + url + "'");
}

Bus::~Bus() = default;

void Bus::publish_bytes(const std::string& channel, const void* data, int size) {
  if (lcm_->publish(channel, data, static_cast<unsigned int>(size)) == 0) {
    ++stats_[channel].published;
    ++published_;
  }
}

void Bus::Handler::handleMessage(const lcm::ReceiveBuffer* rb, const std::string& ch) {
  bus->stats_[ch].bytes_in += rb->data_size;
  if (bus->should_drop(ch)) {
    ++bus->stats_[ch].dropped;
    return;
  }
  fn(rb, ch);
}

void Bus::add_raw(const std::string& channel, RawHandler fn) {
  // LCM channel names are regexes; quote the name so that only this exact channel matches.
  std::string quoted;
  for (char c : channel) {
    if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) quoted += '\\';
    quoted += c;
  }
  subscribe_raw(quoted, std::move(fn));
}

void Bus::subscribe_raw(const std::string& channel_regex, RawHandler handler) {
  auto h = std::make_unique<Handler>(Handler{std::move(handler), this});
  lcm::Subscription* sub = lcm_->subscribe(channel_regex, &Handler::handleMessage, h.get());
  if (sub == nullptr) throw std::runtime_error("cannot subscribe to '" + channel_regex + "'");
  // Queue more than LCM's default 30 so that bursts (e.g. a slow handler) are not lost.
  sub->setQueueCapacity(200);
  handlers_.push_back(std::move(h));
}

int Bus::handle(int timeout_ms) {
  int fd = lcm_->getFileno();
  pollfd p{fd, POLLIN, 0};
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

void Bus::set_drop_fraction(const std::string& channel, double fraction, uint32_t seed) {
  drop_fraction_[channel] = fraction;
  drop_rng_.seed(seed);
}

bool Bus::should_drop(const std::string& channel) {
  if (drop_fraction_.empty()) return false;
  auto it = drop_fraction_.find(channel);
  if (it == drop_fraction_.end() || it->second <= 0) return false;
  return std::uniform_real_distribution<double>(0, 1)(drop_rng_) < it->second;
}

}  // namespace detour
