// The master's speed profile along its way ahead (see speed_profile.hpp).
#include "planner/master/speed_profile.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace detour {
namespace {

constexpr double kStopDone = 0.02;  // m: a stop this close, below this speed (m/s), counts as made
constexpr double kTurnRateShare = 0.98;  // a heading turn spread beside an arc plans for this share of yaw_rate

Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

double SpeedLimits::accel_t() const { return accel * std::sqrt(1.0 - lateral_share * lateral_share); }
double SpeedLimits::jerk_t() const { return jerk * std::sqrt(1.0 - lateral_share * lateral_share); }

double corner_speed(double radius, const SpeedLimits& lim) {
  if (radius <= 0.0) return 0.0;
  // On an arc at speed v: centripetal v^2/r, its jerk (the acceleration turning at v/r) v^3/r^2, yaw rate v/r.
  const double by_accel = std::sqrt(lim.lateral_share * lim.accel * radius);
  const double by_jerk = std::cbrt(lim.lateral_share * lim.jerk * radius * radius);
  return std::min({lim.cruise, by_accel, by_jerk, lim.yaw_rate * radius});
}

double stopping_distance(double v, const SpeedLimits& lim) {
  const double a = lim.accel_t(), j = lim.jerk_t();
  if (v <= 0.0) return 0.0;
  // The deceleration ramps up to a at jerk j, holds and ramps down: v^2 / 2a + v a / 2j. Where a is not
  // reached (v < a^2 / j) the stop takes v sqrt(v / j), which this bounds (AM-GM).
  return v * v / (2.0 * a) + v * a / (2.0 * j);
}

RoundedPath::RoundedPath(const std::vector<Eigen::Vector2d>& in, const SpeedLimits& lim, const FreeFn& free,
                         const SeenFn& seen) {
  for (const auto& p : in)
    if (points_.empty() || (p - points_.back()).norm() > 1e-6) points_.push_back(p);
  if (points_.empty()) points_.push_back(Eigen::Vector2d::Zero());
  const std::size_t n = points_.size();
  Eigen::Vector2d cur = points_.front();
  double s = 0.0;
  auto line_to = [&](const Eigen::Vector2d& b) {
    const double len = (b - cur).norm();
    if (len > 1e-9) pieces_.push_back({s, len, cur, (b - cur) / len, 0.0, 1.0});
    s += len;
    cur = b;
  };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d& p = points_[i];
    const double len_in = (p - points_[i - 1]).norm(), len_out = (points_[i + 1] - p).norm();
    const Eigen::Vector2d d_in = (p - points_[i - 1]) / len_in, d_out = (points_[i + 1] - p) / len_out;
    const double theta = std::acos(std::clamp(d_in.dot(d_out), -1.0, 1.0));
    if (theta < 1e-4) continue;  // collinear: no corner
    Corner c;
    c.vertex = p;
    c.out_dir = d_out;
    c.deflection = theta;
    const bool look_first = lim.look_first_rad > 0.0 && theta > lim.look_first_rad;
    if ((!look_first || seen) && lim.corner_cut_m > 0.0) {
      // An arc of radius r passes r (1/cos(theta/2) - 1) inside the vertex and touches the legs r tan(theta/2) from it.
      const double half = 0.5 * theta, tan_half = std::tan(half);
      const double lend = std::min(i == 1 ? len_in : 0.5 * len_in, 0.5 * len_out);
      const double r_cut = lim.corner_cut_m / (1.0 / std::cos(half) - 1.0);
      c.radius = std::min(r_cut, lend / tan_half);
      const double sign = d_in.x() * d_out.y() - d_in.y() * d_out.x() > 0.0 ? 1.0 : -1.0;
      // Whether every point of the arc of radius r (every 0.1 m) passes `ok`.
      auto arc_all = [&](double r, const FreeFn& ok) {
        const Eigen::Vector2d a = p - d_in * (r * tan_half), centre = a + perp(d_in) * sign * r;
        const int n = std::max(2, static_cast<int>(std::ceil(r * theta / 0.1)));
        for (int k = 0; k <= n; ++k)
          if (!ok(centre + rotate(a - centre, sign * theta * k / n))) return false;
        return true;
      };
      // The arc stays where the map is free: a smaller one (slower) where the corner hugs a blocked zone.
      while (c.radius > 0.05 && free && !arc_all(c.radius, free)) c.radius *= 0.5;
      if (c.radius <= 0.05) c.radius = 0.0;
      if (look_first && c.radius > 0.0) {
        // Seen: the arc, and the leg after it as far as the drone could need to stop from the arc's speed.
        bool ok = arc_all(c.radius, seen);
        const double t0 = c.radius * tan_half;
        const double t1 = std::min(len_out, t0 + stopping_distance(corner_speed(c.radius, lim), lim) + 1.0);
        for (double u = t0; u <= t1 + 1e-9 && ok; u += 0.1) ok = seen(p + d_out * std::min(u, t1));
        if (!ok) c.radius = 0.0;
      }
    }
    c.stop = look_first && c.radius <= 0.0;
    if (c.radius > 0.0) {
      const double half = 0.5 * theta, tan_half = std::tan(half);
      const double sign = d_in.x() * d_out.y() - d_in.y() * d_out.x() > 0.0 ? 1.0 : -1.0;
      const double tlen = c.radius * tan_half;
      const Eigen::Vector2d a = p - d_in * tlen;
      line_to(a);
      const Eigen::Vector2d centre = a + perp(d_in) * sign * c.radius;
      c.s_in = s;
      pieces_.push_back({s, c.radius * theta, centre, (a - centre) / c.radius, c.radius, sign});
      s += c.radius * theta;
      c.s_out = s;
      cur = p + d_out * tlen;
      c.speed = corner_speed(c.radius, lim);
    } else {
      line_to(p);
      c.s_in = c.s_out = s;
      c.speed = 0.0;
    }
    corners_.push_back(c);
  }
  line_to(points_.back());
  length_ = s;
  spread_turns(lim);
}

void RoundedPath::spread_turns(const SpeedLimits& lim) {
  for (std::size_t i = 0; i < corners_.size(); ++i) {
    Corner& c = corners_[i];
    c.s_turn_in = c.s_in;
    c.s_turn_out = c.s_out;
    const double r = c.radius, phi = c.deflection, slack = lim.heading_slack_rad;
    if (r <= 0.0 || slack <= 0.0 || lim.yaw_rate <= 0.0) continue;
    const double v_other = std::min({lim.cruise, std::sqrt(lim.lateral_share * lim.accel * r),
                                     std::cbrt(lim.lateral_share * lim.jerk * r * r)});
    if (lim.yaw_rate * r >= v_other) continue;
    // The heading turns phi linearly over the arc and e before and after it: yaw rate v phi / (r phi + 2 e),
    // at most phi e / (r phi + 2 e) off the tangent (at the arc's ends), which slack bounds. Each straight lends
    // half of itself to each corner beside it (the first and the last all of it: the drone is at the start).
    const double by_slack = phi > 2.0 * slack ? slack * r * phi / (phi - 2.0 * slack) : 1e9;
    // (kTurnRateShare: the profile meets a speed it brakes for within a few tenths of a per cent, at the
    // turn's start; the heading's rate stays below yaw_rate there too.)
    const double needed = (v_other / (kTurnRateShare * lim.yaw_rate) - r) * 0.5 * phi;
    const double before = i == 0 ? c.s_in : 0.5 * (c.s_in - corners_[i - 1].s_out);
    const double after = i + 1 == corners_.size() ? length_ - c.s_out : 0.5 * (corners_[i + 1].s_in - c.s_out);
    const double e = std::max(0.0, std::min({needed, by_slack, before, after}));
    c.speed = std::min(v_other, kTurnRateShare * lim.yaw_rate * (r + 2.0 * e / phi));
    c.s_turn_in = c.s_in - e;
    c.s_turn_out = c.s_out + e;
    const Eigen::Vector2d t0 = at(c.s_turn_in).tangent;
    const double sign = t0.x() * c.out_dir.y() - t0.y() * c.out_dir.x() > 0.0 ? 1.0 : -1.0;
    turns_.push_back({c.s_turn_in, c.s_turn_out, std::atan2(t0.y(), t0.x()), sign * phi});
  }
}

double RoundedPath::heading(double s) const {
  for (const Turn& t : turns_)
    if (s > t.s0 && s < t.s1) return std::remainder(t.yaw0 + t.dyaw * (s - t.s0) / (t.s1 - t.s0), 2.0 * M_PI);
  const Eigen::Vector2d d = at(s).tangent;
  return std::atan2(d.y(), d.x());
}

RoundedPath::Pose RoundedPath::at(double s) const {
  Pose out;
  out.position = points_.back();
  if (pieces_.empty()) return out;
  s = std::clamp(s, 0.0, length_);
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s, [](double v, const Piece& p) { return v < p.s0; });
  const Piece& p = *(it == pieces_.begin() ? it : it - 1);
  const double u = std::clamp(s - p.s0, 0.0, p.len);
  if (p.radius <= 0.0) {
    out.position = p.a + p.dir * u;
    out.tangent = p.dir;
    return out;
  }
  const Eigen::Vector2d radial = rotate(p.dir, p.sign * u / p.radius);
  out.position = p.a + radial * p.radius;
  out.tangent = perp(radial) * p.sign;
  out.curvature = 1.0 / p.radius;
  return out;
}

SpeedProfile::SpeedProfile(RoundedPath path, const SpeedLimits& lim, double v0, double a0)
    : path_(std::move(path)), lim_(lim) {
  smooth_.set_limits(lim_.jerk_t(), lim_.accel_t(), lim_.cruise);
  smooth_.reset(a0, std::max(v0, 0.0), 0.0);
  smooth_.update_durations(command(0.0));
}

double SpeedProfile::command(double dt) const {
  // Each constraint ahead (an arc's speed from where it begins, a stop, the end) holds from the latest
  // moment: when the jerk-limited plan from the current state down to its speed would need the distance
  // left (less what the next period travels). So the profile brakes exactly as late as the limits allow,
  // and reaches the speed at the arc (or rest at the stop) instead of creeping in on a braking curve.
  const double s_now = s(), v_now = speed();
  const double margin = 1.2 * v_now * dt + 0.01;
  auto needed = [&](double d, double c) {
    if (c < lim_.cruise) c *= 0.999;  // the plan is followed in steps: keep the rounding below the bound
    if (d <= 0.0) return c;
    // Below c and staying below it when the acceleration is taken back: nothing to brake for yet.
    const double a_now = accel();
    if (v_now + (a_now > 0.0 ? a_now * a_now / (2.0 * lim_.jerk_t()) : 0.0) <= c) return lim_.cruise;
    sim::VelocitySmoothing probe = smooth_;
    probe.update_durations(c);
    probe.update_traj(probe.total_time());
    return probe.state().x - s_now + margin >= d ? c : lim_.cruise;
  };
  double v = std::min(lim_.cruise, needed(path_.length() - s_now, 0.0));
  const auto& corners = path_.corners();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Corner& c = corners[i];
    if (s_now > c.s_turn_out || (c.speed <= 0.0 && static_cast<int>(i) < stops_made_)) continue;
    v = std::min(v, needed(c.s_turn_in - s_now, c.speed));
    if (c.speed <= 0.0) break;  // nothing beyond a stop matters before it is made
  }
  return v;
}

bool SpeedProfile::corners_reachable() const {
  const double s_now = s();
  const auto& corners = path_.corners();
  for (std::size_t i = static_cast<std::size_t>(stops_made_); i < corners.size(); ++i) {
    const Corner& c = corners[i];
    if (s_now > c.s_turn_in) continue;  // on the arc (or its heading's turn) already, or past it
    if (speed() > c.speed) {
      sim::VelocitySmoothing probe = smooth_;
      probe.update_durations(c.speed);
      probe.update_traj(probe.total_time());
      if (probe.state().x > c.s_turn_in + 1e-6) return false;
    }
    if (c.speed <= 0.0) break;  // nothing beyond a stop matters before it is made
  }
  return true;
}

void SpeedProfile::step(double dt, double time_stretch) {
  smooth_.update_traj(dt, std::clamp(time_stretch, 0.0, 1.0));
  const auto& corners = path_.corners();
  while (stops_made_ < static_cast<int>(corners.size())) {
    const Corner& c = corners[stops_made_];
    const bool made = s() > c.s_out || (c.speed <= 0.0 && s() >= c.s_in - kStopDone && speed() < kStopDone);
    if (!made) break;
    ++stops_made_;
  }
  smooth_.update_durations(command(dt));
}

}  // namespace detour
