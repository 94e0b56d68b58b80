// Lockstep bookkeeping (see lockstep.hpp).
#include "components/lockstep.hpp"

#include <algorithm>
#include <numeric>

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

}  // namespace detour
