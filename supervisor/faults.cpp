// Fault schedule, per-run fault figures and the suite's table (see faults.hpp).
#include "supervisor/faults.hpp"

#include <detour/channels.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace detour::faults {

const std::vector<std::string>& mode_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (auto m : msg::master_status::kModeValues) n.emplace_back(msg::master_status::to_string(m));
    return n;
  }();
  return names;
}

// master_status_t.mode of the name; -1 when none.
int mode_index(const std::string& name) {
  for (auto m : msg::master_status::kModeValues)
    if (msg::master_status::to_string(m) == name) return static_cast<int>(m);
  return -1;
}

const char* action_name(FaultAction::Kind k) {
  switch (k) {
    case FaultAction::Kind::kKill: return "kill";
    case FaultAction::Kind::kStop: return "freeze";
    case FaultAction::Kind::kContinue: return "continue";
    case FaultAction::Kind::kGust: return "gust";
    case FaultAction::Kind::kLoadStart: return "load";
    case FaultAction::Kind::kLoadStop: return "load end";
  }
  return "?";
}

FaultSchedule::FaultSchedule(std::vector<FaultEvent> events) {
  for (auto& e : events) {
    Pending p;
    p.ev = std::move(e);
    if (p.ev.at_s >= 0) p.fire_sim = p.ev.at_s + p.ev.after_s;
    p_.push_back(std::move(p));
  }
}

void FaultSchedule::on_master_mode(int mode, double sim_s) {
  if (mode == mode_) return;
  mode_ = mode;
  for (auto& p : p_) {
    if (p.fired || p.fire_sim || p.ev.when_mode.empty() || mode_index(p.ev.when_mode) != mode) continue;
    if (++p.entries == p.ev.occurrence) p.fire_sim = sim_s + p.ev.after_s;
  }
}

std::vector<FaultAction> FaultSchedule::due(double sim_s, double wall_s) {
  std::vector<FaultAction> out;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    Pending& p = p_[i];
    const FaultEvent& e = p.ev;
    FaultAction a;
    a.event = static_cast<int>(i);
    a.component = e.component;
    a.duration_s = e.duration_s;
    if (!p.fired && p.fire_sim && sim_s + 1e-9 >= *p.fire_sim) {
      p.fired = true;
      if (e.action == "kill") {
        a.kind = FaultAction::Kind::kKill;
        p.ended = true;
      } else if (e.action == "freeze") {
        a.kind = FaultAction::Kind::kStop;
        p.end_wall = wall_s + e.duration_s;
      } else if (e.action == "gust") {
        a.kind = FaultAction::Kind::kGust;
        a.force_n = e.force_n;
        p.ended = true;
      } else {
        a.kind = FaultAction::Kind::kLoadStart;
        a.core = e.core;
        p.end_wall = wall_s + e.duration_s;
      }
      out.push_back(a);
      continue;
    }
    if (p.fired && !p.ended && p.end_wall && wall_s + 1e-9 >= *p.end_wall) {
      p.ended = true;
      a.kind = e.action == "freeze" ? FaultAction::Kind::kContinue : FaultAction::Kind::kLoadStop;
      a.core = e.core;
      out.push_back(a);
    }
  }
  return out;
}

bool FaultSchedule::finished() const {
  return std::all_of(p_.begin(), p_.end(), [](const Pending& p) { return p.fired && p.ended; });
}

void FaultStats::injected(double wall_s) {
  if (!inject_wall_) inject_wall_ = wall_s;
}

void FaultStats::detected(double wall_s) {
  if (inject_wall_ && !detect_wall_ && wall_s >= *inject_wall_) detect_wall_ = wall_s;
}

void FaultStats::sample(double wall_s, double sim_s, bool degraded, bool holding) {
  if (last_sim_ >= 0 && holding_ && sim_s > last_sim_) held_s_ += sim_s - last_sim_;
  last_sim_ = std::max(last_sim_, sim_s);
  holding_ = holding;
  if (!inject_wall_ || wall_s < *inject_wall_) return;
  if (degraded) seen_degraded_ = true;
  if (degraded_ && !degraded) healthy_wall_ = wall_s;
  degraded_ = degraded;
}

std::optional<double> FaultStats::detection_s() const {
  if (!inject_wall_ || !detect_wall_) return std::nullopt;
  return *detect_wall_ - *inject_wall_;
}

std::optional<double> FaultStats::recovery_s() const {
  if (!inject_wall_ || degraded_) return std::nullopt;  // never recovered
  if (!seen_degraded_) return 0.0;                      // nothing to recover from
  return *healthy_wall_ - *inject_wall_;
}

std::vector<FaultRow> summarize(const std::vector<FaultRun>& runs) {
  std::vector<FaultRow> rows;
  std::map<std::string, std::vector<const FaultRun*>> by;
  for (const auto& r : runs) {
    if (!by.count(r.fault)) rows.push_back(FaultRow{r.fault});
    by[r.fault].push_back(&r);
  }
  auto mean_max = [](const std::vector<double>& v, std::optional<double>* mean, std::optional<double>* max) {
    if (v.empty()) return;
    double s = 0;
    for (double x : v) s += x;
    *mean = s / static_cast<double>(v.size());
    *max = *std::max_element(v.begin(), v.end());
  };
  for (auto& row : rows) {
    std::vector<double> det, rec, held;
    for (const FaultRun* r : by[row.fault]) {
      ++row.runs;
      row.completed += r->completed;
      row.collisions += r->collided;
      if (r->detection_s) det.push_back(*r->detection_s);
      if (r->recovery_s) rec.push_back(*r->recovery_s);
      held.push_back(r->held_s);
    }
    mean_max(det, &row.detection_mean, &row.detection_max);
    mean_max(rec, &row.recovery_mean, &row.recovery_max);
    std::optional<double> hm, hx;
    mean_max(held, &hm, &hx);
    row.held_mean = hm.value_or(0.0);
    row.held_max = hx.value_or(0.0);
  }
  return rows;
}

namespace {

std::string num(const std::optional<double>& v, int prec = 2) {
  if (!v) return "";
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << *v;
  return o.str();
}

std::string pair(const std::optional<double>& mean, const std::optional<double>& max) {
  if (!mean) return "–";
  return num(mean) + " / " + num(max);
}

}  // namespace

std::string faults_markdown(const std::vector<FaultRow>& rows, const std::string& title) {
  std::ostringstream o;
  o << "# " << title << "\n\n"
    << "| fault | runs | completed | collisions | detection (s) mean / max | recovery (s) mean / max | time held (s) mean / max |\n"
    << "|---|---|---|---|---|---|---|\n";
  int runs = 0, completed = 0, collisions = 0;
  std::optional<double> det_max;
  for (const auto& r : rows) {
    o << "| " << r.fault << " | " << r.runs << " | " << r.completed << " (" << num(100.0 * r.completed / std::max(1, r.runs), 0)
      << " %) | " << r.collisions << " | " << pair(r.detection_mean, r.detection_max) << " | "
      << pair(r.recovery_mean, r.recovery_max) << " | " << pair(r.held_mean, r.held_max) << " |\n";
    runs += r.runs;
    completed += r.completed;
    collisions += r.collisions;
    if (r.detection_max) det_max = std::max(det_max.value_or(0.0), *r.detection_max);
  }
  o << "\nAll: " << runs << " runs, " << completed << " completed ("
    << num(runs ? 100.0 * completed / runs : 0.0, 1) << " %), " << collisions << " with a collision"
    << (det_max ? ", slowest detection " + num(det_max) + " s" : "") << ".\n";
  return o.str();
}

std::string faults_csv(const std::vector<FaultRow>& rows) {
  std::ostringstream o;
  o << "fault,runs,completed,collisions,detection_mean_s,detection_max_s,recovery_mean_s,recovery_max_s,held_mean_s,"
       "held_max_s\n";
  for (const auto& r : rows)
    o << r.fault << "," << r.runs << "," << r.completed << "," << r.collisions << "," << num(r.detection_mean, 3) << ","
      << num(r.detection_max, 3) << "," << num(r.recovery_mean, 3) << "," << num(r.recovery_max, 3) << ","
      << num(r.held_mean, 3) << "," << num(r.held_max, 3) << "\n";
  return o.str();
}

}  // namespace detour::faults
