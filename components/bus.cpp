// Typed publish/subscribe over a Transport (see bus.hpp).
#include "bus.hpp"

#include "components/lockstep.hpp"

#include <algorithm>
#include <iterator>
#include <regex>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace detour {

bool on_lockstep_bus(const std::string& channel) {
  for (const char* ch : kLockstepBusChannels)
    if (channel == ch) return true;
  return false;
}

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

Bus::Bus(std::unique_ptr<Transport> transport, int64_t run_id) : Bus(*transport, run_id) {
  owned_ = std::move(transport);
}

Bus::Bus(Transport& transport, int64_t run_id) : transport_(&transport), url_(transport.url()), run_id_(run_id) {}

Bus::~Bus() {
  for (int id : subscriptions_) transport_->unsubscribe(id);
}

void Bus::publish_bytes(const std::string& channel, const void* data, int size) {
  if (transport_->publish(channel, data, size)) {
    ++stats_[channel].published;
    ++published_;
  }
}

void Bus::Handler::on_message(const RawMessage& m, const std::string& ch) {
  const RawMessage* rb = &m;
  ChannelStats& st = bus->stats_[ch];
  // The transport hands a message to each matching handler in turn: count it once.
  auto first = bus->first_handler_.try_emplace(ch, this).first;
  if (first->second == this) ++st.arrived;
  st.bytes_in += rb->data_size;
  if (bus->should_drop(ch)) {
    ++bus->stats_[ch].dropped;
    if (bus->on_dropped_) bus->on_dropped_();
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
    bus->held_.push_back({this, ch, std::vector<uint8_t>(p, p + rb->data_size), rb->recv_utime, st.arrived});
    bus->held_new_ = true;
    return;
  }
  fn(rb, ch);
}

void Bus::defer(std::vector<std::string> immediate, std::vector<std::string> sim_channels) {
  deferring_ = true;
  immediate_ = std::move(immediate);
  sim_channels_ = std::move(sim_channels);
}

int Bus::flush_deferred(const std::map<std::string, int64_t>& limits) {
  std::vector<Held> held;
  held.swap(held_);  // a handler may publish, never receive: nothing is added meanwhile
  if (!limits.empty()) {  // what came beyond the limits waits for the next flush, in its order
    auto later = std::stable_partition(held.begin(), held.end(), [&](const Held& h) {
      auto l = limits.find(h.channel);
      return l == limits.end() || h.arrival <= l->second;
    });
    held_.assign(std::make_move_iterator(later), std::make_move_iterator(held.end()));
    held.erase(later, held.end());
  }
  std::vector<std::string> channels;
  channels.reserve(held.size());
  for (const auto& h : held) channels.push_back(h.channel);
  for (std::size_t i : lockstep_order(channels, sim_channels_)) {
    Held& h = held[i];
    RawMessage rb{h.data.data(), static_cast<uint32_t>(h.data.size()), h.recv_utime};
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
  auto h = std::make_unique<Handler>(Handler{std::move(handler), this, channel_regex});
  reads_.clear();
  Handler* raw = h.get();
  handlers_.push_back(std::move(h));
  subscriptions_.push_back(transport_->subscribe(channel_regex, [raw](const RawMessage& m, const std::string& ch) { raw->on_message(m, ch); }));
}

int Bus::handle(int timeout_ms) {
  int dispatched = release_delayed();
  dispatched += transport_->handle(dispatched > 0 ? 0 : next_delayed_ms(timeout_ms));
  dispatched += release_delayed();
  if (held_new_ && on_held_) {
    held_new_ = false;
    on_held_();
  }
  return dispatched;
}

void Bus::counted_published(std::vector<std::string>& channels, std::vector<int64_t>& published) const {
  channels.clear();
  published.clear();
  for (const auto& [ch, st] : stats_)
    if (st.published > 0 && lockstep_counted(ch)) {
      channels.push_back(ch);
      published.push_back(st.published);
    }
}

std::map<std::string, int64_t> Bus::arrived() const {
  std::map<std::string, int64_t> out;
  for (const auto& [ch, st] : stats_)
    if (st.arrived > 0) out[ch] = st.arrived;
  return out;
}

bool Bus::reads(const std::string& channel) {
  auto it = reads_.find(channel);
  if (it != reads_.end()) return it->second;
  bool r = false;
  for (const auto& h : handlers_) {
    try {  // LCM's syntax: a POSIX extended regex matched against the whole name
      r = r || std::regex_match(channel, std::regex(h->regex, std::regex::extended));
    } catch (const std::regex_error&) {
    }
  }
  return reads_[channel] = r;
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
    RawMessage rb{d.data.data(), static_cast<uint32_t>(d.data.size()), d.recv_utime};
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
