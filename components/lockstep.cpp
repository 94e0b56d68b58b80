// Lockstep bookkeeping (see lockstep.hpp).
#include "components/lockstep.hpp"

#include <numeric>
#include <set>

#include <detour/channels.hpp>

namespace detour {

LockstepBarrier::LockstepBarrier(std::vector<std::string> components) : components_(std::move(components)) {
  for (const auto& c : components_) last_[c] = Ack{};
}

bool LockstepBarrier::on_ack(const std::string& component, int64_t utime, bool mission_started) {
  auto it = last_.find(component);
  if (it == last_.end()) return false;
  // A late duplicate of an older step must not undo a newer acknowledgement.
  if (utime >= it->second.utime) it->second = Ack{utime, mission_started};
  return true;
}

bool LockstepBarrier::acked(int64_t utime) const {
  return std::all_of(last_.begin(), last_.end(), [&](const auto& kv) { return kv.second.utime >= utime; });
}

bool LockstepBarrier::started(int64_t utime) const {
  return std::all_of(last_.begin(), last_.end(),
                     [&](const auto& kv) { return kv.second.utime >= utime && kv.second.mission_started; });
}

std::vector<std::string> LockstepBarrier::missing(int64_t utime) const {
  std::vector<std::string> out;
  for (const auto& c : components_)
    if (last_.at(c).utime < utime) out.push_back(c);
  return out;
}

std::vector<std::size_t> lockstep_order(const std::vector<std::string>& channels,
                                        const std::vector<std::string>& sim_channels) {
  std::vector<std::size_t> idx(channels.size());
  std::iota(idx.begin(), idx.end(), 0);
  auto from_sim = [&](std::size_t i) {
    return std::find(sim_channels.begin(), sim_channels.end(), channels[i]) != sim_channels.end();
  };
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    const bool sa = from_sim(a), sb = from_sim(b);
    if (sa != sb) return !sa;     // the others' answers first
    if (sa) return false;         // the simulator's outputs: arrival order
    return channels[a] < channels[b];
  });
  return idx;
}

bool lockstep_counted(const std::string& channel) {
  for (const char* c : {channel::kLockstep, channel::kSimStatus, channel::kRunEvent, channel::kSimCommand, channel::kHeartbeat})
    if (channel == c) return false;
  return true;
}

void LockstepDelivery::on_ack(const std::string& component, int64_t utime, const std::vector<std::string>& channels,
                              const std::vector<int64_t>& published) {
  if (component == self_ || channels.size() != published.size()) return;
  Counts& counts = peers_[component].by_step[utime];  // a repeated step: its latest counts
  counts.clear();
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (lockstep_counted(channels[i])) counts[channels[i]] = published[i];
}

LockstepDelivery::Check LockstepDelivery::check(int64_t prev_utime, int64_t utime,
                                                const std::map<std::string, int64_t>& arrived,
                                                const std::function<bool(const std::string&)>& reads) {
  Check c;
  std::map<std::string, int64_t> expected;
  std::set<std::string> restart;  // channels counted from here (a peer seen for the first time)
  for (auto& [name, p] : peers_) {
    const int64_t want = name == "sim" ? utime : prev_utime;
    auto& steps = p.by_step;
    // Its acknowledgement of `want`; of a later step when that one never came (a respawned peer).
    auto it = steps.upper_bound(want);
    if (it != steps.begin() && std::prev(it)->first == want) --it;
    if (it == steps.end()) {
      c.waiting_for.push_back(name);
      continue;
    }
    for (const auto& [ch, n] : it->second)
      if (reads(ch)) {
        expected[ch] += n;
        p.channels.insert(ch);
        if (!p.seen) restart.insert(ch);
      }
    // A channel it counted before and now leaves out: it has restarted and not published on it yet (a
    // respawned mapper before its first map). Its count is 0, so the fall below is seen; without this,
    // its next messages would be held back until the new count passed the old one.
    for (const auto& ch : p.channels) expected.try_emplace(ch, 0);
    p.seen = true;
    steps.erase(steps.begin(), it);  // older steps are done with
  }
  for (const auto& [ch, n] : expected) {
    auto a = arrived.find(ch);
    const int64_t got = a == arrived.end() ? 0 : a->second;
    auto last = expected_.find(ch);
    // A publisher first heard here (this process's start, or its own), or one that restarted (its
    // count fell): count from here.
    if (restart.count(ch) || (last != expected_.end() && n < last->second)) base_[ch] = n - got;
    const int64_t base = base_.count(ch) ? base_[ch] : 0;
    c.limits[ch] = n - base;
    if (got < n - base) c.gaps.push_back({ch, n - base, got});
  }
  for (const auto& [ch, n] : expected) expected_[ch] = n;  // a waiting peer's channels keep their last count
  return c;
}

void LockstepDelivery::give_up(const Check& c) {
  for (const auto& g : c.gaps) {
    base_[g.channel] += g.expected - g.arrived;
    lost_ += g.expected - g.arrived;
  }
}

}  // namespace detour
