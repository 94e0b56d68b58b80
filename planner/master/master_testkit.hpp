// A kinematic closed loop for the master (tests and benchmark): inflated-box worlds, a map revealed
// within sensor range, a point-mass vehicle that flies toward its setpoint, and a grid A* stand-in planner.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

#include "components/core/grid2d.hpp"
#include "planner/master/master.hpp"
#include "planner/master/path_smoothing.hpp"

namespace detour::testkit {

struct Box {
  double x0, x1, y0, y1;
};

// Marks the box occupied and paints the mapper's square inflation: safety zone, outer rim outside it.
inline void paint_box(Grid2D& g, const Box& b, double d_safe, double rim_width) {
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const double cx = g.center_x(ix), cy = g.center_y(iy);
      const double dx = std::max({b.x0 - cx, 0.0, cx - b.x1}), dy = std::max({b.y0 - cy, 0.0, cy - b.y1});
      const double d = std::max(dx, dy);  // square inflation (Chebyshev distance)
      int8_t v = g.at(ix, iy);
      if (d <= 0.0) v = cell::kOccupied;
      else if (d <= d_safe - rim_width) v = std::max<int8_t>(v, cell::kSafety);
      else if (d <= d_safe) v = std::max<int8_t>(v, cell::kOuterRim);
      g.at(ix, iy) = v;
    }
  }
}

// The obstacles as the mapper would publish them once seen: cells revealed within `range` and the
// field of view are free or occupied, others unknown; inflation comes from the occupied cells seen.
class RevealedWorld {
 public:
  RevealedWorld(std::vector<Box> boxes, Grid2D frame, double d_safe = 3.0, double rim_width = 0.6)
      : boxes_(std::move(boxes)), map_(frame), seen_(frame.cells.size(), 0), d_safe_(d_safe), rim_(rim_width) {
    std::fill(map_.cells.begin(), map_.cells.end(), cell::kUnknown);
  }
  const Grid2D& map() const { return map_; }
  // Whether the camera has looked at p's cell (outside the frame: no).
  bool seen(const Eigen::Vector2d& p) const {
    const int ix = map_.cell_x(p.x()), iy = map_.cell_y(p.y());
    return map_.inside(ix, iy) && seen_[map_.index(ix, iy)];
  }

  void observe(const Eigen::Vector2d& p, double yaw, double range, double fov_deg) {
    bool new_obstacle = false;
    const double half = fov_deg * M_PI / 360.0;
    const int r = static_cast<int>(std::ceil(range / map_.resolution));
    const int cx = map_.cell_x(p.x()), cy = map_.cell_y(p.y());
    for (int iy = cy - r; iy <= cy + r; ++iy) {
      for (int ix = cx - r; ix <= cx + r; ++ix) {
        if (!map_.inside(ix, iy) || seen_[map_.index(ix, iy)]) continue;
        const Eigen::Vector2d c(map_.center_x(ix), map_.center_y(iy));
        const Eigen::Vector2d d = c - p;
        if (d.norm() > range) continue;
        if (fov_deg < 360.0 && d.norm() > map_.resolution &&
            std::abs(std::remainder(std::atan2(d.y(), d.x()) - yaw, 2 * M_PI)) > half)
          continue;
        seen_[map_.index(ix, iy)] = 1;
        if (occupied(c)) {
          seen_occupied_.push_back({ix, iy});
          new_obstacle = true;
        } else if (map_.at(ix, iy) == cell::kUnknown) {
          map_.at(ix, iy) = cell::kFree;
        }
      }
    }
    if (new_obstacle) inflate();
  }

 private:
  bool occupied(const Eigen::Vector2d& c) const {
    for (const auto& b : boxes_)
      if (c.x() >= b.x0 && c.x() <= b.x1 && c.y() >= b.y0 && c.y() <= b.y1) return true;
    return false;
  }
  void inflate() {
    const int rs = static_cast<int>(std::round(d_safe_ / map_.resolution));
    const int rr = static_cast<int>(std::round((d_safe_ - rim_) / map_.resolution));
    for (const auto& [ox, oy] : seen_occupied_) {
      for (int dy = -rs; dy <= rs; ++dy) {
        for (int dx = -rs; dx <= rs; ++dx) {
          const int ix = ox + dx, iy = oy + dy;
          if (!map_.inside(ix, iy)) continue;
          const int8_t v = std::max(std::abs(dx), std::abs(dy)) <= rr ? cell::kSafety : cell::kOuterRim;
          map_.at(ix, iy) = std::max(map_.at(ix, iy), v);
        }
      }
      map_.at(ox, oy) = cell::kOccupied;
    }
  }

  std::vector<Box> boxes_;
  Grid2D map_;
  std::vector<uint8_t> seen_;
  std::vector<std::pair<int, int>> seen_occupied_;
  double d_safe_, rim_;
};

// 8-connected A* over cells the planner may use (below blocked_from: the rim, or the safety zone
// once the master's ladder lets it cross the rim), shortcut by line of sight. Like the real
// planner, a start inside the inflation is moved to the nearest free cell (the path begins there;
// the master gets out along its first segment). Empty: no path.
inline std::vector<Eigen::Vector2d> astar_path(const Grid2D& g, const Eigen::Vector2d& start_in,
                                               const Eigen::Vector2d& goal, int blocked_from = cell::kOuterRim) {
  auto passable = [&](int ix, int iy) { return g.inside(ix, iy) && g.at(ix, iy) < blocked_from; };
  Eigen::Vector2d start = start_in;
  int sx = g.cell_x(start.x()), sy = g.cell_y(start.y());
  const int gx = g.cell_x(goal.x()), gy = g.cell_y(goal.y());
  if (!g.inside(sx, sy) || !g.inside(gx, gy)) return {};
  if (!passable(sx, sy)) {
    const int r = static_cast<int>(std::ceil(3.0 / g.resolution));
    double best = 1e300;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (passable(sx + dx, sy + dy) && std::hypot(dx, dy) < best) {
          best = std::hypot(dx, dy);
          start = {g.center_x(sx + dx), g.center_y(sy + dy)};
        }
    if (best == 1e300) return {};
    sx = g.cell_x(start.x());
    sy = g.cell_y(start.y());
  }
  if (!passable(gx, gy)) return {};
  const std::size_t n = g.cells.size();
  std::vector<double> cost(n, 1e300);
  std::vector<int> parent(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int s = static_cast<int>(g.index(sx, sy)), goal_i = static_cast<int>(g.index(gx, gy));
  cost[s] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [f, i] = open.top();
    open.pop();
    if (i == goal_i) break;
    const int ix = i % g.width, iy = i / g.width;
    if (f - std::hypot(ix - gx, iy - gy) > cost[i] + 1e-9) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !passable(ix + dx, iy + dy)) continue;
        if (dx != 0 && dy != 0 && (!passable(ix + dx, iy) || !passable(ix, iy + dy))) continue;
        const int j = static_cast<int>(g.index(ix + dx, iy + dy));
        const double c = cost[i] + std::hypot(dx, dy);
        if (c < cost[j]) {
          cost[j] = c;
          parent[j] = i;
          open.push({c + std::hypot(ix + dx - gx, iy + dy - gy), j});
        }
      }
    }
  }
  if (parent[goal_i] < 0 && goal_i != s) return {};
  std::vector<Eigen::Vector2d> cells;
  for (int i = goal_i; i >= 0; i = parent[i]) cells.push_back({g.center_x(i % g.width), g.center_y(i / g.width)});
  std::reverse(cells.begin(), cells.end());
  cells.front() = start;
  cells.back() = goal;
  // Line-of-sight shortcut with the planner's rule: the rim blocks.
  MapRules planner_rules;
  planner_rules.blocked_value = blocked_from;
  std::vector<Eigen::Vector2d> out = {cells.front()};
  std::size_t a = 0;
  while (a + 1 < cells.size()) {
    std::size_t b = a + 1;
    while (b + 1 < cells.size() && !scan_segment(g, cells[a], cells[b + 1], planner_rules).blocked) ++b;
    out.push_back(cells[b]);
    a = b;
  }
  return out;
}

inline double polyline_length(const std::vector<Eigen::Vector2d>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

struct Gust {
  double t = 0.0;                                      // when the vehicle is pushed
  Eigen::Vector3d push = Eigen::Vector3d(0, 2.5, 0);  // displacement [m]
};

struct LoopConfig {
  MasterOptions opts;
  Mission mission;
  std::vector<Box> boxes;
  Grid2D frame{-10.0, -20.0, 0.2, 350, 200};  // x -10..60, y -20..20
  Eigen::Vector3d start{0.0, 0.0, 5.0};
  double range = 10.0;      // sensor range [m]
  double fov_deg = 360.0;   // 360: all around; 87: the D435 forward, along the vehicle's yaw
  double accel = 5.0;       // point-mass acceleration limit [m/s^2]
  // > 0: toward a setpoint it stops at, the speed is at most this times the distance left [1/s], as the simulator's
  // PX4-like jerk-limited approach creeps up to a setpoint (world 1: 0.5 m left at ~0.25 m/s, the last metre 3-7 s).
  double approach_gain = 0.0;
  double yaw_rate = 0.785;  // [rad/s]
  double dt = 0.05;         // step period (20 Hz)
  double map_period = 0.1;
  double plan_period = 0.5;  // the stand-in planner republishes this often while a request is active
  double t_max = 300.0;
  std::optional<Gust> gust;
  std::optional<double> map_outage_from;  // no map updates from this time for map_outage_s
  double map_outage_s = 0.0;
  // > 0: the master gets the map cropped, like the mapper's LOCAL_MAP, to the box round the drone and its target (the
  // active request's, else the status target) grown by this much [m]; 0: the whole frame.
  double crop_m = 0.0;
  // The master gets never-seen cells as free, like the mapper's default (unknown_as: free), not unknown.
  bool unknown_as_free = false;
  // >= 0: from this time on the stand-in planner finds no path (it answers "no solution").
  double planner_fails_from = -1.0;
  // From planner_fails_from on, the stand-in planner finds a path only for requests this far up the no-path ladder
  // (kGrowMap: a way that only the grown map holds); kNone: none at all.
  Escalation planner_needs = Escalation::kNone;
  // Called on every map the master gets, with the master's last status (its target and reason): a test's zone that
  // moves with the master's choices.
  std::function<void(Grid2D&, const MasterStatusOut&)> map_filter;
};

// The cells of g within the box round a and b grown by margin (on g's lattice, clipped to g).
inline Grid2D crop_round(const Grid2D& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double margin) {
  const int x0 = std::max(0, g.cell_x(std::min(a.x(), b.x()) - margin));
  const int y0 = std::max(0, g.cell_y(std::min(a.y(), b.y()) - margin));
  const int x1 = std::min(g.width - 1, g.cell_x(std::max(a.x(), b.x()) + margin));
  const int y1 = std::min(g.height - 1, g.cell_y(std::max(a.y(), b.y()) + margin));
  Grid2D out(g.origin_x + x0 * g.resolution, g.origin_y + y0 * g.resolution, g.resolution, std::max(0, x1 - x0 + 1),
             std::max(0, y1 - y0 + 1));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) out.at(x, y) = g.at(x0 + x, y0 + y);
  return out;
}

// The paper's worlds in the loop: world 1's four pillars (2 m x 1 m; shared/paper.md), its frame wide enough
// for world 2's U, and the D435-like forward camera.
inline std::vector<Box> world1_pillars() {
  auto pillar = [](double x, double y) { return Box{x - 1.0, x + 1.0, y - 0.5, y + 0.5}; };
  return {pillar(17.5, 0), pillar(35.5, 0), pillar(26, 6), pillar(26, -6)};
}
inline LoopConfig paper_world_loop(const Mission& mission, std::vector<Box> boxes) {
  LoopConfig c;
  c.mission = mission;
  c.boxes = std::move(boxes);
  c.frame = Grid2D(-10.0, -30.0, 0.2, 350, 300);
  c.fov_deg = 87.0;
  c.opts.refly_missed = true;
  return c;
}

struct LoopResult {
  bool done = false;
  bool aborted = false;
  double t = 0.0;
  double distance = 0.0;
  double max_speed = 0.0;
  int steps_occupied = 0;  // vehicle inside an occupied cell (a collision)
  int steps_safety = 0;    // vehicle inside the safety zone
  int requests = 0;        // distinct plan request ids
  int deactivations = 0;
  double max_deviation_after_return = 0.0;
  std::vector<Mode> modes;  // every mode the master was in, in order of change
  std::vector<TriggerOut> triggers;
  std::vector<double> trigger_yaws;  // the vehicle's yaw at each trigger (its footprint's heading)
  std::vector<PhotoRecord> photos;
  std::vector<ModeChange> history;
  std::vector<std::string> reasons;  // every status reason published, in order (each once while it lasts)
  std::vector<SkippedSegment> skipped;
  std::vector<Eigen::Vector3d> trajectory;
  std::vector<double> yaw_errors;  // |vehicle yaw - flight direction| while moving fast
  std::vector<double> yaws;        // vehicle yaw every step
  int paths_accepted = 0, paths_rejected = 0;
  std::vector<double> step_us;  // wall time of each Master::step (benchmark only; tests never assert on it)
  double avoid_time = 0.0, avoid_distance = 0.0;  // while avoiding or returning
  // Metres flown faster than kBlindSpeed into cells the camera had not looked at (flying blind).
  double blind_m = 0.0;
};

constexpr double kBlindSpeed = 1.25;  // [m/s] a little above MasterOptions::look_speed_mps

inline LoopResult run_loop(const LoopConfig& cfg) {
  Master master(cfg.opts, cfg.mission);
  RevealedWorld world(cfg.boxes, cfg.frame);
  Grid2D truth = cfg.frame;
  std::fill(truth.cells.begin(), truth.cells.end(), cell::kFree);
  for (const auto& b : cfg.boxes) paint_box(truth, b, 3.0, 0.6);

  LoopResult res;
  Eigen::Vector3d p = cfg.start, v = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::optional<PlanRequestOut> request;
  double next_plan_t = 0.0, next_map_t = 0.0;
  int64_t plan_id = 0, last_request_id = 0;
  bool gust_done = false;
  std::optional<MasterStatusOut> last_status;  // the master's status of the last step (none before the first)
  auto as_published = [&](Grid2D g) {
    if (cfg.unknown_as_free) std::replace(g.cells.begin(), g.cells.end(), cell::kUnknown, cell::kFree);
    if (cfg.map_filter) cfg.map_filter(g, last_status.value_or(MasterStatusOut{}));
    return g;
  };
  master.start(0.0);
  for (double t = 0.0; t < cfg.t_max; t += cfg.dt) {
    if (cfg.gust && !gust_done && t >= cfg.gust->t) {
      p += cfg.gust->push;
      gust_done = true;
    }
    master.on_vehicle({t, p, v, yaw});
    const bool outage = cfg.map_outage_from && t >= *cfg.map_outage_from && t < *cfg.map_outage_from + cfg.map_outage_s;
    if (t >= next_map_t - 1e-9 && !outage) {
      world.observe(p.head<2>(), yaw, cfg.range, cfg.fov_deg);
      if (cfg.crop_m > 0.0) {
        const Eigen::Vector2d target = request && request->active ? Eigen::Vector2d(request->target.head<2>())
                                       : last_status                    ? Eigen::Vector2d(last_status->target.head<2>())
                                                                        : Eigen::Vector2d(p.head<2>());
        master.on_local_map(as_published(crop_round(world.map(), p.head<2>(), target, cfg.crop_m)), t);
      } else {
        master.on_local_map(as_published(world.map()), t);
      }
      next_map_t = t + cfg.map_period;
    }
    if (request && request->active && t >= next_plan_t - 1e-9) {
      const int blocked_from = request->escalation >= Escalation::kCrossRim ? cell::kSafety : cell::kOuterRim;
      const bool fails = cfg.planner_fails_from >= 0.0 && t >= cfg.planner_fails_from &&
                         (cfg.planner_needs == Escalation::kNone || request->escalation < cfg.planner_needs);
      auto pts = fails ? std::vector<Eigen::Vector2d>{}
                     : astar_path(world.map(), request->start.head<2>(), request->target.head<2>(), blocked_from);
      // Like the real planner, a failed plan is published too (status no solution): the planner is alive.
      if (!pts.empty()) master.on_path({request->request_id, ++plan_id, pts, polyline_length(pts), 0});
      else master.on_path({request->request_id, ++plan_id, {}, 0.0, 1});
      next_plan_t = t + cfg.plan_period;
    }
    const auto w0 = std::chrono::steady_clock::now();
    Master::Output out = master.step(t);
    last_status = out.status;
    res.step_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - w0).count());
    for (const auto& r : out.plan_requests) {
      if (r.active && r.request_id != last_request_id) {
        ++res.requests;
        last_request_id = r.request_id;
        next_plan_t = t + cfg.dt;  // the planner answers a new request on the next tick
      }
      if (!r.active) ++res.deactivations;
      request = r;
    }
    for (const auto& tr : out.triggers) res.triggers.push_back(tr), res.trigger_yaws.push_back(yaw);
    if (res.reasons.empty() || res.reasons.back() != out.status.reason) res.reasons.push_back(out.status.reason);
    if (res.modes.empty() || res.modes.back() != out.status.mode) res.modes.push_back(out.status.mode);
    if (out.status.mode == Mode::kAborted) {
      res.aborted = true;
      res.t = t;
      break;
    }
    if (out.status.mode == Mode::kDone) {
      res.done = true;
      res.t = t;
      break;
    }
    // Point mass: toward the setpoint, able to stop there, speed and acceleration limited.
    if (out.setpoint) {
      const Eigen::Vector3d d = out.setpoint->position - p;
      const double dist = d.norm();
      double speed = std::min(out.setpoint->max_speed, std::sqrt(2.0 * cfg.accel * dist));
      if (cfg.approach_gain > 0.0 && !out.setpoint->has_velocity) speed = std::min(speed, cfg.approach_gain * dist);
      Eigen::Vector3d want = dist > 1e-9 ? Eigen::Vector3d(d / dist * speed) : Eigen::Vector3d::Zero();
      if (out.setpoint->has_velocity) {  // a moving target (the speed profile), within the speed limit
        want += out.setpoint->velocity;
        if (want.norm() > out.setpoint->max_speed) want *= out.setpoint->max_speed / want.norm();
      }
      Eigen::Vector3d dv = want - v;
      if (dv.norm() > cfg.accel * cfg.dt) dv *= cfg.accel * cfg.dt / dv.norm();
      v += dv;
      const double step = std::clamp(std::remainder(out.setpoint->yaw - yaw, 2 * M_PI), -cfg.yaw_rate * cfg.dt,
                                     cfg.yaw_rate * cfg.dt);
      yaw = std::remainder(yaw + step, 2 * M_PI);
    }
    const Eigen::Vector3d before = p;
    p += v * cfg.dt;
    res.distance += (p - before).norm();
    if (v.head<2>().norm() > kBlindSpeed && !world.seen(p.head<2>())) res.blind_m += (p - before).norm();
    if (out.status.mode == Mode::kAvoiding || out.status.mode == Mode::kReturning) {
      res.avoid_time += cfg.dt;
      res.avoid_distance += (p - before).norm();
    }
    res.max_speed = std::max(res.max_speed, v.head<2>().norm());
    res.trajectory.push_back(p);
    res.yaws.push_back(yaw);
    if (v.head<2>().norm() > 1.0)
      res.yaw_errors.push_back(std::abs(std::remainder(yaw - std::atan2(v.y(), v.x()), 2 * M_PI)));
    const int8_t c = truth.value_at(p.x(), p.y(), cell::kFree);
    if (c >= cell::kOccupied) ++res.steps_occupied;
    if (c >= cell::kSafety) ++res.steps_safety;
  }
  res.photos = master.photos();
  res.history = master.history();
  res.skipped = master.skipped();
  res.paths_accepted = master.paths_accepted();
  res.paths_rejected = master.paths_rejected();
  return res;
}

}  // namespace detour::testkit
