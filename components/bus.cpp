// Typed publish/subscribe over LCM (see bus.hpp).
#include "bus.hpp"

#include "components/lockstep.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <regex>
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

void require_isolated_for(const std::string& url) {
  if (url.rfind("udpm://", 0) == 0 && !in_isolated_network())
    throw std::runtime_error("refusing to use multicast (" + url +
                             ") outside a private network namespace: run through tools/isolate");
}

bool on_lockstep_bus(const std::string& channel) {
  return channel == channel::kLockstep || channel == channel::kSetpoint;
}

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

Bus::Bus(const std::string& url, int64_t run_id) : url_(url), run_id_(run_id) {
  require_isolated_for(url);
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw std::runtime_error("cannot start LCM on '" + url + "'");
  if (const std::string side = lockstep_url(url); !side.empty()) {
    side_ = std::make_unique<lcm::LCM>(side);
    if (!side_->good()) throw std::runtime_error("cannot start LCM on '" + side + "' (LOCKSTEP)");
  }
}

Bus::~Bus() = default;

void Bus::publish_bytes(const std::string& channel, const void* data, int size) {
  lcm::LCM& l = route_side_ && on_lockstep_bus(channel) ? *side_ : *lcm_;
  if (l.publish(channel, data, static_cast<unsigned int>(size)) == 0) {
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
  if (!bus->delay_s_.empty()) {
    auto it = bus->delay_s_.find(ch);
    if (it != bus->delay_s_.end() && it->second > 0) {
      const auto* p = static_cast<const uint8_t*>(rb->data);
      bus->delayed_.push_back({std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                     std::chrono::duration<double>(it->second)),
                               this, ch, std::vector<uint8_t>(p, p + rb->data_size), rb->recv_utime});
      ++bus->stats_[ch].delayed;
      return;
    }
  }
  if (bus->deferring_ && std::find(bus->immediate_.begin(), bus->immediate_.end(), ch) == bus->immediate_.end()) {
    const auto* p = static_cast<const uint8_t*>(rb->data);
    bus->held_.push_back({this, ch, std::vector<uint8_t>(p, p + rb->data_size), rb->recv_utime});
    return;
  }
  fn(rb, ch);
}

void Bus::defer(std::vector<std::string> immediate, std::vector<std::string> sim_channels) {
  deferring_ = true;
  immediate_ = std::move(immediate);
  sim_channels_ = std::move(sim_channels);
}

int Bus::flush_deferred() {
  std::vector<Held> held;
  held.swap(held_);  // a handler may publish, never receive: nothing is added meanwhile
  std::vector<std::string> channels;
  channels.reserve(held.size());
  for (const auto& h : held) channels.push_back(h.channel);
  for (std::size_t i : lockstep_order(channels, sim_channels_)) {
    Held& h = held[i];
    lcm::ReceiveBuffer rb{h.data.data(), static_cast<uint32_t>(h.data.size()), h.recv_utime};
    h.handler->fn(&rb, h.channel);
  }
  return static_cast<int>(held.size());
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
  bool lockstep = false;
  try {  // LCM's channel syntax: a POSIX extended regex matched against the whole name
    const std::regex re(channel_regex, std::regex::extended);
    for (const char* ch : {channel::kLockstep, channel::kSetpoint}) lockstep |= std::regex_match(ch, re);
  } catch (const std::regex_error&) {
    throw std::runtime_error("cannot subscribe to '" + channel_regex + "': not a channel regex");
  }
  for (lcm::LCM* l : {lcm_.get(), lockstep ? side_.get() : nullptr}) {
    if (l == nullptr) continue;
    lcm::Subscription* sub = l->subscribe(channel_regex, &Handler::handleMessage, h.get());
    if (sub == nullptr) throw std::runtime_error("cannot subscribe to '" + channel_regex + "'");
    // Queue more than LCM's default 30 so that bursts (e.g. a slow handler) are not lost.
    sub->setQueueCapacity(200);
    if (l == side_.get()) side_subscribed_ = true;
  }
  handlers_.push_back(std::move(h));
}

int Bus::handle(int timeout_ms) {
  int dispatched = release_delayed();
  const int n = handle_pair(*lcm_, side_subscribed_ ? side_.get() : nullptr, dispatched > 0 ? 0 : next_delayed_ms(timeout_ms));
  return dispatched + std::max(0, n) + release_delayed();
}

void Bus::set_delay(const std::string& channel, double delay_s) { delay_s_[channel] = delay_s; }

int Bus::next_delayed_ms(int cap_ms) const {
  if (delayed_.empty()) return cap_ms;
  auto first = std::min_element(delayed_.begin(), delayed_.end(), [](const Delayed& a, const Delayed& b) { return a.due < b.due; });
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(first->due - std::chrono::steady_clock::now()).count();
  return static_cast<int>(std::clamp<long long>(ms + 1, 0, cap_ms < 0 ? 1 << 30 : cap_ms));
}

int Bus::release_delayed() {
  int n = 0;
  const auto now = std::chrono::steady_clock::now();
  // Arrival order; with per-channel delays a later message may be due first, so scan them all.
  for (auto it = delayed_.begin(); it != delayed_.end();) {
    if (it->due > now) {
      ++it;
      continue;
    }
    Delayed d = std::move(*it);
    it = delayed_.erase(it);
    lcm::ReceiveBuffer rb{d.data.data(), static_cast<uint32_t>(d.data.size()), d.recv_utime};
    d.handler->fn(&rb, d.channel);
    ++n;
  }
  return n;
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
