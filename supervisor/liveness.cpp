// The supervisor's kill rule (see liveness.hpp).
#include "supervisor/liveness.hpp"

#include <detour/channels.hpp>

#include <algorithm>
#include <cstdio>

namespace detour::supervisor {

ComponentInputs component_inputs(const std::string& component) {
  if (component == "mapper") return {{channel::kDepthImage}, false};
  if (component == "planner") return {{channel::kLocalMap}, false};
  if (component == "master") return {{channel::kVehicleState}, false};
  if (component == "sim") return {{}, true};
  return {};
}

void LivenessWatch::start(double now_s) {
  last_heartbeat_s_ = now_s;
  heard_ = false;
  busy_.clear();
  progress_.reset();
  inputs_at_progress_.reset();
}

void LivenessWatch::heartbeat(double now_s, std::optional<double> progress) {
  last_heartbeat_s_ = now_s;
  heard_ = true;
  if (progress && (!progress_ || *progress != *progress_)) {
    progress_ = progress;
    progress_s_ = now_s;
    inputs_at_progress_.reset();
  }
}

void LivenessWatch::inputs(double now_s, double published) {
  inputs_ = published;
  if (progress_ && !inputs_at_progress_ && now_s >= progress_s_ + o_.input_lag_s) inputs_at_progress_ = published;
}

void LivenessWatch::activity(double now_s, double busy_s) {
  busy_.emplace_back(now_s, busy_s);
  while (busy_.size() > 2 && busy_[1].first <= now_s - o_.busy_window_s) busy_.pop_front();
}

static std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

std::string LivenessWatch::verdict(double now_s) const {
  const double limit = heard_ ? o_.heartbeat_timeout_s : std::max(o_.heartbeat_timeout_s, o_.startup_grace_s);
  const double silent = now_s - last_heartbeat_s_;
  if (silent > limit) {
    // Starved, not dead: it ran or waited to run over the last busy_window_s (samples that span it).
    if (silent <= o_.max_silence_s && busy_.size() >= 2) {
      const auto& [t0, b0] = busy_.front();
      const auto& [t1, b1] = busy_.back();
      if (t1 - t0 >= o_.busy_window_s * 0.9 && t1 >= now_s - 0.2 && b1 - b0 >= o_.busy_share * (t1 - t0)) return "";
    }
    return std::string(heard_ ? "silent" : "no heartbeat since its start") + " for " + seconds(silent) + " s";
  }
  if (o_.progress_timeout_s <= 0 || !progress_ || !inputs_at_progress_) return "";
  const double still_s = now_s - progress_s_;
  const double arrived = inputs_ - *inputs_at_progress_;
  if (still_s > o_.progress_timeout_s && arrived > 0)
    return "no progress for " + seconds(still_s) + " s while its inputs kept arriving";
  return "";
}

}  // namespace detour::supervisor
