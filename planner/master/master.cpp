// The mission master's decision logic (see master.hpp).
#include "planner/master/master.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>
#include <variant>

#include "components/core/demand.hpp"
#include "planner/master/refly.hpp"

namespace detour {
namespace {

namespace ms = master_state;
using Resumable = std::variant<ms::Mission, ms::Detour, ms::Refly>;

// The state a hold resumes (only these are ever held), and back.
Resumable to_resume(MasterState&& s) {
  if (auto* m = std::get_if<ms::Mission>(&s)) return Resumable(std::in_place_type<ms::Mission>, std::move(*m));
  if (auto* r = std::get_if<ms::Refly>(&s)) return Resumable(std::in_place_type<ms::Refly>, std::move(*r));
  auto* d = std::get_if<ms::Detour>(&s);
  DETOUR_DEMAND(d != nullptr);  // Idle, Done, Aborted and Holding itself are never held
  return Resumable(std::in_place_type<ms::Detour>, std::move(*d));
}
MasterState from_resume(Resumable&& r) {
  return std::visit([](auto&& x) { return MasterState(std::in_place_type<std::decay_t<decltype(x)>>, std::move(x)); },
                    std::move(r));
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSeenCell_m = 0.25;  // note_seen's cells
constexpr double kMinYawDistance = 0.5;  // [m] below this the flight direction is too noisy to face
constexpr double kTurnInPlaceSpeed = 0.1;  // [m/s] speed limit while turning in place (0 would mean cruise to the sim)
// A substitute photo waits at its position for the heading it was chosen with, within this, for at most
// kSubstituteTurnS (a vehicle that never turns there is triggered anyway).
constexpr double kSubstituteYawTol = 3.0 * M_PI / 180.0;
constexpr double kSubstituteTurnS = 8.0;
// A stop of the re-fly tour is flown through: the setpoint lies kStopLeadM beyond it (where free), and within
// kSubstituteAlignM of a substitute the drone turns to its heading on the way (the straight way there free).
constexpr double kStopLeadM = 2.0;
// A tour's stop on a line with sets is flown through farther: the simulator's approach passes a stop at about 0.4/s
// times the distance left to the setpoint (2 m: 0.8 m/s). (Lockstep world 1 with sets on lines: 2 m 102.1 s, 4 m
// 97.9 s, 6 m 99.3 s; a detour's target kept at 2 m: 4 m there too gave 120.1 s, other detours.)
constexpr double kTourLeadM = 4.0;
constexpr double kSubstituteAlignM = 3.0;
constexpr double kStopLeadYawTol = 15.0 * M_PI / 180.0;  // flown through only with the heading this close
constexpr double kSubstituteDetourM = 10.0;  // [m] a substitute's way may be this much longer than kBlockedLegFactor x straight
constexpr double kSamePositionM = 0.3;       // [m] a top-up's position this close to one of the set's is the same picture
constexpr const char* kPartialSetNote = "its best set is flown for what it sees";
constexpr double kSetMapWaitS = 2.0;    // [s] a blocked stop's set waits at most this long for a map round its photo
constexpr double kSetMapMarginM = 1.0;  // [m]   one that holds the photo's footprint and this much round it
constexpr double kLineTriggerM = 0.3;  // [m] trigger_tolerance(): a line's photo flown to is taken this close,
constexpr double kLineExactM = 0.1;    // [m]   at the closest approach, or at once within this (photo_reached)
// (0.5 m before: a line's footprint is exactly as wide as its corridor, so a photo taken on a detour's way back to
// the line 0.44 m to the side left that strip of its ground unseen; held-back walls line w102 98.79 -> 99.43 %.)
constexpr double kPlanWaitM = 20.0;          // [m] the set choice: a blocked leg's plan (a few seconds) counted as this much way
// A line with sets: a detour's pose is shot for a photo in a zone when it adds this share of the views the photo's
// ground needs (passing_shots), at the peak of that gain. (Lockstep, sets on lines: 0.15 gave world 1 101.6 s and
// world 2 98.6 %, photo 7 unreachable; 0.05 gives 96.8 s and 99.5 %: in world 2 the poses inside the U, where alone
// photo 7's ground is seen, are shot while the drone is there.)
constexpr double kPassShareMin = 0.05;
constexpr double kPassLeftMax = 0.01;  // such shots replace the photo whole when they leave at most this share unseen
constexpr int kDeadEndFailedRoundsMax = 2;  // dead_end_stops: rounds that shot nothing before a photo's dead end is left
constexpr double kDeadEndCheckS = 0.5;  // [s] a detour looks for a dead end's positions (dead_end_stops) this often
constexpr double kSlow = 0.3;            // [m/s] below this the vehicle counts as hovering
// Speed profile: before a stop corner (the camera must look first) the heading leads the way toward the leg after
// it by up to this share of look_before_turn_deg.
constexpr double kLookLeadShare = 0.8;

std::string fmt(double v, int precision = 2) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(precision);
  o << v;
  return o.str();
}

std::string fmt_xy(const Eigen::Vector2d& p) { return "(" + fmt(p.x(), 1) + ", " + fmt(p.y(), 1) + ")"; }

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              double* t_out = nullptr) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 < 1e-12 ? 0.0 : std::clamp((p - a).dot(d) / l2, 0.0, 1.0);
  if (t_out) *t_out = t;
  return (a + d * t - p).norm();
}

}  // namespace

const char* state_name(StateKind k) {
  switch (k) {
    case StateKind::kIdle: return "idle";
    case StateKind::kMission: return "mission";
    case StateKind::kDetour: return "detour";
    case StateKind::kRefly: return "refly";
    case StateKind::kHolding: return "holding";
    case StateKind::kDone: return "done";
    case StateKind::kAborted: return "aborted";
  }
  return "?";
}

const char* escalation_name(Escalation e) {
  switch (e) {
    case Escalation::kNone: return "none";
    case Escalation::kGrowMap: return "grow map";
    case Escalation::kCrossRim: return "cross rim";
    case Escalation::kRetarget: return "re-target";
    case Escalation::kWholeMap: return "whole map";
    case Escalation::kSkip: return "skip segment";
  }
  return "?";
}

std::string MasterOptions::check() const {
  if (acceptance_m >= increment_m)
    return "acceptance_m (" + fmt(acceptance_m) + ") must be below increment_m (" + fmt(increment_m) +
           "), or several waypoints count as reached at once";
  if (rim_value >= blocked_value)
    return "rim_value (" + std::to_string(rim_value) + ") must be below blocked_value (" +
           std::to_string(blocked_value) + ")";
  return "";
}

Master::Master(const MasterOptions& opts, const Mission& mission) : opts_(opts), mission_(mission) {
  rules_.blocked_value = opts.blocked_value;
  rules_.rim_value = opts.rim_value;
  rules_.rim_weight = opts.rim_weight;
  rules_.graze_m = opts.graze_m;
  if (mission_.waypoints.empty()) throw config::Error("master: the mission has no waypoints");
  for (const auto& p : mission_.photos) {
    PhotoRecord r;
    r.planned = p;
    photos_.push_back(r);
  }
  assign_arc_lengths(mission_.waypoints);
}

void Master::assign_arc_lengths(const std::vector<Eigen::Vector3d>& w) {
  // Arc length of each photo along the line w (s = 0 at w[0]): the nearest leg, never going back
  // in flight order.
  std::vector<double> leg_start(1, 0.0);
  for (std::size_t i = 0; i + 1 < w.size(); ++i) leg_start.push_back(leg_start.back() + (w[i + 1] - w[i]).norm());
  std::size_t from_leg = 0;
  for (PhotoRecord& r : photos_) {
    const Eigen::Vector3d& p = r.planned;
    double best = kInf;
    std::size_t best_leg = from_leg;
    r.s = 0.0;
    for (std::size_t i = from_leg; i + 1 < w.size(); ++i) {
      const Eigen::Vector3d d = w[i + 1] - w[i];
      const double t = std::clamp((p - w[i]).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
      const double dist = (w[i] + d * t - p).norm();
      if (dist < best - 1e-6) {
        best = dist;
        best_leg = i;
        r.s = leg_start[i] + t * d.norm();
      }
    }
    from_leg = best_leg;
  }
}

void Master::start(double t) {
  if (state() != StateKind::kIdle) return;
  go(t, ms::Mission{}, "mission started");
}

void Master::resume(double t) {
  if (state() != StateKind::kIdle) return;
  go(t, ms::Mission{true}, "mission resumed (restarted master)");
}

void Master::skip_behind() {
  // Nearest point of the whole mission line (a restarted master knows nothing of the progress).
  double best = kInf, s_proj = 0.0;
  for (std::size_t j = 0; j + 1 < inc_.size(); ++j) {
    double f = 0.0;
    const double d = point_segment_distance(pos2(), inc_[j].position.head<2>(), inc_[j + 1].position.head<2>(), &f);
    if (d < best - 1e-9) {
      best = d;
      s_proj = inc_[j].s + f * (inc_[j + 1].s - inc_[j].s);
    }
  }
  const int n = static_cast<int>(inc_.size());
  while (k_ + 1 < n && inc_[k_].s < s_proj) ++k_;
  // Photos within the trigger tolerance ahead of the projection may still be taken.
  for (auto& r : photos_)
    if (r.state == PhotoRecord::State::kPending && r.s < s_proj - opts_.photo_tolerance_m) r.state = PhotoRecord::State::kSkipped;
}

void Master::on_vehicle(const VehicleIn& v) {
  if (!vehicle_) last_yaw_ = v.yaw;
  vehicle_ = v;
}

void Master::on_local_map(const Grid2D& g, double t, double published_t) {
  map_ = g;
  map_t_ = t;
  if (map_recovery_after_ && published_t > *map_recovery_after_) map_recovery_after_.reset();
}

void Master::on_path(const PathMsg& p) {
  last_path_t_ = last_step_t_;
  Detour* d = detour();
  if (!d || !d->request || p.request_id != d->request->id || p.plan_id <= d->request->last_plan_id) {
    ++paths_ignored_;
    return;
  }
  d->request->last_plan_id = p.plan_id;
  d->incoming = p;
}

std::vector<Eigen::Vector2d> Master::current_path() const {
  const Detour* d = detour();
  if (!d || !d->path) return {};
  return std::vector<Eigen::Vector2d>(d->path->nodes.begin() + static_cast<long>(d->path->cur), d->path->nodes.end());
}

int64_t Master::active_request_id() const {
  const Detour* d = detour();
  return d && d->request ? d->request->id : 0;
}

Escalation Master::escalation() const {
  const Detour* d = detour();
  return d ? d->escalation : Escalation::kNone;
}

// ---- the states and their transitions (master_state.hpp) ---------------------------------------

Mode Master::mode() const {
  switch (state()) {
    case StateKind::kIdle: return Mode::kIdle;
    case StateKind::kMission: return Mode::kMission;
    case StateKind::kDetour: return std::get<ms::Detour>(state_).mode;
    case StateKind::kRefly: return std::get<ms::Refly>(state_).mode;
    case StateKind::kHolding: return Mode::kHolding;
    case StateKind::kDone: return Mode::kDone;
    case StateKind::kAborted: return Mode::kAborted;
  }
  return Mode::kIdle;
}

const Master::Detour* Master::detour() const {
  if (const auto* d = std::get_if<ms::Detour>(&state_)) return d;
  if (const auto* r = std::get_if<ms::Refly>(&state_)) return r;
  if (const auto* h = std::get_if<ms::Holding>(&state_)) {
    if (const auto* d = std::get_if<ms::Detour>(&h->resume)) return d;
    if (const auto* r = std::get_if<ms::Refly>(&h->resume)) return r;
  }
  return nullptr;
}

Master::Detour* Master::detour() { return const_cast<Detour*>(std::as_const(*this).detour()); }

bool Master::in_detour() const { return state() == StateKind::kDetour || state() == StateKind::kRefly; }

Master::Detour& Master::active_detour() {
  DETOUR_DEMAND(in_detour());
  if (auto* r = std::get_if<ms::Refly>(&state_)) return *r;
  return std::get<ms::Detour>(state_);
}

void Master::go(double t, MasterState next, const std::optional<std::string>& reason, bool force) {
  const StateKind from = state(), to = state_kind(next);
  DETOUR_DEMAND(state_transition_allowed(from, to));
  const Mode was = mode();
  state_ = std::move(next);
  state_changes_.push_back({t, from, to});
  if (reason) record_mode(t, was, *reason, force);
}

void Master::set_mode(double t, Mode m, const std::string& reason, bool force) {
  const Mode was = mode();
  if (auto* h = std::get_if<ms::Holding>(&state_)) {
    DETOUR_DEMAND(m == Mode::kHolding);
    h->reason = reason;
  } else {
    DETOUR_DEMAND(m == Mode::kAvoiding || m == Mode::kReturning);  // a detour's; other modes are states (go)
    active_detour().mode = m;
  }
  record_mode(t, was, reason, force);
}

void Master::record_mode(double t, Mode from, const std::string& reason, bool force) {
  const Mode m = mode();
  if (m == from && !force && !(m == Mode::kHolding && reason != reason_)) return;
  reason_ = reason;
  history_.push_back({t, m, reason});
}

bool Master::reached(const Eigen::Vector3d& p, double tol) const { return (p - pos()).norm() <= tol; }

std::string Master::stale_reason(double t) const {
  if (!vehicle_) return "no vehicle state received yet";
  if (t - vehicle_->t > opts_.stale_s)
    return "vehicle state is " + fmt(t - vehicle_->t) + " s old (limit " + fmt(opts_.stale_s) + " s)";
  if (!map_) return "no local map received yet";
  if (map_recovery_after_) return "mapper restarted: waiting for its recovered map";
  if (t - map_t_ > opts_.stale_s)
    return "local map is " + fmt(t - map_t_) + " s old (limit " + fmt(opts_.stale_s) + " s)";
  // Only while it depends on the planner: avoiding, with a request out (a new target's request
  // does not restart the clock; any SAFE_PATH, even for an older request, shows the planner alive).
  if (const Detour* d = detour(); d && d->request && d->mode == Mode::kAvoiding) {
    const double silent = t - std::max(last_path_t_, request_begin_t_);
    if (silent > opts_.planner_silent_s)
      return "planner silent: no SAFE_PATH for plan request " + std::to_string(d->request->id) + " for over " +
             fmt(opts_.planner_silent_s) + " s";
  }
  return "";
}

void Master::build(const Eigen::Vector3d& start) {
  const auto* mission = std::get_if<ms::Mission>(&state_);
  DETOUR_DEMAND(mission != nullptr && inc_.empty());  // once, at the mission's first fresh step
  const bool taking_over = mission->taking_over;
  const auto& w = mission_.waypoints;
  std::vector<Eigen::Vector3d> line;
  const bool lead_in = !taking_over && (start - w.front()).norm() > opts_.acceptance_m;
  if (lead_in) line.push_back(start);
  line.insert(line.end(), w.begin(), w.end());
  // The forward camera sees only the band around the altitude flown: a leg that changes altitude
  // and moves sideways would fly into space never seen. It climbs (or descends) in place first.
  std::vector<Eigen::Vector3d> split{line.front()};
  std::vector<bool> from_lead_in{lead_in};
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector3d& a = line[i];
    const Eigen::Vector3d& b = line[i + 1];
    const bool lead = lead_in && i == 0;
    if (opts_.climb_in_place && std::abs(b.z() - a.z()) > opts_.acceptance_m &&
        (b - a).head<2>().norm() > opts_.acceptance_m) {
      split.push_back(Eigen::Vector3d(a.x(), a.y(), b.z()));
      from_lead_in.push_back(lead);
    }
    split.push_back(b);
    from_lead_in.push_back(false);
  }
  line = split;
  // Segment i runs from line[i] to line[i + 1]; lead-in segments are numbered ..., -2, -1, mission
  // segments 0, 1, ... (a vertical part is a segment of its own, so the setpoint never leads across).
  const int n_lead = static_cast<int>(std::count(from_lead_in.begin(), from_lead_in.end() - 1, true));
  double s0 = 0.0;
  for (int i = 0; i < n_lead; ++i) s0 -= (line[i + 1] - line[i]).norm();
  assign_arc_lengths(std::vector<Eigen::Vector3d>(line.begin() + n_lead, line.end()));
  inc_.push_back({line.front(), s0, 0.0, -n_lead});
  double s = s0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double len = (line[i + 1] - line[i]).norm();
    const int leg = static_cast<int>(i) - n_lead;
    const Eigen::Vector2d d = (line[i + 1] - line[i]).head<2>();
    const double yaw = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : std::numeric_limits<double>::quiet_NaN();
    const int m = std::max(1, static_cast<int>(std::ceil(len / opts_.increment_m - 1e-9)));
    for (int q = 1; q <= m; ++q) {
      const double f = q == m ? 1.0 : q * opts_.increment_m / len;
      inc_.push_back({line[i] + (line[i + 1] - line[i]) * f, s + f * len, yaw, leg});
    }
    s += len;
  }
  // Vertical legs (take-off) face the next horizontal leg; the first waypoint faces its leg.
  double next_yaw = std::isnan(inc_.back().yaw) ? vehicle_->yaw : inc_.back().yaw;
  for (auto it = inc_.rbegin(); it != inc_.rend(); ++it) {
    if (std::isnan(it->yaw) || it == inc_.rend() - 1) it->yaw = next_yaw;
    next_yaw = it->yaw;
  }
  if (taking_over) skip_behind();
}

Master::Output Master::step(double t) {
  requests_out_.clear();
  triggers_out_.clear();
  const double dt = last_step_t_ < 0.0 ? 0.05 : std::clamp(t - last_step_t_, 0.0, 0.5);
  last_step_t_ = t;
  std::optional<SetpointOut> sp;
  bool followed = false;
  activity_.clear();

  if (state() == StateKind::kIdle) {
    activity_ = "waiting for start";
  } else if (state() == StateKind::kDone) {
    sp = setpoint_at(inc_.empty() ? mission_.waypoints.back() : inc_.back().position);
    sp->yaw = last_yaw_;
    activity_ = "hovering at the last waypoint";
  } else if (const auto* aborted = std::get_if<ms::Aborted>(&state_)) {
    sp = setpoint_at(aborted->position);
    sp->yaw = last_yaw_;
    activity_ = "mission aborted: holding";
  } else if (const std::string stale = stale_reason(t); !stale.empty()) {
    // Keep asking, so that a restarted planner learns of the request.
    if (const Detour* d = detour();
        d && d->request && opts_.request_resend_s > 0.0 && t - d->request->sent_t >= opts_.request_resend_s)
      send_request(t, false);
    if (state() == StateKind::kHolding) {
      set_mode(t, Mode::kHolding, stale);
    } else {
      std::optional<Eigen::Vector3d> at;
      if (vehicle_) at = vehicle_->position;
      go(t, ms::Holding{stale, at, to_resume(std::move(state_))}, stale);
    }
    activity_ = "holding: " + stale;
    if (const auto& hold = std::get<ms::Holding>(state_); hold.position) {
      sp = setpoint_at(*hold.position);
      sp->yaw = last_yaw_;
    }
  } else {
    if (auto* hold = std::get_if<ms::Holding>(&state_)) go(t, from_resume(std::move(hold->resume)), "inputs fresh again");
    if (inc_.empty()) build(pos());
    // (Always: known_way asks it too. The mapper shows never-seen cells free by default, unknown_as: free.)
    note_seen();
    // With the profile (and refly), a detour that passes a pending photo within the tolerance takes it (else it
    // would be flown back to).
    const bool on_pass = opts_.speed_profile && opts_.refly_missed && mode() == Mode::kAvoiding;
    if (mode() == Mode::kMission || mode() == Mode::kReturning || on_pass)
      update_photos(dt);
    way_.clear();
    yaw_hold_.reset();
    sp = in_detour() ? detour_step(t) : mission_step(t);
    if (in_detour() && tight_triggers()) passing_shots();
    sp->yaw = yaw_hold_ ? *yaw_hold_ : yaw_for(sp->position);
    followed = !yaw_hold_ && opts_.speed_profile && !way_.empty() && follow(dt, &*sp);
    if (!followed && !yaw_hold_) look_before_turning(&*sp);
    if (!followed && opts_.brake_guard && in_detour()) brake_guard(&*sp);
    last_yaw_ = sp->yaw;
  }
  if (!followed) profile_.reset();

  Output out;
  out.setpoint = sp;
  out.plan_requests = requests_out_;
  out.triggers = triggers_out_;
  MasterStatusOut& st = out.status;
  const Detour* d = detour();
  // A step ends with a detour avoiding or returning (its first step decided), never showing another mode.
  DETOUR_DEMAND(!d || d->mode == Mode::kAvoiding || d->mode == Mode::kReturning);
  st.mode = mode();
  st.num_waypoints = static_cast<int>(inc_.size());
  st.waypoint_index = inc_.empty() ? 0 : std::min<int>(k_, static_cast<int>(inc_.size()) - 1);
  st.target = d ? d->target.position : (inc_.empty() ? mission_.waypoints.front() : inc_[st.waypoint_index].position);
  st.deviation = vehicle_ && !inc_.empty() ? deviation() : 0.0;
  st.path_cost = path_cost_;
  st.request_id = active_request_id();
  st.reason = reason_;
  // What this step did that a later change in the same step would hide from MASTER_STATUS (the sweep counts
  // substituted photos from it) is appended to the published reason.
  for (const std::string& n : step_notes_)
    if (st.reason.find(n) == std::string::npos) st.reason += "; " + n;
  step_notes_.clear();
  st.activity = activity_;
  st.escalation = d ? d->escalation : Escalation::kNone;
  st.segments_skipped = static_cast<int>(skipped_.size());
  st.photos_skipped = photos_given_up_;
  st.photos_unreachable = photos_unreachable();
  out.status_changed = first_status_ || st.mode != last_status_mode_ || st.reason != last_status_reason_;
  first_status_ = false;
  last_status_mode_ = st.mode;
  last_status_reason_ = st.reason;
  return out;
}

// ---- mission: incremental waypoints on the mission line ---------------------------------------

SetpointOut Master::mission_step(double t) {
  const int n = static_cast<int>(inc_.size());
  // Reached within acceptance, or passed along its leg (the setpoint leads, so a drone slightly off
  // the line may go by a waypoint outside the radius); leg ends must be reached.
  auto passed = [&](int j) {
    if (reached(inc_[j].position, opts_.acceptance_m)) return true;
    if (j + 1 >= n || inc_[j + 1].leg != inc_[j].leg) return false;
    const Eigen::Vector3d d = (inc_[j + 1].position - inc_[j].position).normalized();
    const Eigen::Vector3d r = pos() - inc_[j].position;
    return r.dot(d) > 0.0 && (r - d * r.dot(d)).norm() <= opts_.off_course_m;
  };
  while (k_ < n && passed(k_)) pass_inc(k_++);
  if (k_ >= n) {
    std::string why = skipped_.empty() ? std::string("last waypoint reached")
                                       : "last waypoint reached with " + std::to_string(skipped_.size()) +
                                             " segment(s) skipped";
    // Every missed photo not tried yet (all of them with refly_when: end_of_mission) in one pass.
    if (opts_.refly_missed) {
      why += queue_refly(true);
      if (!refly_.empty()) return next_leg(t, why);
    }
    go(t, ms::Done{}, why);
    activity_ = "done";
    path_cost_ = 0.0;
    return setpoint_at(inc_.back().position);
  }
  const Block b = check_ahead();
  if (b.blocked) {
    const int j = next_free_inc(b.end_inc);
    begin_detour(t, Target{inc_[j].position, j, -1},
                 "straight path blocked at " + fmt_xy(b.at) + " (cell " + std::to_string(b.value) + ", " +
                     fmt(b.distance, 1) + " m ahead); detour to incremental waypoint " + std::to_string(j),
                 true);
    return detour_step(t);
  }
  if (const Projection pr = project(); pr.distance > opts_.off_course_m) {
    const double dev = pr.distance;
    // Back to the line ahead of where the drone is abreast of it, not behind.
    int from = k_;
    while (from + 1 < n && inc_[from].s < pr.s + 0.5 * opts_.increment_m) ++from;
    const int j = next_free_inc(from);
    begin_detour(t, Target{inc_[j].position, j, -1},
                 "off course by " + fmt(dev) + " m (limit " + fmt(opts_.off_course_m) +
                     " m); back to incremental waypoint " + std::to_string(j),
                 true);
    return detour_step(t);
  }
  const int j = lead_inc();
  activity_ = "flying to incremental waypoint " + std::to_string(j);
  path_cost_ = (inc_[j].position - pos()).norm();
  if (std::abs(inc_[j].position.z() - pos().z()) <= opts_.acceptance_m)
    set_way("mission " + std::to_string(j), {inc_[j].position});
  return setpoint_at(inc_[j].position);
}

double Master::lookahead() const {
  return std::max({opts_.check_ahead_m, lead_m(),
                   braking_distance(speed_h(), opts_.brake_accel, opts_.brake_jerk) + opts_.brake_margin_m});
}

Master::Block Master::check_ahead() const {
  Block out;
  const int n = static_cast<int>(inc_.size());
  Eigen::Vector2d a = pos2();
  double along = 0.0;
  const double limit = lookahead();
  for (int j = k_; j < n && (j == k_ || along < limit); ++j) {
    const Eigen::Vector2d b = inc_[j].position.head<2>();
    const SegmentScan s = j == k_ ? escape_scan(a, b) : scan_segment(*map_, a, b, rules_);
    if (s.blocked) {
      out.blocked = true;
      out.end_inc = j;
      out.value = s.blocking_value;
      out.distance = along + s.blocked_at;
      out.at = a + (b - a).normalized() * s.blocked_at;
      return out;
    }
    along += (b - a).norm();
    a = b;
  }
  return out;
}

int Master::next_free_inc(int from) const {
  const int j = first_free_inc(from);
  return j >= 0 ? j : static_cast<int>(inc_.size()) - 1;
}

int Master::lead_inc() const {
  int j = k_;
  const int n = static_cast<int>(inc_.size());
  while (j + 1 < n && inc_[j + 1].leg == inc_[k_].leg &&
         (inc_[j + 1].position - pos()).norm() <= lead_m() &&
         !escape_scan(pos2(), inc_[j + 1].position.head<2>()).blocked)
    ++j;
  return j;
}

Master::Projection Master::project() const {
  // Nearest point of the mission line around the current progress (a window, so that a survey's
  // next stripe never counts as "the line").
  Projection out;
  const int n = static_cast<int>(inc_.size());
  if (n == 0) return out;
  const int kk = std::min(k_, n - 1);
  const int lo = std::max(0, kk - 1);
  const Detour* d = detour();
  const int hi = d && d->target.inc >= 0 ? std::max(d->target.inc, kk) : kk;
  const double s_max = inc_[hi].s + lookahead();
  out.distance = (inc_[kk].position.head<2>() - pos2()).norm();
  out.s = inc_[kk].s;
  for (int j = lo; j + 1 < n && inc_[j].s <= s_max; ++j) {
    double t = 0.0;
    const double d = point_segment_distance(pos2(), inc_[j].position.head<2>(), inc_[j + 1].position.head<2>(), &t);
    if (d < out.distance - 1e-9) {
      out.distance = d;
      out.s = inc_[j].s + t * (inc_[j + 1].s - inc_[j].s);
    }
  }
  return out;
}

double Master::deviation() const { return project().distance; }

std::size_t Master::skip_nodes(const std::vector<Eigen::Vector2d>& nodes, std::size_t first,
                               const std::vector<int>* photo) const {
  // skip_reachable_nodes, with the escape from the safety zone limited (escape_scan); a node where a
  // photo is to be taken is never skipped.
  std::size_t k = first;
  while (k + 1 < nodes.size() && !(photo && (*photo)[k] >= 0) && !escape_scan(pos2(), nodes[k + 1]).blocked) ++k;
  return k;
}

SegmentScan Master::escape_scan(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  SegmentScan s = scan_segment(*map_, a, b, rules_, true);
  if (s.blocked) return s;
  // The escape lets a drone pushed into the safety zone leave it; a long run of safety cells is not
  // leaving but flying along an obstacle (a gust pushed the drone in beside it): blocked at once.
  const double len = (b - a).norm(), step = 0.5 * map_->resolution;
  double run = 0.0;
  for (; run <= len; run += step) {
    const Eigen::Vector2d p = a + (b - a) * (len > 0 ? run / len : 0.0);
    const int v = map_->value_at(p.x(), p.y(), cell::kUnknown);
    if (v < rules_.blocked_value || v >= cell::kOccupied) break;
  }
  if (run > opts_.escape_max_m) {
    s.blocked = true;
    s.blocked_at = 0.0;
    s.blocking_value = map_->value_at(a.x(), a.y(), cell::kUnknown);
  }
  return s;
}

// ---- detours: a target off the straight path, reached directly or along planner paths ---------

void Master::begin_detour(double t, const Target& target, const std::string& cause, bool request_now) {
  if (target.inc >= 0) missed_mark_ = missed_order_.size();
  deactivate_request(target.position);  // a request still out (the ladder's skip) is withdrawn naming the new target
  Detour d;
  d.mode = mode();  // until its first step decides: the published mode is recorded there
  d.target = target;
  d.start_t = t;
  d.cause = cause;
  d.no_path_since = t;
  d.progress_t = t;
  d.best_distance = (target.position - pos()).norm();
  if (target.photo >= 0 && !target.via) go(t, MasterState(std::in_place_type<ms::Refly>, ms::Refly{std::move(d)}), std::nullopt);
  else go(t, MasterState(std::in_place_type<ms::Detour>, std::move(d)), std::nullopt);
  if (request_now) send_request(t, true);
}

// Photos the current detour (to an incremental waypoint) would miss: pending, from abreast of the drone
// up to the target, at their reachable position.
namespace {
struct Candidate {
  int photo;
  Eigen::Vector2d at;
};
}  // namespace

// The path choice weighs photos against metres (master.photo_weight_m): a photo this detour would miss is
// flown through where that adds fewer metres than it is worth and both new legs are free on the local map,
// so the way on from the photo is known (never into a pocket the planner would first have to find out of).
void Master::bend_through_photos(FollowedPath* P) const {
  P->photo.assign(P->nodes.size(), -1);
  P->vias = 0;
  P->via_extra_m = 0.0;
  const Target& target = detour()->target;
  if (!opts_.refly_missed || opts_.photo_weight_m <= 0.0 || target.inc < 0) return;
  const double s_from = project().s - opts_.photo_tolerance_m, s_to = inc_[target.inc].s + 1e-6;
  // With substitute sets a photo is taken on the way only at its own position (shifted, its ground is lost).
  const double limit = substitutes_on() ? 0.0 : refly_shift_limit_m();
  for (std::size_t i = 0; i < photos_.size(); ++i) {
    const PhotoRecord& r = photos_[i];
    if (r.state != PhotoRecord::State::kPending || r.s < s_from || r.s > s_to) continue;
    if (std::find(via_dropped_.begin(), via_dropped_.end(), static_cast<int>(i)) != via_dropped_.end()) continue;
    const auto q = reachable_photo_position(*map_, rules_.rim_value, r.planned.head<2>(), limit);
    if (!q) continue;  // in an inflated zone: the re-fly after the detour reports it
    double best = kInf;
    std::size_t at = 0;
    for (std::size_t k = P->cur; k < P->nodes.size(); ++k) {
      const Eigen::Vector2d a = k == P->cur ? pos2() : P->nodes[k - 1], b = P->nodes[k];
      if ((k == P->cur ? escape_scan(a, *q) : scan_segment(*map_, a, *q, rules_)).blocked) continue;
      if (scan_segment(*map_, *q, b, rules_).blocked) continue;
      const double extra = via_extra_m(*map_, rules_, a, *q, b);
      if (extra >= best) continue;
      if (opts_.speed_profile) {
        // A bend the drone cannot brake for at its speed (the photo's corner is a stop for the camera, or
        // too sharp for the speed) would carry it on past the photo, toward what the path went round.
        std::vector<Eigen::Vector2d> way(P->nodes.begin() + static_cast<long>(P->cur), P->nodes.end());
        way.insert(way.begin() + static_cast<long>(k - P->cur), *q);
        if (!way_flyable(way)) continue;
      }
      best = extra, at = k;
    }
    if (best >= opts_.photo_weight_m) continue;
    P->nodes.insert(P->nodes.begin() + static_cast<long>(at), *q);
    P->photo.insert(P->photo.begin() + static_cast<long>(at), static_cast<int>(i));
    ++P->vias;
    P->via_extra_m += best;
  }
}

bool Master::photo_ahead(const FollowedPath& P) const {
  for (std::size_t k = P.cur; k < P.photo.size(); ++k)
    if (P.photo[k] >= 0 && photos_[P.photo[k]].state == PhotoRecord::State::kPending) return true;
  return false;
}

double Master::photo_cost(const PathCost& c, const FollowedPath& P) const {
  return c.cost + P.via_extra_m - opts_.photo_weight_m * P.vias;
}

std::optional<Master::Target> Master::via_photo() const {
  const Target& target = detour()->target;
  if (!opts_.refly_missed || opts_.photo_weight_m <= 0.0 || target.inc < 0) return std::nullopt;
  FollowedPath straight{{target.position.head<2>()}, 0, 0};
  bend_through_photos(&straight);
  for (std::size_t k = 0; k < straight.photo.size(); ++k)
    if (straight.photo[k] >= 0) {
      const PhotoRecord& r = photos_[straight.photo[k]];
      return Target{Eigen::Vector3d(straight.nodes[k].x(), straight.nodes[k].y(), r.planned.z()), -1, straight.photo[k],
                    true, target.inc};
    }
  return std::nullopt;
}

void Master::take_photo_on_the_way(double t, FollowedPath& P, std::size_t k) {
  const int i = P.photo[k];
  P.photo[k] = -1;
  --P.vias;
  PhotoRecord& r = photos_[i];
  if (r.state != PhotoRecord::State::kPending) return;
  r.refly_position = Eigen::Vector3d(P.nodes[k].x(), P.nodes[k].y(), r.planned.z());
  r.refly_shift_m = (P.nodes[k] - r.planned.head<2>()).norm();
  take_photo(i, false);
  set_mode(t, Mode::kAvoiding, "photo " + std::to_string(i) + " taken on the detour's way (path " +
                                   std::to_string(P.plan_id) + " bent through it)", true);
}

void Master::note_progress(double t, bool have_path) {
  Detour& dt = active_detour();
  if (have_path) dt.no_path_since = -1.0;
  else if (dt.no_path_since < 0.0) dt.no_path_since = t;
  const double d = (dt.target.position - pos()).norm();
  if (d < dt.best_distance - opts_.progress_m) {
    dt.best_distance = d;
    dt.progress_t = t;
  }
}

int Master::first_free_inc(int from) const {
  for (int j = std::max(from, 0); j < static_cast<int>(inc_.size()); ++j) {
    const Eigen::Vector3d& p = inc_[j].position;
    if (map_->value_at(p.x(), p.y(), cell::kUnknown) < rules_.rim_value) return j;
  }
  return -1;
}

void Master::abort_mission(double t, const std::string& why) {
  deactivate_request();
  path_cost_ = 0.0;
  go(t, ms::Aborted{pos()}, why);
}

// The no-path ladder. A detour that has had no valid path for escalate_after_s, or has not come
// progress_m closer to its target for stuck_s, takes the next step, each named in the status:
// grow the map; let the planner cross outer-rim cells (a drone that got into a pocket through the
// rim leaves the way it came); re-target past the blocked part; plan on everything seen; skip the
// blocked segment (the next leg, e.g. the next stripe; the last waypoint of a line), or abort when
// nothing of the mission is left to fly.
// What each of the ladder's map steps lets the planner do (the status names it).
static const char* map_step_note(Escalation e) {
  switch (e) {
    case Escalation::kGrowMap: return "local map grown to its largest";
    case Escalation::kCrossRim: return "the planner may cross outer-rim cells";
    case Escalation::kWholeMap: return "planning on everything seen";
    default: return "";
  }
}

bool Master::escalate_if_stuck(double t) {
  Detour& d = active_detour();  // (not used after a skip begins a new detour)
  const bool no_path = d.no_path_since >= 0.0 && t - d.no_path_since >= opts_.escalate_after_s;
  if (d.target.inc < 0) {
    // A re-fly has its own timeout (refly_timeout_s, refly_no_path_s), but a stop without a valid path climbs the
    // ladder's map steps: the map cropped round drone and stop often holds no way round the building between them
    // (held-back buildings line w90 waited out the 60 s timeout at two stops in a row, "waiting for a path").
    if (!opts_.refly_ladder || d.target.photo < 0 || d.target.via || !no_path ||
        photos_[d.target.photo].state == PhotoRecord::State::kPending)  // a dead end's stop: dropped instead
      return false;
    const Escalation next = d.escalation == Escalation::kNone       ? Escalation::kGrowMap
                            : d.escalation == Escalation::kGrowMap  ? Escalation::kCrossRim
                            : d.escalation == Escalation::kCrossRim ? Escalation::kWholeMap
                                                                    : Escalation::kNone;
    if (next == Escalation::kNone) return false;
    const std::string why = "no valid path to re-fly stop for " + fmt(t - d.no_path_since, 1) + " s";
    d.escalation = next;
    d.no_path_since = t;
    set_mode(t, Mode::kAvoiding,
             "escalation " + std::to_string(static_cast<int>(next)) + " (" + escalation_name(next) + "): " + why + "; " +
                 map_step_note(next),
             true);
    send_request(t, false);
    return true;
  }
  const bool stuck = t - d.progress_t >= opts_.stuck_s;
  if (!no_path && !stuck) return false;
  const std::string why = no_path ? "no valid path for " + fmt(t - d.no_path_since, 1) + " s"
                                  : "no progress toward the target for " + fmt(t - d.progress_t, 1) + " s";
  auto step_to = [&](Escalation e, const std::string& what) {
    d.escalation = e;
    d.no_path_since = no_path ? t : d.no_path_since;
    d.progress_t = t;
    d.best_distance = (d.target.position - pos()).norm();
    set_mode(t, Mode::kAvoiding,
             "escalation " + std::to_string(static_cast<int>(e)) + " (" + escalation_name(e) + "): " + why + "; " + what,
             true);
  };
  const int n = static_cast<int>(inc_.size());
  const Target target = d.target;
  switch (d.escalation) {
    case Escalation::kNone:
      step_to(Escalation::kGrowMap, map_step_note(Escalation::kGrowMap));
      send_request(t, false);
      return true;
    case Escalation::kGrowMap:
      step_to(Escalation::kCrossRim, map_step_note(Escalation::kCrossRim));
      send_request(t, false);
      return true;
    case Escalation::kCrossRim: {
      int from = target.inc + 1;
      while (from < n && inc_[from].s < inc_[target.inc].s + opts_.retarget_ahead_m) ++from;
      const int j = first_free_inc(from);
      if (j >= 0 && j != target.inc) {
        d.target = Target{inc_[j].position, j, -1};
        d.path.reset();
        d.incoming.reset();
        deactivate_request();
        step_to(Escalation::kRetarget, "target moved on to incremental waypoint " + std::to_string(j));
        send_request(t, true);
        return true;
      }
      [[fallthrough]];
    }
    case Escalation::kRetarget:
      step_to(Escalation::kWholeMap, map_step_note(Escalation::kWholeMap));
      send_request(t, false);
      return true;
    case Escalation::kWholeMap:
    case Escalation::kSkip: {
      // The next leg after the target's (the next stripe); on the last leg, the last waypoint.
      int j = -1;
      for (int q = target.inc + 1; q < n; ++q)
        if (inc_[q].leg != inc_[target.inc].leg) {
          j = first_free_inc(q);
          break;
        }
      if (j < 0 && target.inc != n - 1 && first_free_inc(n - 1) == n - 1) j = n - 1;
      if (j < 0) {
        abort_mission(t, "escalation 5 (skip segment): " + why + " at the last leg; nothing of the mission is left to fly");
        return true;
      }
      SkippedSegment sk;
      sk.t = t;
      sk.from_inc = k_;
      sk.to_inc = j;
      sk.from = inc_[std::min(k_, n - 1)].position;
      sk.to = inc_[j].position;
      // Photos still pending between the last waypoint passed and the new target go with it (those
      // missed earlier in this detour keep their re-fly chance).
      const double s_from = inc_[std::max(0, std::min(k_, n - 1) - 1)].s;
      for (std::size_t i = 0; i < photos_.size(); ++i) {
        PhotoRecord& r = photos_[i];
        if (r.state == PhotoRecord::State::kPending && r.s >= s_from - 1e-6 && r.s < inc_[j].s - 1e-6) {
          r.state = PhotoRecord::State::kGivenUp;
          sk.photos.push_back(static_cast<int>(i));
        }
      }
      photos_given_up_ += static_cast<int>(sk.photos.size());
      std::string list;
      for (int p : sk.photos) list += (list.empty() ? "" : ",") + std::to_string(p);
      sk.reason = "escalation 5 (skip segment): " + why + "; skipped segment from incremental waypoint " +
                  std::to_string(sk.from_inc) + " " + fmt_xy(sk.from.head<2>()) + " to " + std::to_string(j) + " " +
                  fmt_xy(sk.to.head<2>()) + ", photos given up: " + (list.empty() ? "none" : list);
      skipped_.push_back(sk);
      k_ = j;
      missed_mark_ = missed_order_.size();
      begin_detour(t, Target{inc_[j].position, j, -1}, sk.reason, true);
      set_mode(t, Mode::kAvoiding, sk.reason, true);
      active_detour().cause.clear();
      return true;
    }
  }
  return false;
}

SetpointOut Master::detour_step(double t) {
  Detour* d = &active_detour();
  // A rounded corner at the target passes up to corner_cut_m inside it.
  const bool tour_stop = d->target.photo >= 0 && !d->target.via;  // a stop of the re-fly tour (the queue's front)
  if (tour_stop) {
    // Further stops of the tour the drone passes now with their heading are taken on the way.
    const std::string passing = stops_in_passing();
    if (!passing.empty()) d->cause += (d->cause.empty() ? "" : "; ") + passing.substr(2) + ", still re-flying missed photo " +
                                      std::to_string(d->target.photo);
  }
  // The speed profile rounds a node (up to corner_cut_m inside it) or overshoots its stop by the lag.
  const double accept = opts_.acceptance_m + (profile_ ? opts_.corner_cut_m : 0.0);
  const double tol = d->target.photo >= 0 ? (tour_stop ? stop_tolerance(d->target.photo) : trigger_tolerance()) : accept;
  const bool reached_now = !(d->target.photo >= 0)         ? reached(d->target.position, tol)
                           : tour_stop && photos_[d->target.photo].substitute ? reached(d->target.position, tol)
                                                                              : photo_reached(d->target.position, tol);
  if (reached_now) {
    if (tour_stop) {
      PhotoRecord& r = photos_[d->target.photo];
      // A substitute was chosen with the leg's heading: turn to it there (the position is free) before the trigger,
      // unless the drone arrives so (then it is taken in passing, without a stop). The footprint is the same
      // facing either way: the nearer of the heading and its opposite.
      const double want = std::remainder(vehicle_->yaw - r.substitute_yaw, M_PI);
      if (r.substitute && std::abs(want) > kSubstituteYawTol) {
        if (r.turn_since < 0.0) r.turn_since = t;
        if (t - r.turn_since < kSubstituteTurnS) {
          activity_ = "turning to the chosen heading for substitute photo " + std::to_string(d->target.photo);
          yaw_hold_ = vehicle_->yaw - want;
          SetpointOut sp = setpoint_at(d->target.position);
          sp.max_speed = std::min(sp.max_speed, opts_.look_speed_mps);
          return sp;
        }
      }
      r.turn_since = -1.0;
    }
    return finish_detour(t);
  }
  if (d->target.photo >= 0) {
    const int i = d->target.photo;
    PhotoRecord& r = photos_[i];
    std::string why;
    const Eigen::Vector3d& p = d->target.position;
    if (map_->value_at(p.x(), p.y(), cell::kUnknown) >= rules_.rim_value) {
      // More of the obstacle was seen and covers the re-fly position: the closest free one (or pair) again.
      const double limit = substitutes_on() ? 0.0 : refly_shift_limit_m();
      if (!d->target.via) {
        // The set is chosen on the local map, which the mapper crops round the drone and its target: on a line, first
        // a map that holds the photo's ground (for at most kSetMapWaitS; a survey's footprint seldom fits). World 1: the map round the stop before, still
        // the master's when the tour turned to photo 3's, held half its ground; the new set saw 44.8 % and the
        // photo was given up.
        // (rechoose_sets' stop for a map round the photo: one that holds the positions too.)
        const bool map_wait = !refly_.empty() && refly_.front().photo == i && refly_.front().map_wait;
        if (tight_triggers() && !ground_in_map(i, map_wait ? view_margin(i) : kSetMapMarginM)) {
          if (set_map_wait_t_ < 0.0) set_map_wait_t_ = t;
          if (t - set_map_wait_t_ < kSetMapWaitS) {
            activity_ = "waiting for a map round photo " + std::to_string(i) + " to choose its set";
            return setpoint_at(pos());
          }
        }
        set_map_wait_t_ = -1.0;
        deactivate_request();
        if (map_wait) {
          // rechoose_sets' stop: the set chosen again on this map, or the one chosen on the map before if that
          // sees more and its positions are still free.
          refly_.pop_front();
          std::optional<Replacement> q = replacement_for(i);
          const auto before = rechoice_before_.find(i);
          if (before != rechoice_before_.end()) {
            const std::optional<Replacement>& b = before->second;
            auto free_at = [&](const Eigen::Vector3d& v) { return map_->value_at(v.x(), v.y(), cell::kUnknown) < rules_.rim_value; };
            const bool b_free = b && free_at(b->first) && std::all_of(b->more.begin(), b->more.end(), free_at);
            if (b_free && (!q || (q->partial && b->share > q->share))) q = b;
            rechoice_before_.erase(before);
          }
          return next_leg(t, "photo " + std::to_string(i) + "'s set chosen again on a map round it" + rechoose_photo(i, q));
        }
        // The set is kept: this position is dropped and the set topped up (or, failing that, replaced).
        const std::string where = "the re-fly position " + fmt_xy(p.head<2>()) + " of photo " + std::to_string(i);
        std::string note;
        if (const auto lost = replace_blocked_stop(&note))
          return next_leg(t, give_up_photo(i, "its position is no longer free and " + *lost));
        return next_leg(t, where + " is no longer free" + note);
      }
      if (const auto q = reachable_photo_position(*map_, rules_.rim_value, r.planned.head<2>(), limit)) {
        r.refly_position = Eigen::Vector3d(q->x(), q->y(), r.planned.z());
        r.refly_shift_m = (*q - r.planned.head<2>()).norm();
        d->target.position = *r.refly_position;
        d->path.reset();
        d->incoming.reset();
        deactivate_request();
      } else {
        why = "its position is no longer free and no free cell lies within " + fmt(limit, 1) + " m of it";
      }
    }
    if (d->target.via) {
      // A photo on the way is worth only a short detour: dropped when the ladder would take its first step.
      if (why.empty() && d->no_path_since >= 0.0 && t - d->no_path_since >= opts_.escalate_after_s)
        why = "no valid path for " + fmt(t - d->no_path_since, 1) + " s";
      if (why.empty() && t - d->progress_t >= opts_.stuck_s)
        why = "no progress toward it for " + fmt(t - d->progress_t, 1) + " s";
      if (!why.empty()) {
        via_dropped_.push_back(i);
        deactivate_request();
        return after_via(t, d->target, "photo " + std::to_string(i) + " no longer taken on the way: " + why);
      }
    } else if (why.empty() && r.state == PhotoRecord::State::kPending && d->no_path_since >= 0.0 &&
               t - d->no_path_since >= opts_.escalate_after_s) {
      // A dead end's stop (dead_end_stops) is worth only a short wait, like a photo on the way: the set after the
      // detour is still to come. (Held-back buildings line w100: two rounds of them climbed the whole ladder, 19 s
      // each, with no way to them.)
      why = "no valid path for " + fmt(t - d->no_path_since, 1) + " s";
    } else if (why.empty() && t - d->start_t > opts_.refly_timeout_s) {
      why = "re-fly timed out after " + fmt(opts_.refly_timeout_s, 0) + " s";
    } else if (why.empty() && opts_.refly_no_path_s > 0.0 && d->no_path_since >= 0.0 &&
               t - d->no_path_since >= opts_.refly_no_path_s) {
      // Counted from the ladder's last map step (escalate_if_stuck): waiting out the whole timeout at each such stop
      // cost held-back buildings line w90 two minutes, and the mission its time limit.
      why = "no valid path to its stop for " + fmt(t - d->no_path_since, 1) + " s";
    }
    if (!why.empty()) {
      drop_stops(i);
      deactivate_request();
      if (r.state == PhotoRecord::State::kPending) {  // a dead end's stops (dead_end_stops): the rest after the detour
        end_dead_end_round_if_empty(i);
        return next_leg(t, "photo " + std::to_string(i) + "'s dead-end stops dropped: " + why);
      }
      return next_leg(t, give_up_photo(i, why));
    }
  }
  if (d->target.inc >= 0) {
    // More of the obstacle was seen and covers the target: move on to the next free waypoint.
    const Eigen::Vector3d& p = d->target.position;
    if (map_->value_at(p.x(), p.y(), cell::kUnknown) >= rules_.rim_value) {
      const int j = next_free_inc(d->target.inc + 1);
      d->cause = "target incremental waypoint " + std::to_string(d->target.inc) +
                 " is no longer free; detour to incremental waypoint " + std::to_string(j);
      d->target = Target{inc_[j].position, j, -1};
      d->path.reset();
      d->incoming.reset();
      deactivate_request();
      send_request(t, true);
      set_mode(t, Mode::kAvoiding, d->cause, true);  // a new target is worth a status even in the same mode
      d->cause.clear();
    }
  }
  if (escalate_if_stuck(t) && state() == StateKind::kAborted) {
    activity_ = "mission aborted: holding";
    return setpoint_at(std::get<ms::Aborted>(state_).position);
  }
  d = &active_detour();  // the ladder's skip begins a new detour
  // A new detour or target (cause set) is recorded even in the same mode (one re-fly after another).
  auto reason = [&](const std::string& what) { return d->cause.empty() ? what : d->cause + "; " + what; };
  // A detour to the line (not a photo's) may be about to leave a dead end that sees a photo's ground: checked as the
  // map shows more of it (in the U the way out is found only after 20-40 s).
  if (d->target.inc >= 0 && !d->target.via && t - dead_end_check_t_ >= kDeadEndCheckS) {
    dead_end_check_t_ = t;
    if (const std::string early = dead_end_stops(d->target.inc); !refly_.empty()) {
      deactivate_request();
      return next_leg(t, reason("the way to incremental waypoint " + std::to_string(d->target.inc) + " leaves a dead end") + early);
    }
  }
  const Eigen::Vector2d p2 = pos2(), t2 = d->target.position.head<2>();
  consume_incoming();

  const SegmentScan direct = escape_scan(p2, t2);
  // (Not while off course: a gust's way back to the line is its own business. With the speed profile also
  // then: the way back from round a zone is off course until it meets the line, and a photo it passes just
  // beyond the zone's corner, missed by a few centimetres, cost a U-turn back to it: world 1's photo 8.)
  if (!direct.blocked && d->target.inc >= 0 && (opts_.speed_profile || project().distance <= opts_.off_course_m)) {
    if (const auto via = via_photo()) {
      // A photo just beside the free way to the target: through it first (the mission goes on from there).
      const std::string why = (d->cause.empty() ? "" : d->cause + "; ") + "through photo " + std::to_string(via->photo) +
                              " on the way to incremental waypoint " + std::to_string(d->target.inc);
      deactivate_request();
      begin_detour(t, *via, why, false);
      return detour_step(t);
    }
  }
  // With the speed profile, a followed path bent through a pending photo ahead is kept while the direct way
  // (free now) would pass the photo by: world 1 at 6 m/s left the bend through photo 8 for the direct way and
  // flew back to the photo, two U-turns.
  const bool keep_bend = opts_.speed_profile && d->path && photo_ahead(*d->path) &&
                         path_cost(*map_, p2, d->path->nodes, d->path->cur, rules_).valid;
  if (!direct.blocked && !keep_bend) {
    set_mode(t, Mode::kReturning, reason("direct way to the target is free"), !d->cause.empty());
    d->cause.clear();
    activity_ = "flying directly to the target";
    path_cost_ = (t2 - p2).norm();
    note_progress(t, true);
    if (d->request && opts_.request_resend_s > 0.0 && t - d->request->sent_t >= opts_.request_resend_s)
      send_request(t, false);
    std::vector<Eigen::Vector3d> way{d->target.position};
    const std::string cut = append_way_on(d->target, &way);
    set_way("direct " + std::to_string(d->target.inc) + " " + std::to_string(d->target.photo) + cut, way);
    if (d->target.via && substitutes_on()) hold_photo_heading(photo_leg_yaw(d->target.photo), t2);
    // (A line with sets: a detour's target on the line is flown through too, not crept up to: lockstep world 1 took
    // 5-7 s for the last 1.5 m to each.)
    return tour_stop ? stop_setpoint() : through_setpoint(d->target.position, tight_triggers() && (d->target.via || d->target.inc >= 0), kStopLeadM);
  }
  if (!d->request) send_request(t, true);
  else if (opts_.request_resend_s > 0.0 && t - d->request->sent_t >= opts_.request_resend_s) send_request(t, false);

  if (d->path) {
    FollowedPath& P = *d->path;
    for (;;) {
      const double d = (P.nodes[P.cur] - p2).norm();
      bool taken = false;
      if (P.photo[P.cur] >= 0 && photo_reached(Eigen::Vector3d(P.nodes[P.cur].x(), P.nodes[P.cur].y(), pos().z()),
                                               trigger_tolerance())) {
        take_photo_on_the_way(t, P, P.cur);
        taken = opts_.speed_profile;  // the node's photo is what it was there for (the profile rounds it)
      }
      // A node counts as reached within acceptance_m only when the way on to the next one is free
      // from here: a path turning round a zone's corner is flown to the corner itself.
      if (P.cur + 1 < P.nodes.size() && (d <= accept || taken) && P.photo[P.cur] < 0 &&
          !escape_scan(p2, P.nodes[P.cur + 1]).blocked)
        ++P.cur;
      else {
        // With the profile, a node the drone has passed (the path's start, behind it by the planner's
        // latency) moves on along its segment instead of turning the drone back to it.
        if (profile_ && P.cur + 1 < P.nodes.size() && d <= accept && P.photo[P.cur] < 0) {
          const Eigen::Vector2d a = P.nodes[P.cur], seg = P.nodes[P.cur + 1] - a;
          const double len = seg.norm(), along = len > 1e-9 ? (p2 - a).dot(seg) / len : 0.0;
          if (along > 0.0 && along + opts_.acceptance_m < len) P.nodes[P.cur] = a + seg / len * (along + opts_.acceptance_m);
        }
        break;
      }
    }
    P.cur = skip_nodes(P.nodes, P.cur, &P.photo);
    const PathCost c = path_cost(*map_, p2, P.nodes, P.cur, rules_);
    if (c.valid) {
      set_mode(t, Mode::kAvoiding, reason("following planner path " + std::to_string(P.plan_id)), !d->cause.empty());
      d->cause.clear();
      activity_ = "following path " + std::to_string(P.plan_id) + " node " + std::to_string(P.cur) + "/" +
                  std::to_string(P.nodes.size() - 1);
      path_cost_ = c.cost;
      note_progress(t, true);
      std::vector<Eigen::Vector3d> way;
      for (std::size_t k = P.cur; k < P.nodes.size(); ++k)
        way.emplace_back(P.nodes[k].x(), P.nodes[k].y(), d->target.position.z());
      const std::string cut = append_way_on(d->target, &way);
      set_way("path " + std::to_string(P.plan_id) + " node " + std::to_string(P.cur) + cut, way);
      // A photo on the way is taken with its leg's heading, like the others of its stripe (not across a wedge).
      if (P.photo[P.cur] >= 0 && substitutes_on()) hold_photo_heading(photo_leg_yaw(P.photo[P.cur]), P.nodes[P.cur]);
      const Eigen::Vector3d node(P.nodes[P.cur].x(), P.nodes[P.cur].y(), d->target.position.z());
      // A line's photo node, taken within trigger_tolerance(), is flown through (no creeping the last metre).
      SetpointOut sp = through_setpoint(node, P.photo[P.cur] >= 0 && tight_triggers() && (node.head<2>() - p2).norm() <= opts_.photo_tolerance_m, kStopLeadM);
      if (opts_.sight_cap && !opts_.speed_profile) {
        const std::vector<Eigen::Vector2d> ahead(P.nodes.begin() + static_cast<std::ptrdiff_t>(P.cur), P.nodes.end());
        sight_cap(ahead, &sp);
      }
      return sp;
    }
    d->path.reset();
  }
  set_mode(t, Mode::kAvoiding, reason("waiting for a path"), !d->cause.empty());
  d->cause.clear();
  path_cost_ = -1.0;  // none
  note_progress(t, false);
  // No valid path: stop if the braking distance ahead is blocked, else creep up to the block and wait.
  const double v = speed_h();
  const double brake = braking_distance(v, opts_.brake_accel, opts_.brake_jerk) + opts_.brake_margin_m;
  const Eigen::Vector2d dir =
      v > kSlow ? Eigen::Vector2d(vehicle_->velocity.head<2>() / v) : Eigen::Vector2d((t2 - p2).normalized());
  if (scan_segment(*map_, p2, p2 + dir * brake, rules_, true).blocked) {
    activity_ = "braking: blocked within " + fmt(brake, 1) + " m and no valid path";
    return setpoint_at(pos());
  }
  const double go = std::max(0.0, direct.blocked_at - 1.5 * opts_.brake_margin_m);
  activity_ = "waiting for a path, holding " + fmt(go, 1) + " m short of the block";
  const Eigen::Vector2d stop = p2 + (t2 - p2).normalized() * go;
  return setpoint_at(Eigen::Vector3d(stop.x(), stop.y(), d->target.position.z()));
}

void Master::consume_incoming() {
  Detour& d = active_detour();
  if (!d.incoming) return;
  PathMsg msg = std::move(*d.incoming);
  d.incoming.reset();
  if (msg.status != 0 || msg.points.empty()) {
    ++paths_rejected_;
    return;
  }
  std::vector<Eigen::Vector2d> nodes = msg.points;
  const Eigen::Vector2d t2 = d.target.position.head<2>();
  if ((nodes.back() - t2).norm() > 1e-6) nodes.push_back(t2);
  PathCost incoming = smoothed_path_cost(*map_, pos2(), nodes, 0, rules_);
  PathCost current = d.path ? smoothed_path_cost(*map_, pos2(), d.path->nodes, d.path->cur, rules_) : PathCost{};
  FollowedPath in{std::move(nodes), 0, msg.plan_id};
  // With the profile, bent from the node the drone flies to (never before the path's start, which lies behind
  // it: a bend there turns the drone round).
  if (opts_.speed_profile) in.cur = skip_nodes(in.nodes, 0);
  bend_through_photos(&in);
  // Photos against metres: each photo a path takes on its way is worth photo_weight_m.
  if (incoming.valid) incoming.cost = photo_cost(incoming, in);
  if (current.valid) current.cost = photo_cost(current, *d.path);
  if (should_replace(current, incoming, opts_.hysteresis_m)) {
    in.cur = skip_nodes(in.nodes, in.cur, &in.photo);
    d.path = std::move(in);
    ++paths_accepted_;
  } else {
    ++paths_rejected_;
  }
}

SetpointOut Master::finish_detour(double t) {
  // The detour stays the state until next_leg replaces it (by a re-fly, or the mission).
  deactivate_request();
  Detour& d = active_detour();
  d.path.reset();
  d.incoming.reset();
  const Target done = d.target;
  if (done.inc >= 0) {
    for (int j = k_; j <= done.inc; ++j) pass_inc(j);
    k_ = std::max(k_, done.inc + 1);
    std::string why = "detour target (incremental waypoint " + std::to_string(done.inc) + ") reached";
    if (opts_.refly_missed && opts_.refly_when == "after_detour") why += queue_refly(false);
    return next_leg(t, why);
  }
  if (done.via) {
    PhotoRecord& r = photos_[done.photo];
    if (r.state == PhotoRecord::State::kPending) {
      r.refly_position = done.position;
      r.refly_shift_m = (done.position - r.planned).head<2>().norm();
      take_photo(done.photo, false);
    }
    return after_via(t, done, "photo " + std::to_string(done.photo) + " taken on the detour's way");
  }
  DETOUR_DEMAND(!refly_.empty() && refly_.front().photo == done.photo);  // a re-fly flies the queue's front
  const ReflyStop stop = refly_.front();
  refly_.pop_front();
  std::string why = trigger_stop(stop);
  return next_leg(t, why + stops_in_passing());
}

SetpointOut Master::after_via(double t, Target via, const std::string& why) {
  // The mission goes on from abreast of the photo: the incremental waypoints up to it (not beyond the
  // detour's target) are passed. (Taken up at the waypoint the detour had begun at, behind the drone, the
  // mission went back there, and where an obstacle blocked that way a new detour went backwards and the
  // old detour was flown again: the 240 s time-outs of the 10 m surveys of world seeds 12 and 13.)
  const int n = static_cast<int>(inc_.size());
  const double s_photo = photos_[via.photo].s;
  const int first = k_;
  while (k_ < std::min(via.then_inc, n) && inc_[k_].s <= s_photo + 1e-6) pass_inc(k_++);
  std::string w = why;
  if (k_ > first) {
    w += "; on from incremental waypoint " + std::to_string(k_);
    if (opts_.refly_missed && opts_.refly_when == "after_detour") w += queue_refly(false);
  }
  return next_leg(t, w);
}

SetpointOut Master::next_leg(double t, const std::string& why_in) {
  const std::string why = why_in + rechoose_sets();
  if (!refly_.empty()) {
    const ReflyStop& s = refly_.front();
    const int i = s.photo;
    PhotoRecord& r = photos_[i];
    at_stop(s);
    r.substitute_yaw = s.yaw;
    std::string what = "; re-flying missed photo " + std::to_string(i);
    if (r.state == PhotoRecord::State::kPending) {
      what = "; flying to photo " + std::to_string(i) + "'s dead-end position " + fmt_xy(s.position.head<2>());
    } else if (r.refly_set_size > 0 || r.substitute) {
      const int k = static_cast<int>(r.set_taken.size()) + 1;
      what += ", " + std::to_string(k) + " of " + std::to_string(std::max(r.refly_set_size, 1)) +
              (r.substitute ? " substitutes " : " ") + fmt_xy(s.position.head<2>());
    } else if (r.refly_shift_m > 0.0) {
      what += " from " + fmt(r.refly_shift_m, 1) + " m beside it (its position is in an inflated zone)";
    }
    begin_detour(t, Target{s.position, -1, i}, why + what, false);
    return detour_step(t);
  }
  go(t, ms::Mission{}, why + "; back on the mission line");
  return mission_step(t);
}

void Master::send_request(double t, bool new_id) {
  Detour* d = detour();  // the state's, or the one a hold resumes
  DETOUR_DEMAND(d != nullptr);  // only a detour asks the planner
  // A new demand on the planner, unless a request was withdrawn in this very step (a new target).
  if (!d->request && deactivated_t_ != last_step_t_) request_begin_t_ = t;
  if (new_id || !d->request) d->request = master_state::Request{next_request_id_++, t, -1};
  d->request->sent_t = t;
  requests_out_.push_back({d->request->id, true, d->escalation, pos(), d->target.position});
}

void Master::deactivate_request(const std::optional<Eigen::Vector3d>& named) {
  Detour* d = detour();
  if (!d || !d->request) return;
  deactivated_t_ = last_step_t_;
  requests_out_.push_back({d->request->id, false, d->escalation, pos(), named.value_or(d->target.position)});
  d->request.reset();
}

// ---- photos ---------------------------------------------------------------------------------

void Master::take_photo(int i, bool reflown) {
  PhotoRecord& r = photos_[i];
  r.state = reflown ? PhotoRecord::State::kReflown : PhotoRecord::State::kTaken;
  r.actual = pos();
  r.actual_yaw = vehicle_->yaw;
  triggers_out_.push_back({i, r.planned, r.actual, reflown});
}

void Master::pass_inc(int j) {
  // Photos up to a passed incremental waypoint are taken now (hovering within tolerance) or missed.
  for (std::size_t i = 0; i < photos_.size(); ++i) {
    PhotoRecord& r = photos_[i];
    if (r.state != PhotoRecord::State::kPending || r.s > inc_[j].s + 1e-6) continue;
    if (reached(r.planned, trigger_tolerance())) {
      take_photo(static_cast<int>(i), false);
    } else if (tight_triggers() && j + 1 < static_cast<int>(inc_.size()) && reached(r.planned, opts_.photo_tolerance_m) &&
               (r.planned - pos()).head<2>().dot(vehicle_->velocity.head<2>()) > 0.0) {
      // A line's photo still ahead, the waypoint at it passed within acceptance_m: taken at its closest approach
      // (update_photos), not missed (world 2's photo 3, re-flown from the mission's end, 36 s).
    } else {
      r.state = PhotoRecord::State::kMissed;
      missed_order_.push_back(static_cast<int>(i));
    }
  }
}

void Master::update_photos(double dt) {
  const int n = static_cast<int>(inc_.size());
  const Detour* d = detour();
  const int goal = d && d->target.inc >= 0 ? d->target.inc : std::min(k_, n - 1);
  const double s_limit = inc_[goal].s + opts_.photo_tolerance_m;
  const Eigen::Vector3d v = vehicle_->velocity;
  const double speed = v.norm();
  for (std::size_t i = 0; i < photos_.size() && photos_[i].s <= s_limit; ++i) {
    const PhotoRecord& r = photos_[i];
    if (r.state != PhotoRecord::State::kPending || !reached(r.planned, trigger_tolerance())) continue;
    // While avoiding, only a photo whose position is free (one in an inflated zone is re-flown from beside it).
    if (mode() == Mode::kAvoiding && map_->value_at(r.planned.x(), r.planned.y(), cell::kUnknown) >= rules_.rim_value) continue;
    // Trigger at the closest approach: when it falls within the next half step (or the drone hovers).
    const double ahead = (r.planned - pos()).dot(v) / std::max(speed, 1e-9);
    // (Hovering: at once, but a line's photo, still to be flown through, only within kLineExactM.)
    if ((speed < kSlow && (!tight_triggers() || reached(r.planned, kLineExactM))) || ahead <= 0.5 * speed * dt)
      take_photo(static_cast<int>(i), false);
  }
}

std::string Master::queue_refly(bool all) {
  std::vector<int> candidates;
  if (all) {
    for (std::size_t i = 0; i < photos_.size(); ++i)
      if (photos_[i].state == PhotoRecord::State::kMissed && !photos_[i].refly_failed &&
          stops_queued(static_cast<int>(i)) == 0)
        candidates.push_back(static_cast<int>(i));
  } else {
    for (std::size_t m = missed_mark_; m < missed_order_.size(); ++m)
      if (!photos_[missed_order_[m]].refly_failed) candidates.push_back(missed_order_[m]);
  }
  missed_mark_ = missed_order_.size();
  std::string notes;
  std::vector<ReflyStop> stops;
  for (int i : candidates) {
    const Eigen::Vector2d planned = photos_[i].planned.head<2>();
    if (passing_shots_suffice(i)) {
      PhotoRecord& r = photos_[i];
      r.state = PhotoRecord::State::kReflown;
      r.actual = r.set_taken.back().first;
      r.actual_yaw = r.set_taken.back().second;
      r.refly_set_size = static_cast<int>(r.set_taken.size());
      notes += "; " + note_substituted(i) + " shot in passing";
      continue;
    }
    const auto q = replacement_for(i);
    if (!q) {
      notes += "; " + give_up_photo(i, "its position " + fmt_xy(planned) + " is in an inflated zone (cell " +
                                           std::to_string(map_->value_at(planned.x(), planned.y(), cell::kUnknown)) +
                                           ") and " + no_replacement_reason(i));
      continue;
    }
    if (q->partial) {
      const std::string why = "its position " + fmt_xy(planned) + " is in an inflated zone and " +
                              no_replacement_reason(i) + "; " + kPartialSetNote;
      if (!fly_partial_first(i, why, &notes)) notes += "; " + give_up_photo(i, why);
    }
    for (const ReflyStop& s : assign_replacement(i, *q)) stops.push_back(s);
    assigning_ = stops;  // the next photo's set chooses none of these positions (substitutes_for)
  }
  assigning_.clear();
  if (stops.empty()) return notes;
  // One tour over every position of every set. After a detour it ends where the mission resumes; at the
  // end of the mission it is open.
  tour_end_.reset();
  if (!all && k_ < static_cast<int>(inc_.size())) tour_end_ = inc_[k_].position.head<2>();
  std::vector<Eigen::Vector2d> at;
  for (const ReflyStop& s : stops) at.push_back(s.position.head<2>());
  for (int k : tour_order(*map_, rules_, pos2(), at, tour_end_)) refly_.push_back(stops[k]);
  return notes;
}

const std::string& Master::note_substituted(int photo) {
  step_notes_.push_back("photo " + std::to_string(photo) + " replaced by " + std::to_string(photos_[photo].set_taken.size()) +
                        " substitutes");
  return step_notes_.back();
}

void Master::at_stop(const ReflyStop& s) {
  PhotoRecord& r = photos_[s.photo];
  r.refly_position = s.position;
  r.refly_shift_m = (s.position - r.planned).head<2>().norm();
  r.turn_since = -1.0;
}

int Master::stops_queued(int photo) const {
  return static_cast<int>(std::count_if(refly_.begin(), refly_.end(), [&](const ReflyStop& s) { return s.photo == photo; }));
}

void Master::drop_stops(int photo) {
  refly_.erase(std::remove_if(refly_.begin(), refly_.end(), [&](const ReflyStop& s) { return s.photo == photo; }),
               refly_.end());
}

double Master::stop_tolerance(int photo) const {
  // A substitute's footprint was counted substitute_margin_m smaller: it is triggered no farther off.
  return photos_[photo].substitute ? std::min(opts_.photo_tolerance_m, std::max(0.05, opts_.substitute_margin_m))
                                   : trigger_tolerance();
}

bool Master::tight_triggers() const {
  // A line's photos touch edge to edge: one taken d off its place leaves a strip d wide that no other photo sees
  // (world 1: photos on the detours' way, 0.6-1 m off, cost 2.8 % of the corridor). With sets on lines the photos
  // flown to (on a detour's way, through one beside the way, re-flown) are taken closer, and flown through.
  return substitutes_on() && mission_.footprint_m <= 0.0;
}

double Master::trigger_tolerance() const {
  return tight_triggers() ? std::min(opts_.photo_tolerance_m, kLineTriggerM) : opts_.photo_tolerance_m;
}

bool Master::photo_reached(const Eigen::Vector3d& at, double tol) const {
  if (!reached(at, tol)) return false;
  if (!tight_triggers() || reached(at, kLineExactM)) return true;
  // Within tol but short of the closest approach: on (through_setpoint flies through it).
  const Eigen::Vector2d v = vehicle_->velocity.head<2>();
  return v.norm() >= kSlow && (at.head<2>() - pos2()).dot(v) <= 0.0;
}

bool Master::heading_fits(const ReflyStop& s) const {
  return !photos_[s.photo].substitute || std::abs(std::remainder(vehicle_->yaw - s.yaw, M_PI)) <= kSubstituteYawTol;
}

namespace {
constexpr double kKnownNear_m = 1.0;  // known_way: the drone's own surroundings need not have been looked at
}  // namespace

SetpointOut Master::stop_setpoint() {
  const ReflyStop& s = refly_.front();
  const bool sub = photos_[s.photo].substitute;
  // A substitute with its chosen heading; a line's photo re-flown in place with its leg's (its footprint's).
  if (sub) hold_photo_heading(s.yaw, s.position.head<2>(), true);
  else if (tight_triggers()) hold_photo_heading(photo_leg_yaw(s.photo), s.position.head<2>(), true);
  SetpointOut sp = through_setpoint(s.position, !sub || std::abs(std::remainder(vehicle_->yaw - s.yaw, M_PI)) <= kStopLeadYawTol, tight_triggers() ? kTourLeadM : kStopLeadM);
  // Near the stop (within the stopping way and lead_clear_m), its surroundings must have been looked at, or the
  // drone slows to look_speed_mps until they are. A stop chosen free beside cells never in the image may lie at an
  // obstacle's unseen face (the kinematic loop: a substitute at a box's corner, flown to at 3.5 m/s with the camera
  // 48 deg off the way; the corner came into the map only as the drone overshot into it).
  const double dist = (s.position.head<2>() - pos2()).norm();
  if (opts_.lead_clear_m > 0.0 && dist > kKnownNear_m && sp.max_speed > opts_.look_speed_mps &&
      dist <= stop_need(sp.max_speed) + opts_.lead_clear_m && !clear_of_unseen(s.position.head<2>(), opts_.lead_clear_m)) {
    sp.max_speed = opts_.look_speed_mps;
    activity_ += "; the stop's surroundings not yet looked at: at most " + fmt(sp.max_speed, 1) + " m/s";
  }
  return sp;
}

bool Master::clear_of_unseen(const Eigen::Vector2d& c, double r) const {
  const double step = map_->resolution;
  for (double y = -r; y <= r + 1e-9; y += step)
    for (double x = -r; x <= r + 1e-9; x += step) {
      if (x * x + y * y > r * r) continue;
      const Eigen::Vector2d q = c + Eigen::Vector2d(x, y);
      if (!map_->contains(q.x(), q.y())) return false;
      if (map_->value_at(q.x(), q.y(), cell::kUnknown) >= rules_.blocked_value) continue;
      if (!seen(q)) return false;
    }
  return true;
}

SetpointOut Master::through_setpoint(const Eigen::Vector3d& at, bool lead, double lead_m) {
  const Eigen::Vector2d p2 = pos2(), t2 = at.head<2>();
  const double dist = (t2 - p2).norm();
  Eigen::Vector3d sp = at;
  if (dist > 1e-3 && lead) {
    // Held to a photo's heading, the lead goes beyond only over cells the camera has looked at; else (the way
    // beyond behind the camera) only within the drone's own surroundings (kKnownNear_m), enough not to creep.
    // And its end keeps lead_clear_m (d_safe) from cells never looked at: the longest lead (lead_m, then a metre
    // shorter each) that does, or 1 m. (Held-back forest line w94: a lead 4 m beyond a stop, over cells seen free, ended
    // 2.1 m from a pillar never in the image; the drone set off toward it and braked 0.82 m from it, airframe.)
    const Eigen::Vector2d dir = (t2 - p2) / dist, beyond = t2 + dir * lead_m;
    if (!escape_scan(p2, beyond).blocked && (!yaw_hold_ || known_way(p2, beyond))) {
      double lm = lead_m;
      if (yaw_hold_ && opts_.lead_clear_m > 0.0)
        while (lm > 1.0 + 1e-9 && !clear_of_unseen(t2 + dir * lm, opts_.lead_clear_m)) lm = std::max(1.0, lm - 1.0);
      sp.head<2>() = t2 + dir * lm;
    } else if (yaw_hold_ && dist < kKnownNear_m) {
      const Eigen::Vector2d near = t2 + dir * std::min(lead_m, kKnownNear_m - dist);
      if (!escape_scan(p2, near).blocked) sp.head<2>() = near;
    }
  }
  return setpoint_at(sp);
}

bool Master::known_way(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const double len = (b - a).norm(), step = 0.25 * map_->resolution;
  for (double u = 0.0; u <= len + 1e-9; u += step) {
    const Eigen::Vector2d q = len > 1e-9 ? Eigen::Vector2d(a + (b - a) * (u / len)) : a;
    // Cells the camera has looked at (note_seen), not only mapped ones: with unknown_as: free (the default) the
    // local map shows never-seen cells free. Held-back mixed line w88 at 6 m/s turned toward a tour stop beyond
    // such cells, flew 1.4 m/s with the camera 110 deg off its way, and came within 0.83 m of a pillar it saw late.
    if (map_->value_at(q.x(), q.y(), cell::kUnknown) < cell::kFree || (u > kKnownNear_m && !seen(q))) return false;
  }
  return true;
}

namespace {
constexpr double kSightStopFactor = 1.2;  // sight_cap: the stopping distance's margin for the model's error
constexpr double kSightFloorSpeed = 0.5;  // [m/s] sight_cap never asks less (the camera sees on as it creeps)

// The stop from speed v with acceleration a0 along it (speeding up: first the jerk takes it to zero), then
// braking_distance's ramp, constant deceleration and ramp.
double stop_with_accel(double v, double a0, double accel, double jerk) {
  if (a0 <= 0.0) return braking_distance(v, accel, jerk);
  const double t1 = a0 / jerk;
  const double x1 = v * t1 + 0.5 * a0 * t1 * t1 - jerk * t1 * t1 * t1 / 6.0;
  return x1 + braking_distance(v + 0.5 * a0 * t1, accel, jerk);
}
}  // namespace

double Master::sight_along(const std::vector<Eigen::Vector2d>& points, double until) const {
  return unseen_walk(points, 0.5 * std::min(kSeenCell_m, map_->resolution), 0.0, true, until);
}

double Master::stop_need(double w) const {
  const double v = speed_h();
  const double a0 = v > kSlow ? vehicle_->acceleration.head<2>().dot(vehicle_->velocity.head<2>()) / v : 0.0;
  return kSightStopFactor * stop_with_accel(w, std::max(a0, 0.0), opts_.brake_accel, opts_.brake_jerk) + opts_.brake_margin_m;
}

namespace {
constexpr double kGuardTurn_rad = M_PI / 4.0;  // brake_guard: a setpoint this far off the velocity
}  // namespace

void Master::brake_guard(SetpointOut* sp) {
  // (Held-back utrap line w102 at 4 m/s: the drone sped north at 2.4 m/s toward a path's node past a wall's end,
  // when the tour's next stop, behind it to the south-east, was free by the direct way. The setpoint turned, the
  // vehicle's jerk-limited generator carried it on north through the zone, and it hit the wall's end.)
  if (!vehicle_ || !map_) return;
  const double v = speed_h();
  const Eigen::Vector2d to = sp->position.head<2>() - pos2();
  // (A setpoint already slowed to look_speed_mps turns the drone away at that speed: look_before_turning.)
  if (v <= kSlow || to.norm() < 1e-6 || sp->max_speed <= opts_.look_speed_mps) return;
  const Eigen::Vector2d dir = vehicle_->velocity.head<2>() / v;
  if (std::acos(std::clamp(dir.dot(to.normalized()), -1.0, 1.0)) <= kGuardTurn_rad) return;
  const double need = stop_need(v);
  if (!scan_segment(*map_, pos2(), pos2() + dir * need, rules_, true).blocked) return;
  sp->position = Eigen::Vector3d(pos2().x(), pos2().y(), sp->position.z());
  sp->has_velocity = false;
  activity_ += "; braking first: the stopping way (" + fmt(need, 1) + " m) along the velocity enters a safety zone";
}

void Master::sight_cap(const std::vector<Eigen::Vector2d>& points, SetpointOut* sp) {
  // (Held-back utrap line w88 at 6 m/s, dead_end_stops off: inside the U a path's first node lay 15 m away beyond
  // the arm, over cells never looked at and so published free; the drone sped to 4.7 m/s toward it, saw the arm
  // late and passed 0.29 m from it, centre.)
  if (!vehicle_ || !map_ || opts_.seen_range_m <= 0.0 || opts_.look_before_turn_deg <= 0.0 || points.empty()) return;
  const double top = std::max(sp->max_speed, speed_h());
  const double sight = sight_along(points, stop_need(top) + 1.0);
  if (sight >= stop_need(sp->max_speed)) return;
  double lo = 0.0, hi = sp->max_speed;  // the highest speed whose stop fits within the sight
  for (int k = 0; k < 30; ++k) {
    const double mid = 0.5 * (lo + hi);
    (stop_need(mid) <= sight ? lo : hi) = mid;
  }
  const double cap = std::max(kSightFloorSpeed, lo);
  if (cap < sp->max_speed) {
    sp->max_speed = cap;
    activity_ += "; sight " + fmt(sight, 1) + " m: at most " + fmt(cap, 1) + " m/s";
  }
}

void Master::hold_photo_heading(double yaw, const Eigen::Vector2d& at, bool tour_stop) {
  // The nearer of the heading and its opposite (the same footprint); only over known cells, since the
  // camera then looks across the way (no flying blind).
  const double dist = (at - pos2()).norm();
  if (opts_.yaw_mode != "flight_direction" || dist > kSubstituteAlignM || !known_way(pos2(), at)) return;
  // Nor, for a tour's stop, while its own surroundings (lead_clear_m) hold cells never looked at, until the drone is
  // within kKnownNear_m of it: the camera, on along the way, looks at them first. (A photo on a path or on the way
  // lies on the line and keeps its hold: with it, world 1's photo 8 was shot 16 deg off its leg, 99.85 -> 99.21 %.)
  if (tour_stop && dist > kKnownNear_m && opts_.lead_clear_m > 0.0 && !clear_of_unseen(at, opts_.lead_clear_m)) return;
  yaw_hold_ = vehicle_->yaw - std::remainder(vehicle_->yaw - yaw, M_PI);
}

int Master::set_budget(const PhotoRecord& r) const {
  // (Held-back utrap line w104: photo 6's dead-end rounds shot 7 positions inside the U; the set after the detour, for
  // the ground behind the back wall, then reached 12 taken or queued with 4 lost, and the photo was given up with its
  // last positions, a 13.4 m2 gap.) The positions its rounds lost to the zones are extra too: held-back utrap line
  // w99's photo 6 lost 10 in its rounds, shot 7, and was given up at the first position the set after the detour lost.
  return 2 * opts_.substitute_max_photos + r.dead_end_shots + r.dead_end_lost;
}

std::string Master::trigger_stop(const ReflyStop& s) {
  PhotoRecord& r = photos_[s.photo];
  const std::string n = std::to_string(s.photo);
  at_stop(s);
  if (r.state == PhotoRecord::State::kPending) {  // a dead end's position (dead_end_stops): a shot like one in passing
    r.set_taken.emplace_back(s.position, s.yaw);
    if (r.dead_end_round_shots >= 0) ++r.dead_end_round_shots;
    ++r.dead_end_shots;
    triggers_out_.push_back({s.photo, r.planned, pos(), true});
    return "photo " + n + " shot in its dead end (" + std::to_string(r.set_taken.size()) + " of its set)";
  }
  if (r.state == PhotoRecord::State::kMissed) {
    take_photo(s.photo, true);
  } else {  // a further position of its set: the record keeps the last one
    r.actual = pos();
    r.actual_yaw = vehicle_->yaw;
    triggers_out_.push_back({s.photo, r.planned, r.actual, true});
  }
  r.set_taken.emplace_back(s.position, s.yaw);
  std::string why = "re-flown photo " + n;
  if (r.refly_set_size > 0 || r.substitute)
    why += ", " + std::to_string(r.set_taken.size()) + " of " + std::to_string(std::max(r.refly_set_size, 1));
  // (The sweep's photo figures count a photo whose set is complete as taken: supervisor/metrics.cpp.)
  if (r.substitute && !r.refly_failed && !r.partial_set && stops_queued(s.photo) == 0)
    why += " (" + note_substituted(s.photo) + ")";
  return why;
}

void Master::passing_shots() {
  const Detour* d = detour();
  if (!d || (d->target.inc < 0 && !d->target.via)) return;  // a detour round a zone, not a tour's stop
  const double z = pos().z();
  const double reach = (mission_.footprint_front_per_m + mission_.footprint_side_per_m) * z;
  for (std::size_t k = 0; k < photos_.size(); ++k) {
    PhotoRecord& r = photos_[k];
    const int i = static_cast<int>(k);
    const Eigen::Vector2d c = r.planned.head<2>();
    const bool open = r.state == PhotoRecord::State::kPending || r.state == PhotoRecord::State::kMissed;
    if (!open || r.refly_failed || stops_queued(i) > 0 || (c - pos2()).norm() > reach ||
        static_cast<int>(r.set_taken.size()) >= opts_.substitute_max_photos ||
        map_->value_at(c.x(), c.y(), cell::kUnknown) < rules_.rim_value || std::abs(z - r.planned.z()) > 0.5) {
      r.pass_views = 0;
      continue;
    }
    const long all = substitutes_for(i, {}, 0).views_needed;
    const long left = r.set_taken.empty() ? all : substitutes_for(i, r.set_taken, 0).views_needed;
    auto with_here = r.set_taken;
    with_here.emplace_back(pos(), vehicle_->yaw);
    const long gain = left - substitutes_for(i, with_here, 0).views_needed;
    const long min_gain = static_cast<long>(std::ceil(kPassShareMin * static_cast<double>(all)));
    // At the peak: the gain falls again (the last step's pose was the best on this way; this one is as good within
    // a step's flight).
    if (all > 0 && r.pass_views >= min_gain && gain < r.pass_views && gain >= min_gain) {
      r.set_taken.emplace_back(pos(), vehicle_->yaw);
      r.substitute = true;
      // A shot of a photo still pending (its ground in front of the drone in a dead end) counts for its open
      // dead-end round, or undoes the last round that shot nothing (held-back utrap line w101: both rounds of photo
      // 6 were cut off by new detours with none of their positions shot; three shots in passing followed while the
      // drone hovered there, turned 35-60 deg off the leg, and no round was offered again: wedges by the wall left).
      if (r.state == PhotoRecord::State::kPending) {
        if (r.dead_end_round_shots >= 0) ++r.dead_end_round_shots;
        else if (r.dead_end_failed_rounds > 0) --r.dead_end_failed_rounds;
      }
      triggers_out_.push_back({i, r.planned, pos(), true});
      step_notes_.push_back("photo " + std::to_string(i) + " shot in passing (" + std::to_string(r.set_taken.size()) +
                            " of its set)");
      r.pass_views = 0;
      continue;
    }
    r.pass_views = gain;
  }
}

bool Master::passing_shots_suffice(int i) const {
  const PhotoRecord& r = photos_[i];
  if (!tight_triggers() || r.set_taken.empty() || r.state != PhotoRecord::State::kMissed) return false;
  const long all = substitutes_for(i, {}, 0).views_needed;
  return substitutes_for(i, r.set_taken, 0).views_needed <= static_cast<long>(kPassLeftMax * static_cast<double>(all));
}

std::string Master::dead_end_stops(int j) {
  // Utrap lines: photo 6's ground in front of the U's back wall is seen only from inside the U, and walls lines:
  // photo 3's behind the first wall only from between the walls. After the detour (beside j, out of the U or past
  // the second wall) the way rule excludes those positions, and the photo was given up (97.5-97.8 % of the
  // corridor). So they are flown now, while the drone is in front of them; what else the photo needs is chosen
  // after the detour as before.
  const Eigen::Vector2d later = inc_[j].position.head<2>();
  if (!opts_.dead_end_stops || !tight_triggers() || !opts_.refly_missed || !map_ || !map_->contains(later.x(), later.y()))
    return "";
  // Only where the map shows the way out (from j to the drone): a wall with none is the ladder's business.
  const Eigen::Vector2d here = pos2();
  if (!map_->contains(here.x(), here.y()) ||
      !std::isfinite(way_lengths(*map_, rules_.blocked_value, later)[map_->index(map_->cell_x(here.x()), map_->cell_y(here.y()))]))
    return "";
  const double s_from = project().s - opts_.photo_tolerance_m, s_to = inc_[j].s + 1e-6;
  std::string notes;
  std::vector<ReflyStop> stops;
  for (std::size_t k = 0; k < photos_.size(); ++k) {
    PhotoRecord& r = photos_[k];
    const int i = static_cast<int>(k);
    const Eigen::Vector2d c = r.planned.head<2>();
    if (r.state != PhotoRecord::State::kPending || r.s < s_from || r.s > s_to ||
        static_cast<int>(r.set_taken.size()) >= 2 * opts_.substitute_max_photos ||
        map_->value_at(c.x(), c.y(), cell::kUnknown) < rules_.rim_value || !ground_in_map(i))
      continue;
    // Rounds that shot none of their positions end them (held-back buildings line w100: photo 9's dead-end positions
    // lay behind the drone with no way to them; dropped, offered again as the detour went on, for 140 s until the
    // time limit). Not the first such round: utrap w97's first lost all its positions to the zones within 0.2 s as
    // the back wall was seen, and the next, chosen on that map, was flown (95.5 -> 99.6 %).
    if (r.dead_end_failed_rounds >= kDeadEndFailedRoundsMax) continue;
    // Again as the map shows more of the dead end, while a round adds at least kPassShareMin of the views its ground
    // needs (utrap w86: the first round, chosen while the U's back wall was half seen, left a corner of it).
    const SubstituteSet set = substitutes_for(i, r.set_taken, -1, 1.0, later);
    const double all = static_cast<double>(substitutes_for(i, {}, 0).views_needed);
    if (set.positions.empty() || set.share * static_cast<double>(set.views_needed) < kPassShareMin * all) continue;
    r.substitute = true;
    r.dead_end_round_shots = 0;
    const std::vector<ReflyStop> more = set_stops(i, set);
    stops.insert(stops.end(), more.begin(), more.end());
    assigning_ = stops;
    notes += "; photo " + std::to_string(i) + "'s ground in a dead end: " + std::to_string(set.positions.size()) +
             " position(s) shot before the detour leaves it";
  }
  assigning_.clear();
  if (stops.empty()) return notes;
  tour_end_.reset();
  std::vector<Eigen::Vector2d> at;
  for (const ReflyStop& s : stops) at.push_back(s.position.head<2>());
  for (int q : tour_order(*map_, rules_, pos2(), at, std::nullopt)) refly_.push_back(stops[q]);
  return notes;
}

void Master::end_dead_end_round_if_empty(int i) {
  PhotoRecord& r = photos_[i];
  if (r.dead_end_round_shots < 0 || stops_queued(i) > 0) return;
  if (r.dead_end_round_shots == 0) ++r.dead_end_failed_rounds;
  r.dead_end_round_shots = -1;
}

std::string Master::stops_in_passing() {
  std::string out;
  for (std::size_t k = 1; k < refly_.size();) {
    const ReflyStop s = refly_[k];
    if (reached(s.position, stop_tolerance(s.photo)) && heading_fits(s)) {
      refly_.erase(refly_.begin() + static_cast<std::ptrdiff_t>(k));
      out += "; " + trigger_stop(s) + " in passing";
    } else {
      ++k;
    }
  }
  return out;
}

std::vector<std::pair<Eigen::Vector3d, double>> Master::set_so_far(int i, bool queued) const {
  std::vector<std::pair<Eigen::Vector3d, double>> out = photos_[i].set_taken;
  if (queued)
    for (const ReflyStop& s : refly_)
      if (s.photo == i) out.emplace_back(s.position, s.yaw);
  return out;
}

std::vector<Master::ReflyStop> Master::set_stops(int i, const SubstituteSet& set) const {
  std::vector<ReflyStop> out;
  for (std::size_t k = 0; k < set.positions.size(); ++k)
    out.push_back({i, Eigen::Vector3d(set.positions[k].x(), set.positions[k].y(), photos_[i].planned.z()), set.yaws[k]});
  return out;
}

std::optional<std::string> Master::replace_blocked_stop(std::string* note) {
  const ReflyStop lost = refly_.front();
  refly_.pop_front();
  const int i = lost.photo;
  PhotoRecord& r = photos_[i];
  // A line's partial set (the photo reported unreachable) is flown once: a lost position is only dropped (forest
  // line: one photo's set of 6 chosen afresh after each lost position, 60 s).
  const int flown = static_cast<int>(r.set_taken.size()) + stops_queued(i);  // positions taken or queued
  r.lost_at.push_back(lost.position.head<2>());
  if (r.refly_failed || r.partial_set) {
    // The lost position is replaced by the one that sees most of what the rest of the set leaves, up to
    // 2 x substitute_max_photos positions in all, the lost ones counted (buildings lines: the growing zones round
    // the roofs swallowed the positions of short sets, and what they would have seen stayed unseen). Uncounted,
    // held-back buildings line w92 swapped photo 3's last position between two cells 0.2 m apart, each blocked
    // on the map that the other, as the mapper's target, cropped: every step for 205 s, until the time limit.
    const int all = flown + static_cast<int>(r.lost_at.size());
    if (tight_triggers() && r.substitute && all <= set_budget(r)) {
      const SubstituteSet top = substitutes_for(i, set_so_far(i, true), 1, 1.0);
      if (!top.positions.empty()) {
        push_front_tour(set_stops(i, top));
        *note = "; replaced by " + fmt_xy(top.positions[0]) + " (the photo's partial set goes on)";
        return std::nullopt;
      }
    }
    *note = "; dropped (the photo's partial set goes on)";
    return std::nullopt;
  }
  if (r.state == PhotoRecord::State::kPending) {  // a dead end's stop (dead_end_stops): the set comes after the detour
    ++r.dead_end_lost;
    end_dead_end_round_if_empty(i);
    *note = "; dropped (the photo's set is chosen after the detour)";
    return std::nullopt;
  }
  if (r.substitute) {
    // What the rest of the set sees counts: only what it leaves short is sought, first with the positions
    // still queued kept, then with only those taken. The whole set must still see substitute_min_share of
    // the photo's ground (of the views it needs with none of the set taken).
    // At most twice substitute_max_photos positions in all: a zone that keeps swallowing them gives the photo up.
    if (flown + static_cast<int>(r.lost_at.size()) > set_budget(r)) {
      drop_stops(i);
      return "its set lost positions to the growing zone until " + std::to_string(flown) + " were taken or queued, " +
             std::to_string(r.lost_at.size()) + " lost";
    }
    const long all = substitutes_for(i, {}, 0).views_needed;
    for (const bool keep_queued : {true, false}) {
      const std::vector<std::pair<Eigen::Vector3d, double>> rest = set_so_far(i, keep_queued);
      // Only the shortfall: what the whole set needs to see substitute_min_share of the photo's ground.
      const long short_views = substitutes_for(i, rest, 0).views_needed;
      const double want = short_views > 0 ? (opts_.substitute_min_share * all - (all - short_views)) / short_views : 0.0;
      SubstituteSet top;
      if (want > 0.0) top = substitutes_for(i, rest, -1, std::min(1.0, want));
      else top.share = 1.0, top.views_needed = short_views;
      const double seen = static_cast<double>(all - top.views_needed) + top.share * top.views_needed;
      if (all > 0 && seen < opts_.substitute_min_share * all - 1e-9) continue;
      if (!keep_queued) drop_stops(i);
      r.refly_set_size = static_cast<int>(r.set_taken.size()) + stops_queued(i) + static_cast<int>(top.positions.size());
      const std::vector<ReflyStop> add = set_stops(i, top);
      push_front_tour(add);
      *note = "; its set kept" + std::string(keep_queued ? "" : " (the positions taken)") + ", " +
              std::to_string(add.size()) + " position(s) added";
      if (stops_queued(i) == 0 && !r.set_taken.empty() && !r.refly_failed) *note += " (" + note_substituted(i) + ")";
      return std::nullopt;
    }
  }
  // A new set (or position) afresh; the triggers already taken of the old one stay taken.
  drop_stops(i);
  const auto q = replacement_for(i);
  if (!q) return no_replacement_reason(i);
  if (!tight_triggers()) r.set_taken.clear();  // (a line's new set was chosen for what they leave)
  const std::string short_reason = q->partial ? no_replacement_reason(i) + "; " + kPartialSetNote : "";
  push_front_tour(assign_replacement(i, *q));
  if (q->partial && !fly_partial_first(i, "its position is no longer free and " + short_reason, note)) return short_reason;
  if (!q->partial) *note = "; a new set";
  return std::nullopt;
}

bool Master::fly_partial_first(int i, const std::string& why, std::string* note) {
  PhotoRecord& r = photos_[i];
  if (!tight_triggers() || r.rechosen) return false;
  r.partial_set = true;
  r.unreachable_reason = why;  // the reason if the second choice is short too (the photo is not given up yet)
  *note += "; photo " + std::to_string(i) + "'s best set is flown, then chosen again for what it leaves";
  return true;
}

std::string Master::rechoose_sets() {
  // The first set was chosen on the local map of that moment, cropped round the drone and its target: on buildings
  // lines it often held little of the photo's ground and of the free positions round it (world seed 42: a set of 0
  // positions, 50 % with 6), and the photo was given up. Its flight has since mapped that neighbourhood.
  std::string notes;
  for (std::size_t k = 0; k < photos_.size(); ++k) {
    PhotoRecord& r = photos_[k];
    const int i = static_cast<int>(k);
    if (!r.partial_set || stops_queued(i) > 0) continue;
    r.partial_set = false;
    r.rechosen = true;
    if (r.refly_failed) continue;
    const std::string first = r.unreachable_reason;
    const int flown = static_cast<int>(r.set_taken.size());
    if (flown >= set_budget(r)) {  // (as many as a set topped up after lost positions)
      notes += "; " + give_up_photo(i, first + " (not chosen again: " + std::to_string(flown) + " positions taken)");
      continue;
    }
    // Chosen again on a map that holds the positions which see the photo's ground, not only the ground: the local
    // map is cropped round the drone and its target, and after its set's flight that is the last position of the
    // set (held-back walls lines w105 and w106: photo 3's ground west of the first wall, its set flown from east of
    // it; the map then began 1.5 m west of the wall's zone, the set found saw 29.8 % with 3, and the photo was given
    // up, 95.5 % of the corridor). So when the set found here is short, a stop at the photo's blocked place first:
    // the mapper crops round it as the target, the stop waits there for that map (kSetMapWaitS, as a blocked stop
    // does; it is never flown to), and the set is chosen again on it; the better of the two is taken
    // (Master::detour_step). Once per photo (rechosen).
    const auto q = replacement_for(i);
    if ((!q || q->partial) && tight_triggers() &&
        map_->value_at(r.planned.x(), r.planned.y(), cell::kUnknown) >= rules_.rim_value &&
        !ground_in_map(i, view_margin(i))) {
      rechoice_before_[i] = q;
      push_front_tour({{i, r.planned, photo_leg_yaw(i), true}});
      notes += "; photo " + std::to_string(i) + "'s set to be chosen again on a map round it";
      continue;
    }
    notes += rechoose_photo(i, q);
  }
  return notes;
}

std::string Master::rechoose_photo(int i, const std::optional<Replacement>& q) {
  PhotoRecord& r = photos_[i];
  std::string notes;
  if (!q || q->partial) {
    notes += "; " + give_up_photo(i, r.unreachable_reason + " (chosen again after its flight: " + no_replacement_reason(i) + ")");
    if (!q) return notes;
  }
  std::vector<ReflyStop> add = assign_replacement(i, *q);
  if (q->substitute) r.substitute = true;
  notes += "; photo " + std::to_string(i) + "'s set chosen again: " + std::to_string(add.size()) + " position(s)";
  push_front_tour(add);
  return notes;
}

std::string Master::give_up_photo(int i, const std::string& why) {
  photos_[i].refly_failed = true;
  photos_[i].unreachable_reason = why;
  // Published even when a later change in the same step sets the reason (held-back walls line w101: photo 3 given up
  // on the way back to the line, whose first step found the way blocked; MASTER_STATUS showed only the new detour).
  step_notes_.push_back("photo " + std::to_string(i) + " unreachable: " + why);
  return step_notes_.back();
}

int Master::photos_unreachable() const {
  return static_cast<int>(
      std::count_if(photos_.begin(), photos_.end(), [](const PhotoRecord& r) { return r.refly_failed; }));
}

double Master::photo_leg_yaw(int i) const {
  double yaw = 0.0, best = std::numeric_limits<double>::infinity();
  for (const auto& w : inc_)
    if (w.leg >= 0 && std::abs(w.s - photos_[i].s) < best) best = std::abs(w.s - photos_[i].s), yaw = w.yaw;
  return yaw;
}

bool Master::substitutes_on() const {
  // A line's sets (and its tight triggers) need the re-fly: without it a photo passed 0.5 m off would only be lost,
  // so a line with refly_missed false flies the paper's master, whatever substitute_lines says.
  return opts_.substitute_max_photos > 0 && mission_.footprint_front_per_m > 0.0 && mission_.footprint_side_per_m > 0.0 &&
         (mission_.footprint_m > 0.0 || (opts_.substitute_lines && opts_.refly_missed));
}

bool Master::ground_in_map(int i) const { return ground_in_map(i, kSetMapMarginM); }

double Master::view_margin(int i) const {
  // A position sees a ground point up to half the footprint's longer side from it (turned across the leg).
  return 0.5 * std::max(mission_.footprint_front_per_m, mission_.footprint_side_per_m) * photos_[i].planned.z();
}

bool Master::ground_in_map(int i, double margin_m) const {
  const PhotoRecord& r = photos_[i];
  const double yaw = photo_leg_yaw(i), z = r.planned.z();
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), n(-u.y(), u.x());
  const double hf = 0.5 * mission_.footprint_front_per_m * z + margin_m,
               hs = 0.5 * mission_.footprint_side_per_m * z + margin_m;
  for (const double a : {-hf, hf})
    for (const double c : {-hs, hs}) {
      const Eigen::Vector2d q = r.planned.head<2>() + a * u + c * n;
      if (!map_->contains(q.x(), q.y())) return false;
    }
  return true;
}

bool Master::in_coverage_area(const Eigen::Vector2d& p) const {
  if (mission_.coverage_area.empty()) return true;
  for (const auto& poly : mission_.coverage_area) {
    bool in = false;  // crossings of the ray from p toward +x, by the even-odd rule
    for (std::size_t a = 0, b = poly.size() - 1; a < poly.size(); b = a++)
      if ((poly[a].y() > p.y()) != (poly[b].y() > p.y()) &&
          p.x() < poly[b].x() + (p.y() - poly[b].y()) * (poly[a].x() - poly[b].x()) / (poly[a].y() - poly[b].y()))
        in = !in;
    if (in) return true;
  }
  return false;
}

SubstituteSet Master::substitutes_for(int i, const std::vector<std::pair<Eigen::Vector3d, double>>& also,
                                     int max_photos, double min_share,
                                     const std::optional<Eigen::Vector2d>& dead_end_of) const {
  const PhotoRecord& r = photos_[i];
  const double z = r.planned.z();
  // Only positions the drone reaches by a short way on the local map (outside the safety zone): at most
  // kBlockedLegFactor times the straight line plus kSubstituteDetourM. (World 2's photo 7 behind the U's back
  // wall: substitutes inside the U, 8 m away in a line and ~60 m round its arms, led the drone back into the
  // trap it had needed 75 s to leave, and the run timed out.)
  // (The ground only, max_photos 0, needs no way: passing_shots asks for it every step.)
  const std::vector<double> way =
      max_photos == 0 ? std::vector<double>{} : way_lengths(*map_, rules_.blocked_value, pos2());
  const Eigen::Vector2d from = pos2();
  const std::vector<double> later =
      dead_end_of ? way_lengths(*map_, rules_.blocked_value, *dead_end_of) : std::vector<double>{};
  // (A rule keeping positions one cell clear of the zones, so that none is swallowed when the map sees more of
  // the obstacle, cost world 1 two photos: the ground beside a pillar is seen only from the zone's very edge.)
  // Not again where the set has a position (the same picture).
  // Nor where another photo's set has one, taken or queued (a second picture from the same place is no view);
  // the fallback below counts their views.
  std::vector<std::pair<Eigen::Vector3d, double>> elsewhere;
  for (std::size_t j = 0; j < photos_.size(); ++j)
    if (static_cast<int>(j) != i && photos_[j].substitute)
      elsewhere.insert(elsewhere.end(), photos_[j].set_taken.begin(), photos_[j].set_taken.end());
  auto add_stops = [&](const auto& stops) {
    for (const ReflyStop& s : stops)
      if (s.photo != i && photos_[s.photo].substitute) elsewhere.emplace_back(s.position, s.yaw);
  };
  add_stops(refly_);
  add_stops(assigning_);
  auto usable = [&](const Eigen::Vector2d& p) {
    if (!map_->contains(p.x(), p.y())) return false;
    for (const auto& q : r.lost_at)  // swallowed by the zone once: not again
      if ((q - p).norm() < kSamePositionM) return false;
    for (const auto& a : also)
      if ((a.first.head<2>() - p).norm() < kSamePositionM) return false;
    for (const auto& q : elsewhere)
      if ((q.first.head<2>() - p).norm() < kSamePositionM) return false;
    const std::size_t k = map_->index(map_->cell_x(p.x()), map_->cell_y(p.y()));
    // No way at all on this map is not a long way: the local map is cropped round the drone and its target, and
    // the way round an obstacle wider than the crop lies outside it (held-back buildings line w95: photo 2 beside a
    // building 12 m wide, chosen for from beyond it; every position west of it was left out, and the photo was
    // given up with "the best set found sees 0.0 % with 0"). Such a position is costed as a plan (cost.from); its
    // stop climbs the re-fly ladder (the map grows) and is given up after refly_no_path_s if no way shows.
    if (!std::isinf(way[k]) && way[k] > kBlockedLegFactor * (p - from).norm() + kSubstituteDetourM) return false;
    return !dead_end_of || later[k] > kBlockedLegFactor * (p - *dead_end_of).norm() + kSubstituteDetourM;
  };
  // What the set must give each point: the planned views less those of the other photos taken in place (their
  // positions free on the local map; a photo itself replaced or given up counts for nothing), all counted
  // margin_m smaller, like the substitutes. (A survey's neighbours see most of a photo's ground already: a line's none.)
  auto per_axis = [](double pct) { return std::max(1, static_cast<int>(std::floor(1.0 / (1.0 - pct / 100.0) + 1e-9))); };
  const int required = per_axis(mission_.front_overlap_pct) * per_axis(mission_.side_overlap_pct);
  struct Other {
    Eigen::Vector2d c, u;
    double hf, hs;
  };
  std::vector<Other> others;
  auto add_view = [&](const Eigen::Vector2d& c, double yaw, double h, double margin = -1.0) {
    const double m = margin < 0.0 ? opts_.substitute_margin_m : margin;
    others.push_back({c, {std::cos(yaw), std::sin(yaw)}, 0.5 * mission_.footprint_front_per_m * h - m,
                      0.5 * mission_.footprint_side_per_m * h - m});
  };
  // A waypoint line (no survey footprint): its photos touch edge to edge, so every point of a photo's ground
  // has that photo alone. The set is asked for the whole footprint, and photo_tolerance_m beyond its ends along
  // the line what the photos beside it leave unseen: those taken count where they were taken (on a detour's way
  // up to photo_tolerance_m off their place, turned with the flight), the others where planned; other sets'
  // positions count from the first choice (one view a point: the fallback's rule is the line's own).
  const bool line = mission_.footprint_m <= 0.0;
  const double reach = (mission_.footprint_front_per_m + mission_.footprint_side_per_m) * z;
  std::vector<Other> taken_ground;  // a line: the planned footprints of the photos taken (beyond this one's, the
                                    // set sees only what they left unseen of theirs, never a missed neighbour's)
  for (std::size_t j = 0; j < photos_.size(); ++j) {
    const PhotoRecord& o = photos_[j];
    const Eigen::Vector2d c = o.planned.head<2>();
    if (static_cast<int>(j) == i || o.refly_failed || (c - r.planned.head<2>()).norm() > reach) continue;
    const bool taken = o.state == PhotoRecord::State::kTaken || o.state == PhotoRecord::State::kReflown;
    if (line && taken && !o.substitute) {
      add_view(c, photo_leg_yaw(static_cast<int>(j)), o.planned.z(), 0.0);
      taken_ground.push_back(others.back());
      others.back() = {o.actual.head<2>(), {std::cos(o.actual_yaw), std::sin(o.actual_yaw)}, others.back().hf,
                       others.back().hs};
      continue;
    }
    if (map_->value_at(c.x(), c.y(), cell::kUnknown) >= rules_.rim_value) continue;
    add_view(c, photo_leg_yaw(static_cast<int>(j)), o.planned.z(), line ? 0.0 : -1.0);
  }
  // The set's own positions already given (`also`) see this ground too.
  for (const auto& [c, yaw] : also) add_view(c.head<2>(), yaw, z);
  // `shared`: the fallback when no set gives every view the photos taken in place leave short. Then the other
  // photos' substitutes (taken, queued, chosen just before) count as views too, and this set gives at most one
  // view per cell: its photo's own share, the neighbours in the zone giving theirs with their sets. (World seed
  // 22's 10 m survey: runs of 2-3 photos in one zone each asked their set for every missing view, no 6 positions
  // gave 90 % of that, and 18 photos were given up. Used always, the one-view rule cost the 40 m surveys their
  // redundancy: 98.3 / 98.9 % instead of 100 % on world seeds 53 / 51.) A photo whose whole ground the others'
  // sets see is then reported unreachable with "nothing to substitute" (its ground is judged by the coverage metric).
  bool shared = false;
  auto sees = [](const Other& o, const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - o.c;
    return std::abs(d.dot(o.u)) <= o.hf && std::abs(o.u.x() * d.y() - o.u.y() * d.x()) <= o.hs;
  };
  const double leg_yaw = photo_leg_yaw(i), own_half_front = 0.5 * mission_.footprint_front_per_m * z;
  const Eigen::Vector2d leg_u(std::cos(leg_yaw), std::sin(leg_yaw));
  auto needed = [&](const Eigen::Vector2d& p) {
    if (line) {
      if (!in_coverage_area(p)) return 0;
      if (std::abs((p - r.planned.head<2>()).dot(leg_u)) > own_half_front &&
          std::none_of(taken_ground.begin(), taken_ground.end(), [&](const Other& o) { return sees(o, p); }))
        return 0;
    }
    int views = 0;
    for (const Other& o : others) views += sees(o, p);
    const int short_of = std::max(0, required - views);
    return shared ? std::min(1, short_of) : short_of;
  };
  // Marginal gain per metre: a position costs its way from the drone (over the map), or from a position
  // chosen before it (straight, kBlockedLegFactor times where blocked), plus substitute_stop_m; a way the
  // straight line does not give needs a plan, worth kPlanWaitM more (walls lines: 13-16 s per crossing).
  SubstituteReach cost;
  auto planned_way = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return kBlockedLegFactor * (b - a).norm() + kPlanWaitM;
  };
  cost.from = [&](const Eigen::Vector2d& p) {
    const double w = way[map_->index(map_->cell_x(p.x()), map_->cell_y(p.y()))];
    if (std::isinf(w)) return planned_way(from, p);  // no way on the map: a plan (usable)
    return w + (scan_segment(*map_, from, p, rules_).blocked ? kPlanWaitM : 0.0);
  };
  cost.leg = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return scan_segment(*map_, a, b, rules_).blocked ? planned_way(a, b) : (b - a).norm();
  };
  cost.stop_m = opts_.substitute_stop_m;
  const int max_n = max_photos < 0 ? opts_.substitute_max_photos : max_photos;
  const double share = min_share < 0.0 ? opts_.substitute_min_share : min_share;
  SubstituteGround ground;
  if (line) {
    ground.half_front_m = 0.5 * mission_.footprint_front_per_m * z + opts_.photo_tolerance_m;
    ground.half_side_m = 0.5 * mission_.footprint_side_per_m * z;
  }
  auto choose = [&] {
    return substitute_photo_set(*map_, rules_.rim_value, r.planned.head<2>(), photo_leg_yaw(i),
                                mission_.footprint_front_per_m * z, mission_.footprint_side_per_m * z,
                                opts_.substitute_margin_m, max_n, share, opts_.yaw_mode != "mission", usable, needed, &cost,
                                ground);
  };
  auto count_elsewhere = [&] {
    shared = true;
    for (const auto& [c, yaw] : elsewhere)
      if ((c.head<2>() - r.planned.head<2>()).norm() <= reach) add_view(c.head<2>(), yaw, z);
  };
  if (line) {
    count_elsewhere();
    return choose();
  }
  SubstituteSet whole = choose();
  if (max_n == 0 || whole.share >= share) return whole;
  count_elsewhere();
  return choose();
}

std::optional<Master::Replacement> Master::replacement_for(int i) const {
  const PhotoRecord& r = photos_[i];
  const Eigen::Vector2d planned = r.planned.head<2>();
  auto at = [&](const Eigen::Vector2d& q) { return Eigen::Vector3d(q.x(), q.y(), r.planned.z()); };
  if (substitutes_on()) {
    if (map_->value_at(planned.x(), planned.y(), cell::kUnknown) < rules_.rim_value) return Replacement{r.planned};
    // A line's shots taken (in passing on a detour, or of a set that lost a position) see their part: the set is
    // asked for the rest, and judged by what it and they see of the whole.
    const auto taken = tight_triggers() ? r.set_taken : std::vector<std::pair<Eigen::Vector3d, double>>{};
    // The rest is asked for all but kPassLeftMax of the whole (asked for substitute_min_share of the rest, a set after
    // shots in passing left up to 10 % of it unseen: the box line's corridor fell to 98.3 %).
    double want = -1.0;
    const long all = taken.empty() ? 0 : substitutes_for(i, {}, 0).views_needed;
    if (all > 0) {
      const long rest = substitutes_for(i, taken, 0).views_needed;
      if (rest > 0) want = std::clamp(1.0 - kPassLeftMax * static_cast<double>(all) / static_cast<double>(rest), 0.5, 1.0);
    }
    SubstituteSet set = substitutes_for(i, taken, -1, want);
    if (all > 0) set.share = (static_cast<double>(all - set.views_needed) + set.share * set.views_needed) / all;
    if (set.positions.empty() || set.share < opts_.substitute_min_share) {
      // No set sees enough: the closest free position within the shift limit still sees most of it (the
      // buildings lines lost 2 such photos, 57.8 -> 54.1 %, before this fallback).
      if (const auto q = reachable_photo_position(*map_, rules_.rim_value, planned, refly_shift_limit_m()))
        return Replacement{at(*q)};
      // A line: the best set still sees its part of a ground no other photo sees (walls lines: 70-78 % with 6). It
      // is flown, and the photo reported unreachable.
      if (mission_.footprint_m > 0.0 || set.positions.empty()) return std::nullopt;
    }
    Replacement q{at(set.positions[0]), {}, true, set.yaws, set.share < opts_.substitute_min_share, set.share};
    for (std::size_t k = 1; k < set.positions.size(); ++k) q.more.push_back(at(set.positions[k]));
    return q;
  }
  if (const auto q = reachable_photo_position(*map_, rules_.rim_value, planned, refly_shift_limit_m()))
    return Replacement{at(*q)};
  const double yaw = photo_leg_yaw(i);
  const double sum = mission_.footprint_front_per_m * r.planned.z() - 2.0 * opts_.photo_tolerance_m;
  if (const auto pr = replacement_pair(*map_, rules_.rim_value, planned, {std::cos(yaw), std::sin(yaw)}, sum))
    return Replacement{at(pr->first), {at(pr->second)}};
  return std::nullopt;
}

std::vector<Master::ReflyStop> Master::assign_replacement(int i, const Replacement& q) {
  PhotoRecord& r = photos_[i];
  std::vector<ReflyStop> out{{i, q.first, q.yaws.empty() ? 0.0 : q.yaws[0]}};
  for (std::size_t k = 0; k < q.more.size(); ++k) out.push_back({i, q.more[k], k + 1 < q.yaws.size() ? q.yaws[k + 1] : 0.0});
  r.refly_position = q.first;
  r.refly_shift_m = (q.first - r.planned).head<2>().norm();
  // (A line's set counts the shots already taken of it, in passing or before a lost position.)
  const int n = static_cast<int>(out.size()) + (q.substitute && tight_triggers() ? static_cast<int>(r.set_taken.size()) : 0);
  r.refly_set_size = n > 1 ? n : 0;
  r.substitute = q.substitute;
  r.substitute_yaw = out.front().yaw;
  r.turn_since = -1.0;
  return out;
}

void Master::push_front_tour(const std::vector<ReflyStop>& add) {
  // A line: the new stops and those still queued make one tour again, ending where the mission resumes (world 1:
  // a top-up put in front of the tour west of pillar 2, with the mission east of it, cost a second loop round it).
  // Else the new stops go in front of the queue, in an open tour from the drone.
  const bool line = tight_triggers();
  std::vector<ReflyStop> all(add.begin(), add.end());
  if (line) all.insert(all.end(), refly_.begin(), refly_.end());
  std::vector<Eigen::Vector2d> at;
  for (const ReflyStop& s : all) at.push_back(s.position.head<2>());
  const std::vector<int> order = tour_order(*map_, rules_, pos2(), at, line ? tour_end_ : std::nullopt);
  if (line) refly_.clear();
  for (auto it = order.rbegin(); it != order.rend(); ++it) refly_.push_front(all[*it]);
}

std::string Master::no_replacement_reason(int i) const {
  if (substitutes_on()) {
    const SubstituteSet set = substitutes_for(i);
    if (set.ground_cells == 0)
      return "nothing to substitute: its footprint sees only obstacle, or the photos beside it (and their substitute sets) see its ground with the planned overlap";
    return "no set of up to " + std::to_string(opts_.substitute_max_photos) +
           " free positions sees " + fmt(100.0 * opts_.substitute_min_share, 0) +
           " % of its obstacle-free ground (the best set found sees " + fmt(100.0 * set.share, 1) + " % with " +
           std::to_string(set.positions.size()) + "), nor does a free cell lie within " + fmt(refly_shift_limit_m(), 1) + " m of it";
  }
  const double sum = mission_.footprint_front_per_m * photos_[i].planned.z() - 2.0 * opts_.photo_tolerance_m;
  return "no free cell lies within " + fmt(refly_shift_limit_m(), 1) +
         " m of it, nor a free pair either side along its stripe within " + fmt(std::max(0.0, sum), 1) +
         " m of each other (the footprint less the trigger tolerance at both)";
}

double Master::refly_shift_limit_m() const {
  return refly_shift_limit(mission_.footprint_m, opts_.refly_overlap_min, opts_.refly_shift_cap_m,
                           opts_.refly_shift_max_m);
}

// ---- heading and setpoints ------------------------------------------------------------------

double Master::mission_yaw() const {
  const int n = static_cast<int>(inc_.size());
  const Detour* d = detour();
  if (d && d->target.photo >= 0) {
    const double s = photos_[d->target.photo].s;
    for (int j = 0; j < n; ++j)
      if (inc_[j].s >= s - 1e-6 && inc_[j].leg >= 0) return inc_[j].yaw;
  }
  const int j = d && d->target.inc >= 0 ? d->target.inc : std::min(k_, n - 1);
  return inc_[j].yaw;
}

double Master::yaw_for(const Eigen::Vector3d& setpoint) const {
  if (opts_.yaw_mode == "mission") return mission_yaw();
  const Eigen::Vector2d d = setpoint.head<2>() - pos2();
  if (d.norm() > kMinYawDistance) return std::atan2(d.y(), d.x());
  const Eigen::Vector2d v = vehicle_->velocity.head<2>();
  if (v.norm() > kMinYawDistance) return std::atan2(v.y(), v.x());
  return last_yaw_;
}

// The camera looks forward only: moving in a direction it has not looked at is flying blind (the
// paper's crash; here, the unseen far side of world2's arm ends). While the heading is far from where
// the drone is about to go, it stops and turns in place: it slows to kTurnInPlaceSpeed toward the
// point where it would come to rest along its current velocity (ground already in view), braking
// straight instead of curving into the new direction. That is only safe when the local map is free
// along that braking line; when it is not (the path turns away from an obstacle ahead, a gust pushed
// the drone toward one), or with turn_in_place off, it follows the way ahead at look_speed_mps.
void Master::look_before_turning(SetpointOut* sp) const {
  if (opts_.yaw_mode != "flight_direction" || opts_.look_before_turn_deg <= 0 || !vehicle_) return;
  const Eigen::Vector2d d = sp->position.head<2>() - pos2();
  if (d.norm() < opts_.acceptance_m) return;
  const double err = std::abs(std::remainder(sp->yaw - vehicle_->yaw, 2 * M_PI)) * 180.0 / M_PI;
  if (err <= opts_.look_before_turn_deg) return;
  // A line with sets: toward a stop of the re-fly tour over cells the map knows (known_way: none unknown; the way
  // itself was checked free where the setpoint was chosen; the way back along a pillar the detour has just flown,
  // round its end), the heading turns on the way. (Lockstep world 1: 15 s of its 102 s
  // were turns in place, three of them U-turns of 4 s; 97.9 -> 93.4 s. In every detour, not only the tour's, world
  // 2 flew 88.7 s instead of 104.5 s, but 1.11 m from the U's wall instead of 2.04 m: not taken.)
  if (const Detour* d = detour(); tight_triggers() && d && d->target.photo >= 0 && !d->target.via && map_ &&
                                  known_way(pos2(), sp->position.head<2>()))
    return;
  if (opts_.turn_in_place && map_) {
    const Eigen::Vector2d v = vehicle_->velocity.head<2>();
    const double speed = v.norm();
    Eigen::Vector2d rest = pos2(), beyond = pos2();
    // (Below kSlow the drone turns where it is: a rest point a centimetre ahead, renewed every step, kept a point
    // mass creeping on at kTurnInPlaceSpeed for as long as the turn took, into a safety zone.)
    if (speed > kSlow) {
      const double brake = braking_distance(speed, opts_.brake_accel, opts_.brake_jerk);
      rest += v / speed * brake;
      beyond += v / speed * (brake + opts_.brake_margin_m);
    }
    if (!scan_segment(*map_, pos2(), beyond, rules_, true).blocked) {
      sp->position.head<2>() = rest;
      sp->max_speed = std::min(sp->max_speed, kTurnInPlaceSpeed);
      return;
    }
  }
  sp->max_speed = std::min(sp->max_speed, opts_.look_speed_mps);
}

// ---- the speed profile along the way ahead ---------------------------------------------------

SpeedLimits Master::speed_limits() const {
  SpeedLimits lim;
  lim.cruise = mission_.cruise_speed;
  lim.accel = opts_.brake_accel;
  lim.jerk = opts_.brake_jerk;
  lim.yaw_rate = opts_.yaw_rate_dps * M_PI / 180.0;
  lim.lateral_share = opts_.lateral_share;
  lim.corner_cut_m = opts_.corner_cut_m;
  const bool look_first = opts_.yaw_mode == "flight_direction" && opts_.look_before_turn_deg > 0.0;
  lim.look_first_rad = look_first ? opts_.look_before_turn_deg * M_PI / 180.0 : 0.0;
  // The heading may lead and lag an arc by as much as it leads the way before a stop corner (the way stays in
  // the camera's view), so the yaw rate bounds the arcs less.
  lim.heading_slack_rad = kLookLeadShare * lim.look_first_rad;
  return lim;
}

double Master::lead_m() const {
  if (!opts_.speed_profile) return opts_.setpoint_lead_m;
  // The way must reach beyond where the profile has to start braking for its end: PX4's conservative
  // stopping distance from cruise (computeMaxSpeedFromDistance: (v^2 + 4 a^2 v / j) / 2a, above the profile's
  // own), plus one increment (the end moves on in steps) and the margin.
  const SpeedLimits lim = speed_limits();
  const double a = lim.accel_t(), j = lim.jerk_t(), v = lim.cruise;
  const double stop = (v * v + 4.0 * a * a / j * v) / (2.0 * a);
  return std::max(opts_.setpoint_lead_m, stop + opts_.increment_m + opts_.brake_margin_m);
}

void Master::set_way(const std::string& key, std::vector<Eigen::Vector3d> points) {
  way_key_ = key;
  way_ = std::move(points);
}

bool Master::append_if_free(const Eigen::Vector3d& from, const Eigen::Vector3d& to, std::vector<Eigen::Vector3d>* points) const {
  // Nobody has checked the way on beyond a detour's target (the master checks the line once it flies there, too
  // late at speed: a forest's next tree 1.5 m past the target). A blocked leg ends the way brake_margin_m short
  // of its first blocked cell, so the profile brakes for that.
  const SegmentScan scan = map_ ? scan_segment(*map_, from.head<2>(), to.head<2>(), rules_) : SegmentScan{};
  if (!scan.blocked) {
    points->push_back(to);
    return true;
  }
  const double keep = scan.blocked_at - opts_.brake_margin_m;
  if (keep > 0.0) points->push_back(from + (to - from).normalized() * keep);
  return false;
}

bool Master::append_continuation(int j, std::vector<Eigen::Vector3d>* points) const {
  if (j < 0) return true;
  const int n = static_cast<int>(inc_.size());
  for (int q = j + 1; q < n && inc_[q].leg == inc_[j].leg && (inc_[q].position - inc_[j].position).norm() <= lead_m(); ++q) {
    if (std::abs(inc_[q].position.z() - inc_[j].position.z()) > 1e-6) break;  // a vertical leg: the way ends
    if (!append_if_free(inc_[q - 1].position, inc_[q].position, points)) return false;
  }
  return true;
}

std::string Master::append_way_on(const Target& target, std::vector<Eigen::Vector3d>* points) const {
  // A photo on the detour's way is flown through toward the detour's target, not stopped at.
  const bool whole = !target.via || target.then_inc < 0
                         ? append_continuation(target.inc, points)
                         : append_if_free(target.position, inc_[target.then_inc].position, points) &&
                               append_continuation(target.then_inc, points);
  // A way cut short is another way (the profile follows it anew), and so is one cut elsewhere as the zone grows.
  if (whole || points->empty()) return "";
  return " cut at " + fmt_xy(points->back().head<2>());
}

RoundedPath Master::rounded_way(const std::vector<Eigen::Vector2d>& points, const SpeedLimits& lim) const {
  std::vector<Eigen::Vector2d> pts{pos2()};
  pts.insert(pts.end(), points.begin(), points.end());
  RoundedPath::SeenFn looked;
  if (opts_.seen_range_m > 0.0) looked = [this](const Eigen::Vector2d& p) { return seen(p); };
  return RoundedPath(
      pts, lim, [this](const Eigen::Vector2d& p) { return map_->value_at(p.x(), p.y(), cell::kUnknown) < rules_.blocked_value; },
      looked);
}

namespace {
constexpr double kSeenMove_m = 0.05;    // note_seen looks again once the drone has moved this far
constexpr double kSeenTurn_rad = 0.02;  // or turned this far
int64_t seen_key(const Eigen::Vector2d& p) {
  const auto ix = static_cast<int64_t>(std::floor(p.x() / kSeenCell_m));
  const auto iy = static_cast<int64_t>(std::floor(p.y() / kSeenCell_m));
  return (ix << 32) | (iy & 0xffffffffLL);
}
}  // namespace

void Master::note_seen() {
  if (opts_.seen_range_m <= 0.0 || opts_.look_before_turn_deg <= 0.0 || !vehicle_ || !map_) return;
  // Not again before the view has moved (a hover, a hold): kSeenMove_m or kSeenTurn_rad, or a new map.
  const Eigen::Vector3d pose(vehicle_->position.x(), vehicle_->position.y(), vehicle_->yaw);
  if (seen_map_t_ == map_t_ && (pose.head<2>() - seen_pose_.head<2>()).norm() < kSeenMove_m &&
      std::abs(std::remainder(pose.z() - seen_pose_.z(), 2 * M_PI)) < kSeenTurn_rad)
    return;
  seen_map_t_ = map_t_;
  seen_pose_ = pose;
  // Rays across the camera's view (seen_half_angle_deg each side of the heading), each up to seen_range_m
  // or the first occupied (or unmapped) cell; cells the local map shows unknown are not counted seen.
  const double half = opts_.seen_half_angle_deg * M_PI / 180.0, range = opts_.seen_range_m;
  const double step = 0.5 * std::min(kSeenCell_m, map_->resolution);
  const int rays = static_cast<int>(std::ceil(2.0 * half * range / step));
  const Eigen::Vector2d o = pos2();
  for (int k = 0; k <= rays; ++k) {
    const double a = vehicle_->yaw - half + 2.0 * half * k / rays;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    for (double u = 0.0; u <= range; u += step) {
      const Eigen::Vector2d p = o + dir * u;
      if (!map_->contains(p.x(), p.y())) break;
      const int v = map_->value_at(p.x(), p.y(), cell::kOccupied);
      if (v >= cell::kOccupied) break;
      if (v != cell::kUnknown) seen_.insert(seen_key(p));
    }
  }
}

bool Master::seen(const Eigen::Vector2d& p) const { return seen_.count(seen_key(p)) > 0; }

bool Master::looked_along(const RoundedPath& path, double v, double err) const {
  // As a sharp corner is rounded where the camera has looked along its way on (RoundedPath), a new way that
  // starts off sharply from the heading is taken up at once where the camera has looked along it: as far as the
  // drone flies at v while the heading turns round to within the slack of it, plus the stopping distance from v.
  // No stop to turn in place toward cells already seen. Not for a way that turns back (beyond a right angle the
  // vehicle would run on away from it while the new speed builds up).
  if (opts_.seen_range_m <= 0.0 || err > 0.5 * M_PI) return false;
  const SpeedLimits lim = speed_limits();
  const double turning = v * std::max(0.0, err - lim.heading_slack_rad) / lim.yaw_rate;
  const double until = std::min(path.length(), turning + stopping_distance(v, lim) + 1.0);
  for (double u = 0.0; u <= until + 1e-9; u += 0.1)
    if (!seen(path.at(std::min(u, until)).position)) return false;
  return true;
}

bool Master::way_flyable(const std::vector<Eigen::Vector2d>& points) const {
  if (!vehicle_) return true;
  const SpeedLimits lim = speed_limits();
  // At the higher of the vehicle's speed and its reference's (the one it catches up with).
  const double v0 = std::max(speed_h(), profile_ ? profile_->speed() : 0.0);
  const double a0 = profile_ ? std::max(0.0, profile_->accel()) : 0.0;
  return SpeedProfile(rounded_way(points, lim), lim, v0, a0).corners_reachable();
}

namespace {
constexpr double kSightFloor_m = 1.0;  // a way is never cut shorter (the drone creeps on as the camera sees on)
constexpr double kSightStep_m = 0.5;   // a cut way is taken up again once the sight has grown this much
constexpr double kSightSkip_m = 0.5;   // the drone's own cell and the camera's near range are not looked at

// Cuts the polyline (from, then *points) at distance s along it: true if it was longer.
bool cut_polyline(const Eigen::Vector2d& from, double s, std::vector<Eigen::Vector2d>* points) {
  Eigen::Vector2d a = from;
  for (std::size_t i = 0; i < points->size(); ++i) {
    const double len = ((*points)[i] - a).norm();
    if (len > s) {
      (*points)[i] = a + ((*points)[i] - a) * (s / len);
      points->resize(i + 1);
      return true;
    }
    s -= len;
    a = (*points)[i];
  }
  return false;
}
}  // namespace

double Master::first_unseen_along(const std::vector<Eigen::Vector2d>& points) const {
  return unseen_walk(points, 0.5 * map_->resolution, kSightSkip_m, false, kInf);
}

double Master::unseen_walk(const std::vector<Eigen::Vector2d>& points, double step, double skip, bool looked,
                           double until) const {
  // Blocked cells the drone is in (a detour may pass through a safety zone's edge) do not count: only a
  // blocked cell after a free one, or any unknown or unmapped cell.
  double s = 0.0;
  bool left_block = false;
  Eigen::Vector2d a = pos2();
  for (const Eigen::Vector2d& b : points) {
    const double len = (b - a).norm();
    for (double u = 0.0; u < len && s + u <= until; u += step) {
      const Eigen::Vector2d p = a + (b - a) * (u / len);
      const int v = map_->contains(p.x(), p.y()) ? map_->value_at(p.x(), p.y(), cell::kUnknown) : cell::kUnknown;
      const bool blocked = v >= rules_.blocked_value;
      left_block |= !blocked && v != cell::kUnknown;
      if (s + u >= skip && (v == cell::kUnknown || (blocked && left_block))) return s + u;
      if (looked && s + u > kKnownNear_m && !seen(p)) return s + u;
    }
    s += len;
    a = b;
    if (s > until) break;
  }
  return kInf;
}

// Streams the profile's reference (position and velocity: the vehicle's generator moves the target on between
// two setpoints) instead of the setpoint mission_step / detour_step chose. False: not now (no way, or the
// camera must look first), and the caller's setpoint stands.
bool Master::follow(double dt, SetpointOut* sp) {
  const SpeedLimits lim = speed_limits();
  // A new way is taken over from the vehicle, but not inside an arc (nor just before it): that arc
  // would be cut off with a kink. The old way holds on for that second (the mission line after a detour,
  // a path a metre cheaper); a way that has to end now is no way (the caller stops).
  // Only while the new way goes on the way the arc does: a new way that starts off elsewhere (a photo
  // to re-fly behind the drone once a detour ends) would see the old arc carry the drone on at speed,
  // away from it and toward what lies beyond (world 1 at 6 m/s: 3 m further, 0.85 m from the next pillar).
  auto near_arc = [&] {
    const double s = profile_->s();
    const double same = lim.look_first_rad > 0.0 ? lim.look_first_rad : M_PI / 2.0;
    const Eigen::Vector2d first = way_.front().head<2>() - pos2();
    for (const Corner& c : profile_->path().corners())
      if (!c.stop && s >= c.s_turn_in - 2.0 && s <= c.s_turn_out)
        return first.norm() < 1e-6 || std::acos(std::clamp(first.normalized().dot(c.out_dir), -1.0, 1.0)) <= same;
    return false;
  };
  // A vehicle pushed away from the reference (a gust) starts a new one where it is.
  if (profile_ && (profile_->pose().position - pos2()).norm() > 2.0 * opts_.follow_lag_m) profile_.reset();
  std::vector<Eigen::Vector2d> pts;
  for (const auto& w : way_) pts.push_back(w.head<2>());
  // The way ends sight_margin_m before its first unknown (or blocked, or unmapped) cell, so the drone can always
  // stop within what the camera has seen; a way cut short is taken up again (further) once the camera has seen on
  // by kSightStep_m. Beyond a stop corner it is not cut (the drone stops there and turns to look first), and it
  // is looked at again once that corner is passed.
  const double unseen = opts_.sight_margin_m > 0.0 ? first_unseen_along(pts) : kInf;
  const double sight = std::max(kSightFloor_m, unseen - opts_.sight_margin_m);
  const bool same_way = profile_ && way_key_ == profile_key_;
  const bool sight_grew = same_way && profile_cut_ && sight > profile_->path().length() - profile_->s() + kSightStep_m;
  const bool stop_passed = same_way && unseen < kInf && profile_->s() > profile_stop_s_;
  if (!profile_ || ((way_key_ != profile_key_ || sight_grew || stop_passed) && !near_arc())) {
    // From the vehicle, as the master checked the way (the reference is within follow_lag_m of it).
    double v0 = profile_ ? profile_->speed() : 0.0, a0 = profile_ ? profile_->accel() : 0.0;
    RoundedPath path = rounded_way(pts, lim);
    auto first_stop = [](const RoundedPath& r) {
      for (const Corner& c : r.corners())
        if (c.stop) return c;
      Corner none;
      none.s_in = none.s_out = kInf;
      return none;
    };
    bool cut = false;
    if (unseen < first_stop(path).s_in && cut_polyline(pos2(), sight, &pts)) {
      cut = true;
      path = rounded_way(pts, lim);
    }
    const double stop_out = first_stop(path).s_out;
    if (path.length() < 1e-3) return false;
    const Eigen::Vector2d d1 = path.at(0.0).tangent;
    // The camera must look first. A reference about to stop anyway (the corner the master counted as reached
    // within acceptance_m) makes that stop on its way, turns there and goes on; else the caller's
    // look_before_turning brakes and turns in place (or creeps).
    const double err = std::abs(std::remainder(std::atan2(d1.y(), d1.x()) - vehicle_->yaw, 2 * M_PI));
    bool keep_old = false;
    if (lim.look_first_rad > 0.0 && err > lim.look_first_rad && !looked_along(path, std::max(v0, speed_h()), err)) {
      if (profile_ && !profile_->finished()) {
        double stop_at = profile_->path().length();
        const auto& cs = profile_->path().corners();
        for (std::size_t i = profile_->corners_passed(); i < cs.size(); ++i)
          if (cs[i].speed <= 0.0) {
            stop_at = cs[i].s_in;
            break;
          }
        keep_old = stop_at - profile_->s() <= 2.0 * opts_.acceptance_m;
      }
      if (!keep_old) {
        profile_.reset();
        return false;
      }
    }
    if (!keep_old) {  // (a kept way is rebuilt once its stop is made and the heading is round)
      if (profile_) {
        // A kink within the camera's view: the speed along the new direction carries on, the vehicle's
        // jerk-limited generator rounds it.
        const double along = std::max(0.0, profile_->pose().tangent.dot(d1));
        v0 *= along;
        a0 *= along;
      } else {
        v0 = std::max(0.0, vehicle_->velocity.head<2>().dot(d1));
      }
      profile_.emplace(std::move(path), lim, v0, a0);
      profile_key_ = way_key_;
      profile_cut_ = cut;
      profile_stop_s_ = stop_out + kSightStep_m;
    }
  }
  // PX4's time stretch: the reference waits for a vehicle lagging behind it.
  const RoundedPath::Pose before = profile_->pose();
  const double lag = (before.position - pos2()).dot(before.tangent);
  double stretch = 1.0 - std::clamp((lag - opts_.follow_lag_m) / opts_.follow_lag_m, 0.0, 1.0);
  double yaw = std::atan2(before.tangent.y(), before.tangent.x());
  // At a corner too sharp for the camera: stop on it, turn in place toward the next leg, then go on.
  const auto& corners = profile_->path().corners();
  const int next = profile_->corners_passed();
  if (next < static_cast<int>(corners.size()) && corners[next].stop && profile_->s() >= corners[next].s_in - 0.3) {
    const Corner& c = corners[next];
    yaw = std::atan2(c.out_dir.y(), c.out_dir.x());
    // A kept old way (its stop was due) turns toward the new way, not toward the old leg it will not fly.
    if (way_key_ != profile_key_) {
      const Eigen::Vector2d first = way_.front().head<2>() - pos2();
      if (first.norm() > 1e-6) yaw = std::atan2(first.y(), first.x());
    }
    const double err = std::abs(std::remainder(yaw - vehicle_->yaw, 2 * M_PI));
    if (err > lim.look_first_rad && profile_->s() >= c.s_in - 0.03) stretch = 0.0;
    activity_ += "; turning in place toward the next leg";
  }
  profile_->step(dt, stretch);
  const RoundedPath::Pose now = profile_->pose();
  sp->position = Eigen::Vector3d(now.position.x(), now.position.y(), way_.back().z());
  sp->has_velocity = true;
  sp->velocity = Eigen::Vector3d(now.tangent.x(), now.tangent.y(), 0.0) * (profile_->speed() * stretch);
  sp->max_speed = mission_.cruise_speed;
  if (next >= static_cast<int>(corners.size()) || !corners[next].stop || profile_->s() < corners[next].s_in - 0.3) {
    yaw = std::atan2(now.tangent.y(), now.tangent.x());
    // Round an arc the heading turns over a longer stretch (RoundedPath::heading), off the tangent by at most
    // the slack.
    double off = std::remainder(profile_->path().heading(profile_->s()) - yaw, 2 * M_PI);
    // The camera looks round a stop corner ahead before the drone is there: the heading leads the way toward
    // the leg after it, by less than the camera may be off the way (so it still faces where the drone flies).
    if (next < static_cast<int>(corners.size()) && corners[next].stop && corners[next].s_in - profile_->s() <= lead_m()) {
      const Eigen::Vector2d out = corners[next].out_dir;
      const double turn = std::atan2(now.tangent.x() * out.y() - now.tangent.y() * out.x(), now.tangent.dot(out));
      off += std::clamp(turn, -kLookLeadShare * lim.look_first_rad, kLookLeadShare * lim.look_first_rad);
    }
    yaw += std::clamp(off, -kLookLeadShare * lim.look_first_rad, kLookLeadShare * lim.look_first_rad);
  }
  if (opts_.yaw_mode == "flight_direction") sp->yaw = yaw;
  return true;
}

SetpointOut Master::setpoint_at(const Eigen::Vector3d& p) const {
  SetpointOut sp;
  sp.position = p;
  sp.max_speed = mission_.cruise_speed;
  sp.yaw = last_yaw_;
  return sp;
}

}  // namespace detour
