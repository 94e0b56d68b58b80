// The speed profile keeps the PX4-like limits: tangential acceleration and jerk within what the arcs leave,
// centripetal acceleration, its jerk and the yaw rate within the arcs' share, the speed at each corner
// within that corner's bound, stops where the camera must look first, cruise on long straights.
#include "planner/master/speed_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace detour {
namespace {

constexpr double kDt = 0.01;

SpeedLimits limits(double cruise) {
  SpeedLimits lim;
  lim.cruise = cruise;
  lim.look_first_rad = 35.0 * std::numbers::pi / 180.0;
  return lim;
}

// A detour-like way: 20° and 30° bends (rounded), a 60° one (a stop), a 10° one, then a long leg.
std::vector<Eigen::Vector2d> zigzag() {
  std::vector<Eigen::Vector2d> p{{0, 0}};
  double heading = 0.0;
  const double turns_deg[] = {20, -30, 60, -10, 0};
  const double legs[] = {15, 8, 10, 12, 40};
  for (int i = 0; i < 5; ++i) {
    p.push_back(p.back() + legs[i] * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
    heading += turns_deg[i] * std::numbers::pi / 180.0;
  }
  return p;
}

struct Flight {
  double max_accel_t = 0, max_jerk_t = 0, max_accel_n = 0, max_jerk_n = 0, max_yaw_rate = 0, max_speed = 0;
  double max_heading_rate = 0;  // of RoundedPath::heading, by finite differences
  double max_heading_off = 0;   // |heading - tangent direction|
  double time = 0;
  std::vector<double> corner_speed_max;  // per corner: the highest speed between s_in and s_out
};

Flight fly(SpeedProfile& prof) {
  Flight f;
  const auto& corners = prof.path().corners();
  f.corner_speed_max.assign(corners.size(), 0.0);
  double prev_a = prof.accel();
  double prev_h = prof.path().heading(prof.s());
  for (int k = 0; k < 200000 && !prof.finished(); ++k) {
    prof.step(kDt);
    const double h = prof.path().heading(prof.s());
    const Eigen::Vector2d tan = prof.pose().tangent;
    f.max_heading_rate = std::max(f.max_heading_rate, std::abs(std::remainder(h - prev_h, 2 * std::numbers::pi)) / kDt);
    f.max_heading_off = std::max(f.max_heading_off, std::abs(std::remainder(h - std::atan2(tan.y(), tan.x()), 2 * std::numbers::pi)));
    prev_h = h;
    f.time += kDt;
    const double v = prof.speed(), a = prof.accel();
    const double kappa = prof.pose().curvature;
    f.max_speed = std::max(f.max_speed, v);
    f.max_accel_t = std::max(f.max_accel_t, std::abs(a));
    f.max_jerk_t = std::max(f.max_jerk_t, std::abs(a - prev_a) / kDt);  // finite differences, not the plan's word
    f.max_accel_n = std::max(f.max_accel_n, v * v * kappa);
    f.max_jerk_n = std::max(f.max_jerk_n, v * v * v * kappa * kappa);
    f.max_yaw_rate = std::max(f.max_yaw_rate, v * kappa);
    prev_a = a;
    for (std::size_t i = 0; i < corners.size(); ++i)
      if (prof.s() >= corners[i].s_in - 1e-9 && prof.s() <= corners[i].s_out + 1e-9)
        f.corner_speed_max[i] = std::max(f.corner_speed_max[i], v);
  }
  return f;
}

TEST(SpeedProfile, CornersAreRoundedWithinTheCutOrStops) {
  const SpeedLimits lim = limits(4.0);
  const RoundedPath path(zigzag(), lim);
  ASSERT_EQ(path.corners().size(), 4u);
  EXPECT_FALSE(path.corners()[0].stop);
  EXPECT_FALSE(path.corners()[1].stop);
  EXPECT_TRUE(path.corners()[2].stop);  // 60° > 35°: the camera looks first
  EXPECT_FALSE(path.corners()[3].stop);
  for (const Corner& c : path.corners()) {
    if (c.stop) {
      EXPECT_EQ(c.radius, 0.0);
      EXPECT_EQ(c.speed, 0.0);
      continue;
    }
    // The arc's middle is at most corner_cut_m inside the vertex.
    const Eigen::Vector2d mid = path.at(0.5 * (c.s_in + c.s_out)).position;
    EXPECT_LE((mid - c.vertex).norm(), lim.corner_cut_m + 1e-9);
    EXPECT_GT(c.radius, 0.0);
    EXPECT_NEAR(c.speed, corner_speed(c.radius, lim), 1e-12);
  }
  // The path is continuous and its tangent too (a tangent arc per corner), but at the stop.
  const double s_stop = path.corners()[2].s_in;
  for (double s = 0.0; s + 0.01 < path.length(); s += 0.01) {
    const auto a = path.at(s), b = path.at(s + 0.01);
    if (s <= s_stop && s + 0.01 >= s_stop) continue;
    EXPECT_NEAR((b.position - a.position).norm(), 0.01, 1e-6) << "at s = " << s;
    if (a.curvature > 0 || b.curvature > 0) continue;
    EXPECT_GT(a.tangent.dot(b.tangent), std::cos(0.01)) << "at s = " << s;
  }
}

TEST(SpeedProfile, RespectsAccelerationJerkAndCornerBounds) {
  for (double cruise : {4.0, 8.0}) {
    const SpeedLimits lim = limits(cruise);
    SpeedProfile prof(RoundedPath(zigzag(), lim), lim);
    const Flight f = fly(prof);
    ASSERT_TRUE(prof.finished()) << "cruise " << cruise;
    EXPECT_LE(f.max_speed, cruise + 1e-6);
    EXPECT_NEAR(f.max_speed, cruise, 1e-3) << "the 40 m leg reaches cruise";
    EXPECT_LE(f.max_accel_t, lim.accel_t() + 1e-6);
    EXPECT_LE(f.max_jerk_t, lim.jerk_t() + 1e-6);
    // The arcs: centripetal acceleration and its jerk within their share, the heading within the yaw rate.
    EXPECT_LE(f.max_accel_n, lim.lateral_share * lim.accel + 1e-6);
    EXPECT_LE(f.max_jerk_n, lim.lateral_share * lim.jerk + 1e-6);
    EXPECT_LE(f.max_yaw_rate, lim.yaw_rate + 1e-6);
    EXPECT_LE(f.max_heading_off, 1e-9) << "no slack: the heading is the tangent's";
    // So the vector sums stay within MPC_ACC_HOR and MPC_JERK_AUTO.
    EXPECT_LE(std::hypot(f.max_accel_t, f.max_accel_n), lim.accel + 1e-6);
    const auto& corners = prof.path().corners();
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const Corner& c = corners[i];
      // At a stop the profile is (nearly) at rest; on an arc never above the arc's bound.
      EXPECT_LE(f.corner_speed_max[i], c.stop ? 0.05 : c.speed + 1e-6) << "corner " << i << " cruise " << cruise;
      if (!c.stop) EXPECT_GT(f.corner_speed_max[i], 0.5 * c.speed) << "it slows only as much as needed";
    }
  }
}

TEST(SpeedProfile, GentleCornersKeepCruise) {
  // A 10° bend with long legs: the arc's bound is above 4 m/s, so the profile never slows.
  const SpeedLimits lim = limits(4.0);
  const std::vector<Eigen::Vector2d> pts{{0, 0}, {30, 0}, {30 + 30 * std::cos(0.1745), 30 * std::sin(0.1745)},
                                         {200, 30 * std::sin(0.1745)}};
  SpeedProfile prof(RoundedPath(pts, lim), lim);
  ASSERT_GE(prof.path().corners().front().speed, 4.0);
  double min_after_cruise = 1e9;
  bool cruising = false;
  while (!prof.finished() && prof.s() < 150.0) {
    prof.step(kDt);
    if (prof.speed() >= 4.0 - 1e-6) cruising = true;
    if (cruising) min_after_cruise = std::min(min_after_cruise, prof.speed());
  }
  EXPECT_TRUE(cruising);
  EXPECT_GE(min_after_cruise, 4.0 - 1e-6);
}

// A stop (a 47 deg bend for the forward camera) 3.3 m ahead cannot be braked for at 5.8 m/s, but can at 1 m/s
// or from 12 m away; the way's end is no constraint.
TEST(SpeedProfile, CornersReachableFromTheCurrentSpeed) {
  const SpeedLimits lim = limits(6.0);
  auto way = [](double before) {
    return std::vector<Eigen::Vector2d>{{0, 0}, {before, 0}, {before + 3.4, -3.6}, {before + 12, -3.6}};
  };
  const RoundedPath near(way(3.3), lim), far(way(12.0), lim);
  ASSERT_TRUE(near.corners().front().stop);
  EXPECT_FALSE(SpeedProfile(near, lim, 5.8).corners_reachable());
  EXPECT_TRUE(SpeedProfile(near, lim, 1.0).corners_reachable());
  EXPECT_TRUE(SpeedProfile(far, lim, 5.8).corners_reachable());
  EXPECT_TRUE(SpeedProfile(RoundedPath({{0, 0}, {2, 0}}, lim), lim, 5.8).corners_reachable());
}

// A corner too sharp for the camera is a stop only where the camera has not looked along its way on: seen
// (the arc, and the leg after it up to the stopping distance from the arc's speed) it is rounded like a gentle
// one, and the profile keeps the same bounds through it; one unseen point on that stretch keeps the stop.
TEST(SpeedProfile, ASharpCornerWhoseWayOnWasSeenIsRounded) {
  const SpeedLimits lim = limits(4.0);
  const std::vector<Eigen::Vector2d> pts{{0, 0}, {10, 0}, {10 + 10 * std::cos(1.0), 10 * std::sin(1.0)},
                                         {40, 10 * std::sin(1.0)}};  // a 57 deg bend, then 33 deg back
  const RoundedPath unseen(pts, lim);
  ASSERT_TRUE(unseen.corners().front().stop);
  const RoundedPath seen(pts, lim, {}, [](const Eigen::Vector2d&) { return true; });
  const Corner& c = seen.corners().front();
  EXPECT_FALSE(c.stop);
  EXPECT_GT(c.radius, 0.0);
  EXPECT_NEAR(c.speed, corner_speed(c.radius, lim), 1e-12);
  EXPECT_LE((seen.at(0.5 * (c.s_in + c.s_out)).position - c.vertex).norm(), lim.corner_cut_m + 1e-9);
  // Seen only up to 1 m past the arc's end on the next leg: less than the stopping distance from its speed.
  const Eigen::Vector2d d_out = (pts[2] - pts[1]).normalized();
  const double reach = c.radius * std::tan(0.5 * c.deflection) + 1.0;
  const RoundedPath partly(pts, lim, {}, [&](const Eigen::Vector2d& p) {
    return (p - pts[1]).dot(d_out) <= reach || p.x() < pts[1].x();
  });
  EXPECT_TRUE(partly.corners().front().stop);
  // Flown: within the arc's bound, above half of it, and the tangential limits kept.
  SpeedProfile prof(seen, lim);
  const Flight f = fly(prof);
  ASSERT_TRUE(prof.finished());
  EXPECT_LE(f.corner_speed_max[0], c.speed + 1e-6);
  EXPECT_GT(f.corner_speed_max[0], 0.5 * c.speed);
  EXPECT_LE(f.max_accel_t, lim.accel_t() + 1e-6);
  EXPECT_LE(f.max_jerk_t, lim.jerk_t() + 1e-6);
  EXPECT_LE(f.max_accel_n, lim.lateral_share * lim.accel + 1e-6);
  EXPECT_LE(f.max_yaw_rate, lim.yaw_rate + 1e-6);
  EXPECT_GT(stopping_distance(c.speed, lim), 1.0);
}

// With heading slack the heading turns for a sharp arc over the straights beside it too (leading the way before
// the arc, lagging after it, never more than the slack off it), so the yaw rate bounds the arc less: the same arc
// is flown faster, the heading's rate still within yaw_rate and the arc's other bounds kept. Without slack the
// arc's speed is the yaw rate's (world 1's 70-80 degree arcs round the pillars' zones: 1.3-1.7 m/s).
TEST(SpeedProfile, HeadingSlackSpreadsAnArcsTurnAndLetsItBeFlownFaster) {
  SpeedLimits plain = limits(4.0);
  SpeedLimits lim = plain;
  lim.heading_slack_rad = 0.8 * plain.look_first_rad;
  const double bend = 80.0 * std::numbers::pi / 180.0;
  const std::vector<Eigen::Vector2d> pts{{0, 0}, {10, 0}, {10 + 10 * std::cos(bend), 10 * std::sin(bend)},
                                         {10 + 40 * std::cos(bend), 40 * std::sin(bend)}};
  auto all_seen = [](const Eigen::Vector2d&) { return true; };
  const RoundedPath narrow(pts, plain, {}, all_seen), wide(pts, lim, {}, all_seen);
  const Corner &c0 = narrow.corners().front(), &c = wide.corners().front();
  ASSERT_FALSE(c.stop);
  EXPECT_EQ(c.radius, c0.radius) << "the same arc";
  EXPECT_NEAR(c0.speed, plain.yaw_rate * c0.radius, 1e-12) << "without slack the yaw rate bounds it";
  EXPECT_DOUBLE_EQ(c0.s_turn_in, c0.s_in);
  EXPECT_GT(c.speed, 1.3 * c0.speed);
  EXPECT_LE(c.speed, corner_speed(c.radius, SpeedLimits{lim.cruise, lim.accel, lim.jerk, 1e9}) + 1e-12);
  EXPECT_LT(c.s_turn_in, c.s_in);
  EXPECT_GT(c.s_turn_out, c.s_out);
  // The heading: the way's direction outside the turn, continuous, within the slack of the tangent.
  EXPECT_NEAR(wide.heading(c.s_turn_in - 0.1), 0.0, 1e-9);
  EXPECT_NEAR(wide.heading(c.s_turn_out + 0.1), bend, 1e-9);
  for (double s = 0.0; s + 0.01 < wide.length(); s += 0.01) {
    const Eigen::Vector2d t = wide.at(s).tangent;
    EXPECT_LE(std::abs(std::remainder(wide.heading(s) - std::atan2(t.y(), t.x()), 2 * std::numbers::pi)),
              lim.heading_slack_rad + 1e-9) << "at s = " << s;
    EXPECT_LT(std::abs(wide.heading(s + 0.01) - wide.heading(s)), 0.02) << "at s = " << s;
  }
  SpeedProfile slow(narrow, plain), fast(wide, lim);
  const Flight fs = fly(slow), ff = fly(fast);
  ASSERT_TRUE(slow.finished() && fast.finished());
  EXPECT_LT(ff.time, fs.time - 0.2);
  EXPECT_LE(ff.max_heading_rate, lim.yaw_rate + 1e-6);
  EXPECT_LE(ff.max_heading_off, lim.heading_slack_rad + 1e-9);
  EXPECT_LE(ff.corner_speed_max[0], c.speed + 1e-6);
  EXPECT_GT(ff.corner_speed_max[0], 0.9 * c.speed);
  EXPECT_LE(ff.max_accel_n, lim.lateral_share * lim.accel + 1e-6);
  EXPECT_LE(ff.max_jerk_n, lim.lateral_share * lim.jerk + 1e-6);
  EXPECT_LE(ff.max_accel_t, lim.accel_t() + 1e-6);
  EXPECT_LE(ff.max_jerk_t, lim.jerk_t() + 1e-6);
}

TEST(SpeedProfile, TimeStretchWaitsAndAStartAtSpeedContinues) {
  const SpeedLimits lim = limits(4.0);
  SpeedProfile prof(RoundedPath({{0, 0}, {100, 0}}, lim), lim, 3.0, 0.0);
  EXPECT_NEAR(prof.speed(), 3.0, 1e-12);
  prof.step(0.5, 0.0);  // a lagging vehicle: the clock stands
  EXPECT_NEAR(prof.s(), 0.0, 1e-12);
  prof.step(0.5);
  EXPECT_GT(prof.s(), 1.5);
  EXPECT_GT(prof.speed(), 3.0);
}

}  // namespace
}  // namespace detour
