// detour-planner: RRT* on the latest LOCAL_MAP from the latest drone position while a
// PLAN_REQUEST is active; publishes every path on SAFE_PATH; asks for a larger map when it finds none.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include <detour/map_request_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/grid_msg.hpp"
#include "components/runtime.hpp"
#include "planner/rrt_star.hpp"

namespace detour {
namespace {

class PlannerProcess {
 public:
  PlannerProcess(Component& c, const RrtOptions& opts) : c_(c), opts_(opts) {
    seed_ = scenario_seed(c.config());
    rrt_ = std::make_unique<RrtStar>(opts_);
    c.bus().subscribe<occupancy_grid_t>(channel::kLocalMap, std::function<void(const occupancy_grid_t&)>(
                                                         [this](const occupancy_grid_t& m) { on_map(m); }));
    c.bus().subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>(
                                                            [this](const vehicle_state_t& m) {
                                                              position_ = Eigen::Vector2d(m.position[0], m.position[1]);
                                                              have_position_ = position_.allFinite();
                                                            }));
    c.bus().subscribe<plan_request_t>(channel::kPlanRequest, std::function<void(const plan_request_t&)>(
                                                          [this](const plan_request_t& m) { on_request(m); }));
    if (opts_.max_rate_hz > 0) {
      c.loop().every(1.0 / opts_.max_rate_hz, [this] { tick(); });
    } else if (c.lockstep()) {
      c.loop().every(0.0, [this] { tick(); });  // uncapped in lockstep: one plan per simulator step
    } else {
      // Uncapped: plan again as soon as the last plan is out, while there is something to plan.
      c.loop().set_idle([this] {
        if (!active_ || !have_map_ || !have_position_) return 50;
        tick();
        return 0;
      });
    }
    c.set_state(Component::State::kReady);
  }

 private:
  void on_map(const occupancy_grid_t& m) {
    if (std::string p = grid_problem(m); !p.empty()) {
      c_.set_counter("bad_maps", ++bad_maps_);
      return;
    }
    map_ = to_grid(m);
    map_utime_ = m.utime;
    c_.add_progress();  // maps taken, and plans made (tick)
    have_map_ = true;
  }

  void on_request(const plan_request_t& m) {
    if (m.request_id < request_id_) return;  // an old, superseded request
    Eigen::Vector2d target(m.target[0], m.target[1]);
    if (!target.allFinite()) {
      c_.set_counter("bad_requests", ++bad_requests_);
      return;
    }
    if (m.request_id != request_id_) {
      failures_ = 0;
      last_success_us_ = c_.clock().now_us();
      have_previous_ = false;
    }
    // The master's no-path ladder: from ESCALATION_CROSS_RIM on, outer-rim cells may be entered.
    const bool cross_rim = m.active && m.escalation >= plan_request_t::ESCALATION_CROSS_RIM;
    if (cross_rim != cross_rim_) {
      cross_rim_ = cross_rim;
      RrtOptions o = opts_;
      if (cross_rim) o.blocked_from = std::max(opts_.blocked_from, opts_.escalated_blocked_from);
      rrt_->set_options(o);
      have_previous_ = false;
      c_.set_counter("cross_rim", cross_rim ? 1 : 0);
    }
    request_id_ = m.request_id;
    active_ = m.active;
    target_ = target;
    altitude_ = std::isfinite(m.target[2]) ? m.target[2] : 0.0;
  }

  void tick() {
    if (!active_ || !have_map_ || !have_position_) return;
    const int64_t id = request_id_;
    PlanResult r = have_previous_ ? rrt_->replan(map_, position_, target_, seed_ + plans_)
                                  : rrt_->plan(map_, position_, target_, seed_ + plans_);
    ++plans_;
    c_.add_progress();
    have_previous_ = r.solved();
    record_time(r.time_us);
    path_t p{};
    p.utime = c_.clock().now_us();
    p.request_id = id;
    p.plan_id = ++plan_id_;
    p.iterations = r.iterations;
    p.planning_time_us = r.time_us;
    p.start_moved = r.start_moved;
    p.target_moved = r.target_moved;
    p.map_utime = map_utime_;
    if (r.solved()) {
      failures_ = 0;
      last_success_us_ = c_.clock().now_us();
      p.status = path_t::STATUS_EXACT;
      p.length = r.length;
      p.cost = r.cost;
      for (const auto& q : r.path) p.points.push_back({q.x(), q.y(), altitude_});
    } else {
      ++failures_;
      ++total_failures_;
      p.status = r.status == PlanResult::Status::kNoFreeCell ? path_t::STATUS_INVALID_TARGET : path_t::STATUS_NO_SOLUTION;
      maybe_maximize();
    }
    p.num_points = static_cast<int32_t>(p.points.size());
    // Planning is synchronous: no request can have arrived since `id` was read, so this path
    // answers the current request.
    c_.bus().publish(channel::kSafePath, p);
    c_.set_counter("plans", static_cast<double>(plans_));
    c_.set_counter("failures", static_cast<double>(total_failures_));
  }

  void maybe_maximize() {
    const double since_ms = (c_.clock().now_us() - last_success_us_) * 1e-3;
    if (failures_ < opts_.max_failures_before_maximize && since_ms < opts_.no_solution_ms_before_maximize) return;
    map_request_t m{};
    m.utime = c_.clock().now_us();
    m.request_id = request_id_;
    m.maximize_map = true;
    c_.bus().publish(channel::kMapRequest, m);
    c_.set_counter("maximize_requests", ++maximize_requests_);
    failures_ = 0;
    last_success_us_ = c_.clock().now_us();
  }

  void record_time(int64_t us) {
    times_.push_back(us);
    if (times_.size() > 500) times_.pop_front();
    std::vector<int64_t> s(times_.begin(), times_.end());
    std::sort(s.begin(), s.end());
    auto pct = [&](double q) { return static_cast<double>(s[static_cast<std::size_t>(q * (s.size() - 1))]); };
    c_.set_counter("plan_us_p50", pct(0.5));
    c_.set_counter("plan_us_p95", pct(0.95));
    c_.set_counter("plan_us_max", static_cast<double>(s.back()));
  }

  Component& c_;
  RrtOptions opts_;
  std::unique_ptr<RrtStar> rrt_;
  uint64_t seed_ = 1;
  Grid2D map_;
  int64_t map_utime_ = 0;
  bool have_map_ = false, have_position_ = false, active_ = false, have_previous_ = false, cross_rim_ = false;
  Eigen::Vector2d position_{0, 0}, target_{0, 0};
  double altitude_ = 0.0;
  int64_t request_id_ = 0, plan_id_ = 0, plans_ = 0, total_failures_ = 0;
  int failures_ = 0;
  int64_t last_success_us_ = 0;
  double bad_maps_ = 0, bad_requests_ = 0, maximize_requests_ = 0;
  std::deque<int64_t> times_;
};

}  // namespace
}  // namespace detour

int main(int argc, char** argv) {
  std::unique_ptr<detour::PlannerProcess> p;
  detour::RrtOptions opts;
  return detour::component_main(
      argc, argv, "planner", "RRT* planner: plans while a PLAN_REQUEST is active.",
      [&](detour::Component& c) { p = std::make_unique<detour::PlannerProcess>(c, opts); },
      [&](const detour::config::Document& d) {
        opts = detour::load_rrt_options(d.section("planner"));
        if (detour::scenario_lockstep(d)) {
          // Sim time for every budget: an iteration count instead of the wall-clock budget, so that
          // the paths do not depend on the machine or its load.
          opts.time_budget_ms = 0;
          opts.max_iterations = opts.max_iterations > 0 ? std::min(opts.max_iterations, opts.lockstep_iterations)
                                                        : opts.lockstep_iterations;
        }
      });
}
