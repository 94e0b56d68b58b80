// Reads a run's LCM log once into per-channel records, sorts them by sim time and derives the
// run metrics (see metrics.hpp) and the trace the plots draw.
#include "supervisor/metrics.hpp"

#include "components/bus.hpp"
#include "components/core/demand.hpp"

#include "lcmtypes/record_stream.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include <detour/registry.hpp>

#include "components/grid_msg.hpp"
#include "components/lockstep.hpp"
#include "mapper/mapper_options.hpp"

namespace detour::supervisor {
bool PlannedPath::found() const {
  return (status == detour::path_t::STATUS_EXACT || status == detour::path_t::STATUS_APPROXIMATE) && !points.empty();
}

namespace {

Eigen::Vector3d vec3(const double* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

// A plan request is active: the paper's "during the path planning" (AVOIDING, then RETURNING).
bool planning_mode(Mode m) { return m == Mode::kAvoiding || m == Mode::kReturning; }

template <class T>
void sort_by_utime(std::vector<T>& v) {
  std::stable_sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.utime < b.utime; });
}

// The pieces of each message the analysis uses (depth pixels and full grids are not kept).
struct StatusRec {
  int64_t utime;
  Mode mode;
  std::string reason;
  int segments_skipped = 0, photos_skipped = 0, photos_unreachable = 0;
};
struct FrameRec {
  int64_t utime;
  int width, height;
  double fx, fy, cx, cy, min_range, max_range;
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
};
struct SetpointRec { int64_t utime; Eigen::Vector3d position; };
struct EventRec { int64_t utime; int8_t event; };
struct TriggerRec { int64_t utime; int index; Eigen::Vector3d planned, actual; bool reflown; };

struct LogRecords {
  std::vector<TrajectorySample> states;
  std::vector<StatusRec> statuses;
  std::vector<FrameRec> frames;
  std::vector<PlannedPath> paths;
  std::vector<SetpointRec> setpoints;
  std::vector<EventRec> events;
  std::vector<TriggerRec> triggers;
  std::optional<detour::mission_t> mission;
  std::optional<int64_t> collision_utime;
  std::map<std::string, std::vector<int64_t>> utimes;  // every event's utime, per channel
  // Last local map per plan target (key: target rounded to 0.5 m), oldest first.
  std::vector<std::pair<std::pair<long, long>, Grid2D>> local_maps;
};

constexpr int kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;  // sync, eventnum, timestamp, two lengths

class LogReader {
 public:
  LogReader(const MetricsOptions& o, RunMetrics& m, LogRecords& r) : opts_(o), m_(m), r_(r) { add_handlers(); }

  void read(const std::string& path) {
    int64_t pos = 0;
    record::LogSummary sum;
    try {
      sum = record::read_log(path, [&](const record::LogEvent& ev) {
        // The reader skips garbage up to the next sync word; a gap means a broken event.
        if (ev.offset != pos) {
          m_.partial = true;
          return false;
        }
        pos = ev.offset + kEventHeaderBytes + static_cast<int64_t>(ev.channel.size()) + ev.size;
        ++m_.messages[ev.channel];
        // Every detour type starts with int64 utime after the 8-byte fingerprint (big endian).
        if (ev.size >= 16) r_.utimes[ev.channel].push_back(record::be64(ev.data + 8));
        if (!dispatch_guarded(ev.channel, ev.data, ev.size)) {
          ++m_.decode_errors[ev.channel];
          ++m_.decode_errors_total;
        }
        return true;
      });
    } catch (const record::InputError& e) {
      // A readable file that does not start with an event: a broken log, with nothing in it (as
      // lcm::LogFile read it: garbage up to the first sync word is a gap).
      std::error_code ec;
      if (std::filesystem::is_regular_file(path, ec) && std::ifstream(path).good()) {
        m_.partial = true;
        return;
      }
      throw std::runtime_error("cannot open LCM log '" + path + "': " + e.what());
    }
    // A clean log ends exactly after its last event; anything else is a truncated event.
    if (!m_.partial && pos != sum.file_bytes) m_.partial = true;
  }

 private:
  // One handler per channel the metrics read; false when the event is inconsistent. Decoding goes
  // through the bus's checked decoder: declared lengths must fit the bytes, so a corrupt log cannot
  // ask for a huge allocation.
  template <class Msg, class Fn>
  void on(const char* channel, Fn fn) {
    DETOUR_DEMAND(registry::carries<Msg>(channel));
    handlers_[channel] = [fn = std::move(fn)](const void* data, int len) {
      Msg m{};
      return decode_message(data, len, m) && fn(m);
    };
  }

  void add_handlers() {
    on<vehicle_state_t>(channel::kVehicleState, [this](const vehicle_state_t& m) {
      r_.states.push_back({m.utime, vec3(m.position), vec3(m.velocity), Mode::kIdle, m.yaw});
      return true;
    });
    on<sim_status_t>(channel::kSimStatus, [this](const sim_status_t& m) {
      if (m.collided && !m_.collided) {
        m_.collided = true;
        m_.collision_point = vec3(m.collision_point);
        m_.collision_object = m.collision_object;
        r_.collision_utime = m.collision_utime > 0 ? m.collision_utime : m.utime;
      }
      return true;
    });
    on<master_status_t>(channel::kMasterStatus, [this](const master_status_t& m) {
      r_.statuses.push_back({m.utime, static_cast<Mode>(m.mode), m.reason, m.segments_skipped, m.photos_skipped,
                              m.photos_unreachable});
      return true;
    });
    on<depth_image_t>(channel::kDepthImage, [this](const depth_image_t& m) {
      if (m.fx <= 0 || m.fy <= 0) return false;
      const double* q = m.sensor_orientation;
      r_.frames.push_back({m.utime, m.width, m.height, m.fx, m.fy, m.cx, m.cy, m.min_range, m.max_range,
                           vec3(m.sensor_position), Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()});
      return true;
    });
    on<occupancy_grid_t>(channel::kLocalMap, [this](const occupancy_grid_t& m) {
      if (!grid_problem(m).empty()) return false;
      keep_local_map(m);
      return true;
    });
    on<path_t>(channel::kSafePath, [this](const path_t& m) {
      PlannedPath p{m.utime, m.request_id, m.planning_time_us, m.status, {}};
      for (const auto& pt : m.points) p.points.push_back(vec3(pt.data()));
      r_.paths.push_back(std::move(p));
      return true;
    });
    on<setpoint_t>(channel::kSetpoint, [this](const setpoint_t& m) {
      r_.setpoints.push_back({m.utime, vec3(m.position)});
      return true;
    });
    on<mission_t>(channel::kMission, [this](const mission_t& m) {
      r_.mission = m;
      return true;
    });
    on<camera_trigger_t>(channel::kCameraTrigger, [this](const camera_trigger_t& m) {
      r_.triggers.push_back({m.utime, m.index, vec3(m.planned), vec3(m.actual), m.reflown != 0});
      return true;
    });
    on<heartbeat_t>(channel::kHeartbeat, [this](const heartbeat_t& m) {
      for (int i = 0; i < m.num_counters; ++i)
        if (m.counter_names[i] == "cpu_s") m_.cpu_s[m.component] = m.counter_values[i];
        else if (m.counter_names[i] == "max_rss_kb") {  // ru_maxrss; the largest over respawns counts
          double& peak = m_.peak_rss_mb[m.component];
          peak = std::max(peak, m.counter_values[i] / 1024.0);
        }
      return true;
    });
    on<run_event_t>(channel::kRunEvent, [this](const run_event_t& m) {
      r_.events.push_back({m.utime, m.event});
      return true;
    });
  }

  // Generated decoders throw (e.g. std::length_error) on a negative array length.
  bool dispatch_guarded(const std::string& ch, const void* data, int len) {
    try {
      auto h = handlers_.find(ch);
      return h == handlers_.end() || h->second(data, len);  // other channels are counted only
    } catch (const std::exception&) {
      return false;
    }
  }

  void keep_local_map(const detour::occupancy_grid_t& m) {
    if (opts_.max_local_maps <= 0) return;
    std::pair<long, long> key(std::lround(m.target[0] * 2), std::lround(m.target[1] * 2));
    auto& maps = r_.local_maps;
    maps.erase(std::remove_if(maps.begin(), maps.end(), [&](const auto& e) { return e.first == key; }), maps.end());
    maps.emplace_back(key, to_grid(m));
    if (static_cast<int>(maps.size()) > opts_.max_local_maps) maps.erase(maps.begin());
  }

  const MetricsOptions& opts_;
  RunMetrics& m_;
  LogRecords& r_;
  std::map<std::string, std::function<bool(const void*, int)>, std::less<>> handlers_;
};

double seconds(int64_t us) { return static_cast<double>(us) * 1e-6; }

// Index of the first frame (at or after `from`) in which a ray of the sparse grid hits an
// obstacle within the camera's range; `obstacle` gets the obstacle index.
std::optional<std::size_t> first_frame_seeing_obstacle(const std::vector<FrameRec>& frames, int64_t from,
                                                       const sim::World& world, const MetricsOptions& o,
                                                       int* obstacle) {
  if (world.obstacles().empty()) return std::nullopt;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FrameRec& fr = frames[f];
    if (fr.utime < from) continue;
    const Eigen::Matrix3d rot = fr.orientation.toRotationMatrix();
    for (int j = 0; j < o.visibility_rays_y; ++j) {
      double v = (j + 0.5) * fr.height / o.visibility_rays_y;
      for (int i = 0; i < o.visibility_rays_x; ++i) {
        double u = (i + 0.5) * fr.width / o.visibility_rays_x;
        // z = 1 in the camera frame, so the ray parameter is the depth along the optical axis.
        Eigen::Vector3d d = rot * Eigen::Vector3d((u - fr.cx) / fr.fx, (v - fr.cy) / fr.fy, 1.0);
        int hit = -2;
        double t = world.raycast(fr.position, d, fr.max_range, &hit);
        if (hit >= 0 && t >= fr.min_range) {
          *obstacle = hit;
          return f;
        }
      }
    }
  }
  return std::nullopt;
}

template <class T>
typename std::vector<T>::const_iterator first_at_or_after(const std::vector<T>& v, int64_t utime) {
  return std::lower_bound(v.begin(), v.end(), utime, [](const T& a, int64_t t) { return a.utime < t; });
}

// Consumes the records (the samples and paths move into the trace).
// Distance a jerk- and acceleration-limited ramp from rest needs to reach v (and as much to stop again).
double ramp_distance(double v, double accel, double jerk) {
  if (v <= accel * accel / jerk) return v * std::sqrt(v / jerk);  // triangular acceleration
  return 0.5 * v * (accel / jerk + v / accel);
}

void straight_legs(const std::vector<TrajectorySample>& samples, int64_t start, int64_t end, const MetricsOptions& o,
                   RunMetrics& m) {
  if (!m.cruise_speed) return;
  const double need = 2.0 * ramp_distance(0.9 * *m.cruise_speed, o.leg_accel, o.leg_jerk);
  m.long_leg_m = need;
  double len = 0.0, vmax = 0.0, heading = 0.0;
  const TrajectorySample* prev = nullptr;
  auto close = [&] {
    if (prev && len >= need) {
      ++m.long_legs;
      m.v_max_long_legs = std::min(m.v_max_long_legs.value_or(vmax), vmax);
    }
    prev = nullptr;
    len = vmax = 0.0;
  };
  for (const auto& s : samples) {
    if (s.utime < start || s.utime > end) continue;
    const double v = s.speed_xy();
    if (v < 0.3) {
      close();
      continue;
    }
    const double h = std::atan2(s.velocity.y(), s.velocity.x());
    if (prev && std::abs(std::remainder(h - heading, 2.0 * M_PI)) > o.leg_turn_deg * M_PI / 180.0) close();
    if (!prev) heading = h;
    else len += (s.position - prev->position).head<2>().norm();
    vmax = std::max(vmax, v);
    prev = &s;
  }
  close();
}

void compute(LogRecords& r, const sim::World& world, const MetricsOptions& o, RunAnalysis& out) {
  RunMetrics& m = out.metrics;
  RunTrace& tr = out.trace;
  m.d_safe_m = o.d_safe_m;
  tr.samples = std::move(r.states);
  tr.paths = std::move(r.paths);
  const auto& samples = tr.samples;

  // Master mode in force at every sample.
  std::size_t si = 0;
  Mode mode = Mode::kIdle;
  for (auto& s : tr.samples) {
    while (si < r.statuses.size() && r.statuses[si].utime <= s.utime) mode = r.statuses[si++].mode;
    s.mode = mode;
  }
  auto mode_at = [&](int64_t t) {
    auto it = std::upper_bound(r.statuses.begin(), r.statuses.end(), t,
                               [](int64_t x, const StatusRec& s) { return x < s.utime; });
    return it == r.statuses.begin() ? Mode::kIdle : std::prev(it)->mode;
  };

  // Mission window: the master leaving IDLE (else the supervisor's START_MISSION, else the log).
  std::optional<int64_t> start, done, aborted;
  std::string last_reason;
  for (const auto& s : r.statuses) {
    if (!start && s.mode != Mode::kIdle) start = s.utime;
    if (!done && s.mode == Mode::kDone) done = s.utime;
    if (!aborted && !done && s.mode == Mode::kAborted) {
      aborted = s.utime;
      m.aborted_reason = s.reason;
    }
    // The ladder's steps and skips, once each (the status repeats at 10 Hz).
    if (s.reason != last_reason && s.reason.rfind("escalation ", 0) == 0) {
      ++m.escalations;
      if (s.reason.find("skipped segment") != std::string::npos) m.skipped_segments.push_back(s.reason);
    }
    last_reason = s.reason;
    m.segments_skipped = std::max(m.segments_skipped, s.segments_skipped);
    m.photos_skipped = std::max(m.photos_skipped, s.photos_skipped);
  }
  if (!r.statuses.empty() && !r.statuses.back().reason.empty()) m.last_reason = r.statuses.back().reason;
  bool completed_event = false, collided_event = false;
  for (const auto& e : r.events) {
    if (!start && e.event == detour::run_event_t::EVENT_START_MISSION && e.utime > 0) start = e.utime;
    if (e.event == detour::run_event_t::EVENT_COMPLETED) {
      completed_event = true;
      if (!done && e.utime > 0) done = e.utime;
    }
    if (e.event == detour::run_event_t::EVENT_COLLIDED) collided_event = true;
  }
  m.collided = m.collided || collided_event;
  const bool finished = completed_event || done.has_value();
  m.completed = !m.collided && finished && m.segments_skipped == 0;
  m.outcome = m.collided                       ? "collided"
              : finished && m.segments_skipped ? "completed_with_skips"
              : finished                       ? "completed"
              : aborted                        ? "aborted"
                                               : "not_completed";
  const int64_t log_end = samples.empty() ? 0 : samples.back().utime;
  if (!start) start = samples.empty() ? 0 : samples.front().utime;
  int64_t end = log_end;
  if (done) end = std::min(end, *done);
  if (r.collision_utime) end = std::min(end, *r.collision_utime);
  if (aborted && !done) end = std::min(end, *aborted);
  tr.mission_start_utime = *start;
  tr.mission_end_utime = end;
  if (done) m.mission_time_s = seconds(*done - *start);
  m.lockstep = m.messages.count(channel::kLockstep) > 0;
  for (const auto& [ch, us] : r.utimes) {
    if (std::find(kWallTimedChannels.begin(), kWallTimedChannels.end(), ch) != kWallTimedChannels.end()) continue;
    const auto n = std::count_if(us.begin(), us.end(), [&](int64_t u) { return u >= *start && u <= end; });
    if (n > 0) m.messages_in_mission[ch] = n;
  }
  if (samples.size() >= 2) m.sim_duration_s = seconds(samples.back().utime - samples.front().utime);

  // Kinematics and clearance over the samples inside the window.
  double v_max = -1, dist = 0, inside = 0, min_clear = sim::kInf;
  double rrt_speed_sum = 0;
  int rrt_samples = 0, window_samples = 0;
  const TrajectorySample* prev = nullptr;
  bool prev_inside = false;
  for (const auto& s : samples) {
    if (s.utime < *start || s.utime > end) continue;
    ++window_samples;
    if (planning_mode(s.mode)) rrt_speed_sum += s.speed_xy(), ++rrt_samples;
    v_max = std::max(v_max, s.speed_xy());
    double c = world.clearance(s.position);
    min_clear = std::min(min_clear, c);
    if (prev) {
      dist += (s.position - prev->position).norm();
      if (prev_inside) inside += seconds(s.utime - prev->utime);
    }
    prev = &s;
    prev_inside = c < o.d_safe_m;
  }
  if (window_samples > 0) {
    m.v_max = v_max;
    m.time_inside_dsafe_s = inside;
    if (std::isfinite(min_clear)) {
      m.min_clearance_m = min_clear;
      m.min_clearance_airframe_m = min_clear - o.airframe_radius_m;
    }
  }
  if (window_samples >= 2) m.distance_m = dist;
  if (rrt_samples > 0) m.v_mean_rrt = rrt_speed_sum / rrt_samples;

  // AVOIDING and planning (AVOIDING + RETURNING) intervals inside the window: from each such
  // status to the next status.
  double avoiding = 0, planning = 0;
  for (std::size_t i = 0; i < r.statuses.size(); ++i) {
    const Mode mode = r.statuses[i].mode;
    if (!planning_mode(mode)) continue;
    int64_t a = std::max(r.statuses[i].utime, *start);
    int64_t b = std::min(i + 1 < r.statuses.size() ? r.statuses[i + 1].utime : log_end, end);
    if (b <= a) continue;
    planning += seconds(b - a);
    if (mode == Mode::kAvoiding) avoiding += seconds(b - a);
  }
  std::vector<double> plan_ms;
  for (const auto& p : tr.paths) {
    ++m.safe_paths;
    plan_ms.push_back(p.planning_time_us * 1e-3);
    if (p.utime < *start || p.utime > end) continue;
    const Mode mode = mode_at(p.utime);
    if (mode == Mode::kAvoiding) ++m.safe_paths_avoiding;
    if (!planning_mode(mode)) continue;
    ++m.safe_paths_planning;
    if (p.found()) ++m.paths_found_planning;
  }
  if (avoiding > 0) m.avoiding_time_s = avoiding;
  if (planning > 0) {
    m.planning_time_s = planning;
    m.rrt_rate_hz = m.paths_found_planning / planning;
    m.safe_path_rate_hz = m.safe_paths_planning / planning;
  }
  if (m.safe_paths_planning > 0)
    m.plan_failure_pct = 100.0 * (m.safe_paths_planning - m.paths_found_planning) / m.safe_paths_planning;
  m.planner_time_p50_ms = percentile(plan_ms, 0.50);
  m.planner_time_p95_ms = percentile(plan_ms, 0.95);

  // Photos.
  if (r.mission) {
    for (const auto& w : r.mission->waypoints) tr.mission_waypoints.push_back(vec3(w.data()));
    for (const auto& p : r.mission->photo_positions) tr.photo_positions.push_back(vec3(p.data()));
    m.photos_planned = r.mission->num_photos;
    m.cruise_speed = r.mission->cruise_speed;
    straight_legs(samples, *start, end, o, m);
  }
  std::set<int> taken, on_target;
  double err_max = -1;
  for (const auto& t : r.triggers) {
    ++m.camera_triggers;
    taken.insert(t.index);
    if (t.reflown) ++m.photos_reflown;
    err_max = std::max(err_max, (t.actual - t.planned).norm());
    if ((t.actual - t.planned).norm() <= kPhotoTargetM) on_target.insert(t.index);
    tr.photos_taken.push_back(t.actual);
    auto at = std::upper_bound(samples.begin(), samples.end(), t.utime,
                               [](int64_t x, const TrajectorySample& s) { return x < s.utime; });
    const double yaw = at == samples.begin() ? 0.0 : std::prev(at)->yaw;
    tr.shots.push_back({t.utime, t.index, t.planned, t.actual, yaw, t.reflown});
  }
  // Re-flies: the master's reason names them ("...; re-flying missed photo N" while it flies back);
  // MASTER_STATUS counts the photos it reported unreachable ("photo N unreachable: <why>").
  if (!r.statuses.empty()) {
    int unreachable = 0;
    for (const auto& s : r.statuses) unreachable = std::max(unreachable, s.photos_unreachable);
    m.photos_unreachable = unreachable;
    std::set<int> substituted;
    static const std::regex kReplaced("photo ([0-9]+) replaced by [0-9]+ substitutes");
    for (const auto& s : r.statuses)
      for (std::sregex_iterator it(s.reason.begin(), s.reason.end(), kReplaced), end; it != end; ++it)
        if (const int i = std::stoi((*it)[1].str()); !on_target.count(i)) substituted.insert(i);
    m.photos_substituted = static_cast<int>(substituted.size());
    std::set<int> given_up;
    static const std::regex kUnreachable("photo ([0-9]+) unreachable: ");
    for (const auto& s : r.statuses)
      for (std::sregex_iterator it(s.reason.begin(), s.reason.end(), kUnreachable), end; it != end; ++it)
        if (const int i = std::stoi((*it)[1].str()); taken.count(i)) given_up.insert(i);
    m.photos_unreachable_flown = static_cast<int>(given_up.size());
    double dist = 0, time = 0;
    bool any = false;
    std::size_t k = 0;
    std::string reason;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      while (k < r.statuses.size() && r.statuses[k].utime <= samples[i].utime) reason = r.statuses[k++].reason;
      const bool refly = reason.find("re-flying missed photo") != std::string::npos;
      any = any || refly;
      if (refly && i > 0) {
        dist += (samples[i].position - samples[i - 1].position).norm();
        time += seconds(samples[i].utime - samples[i - 1].utime);
      }
    }
    if (any) m.refly_extra_m = dist, m.refly_extra_s = time;
  }
  m.photos_taken = static_cast<int>(taken.size());
  m.photos_within_1m = static_cast<int>(on_target.size());
  if (err_max >= 0) m.photo_error_max_m = err_max;
  if (m.photos_planned) {
    int hit = 0;
    for (int i : taken) hit += (i >= 0 && i < *m.photos_planned);
    m.photos_missed = *m.photos_planned - hit;
  }

  // Reaction to the first obstacle seen.
  int obstacle = -1;
  if (auto f = first_frame_seeing_obstacle(r.frames, *start, world, o, &obstacle)) {
    const int64_t seen = r.frames[*f].utime;
    auto& rl = m.reaction_latency;
    rl.obstacle = world.obstacles()[obstacle].name;
    rl.seen_s = seconds(seen - *start);
    if (auto p = first_at_or_after(tr.paths, seen); p != tr.paths.end()) rl.to_path_ms = (p->utime - seen) * 1e-3;
    auto turn = std::find_if(first_at_or_after(r.setpoints, seen), r.setpoints.cend(), [&](const SetpointRec& s) {
      return distance_to_polyline_xy(s.position, tr.mission_waypoints) > o.turn_deviation_m;
    });
    if (!tr.mission_waypoints.empty() && turn != r.setpoints.end()) rl.to_turn_ms = (turn->utime - seen) * 1e-3;
  }

  for (const auto& e : r.local_maps) tr.local_maps.push_back(e.second);
  tr.collision_point = m.collision_point;
}

// ---- JSON ----
std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}
std::string json_number(const std::optional<double>& v) { return v ? json_number(*v) : "null"; }
std::string json_int(const std::optional<int>& v) { return v ? std::to_string(*v) : "null"; }
std::string json_bool(bool b) { return b ? "true" : "false"; }

// Keys in insertion order, values as ready JSON text.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, std::string raw) {
    fields_.emplace_back(key, std::move(raw));
    return *this;
  }
  JsonObject& add(const std::string& key, const JsonObject& o) { return add(key, o.str()); }
  std::string str() const {
    std::string s = "{";
    for (std::size_t i = 0; i < fields_.size(); ++i)
      s += (i ? ", " : "") + json_string(fields_[i].first) + ": " + fields_[i].second;
    return s + "}";
  }
  // One key per line at the top level; nested objects stay on one line.
  std::string pretty() const {
    std::string s = "{\n";
    for (std::size_t i = 0; i < fields_.size(); ++i)
      s += "  " + json_string(fields_[i].first) + ": " + fields_[i].second + (i + 1 < fields_.size() ? ",\n" : "\n");
    return s + "}\n";
  }

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

template <class Map>
JsonObject json_map(const Map& m) {
  JsonObject o;
  for (const auto& [k, v] : m) o.add(k, json_number(static_cast<double>(v)));
  return o;
}

}  // namespace

const std::vector<std::string> kWallTimedChannels{channel::kHeartbeat, channel::kLockstep, channel::kRunEvent, channel::kSimCommand, channel::kSimStatus};

std::vector<Eigen::Vector3d> RunTrace::mission_positions() const {
  std::vector<Eigen::Vector3d> out;
  for (const auto& s : samples)
    if (s.utime >= mission_start_utime && s.utime <= mission_end_utime) out.push_back(s.position);
  return out;
}

std::optional<double> percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  double pos = q * static_cast<double>(values.size() - 1);
  auto lo = static_cast<std::size_t>(std::floor(pos));
  std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double distance_to_polyline_xy(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& line) {
  if (line.empty()) return sim::kInf;
  const Eigen::Vector2d q = p.head<2>();
  double best = (q - line.front().head<2>()).norm();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    Eigen::Vector2d a = line[i].head<2>(), ab = line[i + 1].head<2>() - a;
    double len2 = ab.squaredNorm();
    double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (q - (a + t * ab)).norm());
  }
  return best;
}

MetricsOptions load_metrics_options(const config::Document& doc) {
  MetricsOptions o = config::load<MetricsOptions>(doc, "metrics");
  o.d_safe_m = config::load<mapper::MapperOptions>(doc, "mapper").d_safe_m;
  return o;
}

RunAnalysis analyse_log(const std::string& log_path, const sim::World& world, const MetricsOptions& options) {
  RunAnalysis out;
  LogRecords rec;
  LogReader(options, out.metrics, rec).read(log_path);
  sort_by_utime(rec.states);
  sort_by_utime(rec.statuses);
  sort_by_utime(rec.frames);
  sort_by_utime(rec.paths);
  sort_by_utime(rec.setpoints);
  sort_by_utime(rec.events);
  sort_by_utime(rec.triggers);
  compute(rec, world, options, out);
  return out;
}

RunMetrics compute_metrics(const std::string& log_path, const sim::World& world, const MetricsOptions& options) {
  return analyse_log(log_path, world, options).metrics;
}

void set_shortest_safe(RunMetrics& m, std::optional<double> shortest_safe_m) {
  m.shortest_safe_m = shortest_safe_m;
  m.dtrv_ratio.reset();
  if (m.completed && m.distance_m && shortest_safe_m && *shortest_safe_m > 0)
    m.dtrv_ratio = *m.distance_m / *shortest_safe_m;
}

std::string metrics_json(const RunMetrics& m) {
  const ReactionLatency& rl = m.reaction_latency;
  JsonObject reaction;
  reaction.add("obstacle", rl.obstacle ? json_string(*rl.obstacle) : "null")
      .add("seen_s", json_number(rl.seen_s))
      .add("to_path", json_number(rl.to_path_ms))
      .add("to_turn", json_number(rl.to_turn_ms));
  std::string point = "null";
  if (m.collision_point) {
    const auto& p = *m.collision_point;
    point = "[" + json_number(p.x()) + ", " + json_number(p.y()) + ", " + json_number(p.z()) + "]";
  }
  JsonObject o;
  std::string skips = "[";
  for (std::size_t i = 0; i < m.skipped_segments.size(); ++i) skips += (i ? ", " : "") + json_string(m.skipped_segments[i]);
  skips += "]";
  // Lockstep: what the wall clock decides is in metrics_wall.json (see RunMetrics::lockstep).
  const bool ls = m.lockstep;
  o.add("outcome", json_string(m.outcome))
      .add("lockstep", json_bool(m.lockstep))
      .add("completed", json_bool(m.completed))
      .add("collided", json_bool(m.collided))
      .add("aborted_reason", m.aborted_reason.empty() ? "null" : json_string(m.aborted_reason))
      .add("escalations", std::to_string(m.escalations))
      .add("segments_skipped", std::to_string(m.segments_skipped))
      .add("photos_skipped", std::to_string(m.photos_skipped))
      .add("skipped_segments", skips)
      .add("partial", json_bool(m.partial))
      .add("v_max", json_number(m.v_max))
      .add("v_mean_rrt", json_number(m.v_mean_rrt))
      .add("long_leg_m", json_number(m.long_leg_m))
      .add("long_legs", std::to_string(m.long_legs))
      .add("v_max_long_legs", json_number(m.v_max_long_legs))
      .add("rrt_rate_hz", json_number(m.rrt_rate_hz))
      .add("safe_path_rate_hz", json_number(m.safe_path_rate_hz))
      .add("plan_failure_pct", json_number(m.plan_failure_pct))
      .add("planning_time_s", json_number(m.planning_time_s))
      .add("distance_m", json_number(m.distance_m))
      .add("mission_time_s", json_number(m.mission_time_s))
      .add("avoiding_time_s", json_number(m.avoiding_time_s))
      .add("min_clearance_m", json_number(m.min_clearance_m))
      .add("min_clearance_airframe_m", json_number(m.min_clearance_airframe_m))
      .add("time_inside_dsafe_s", json_number(m.time_inside_dsafe_s))
      .add("d_safe_m", json_number(m.d_safe_m))
      .add("shortest_safe_m", json_number(m.shortest_safe_m))
      .add("dtrv_ratio", json_number(m.dtrv_ratio))
      .add("last_reason", m.last_reason ? json_string(*m.last_reason) : "null")
      .add("cruise_speed", json_number(m.cruise_speed))
      .add("photos_planned", json_int(m.photos_planned))
      .add("photos_taken", std::to_string(m.photos_taken))
      .add("photos_missed", json_int(m.photos_missed))
      .add("photos_reflown", std::to_string(m.photos_reflown))
      .add("camera_triggers", std::to_string(m.camera_triggers))
      .add("photo_error_max_m", json_number(m.photo_error_max_m))
      .add("photos_within_1m", std::to_string(m.photos_within_1m))
      .add("photos_unreachable", json_int(m.photos_unreachable))
      .add("photos_substituted", json_int(m.photos_substituted))
      .add("photos_unreachable_flown", json_int(m.photos_unreachable_flown))
      .add("coverage_pct", json_number(m.coverage_pct))
      .add("overlap_ok_pct", json_number(m.overlap_ok_pct))
      .add("overlap_vs_plan_pct", json_number(m.overlap_vs_plan_pct))
      .add("obstacle_free_overlap_ok_pct", json_number(m.obstacle_free_overlap_ok_pct))
      .add("obstacle_free_overlap_ok_plan_pct", json_number(m.obstacle_free_overlap_ok_plan_pct))
      .add("obstacle_free_overlap_ok_taken_as_planned_pct", json_number(m.obstacle_free_overlap_ok_taken_as_planned_pct))
      .add("obstacle_free_seeable_pct", json_number(m.obstacle_free_seeable_pct))
      .add("largest_gap_m2", json_number(m.largest_gap_m2))
      .add("refly_extra_m", json_number(m.refly_extra_m))
      .add("refly_extra_s", json_number(m.refly_extra_s))
      .add("reaction_latency_ms", reaction)
      .add("safe_paths", std::to_string(m.safe_paths))
      .add("safe_paths_avoiding", std::to_string(m.safe_paths_avoiding))
      .add("safe_paths_planning", std::to_string(m.safe_paths_planning))
      .add("paths_found_planning", std::to_string(m.paths_found_planning))
      .add("planner_time_p50_ms", ls ? "null" : json_number(m.planner_time_p50_ms))
      .add("planner_time_p95_ms", ls ? "null" : json_number(m.planner_time_p95_ms))
      .add("collision_object", m.collision_object ? json_string(*m.collision_object) : "null")
      .add("collision_point", point)
      .add("sim_duration_s", ls ? "null" : json_number(m.sim_duration_s))
      .add("cpu_s", ls ? "null" : json_map(m.cpu_s).str())
      .add("peak_rss_mb", ls ? "null" : json_map(m.peak_rss_mb).str())
      .add("messages", json_map(ls ? m.messages_in_mission : m.messages))
      .add("decode_errors", json_map(m.decode_errors))
      .add("decode_errors_total", std::to_string(m.decode_errors_total));
  return o.pretty();
}

std::string metrics_wall_json(const RunMetrics& m) {
  JsonObject o;
  o.add("planner_time_p50_ms", json_number(m.planner_time_p50_ms))
      .add("planner_time_p95_ms", json_number(m.planner_time_p95_ms))
      .add("sim_duration_s", json_number(m.sim_duration_s))
      .add("cpu_s", json_map(m.cpu_s))
      .add("peak_rss_mb", json_map(m.peak_rss_mb))
      .add("messages", json_map(m.messages));
  return o.pretty();
}

namespace {
void write_text(const std::string& text, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  f << text;
  if (!f) throw std::runtime_error("error writing '" + path + "'");
}
}  // namespace

void write_metrics_json(const RunMetrics& m, const std::string& path) {
  write_text(metrics_json(m), path);
  if (m.lockstep)
    write_text(metrics_wall_json(m), (std::filesystem::path(path).parent_path() / kMetricsWallFile).string());
}

RunMetrics read_metrics_json(const std::string& path) {
  YAML::Node j;
  try {
    j = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("cannot read metrics '" + path + "': " + e.what());
  }
  if (!j.IsMap()) throw std::runtime_error("cannot read metrics '" + path + "': not a JSON object");
  auto num = [](const YAML::Node& n) -> std::optional<double> {
    if (!n || !n.IsScalar()) return std::nullopt;
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      return std::nullopt;
    }
  };
  auto integer = [&](const YAML::Node& n) -> std::optional<int> {
    auto v = num(n);
    return v ? std::optional<int>(static_cast<int>(std::lround(*v))) : std::nullopt;
  };
  auto text = [](const YAML::Node& n) -> std::optional<std::string> {
    return n && n.IsScalar() && n.Tag() != "tag:yaml.org,2002:null" ? std::optional(n.Scalar()) : std::nullopt;
  };
  auto flag = [](const YAML::Node& n) { return n && n.IsScalar() && n.Scalar() == "true"; };
  auto counts = [&](const YAML::Node& n, auto& out) {
    if (!n || !n.IsMap()) return;
    for (const auto& kv : n)
      if (auto v = num(kv.second)) out[kv.first.as<std::string>()] = static_cast<std::decay_t<decltype(out.begin()->second)>>(*v);
  };
  RunMetrics m;
  // The fields read back under their own names: optional numbers, counts (0 when absent) and
  // optional counts; the others, with their own rules, below.
#define DETOUR_FIELD(f) {#f, &RunMetrics::f}
  static const std::pair<const char*, std::optional<double> RunMetrics::*> kNumbers[] = {
      DETOUR_FIELD(v_max), DETOUR_FIELD(v_mean_rrt), DETOUR_FIELD(long_leg_m), DETOUR_FIELD(v_max_long_legs),
      DETOUR_FIELD(rrt_rate_hz), DETOUR_FIELD(safe_path_rate_hz), DETOUR_FIELD(plan_failure_pct),
      DETOUR_FIELD(planning_time_s), DETOUR_FIELD(distance_m), DETOUR_FIELD(mission_time_s),
      DETOUR_FIELD(avoiding_time_s), DETOUR_FIELD(min_clearance_m), DETOUR_FIELD(min_clearance_airframe_m),
      DETOUR_FIELD(time_inside_dsafe_s), DETOUR_FIELD(shortest_safe_m), DETOUR_FIELD(dtrv_ratio),
      DETOUR_FIELD(cruise_speed), DETOUR_FIELD(photo_error_max_m), DETOUR_FIELD(coverage_pct),
      DETOUR_FIELD(overlap_ok_pct), DETOUR_FIELD(overlap_vs_plan_pct), DETOUR_FIELD(obstacle_free_overlap_ok_pct),
      DETOUR_FIELD(obstacle_free_overlap_ok_plan_pct), DETOUR_FIELD(obstacle_free_overlap_ok_taken_as_planned_pct),
      DETOUR_FIELD(obstacle_free_seeable_pct),
      DETOUR_FIELD(largest_gap_m2), DETOUR_FIELD(refly_extra_m), DETOUR_FIELD(refly_extra_s),
      DETOUR_FIELD(planner_time_p50_ms), DETOUR_FIELD(planner_time_p95_ms), DETOUR_FIELD(sim_duration_s)};
  static const std::pair<const char*, int RunMetrics::*> kCounts[] = {
      DETOUR_FIELD(escalations), DETOUR_FIELD(segments_skipped), DETOUR_FIELD(photos_skipped),
      DETOUR_FIELD(long_legs), DETOUR_FIELD(photos_taken), DETOUR_FIELD(photos_reflown),
      DETOUR_FIELD(camera_triggers), DETOUR_FIELD(photos_within_1m), DETOUR_FIELD(safe_paths),
      DETOUR_FIELD(safe_paths_avoiding), DETOUR_FIELD(safe_paths_planning), DETOUR_FIELD(paths_found_planning)};
  static const std::pair<const char*, std::optional<int> RunMetrics::*> kOptionalCounts[] = {
      DETOUR_FIELD(photos_planned), DETOUR_FIELD(photos_missed), DETOUR_FIELD(photos_unreachable),
      DETOUR_FIELD(photos_substituted), DETOUR_FIELD(photos_unreachable_flown)};
#undef DETOUR_FIELD
  for (const auto& [key, field] : kNumbers) m.*field = num(j[key]);
  for (const auto& [key, field] : kCounts) m.*field = integer(j[key]).value_or(0);
  for (const auto& [key, field] : kOptionalCounts) m.*field = integer(j[key]);
  m.partial = flag(j["partial"]);
  m.completed = flag(j["completed"]);
  m.outcome = text(j["outcome"]).value_or(m.completed ? "completed" : "not_completed");
  m.aborted_reason = text(j["aborted_reason"]).value_or("");
  if (const YAML::Node s = j["skipped_segments"]; s && s.IsSequence())
    for (const auto& e : s)
      if (e.IsScalar()) m.skipped_segments.push_back(e.Scalar());
  m.collided = flag(j["collided"]);
  m.collision_object = text(j["collision_object"]);
  if (const YAML::Node p = j["collision_point"]; p && p.IsSequence() && p.size() == 3)
    m.collision_point = Eigen::Vector3d(p[0].as<double>(), p[1].as<double>(), p[2].as<double>());
  m.d_safe_m = num(j["d_safe_m"]).value_or(0.0);
  m.last_reason = text(j["last_reason"]);
  if (const YAML::Node r = j["reaction_latency_ms"]; r && r.IsMap()) {
    m.reaction_latency.obstacle = text(r["obstacle"]);
    m.reaction_latency.seen_s = num(r["seen_s"]);
    m.reaction_latency.to_path_ms = num(r["to_path"]);
    m.reaction_latency.to_turn_ms = num(r["to_turn"]);
  }
  counts(j["cpu_s"], m.cpu_s);
  counts(j["peak_rss_mb"], m.peak_rss_mb);
  m.lockstep = flag(j["lockstep"]);
  counts(j["messages"], m.lockstep ? m.messages_in_mission : m.messages);
  counts(j["decode_errors"], m.decode_errors);
  m.decode_errors_total = integer(j["decode_errors_total"]).value_or(0);
  return m;
}

}  // namespace detour::supervisor
