// Replay through components: channel ownership, the fingerprint check and the replay diff.
#include "supervisor/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <detour/registry.hpp>

#include "supervisor/inspect.hpp"

namespace detour::supervisor {
namespace {

// Who publishes what (components/*_main.cpp); the simulator and the supervisor are never re-run.
const std::map<std::string, std::vector<std::string>>& outputs() {
  static const std::map<std::string, std::vector<std::string>> o{
      {"mapper", {channel::kLocalMap, channel::kProjectedMap}},
      {"planner", {channel::kSafePath, channel::kMapRequest}},
      {"master", {channel::kSetpoint, channel::kPlanRequest, channel::kCameraTrigger, channel::kMasterStatus, channel::kMission}},
  };
  return o;
}

std::string hex(int64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(v));
  return b;
}

struct Event {
  int64_t utime;  // sim time of the message (its first field after the fingerprint)
  std::vector<uint8_t> data;
};

int64_t utime_of(const std::vector<uint8_t>& d) {
  if (d.size() < 16) return 0;
  uint64_t v = 0;
  for (int i = 8; i < 16; ++i) v = (v << 8) | d[i];
  return static_cast<int64_t>(v);
}

std::map<std::string, std::vector<Event>> load(const std::string& path, const std::vector<std::string>& channels) {
  std::map<std::string, std::vector<Event>> out;
  for (const auto& c : channels) out[c];
  inspect::read_log(path, [&](const inspect::LogEvent& ev) {
    auto it = out.find(ev.channel);
    if (it != out.end()) {
      std::vector<uint8_t> d(ev.data, ev.data + ev.size);
      it->second.push_back({utime_of(d), std::move(d)});
    }
    return true;
  });
  return out;
}

template <class M>
std::optional<M> decode(const std::vector<uint8_t>& d) {
  M m;
  if (m.decode(d.data(), 0, static_cast<int>(d.size())) < 0) return std::nullopt;
  return m;
}

// Compares one pair; true when they differ. Fills the channel's cell and point figures.
bool differ(const std::string& ch, const Event& a, const Event& b, ChannelDiff& cd) {
  if (ch == channel::kLocalMap || ch == channel::kProjectedMap) {
    auto ga = decode<occupancy_grid_t>(a.data), gb = decode<occupancy_grid_t>(b.data);
    if (!ga || !gb) return a.data != b.data;
    const bool same_geometry = ga->width == gb->width && ga->height == gb->height && ga->origin_x == gb->origin_x &&
                               ga->origin_y == gb->origin_y && ga->resolution == gb->resolution;
    const int64_t n = std::max<int64_t>(ga->values.size(), gb->values.size());
    cd.cells += n;
    int64_t d = 0;
    if (!same_geometry) {
      d = n;
    } else {
      for (std::size_t i = 0; i < ga->values.size(); ++i) d += ga->values[i] != gb->values[i];
    }
    cd.cells_differing += d;
    if (d > 0 || !same_geometry || ga->source_utime != gb->source_utime || ga->d_corner != gb->d_corner ||
        ga->target[0] != gb->target[0] || ga->target[1] != gb->target[1])
      return true;
    cd.stamp_only += ga->utime != gb->utime;
    return false;
  }
  if (ch == channel::kSafePath) {  // planning_time_us is wall clock: compare the geometry
    auto pa = decode<path_t>(a.data), pb = decode<path_t>(b.data);
    if (!pa || !pb) return a.data != b.data;
    if (pa->points.size() != pb->points.size()) {
      cd.max_point_distance_m = std::numeric_limits<double>::infinity();
      return true;
    }
    double worst = 0;
    for (std::size_t i = 0; i < pa->points.size(); ++i)
      worst = std::max(worst, std::hypot(pa->points[i][0] - pb->points[i][0], pa->points[i][1] - pb->points[i][1],
                                         pa->points[i][2] - pb->points[i][2]));
    cd.max_point_distance_m = std::max(cd.max_point_distance_m, worst);
    if (worst > 0 || pa->status != pb->status || pa->map_utime != pb->map_utime) return true;
    cd.stamp_only += pa->utime != pb->utime;
    return false;
  }
  return a.data != b.data;
}

std::vector<ModeChange> mode_changes(const std::vector<Event>& status) {
  std::vector<ModeChange> out;
  for (const auto& e : status) {
    auto m = decode<master_status_t>(e.data);
    if (m && (out.empty() || out.back().mode != m->mode)) out.push_back({m->utime, m->mode, m->reason});
  }
  return out;
}

void earliest(std::optional<int64_t>& into, int64_t t) {
  if (!into || t < *into) into = t;
}

std::string opt_s(const std::optional<int64_t>& t) {
  if (!t) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", *t * 1e-6);
  return b;
}

}  // namespace

const std::vector<std::string>& replayable_components() {
  static const std::vector<std::string> c{"mapper", "planner", "master"};
  return c;
}

std::vector<std::string> outputs_of(const std::string& component) {
  auto it = outputs().find(component);
  if (it == outputs().end())
    throw std::invalid_argument("unknown component '" + component + "' (re-runnable: mapper, planner, master)");
  return it->second;
}

std::vector<std::string> parse_rerun(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    outputs_of(name);  // throws on an unknown name
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  if (out.empty()) throw std::invalid_argument("--rerun needs at least one of mapper, planner, master");
  return out;
}

const std::map<std::string, std::string>& channel_types() {
  static const std::map<std::string, std::string> t = [] {
    std::map<std::string, std::string> m;
    for (const auto& [ch, type] : registry::kChannels) m.emplace(ch, type);
    return m;
  }();
  return t;
}

std::string FingerprintMismatch::message() const {
  return "channel " + channel + " (" + type + "): expected fingerprint " + hex(expected) + " (this build), found " +
         hex(found) + " (log event " + std::to_string(index) + ")";
}

LogCheck check_log(const std::string& path) {
  std::map<std::string, int64_t> expected;
  for (const auto& [ch, type] : channel_types())
    for (const auto& t : inspect::known_types())
      if (t.name == type) expected[ch] = t.hash;
  LogCheck out;
  std::map<std::string, bool> reported;
  std::vector<int64_t> steps;
  inspect::LogSummary s = inspect::read_log(path, [&](const inspect::LogEvent& ev) {
    ++out.counts[ev.channel];
    sim_status_t st;
    if (ev.channel == channel::kSimStatus && st.decode(ev.data, 0, ev.size) >= 0 && !st.paused) steps.push_back(st.utime);
    auto it = expected.find(ev.channel);
    if (it == expected.end() || reported[ev.channel]) return true;
    auto fp = inspect::fingerprint(ev.data, static_cast<std::size_t>(std::max(ev.size, 0)));
    if (fp && *fp != it->second) {
      reported[ev.channel] = true;
      out.mismatches.push_back({ev.channel, channel_types().at(ev.channel), it->second, *fp, ev.index});
    }
    return true;
  });
  out.problem = s.problem();
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  int64_t period = 0;
  for (std::size_t i = 1; i < steps.size(); ++i)
    if (period == 0 || steps[i] - steps[i - 1] < period) period = steps[i] - steps[i - 1];
  out.sim_steps = static_cast<int64_t>(steps.size());
  for (std::size_t i = 1; period > 0 && i < steps.size(); ++i) out.sim_steps_missing += (steps[i] - steps[i - 1]) / period - 1;
  return out;
}

ReplayDiff diff_logs(const std::string& original, const std::string& replayed, const std::vector<std::string>& channels) {
  std::vector<std::string> wanted = channels;
  if (std::find(wanted.begin(), wanted.end(), channel::kMasterStatus) == wanted.end()) wanted.push_back(channel::kMasterStatus);
  auto a = load(original, wanted), b = load(replayed, wanted);
  ReplayDiff out;
  for (const auto& ch : channels) {
    ChannelDiff cd;
    cd.channel = ch;
    const auto &ea = a[ch], &eb = b[ch];
    cd.original = static_cast<int64_t>(ea.size());
    cd.replayed = static_cast<int64_t>(eb.size());
    const std::size_t n = std::min(ea.size(), eb.size());
    for (std::size_t i = 0; i < n; ++i) {
      ++cd.compared;
      if (differ(ch, ea[i], eb[i], cd)) {
        ++cd.differing;
        earliest(cd.first_divergence_utime, std::min(ea[i].utime, eb[i].utime));
      }
    }
    if (ea.size() != eb.size()) {  // the first message one log has and the other not
      const auto& longer = ea.size() > eb.size() ? ea : eb;
      earliest(cd.first_divergence_utime, longer[n].utime);
    }
    if (cd.first_divergence_utime) earliest(out.first_divergence_utime, *cd.first_divergence_utime);
    out.channels.push_back(cd);
  }
  out.original_modes = mode_changes(a[channel::kMasterStatus]);
  out.replayed_modes = mode_changes(b[channel::kMasterStatus]);
  const auto &ma = out.original_modes, &mb = out.replayed_modes;
  for (std::size_t i = 0; i < std::max(ma.size(), mb.size()); ++i) {
    if (i < ma.size() && i < mb.size() && ma[i].mode == mb[i].mode && ma[i].utime == mb[i].utime) continue;
    earliest(out.first_divergence_utime, i < ma.size() && i < mb.size() ? std::min(ma[i].utime, mb[i].utime)
                                         : i < ma.size()                ? ma[i].utime
                                                                        : mb[i].utime);
    break;
  }
  return out;
}

std::string ReplayDiff::json() const {
  std::ostringstream o;
  o << "{\n  \"identical\": " << (identical() ? "true" : "false") << ",\n  \"first_divergence_s\": "
    << opt_s(first_divergence_utime) << ",\n  \"original_steps_missing\": " << original_steps_missing
    << ",\n  \"channels\": {";
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const auto& c = channels[i];
    o << (i ? "," : "") << "\n    " << inspect::json_escape(c.channel) << ": {\"original\": " << c.original
      << ", \"replayed\": " << c.replayed << ", \"compared\": " << c.compared << ", \"differing\": " << c.differing
      << ", \"stamp_only\": " << c.stamp_only
      << ", \"first_divergence_s\": " << opt_s(c.first_divergence_utime);
    if (c.channel == channel::kLocalMap || c.channel == channel::kProjectedMap)
      o << ", \"cells\": " << c.cells << ", \"cells_differing\": " << c.cells_differing;
    if (c.channel == channel::kSafePath)
      o << ", \"max_point_distance_m\": "
        << (std::isfinite(c.max_point_distance_m) ? std::to_string(c.max_point_distance_m) : std::string("null"));
    o << "}";
  }
  auto modes = [&](const std::vector<ModeChange>& m) {
    std::string s = "[";
    for (std::size_t i = 0; i < m.size(); ++i)
      s += std::string(i ? ", " : "") + "{\"t_s\": " + opt_s(m[i].utime) + ", \"mode\": " + std::to_string(m[i].mode) +
           ", \"reason\": " + inspect::json_escape(m[i].reason) + "}";
    return s + "]";
  };
  o << "\n  },\n  \"mode_changes\": {\"original\": " << modes(original_modes)
    << ",\n    \"replayed\": " << modes(replayed_modes) << "}\n}\n";
  return o.str();
}

std::string ReplayDiff::markdown() const {
  std::ostringstream o;
  o << (identical() ? "The replay matches the original: no channel differs.\n\n"
                    : "First divergence at sim time " + opt_s(first_divergence_utime) + " s.\n\n");
  o << "| channel | original | replayed | differing pairs | first divergence (s) | cells differing | max path point distance (m) |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const auto& c : channels) {
    const bool map = c.channel == channel::kLocalMap || c.channel == channel::kProjectedMap;
    o << "| " << c.channel << " | " << c.original << " | " << c.replayed << " | " << c.differing << " / " << c.compared
      << " | " << (c.first_divergence_utime ? opt_s(c.first_divergence_utime) : "-") << " | "
      << (map ? std::to_string(c.cells_differing) + " / " + std::to_string(c.cells) : "-") << " | "
      << (c.channel == channel::kSafePath ? std::to_string(c.max_point_distance_m) : "-") << " |\n";
  }
  o << "\nMode changes: " << original_modes.size() << " in the original, " << replayed_modes.size()
    << " in the replay.\n";
  int64_t stamps = 0;
  for (const auto& c : channels) stamps += c.stamp_only;
  if (stamps > 0 || original_steps_missing > 0)
    o << "\n" << stamps << " map/path message(s) equal in content carry another clock stamp; the original recording "
      << "lost " << original_steps_missing << " simulator step(s) (SIM_STATUS), after which a re-run component stamps "
      << "with an older time.\n";
  return o.str();
}

}  // namespace detour::supervisor
