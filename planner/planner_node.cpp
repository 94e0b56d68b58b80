// The planner process's policy (see planner_node.hpp).
#include "planner/planner_node.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <detour/map_request_t.hpp>
#include <detour/path_t.hpp>

#include "components/grid_msg.hpp"

namespace detour {

RrtOptions PlannerNode::run_options(RrtOptions opts, bool lockstep) {
  if (lockstep) {
    opts.time_budget_ms = 0;
    opts.max_iterations =
        opts.max_iterations > 0 ? std::min(opts.max_iterations, opts.lockstep_iterations) : opts.lockstep_iterations;
  }
  return opts;
}

PlannerNode::PlannerNode(NodeHost& host, const RrtOptions& opts, uint64_t seed) : host_(host), opts_(opts), seed_(seed) {
  rrt_ = std::make_unique<RrtStar>(opts_);
  Bus& bus = host.bus();
  bus.subscribe<occupancy_grid_t>(channel::kLocalMap, std::function<void(const occupancy_grid_t&)>(
                                                          [this](const occupancy_grid_t& m) { on_map(m); }));
  bus.subscribe<vehicle_state_t>(channel::kVehicleState, std::function<void(const vehicle_state_t&)>(
                                                             [this](const vehicle_state_t& m) { on_vehicle(m); }));
  bus.subscribe<plan_request_t>(channel::kPlanRequest, std::function<void(const plan_request_t&)>(
                                                           [this](const plan_request_t& m) { on_request(m); }));
  if (opts_.max_rate_hz > 0) {
    host.loop().every(1.0 / opts_.max_rate_hz, [this] { tick(); });
  } else if (host.lockstep()) {
    host.loop().every(0.0, [this] { tick(); });  // uncapped in lockstep: one plan per simulator step
  } else {
    // Uncapped: plan again as soon as the last plan is out, while there is something to plan.
    host.loop().set_idle([this] {
      if (!can_plan()) return 50;
      tick();
      return 0;
    });
  }
  host.set_state(NodeState::kReady);
}

void PlannerNode::on_map(const occupancy_grid_t& m) {
  if (std::string p = grid_problem(m); !p.empty()) {
    host_.set_counter("bad_maps", ++bad_maps_);
    return;
  }
  map_ = to_grid(m);
  map_utime_ = m.utime;
  host_.add_progress();  // maps taken, and plans made (tick)
  have_map_ = true;
}

void PlannerNode::on_vehicle(const vehicle_state_t& m) {
  position_ = Eigen::Vector2d(m.position[0], m.position[1]);
  have_position_ = position_.allFinite();
}

void PlannerNode::on_request(const plan_request_t& m) {
  if (m.request_id < request_id_) return;  // an old, superseded request
  Eigen::Vector2d target(m.target[0], m.target[1]);
  if (!target.allFinite()) {
    host_.set_counter("bad_requests", ++bad_requests_);
    return;
  }
  if (m.request_id != request_id_) {
    failures_ = 0;
    last_success_us_ = host_.clock().now_us();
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
    host_.set_counter("cross_rim", cross_rim ? 1 : 0);
  }
  request_id_ = m.request_id;
  active_ = m.active;
  target_ = target;
  altitude_ = std::isfinite(m.target[2]) ? m.target[2] : 0.0;
}

void PlannerNode::tick() {
  if (!can_plan()) return;
  const int64_t id = request_id_;
  PlanResult r = have_previous_ ? rrt_->replan(map_, position_, target_, seed_ + plans_)
                                : rrt_->plan(map_, position_, target_, seed_ + plans_);
  ++plans_;
  host_.add_progress();
  have_previous_ = r.solved();
  record_time(r.time_us);
  path_t p{};
  p.utime = host_.clock().now_us();
  p.request_id = id;
  p.plan_id = ++plan_id_;
  p.iterations = r.iterations;
  p.planning_time_us = r.time_us;
  p.start_moved = r.start_moved;
  p.target_moved = r.target_moved;
  p.map_utime = map_utime_;
  if (r.solved()) {
    failures_ = 0;
    last_success_us_ = host_.clock().now_us();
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
  host_.bus().publish(channel::kSafePath, p);
  host_.set_counter("plans", static_cast<double>(plans_));
  host_.set_counter("failures", static_cast<double>(total_failures_));
}

void PlannerNode::maybe_maximize() {
  const double since_ms = (host_.clock().now_us() - last_success_us_) * 1e-3;
  if (failures_ < opts_.max_failures_before_maximize && since_ms < opts_.no_solution_ms_before_maximize) return;
  map_request_t m{};
  m.utime = host_.clock().now_us();
  m.request_id = request_id_;
  m.maximize_map = true;
  host_.bus().publish(channel::kMapRequest, m);
  host_.set_counter("maximize_requests", ++maximize_requests_);
  failures_ = 0;
  last_success_us_ = host_.clock().now_us();
}

void PlannerNode::record_time(int64_t us) {
  times_.push_back(us);
  if (times_.size() > 500) times_.pop_front();
  std::vector<int64_t> s(times_.begin(), times_.end());
  std::sort(s.begin(), s.end());
  auto pct = [&](double q) { return static_cast<double>(s[static_cast<std::size_t>(q * (s.size() - 1))]); };
  host_.set_counter("plan_us_p50", pct(0.5));
  host_.set_counter("plan_us_p95", pct(0.95));
  host_.set_counter("plan_us_max", static_cast<double>(s.back()));
}

}  // namespace detour
