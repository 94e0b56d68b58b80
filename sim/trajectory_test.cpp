// Tests of the PX4-like setpoint smoothing: jerk/acceleration/speed limits, straight lines,
// stopping distance, continuity when the setpoint changes, yaw-rate and vertical limits.
#include "sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace detour::sim {
namespace {

constexpr double kDt = 0.004;

// Runs the generator alone (the vehicle exactly on the trajectory) and records its extremes.
struct Extremes {
  double max_speed_xy = 0.0, max_acc_xy = 0.0, max_jerk = 0.0;
  double max_vz_up = 0.0, max_vz_down = 0.0, max_az_up = 0.0, max_az_down = 0.0;
  double max_dv = 0.0, max_da = 0.0;  // largest change per step
  TrajectorySample last;
};

Extremes run(TrajectoryGenerator& g, double seconds) {
  Extremes r;
  TrajectorySample prev = g.sample();
  for (double t = 0; t < seconds; t += kDt) {
    const TrajectorySample s = g.update(kDt, g.sample().position);
    r.max_speed_xy = std::max(r.max_speed_xy, s.velocity.head<2>().norm());
    r.max_acc_xy = std::max(r.max_acc_xy, s.acceleration.head<2>().norm());
    r.max_jerk = std::max(r.max_jerk, s.jerk.cwiseAbs().maxCoeff());
    r.max_vz_up = std::max(r.max_vz_up, s.velocity.z());
    r.max_vz_down = std::max(r.max_vz_down, -s.velocity.z());
    r.max_az_up = std::max(r.max_az_up, s.acceleration.z());
    r.max_az_down = std::max(r.max_az_down, -s.acceleration.z());
    r.max_dv = std::max(r.max_dv, (s.velocity - prev.velocity).norm());
    r.max_da = std::max(r.max_da, (s.acceleration - prev.acceleration).norm());
    prev = s;
  }
  r.last = prev;
  return r;
}

TEST(MaxSpeedFromDistance, MatchesPx4Formula) {
  // PX4: b = 4 a^2 / j, v = (-b + sqrt(b^2 + 8 a d + 4 vf^2)) / 2.
  EXPECT_DOUBLE_EQ(max_speed_from_distance(4, 5, 0, 0), 0.0);
  EXPECT_NEAR(max_speed_from_distance(4, 5, 10, 0), 0.5 * (-25 + std::sqrt(625 + 400)), 1e-12);
  EXPECT_DOUBLE_EQ(max_speed_from_distance(4, 5, 0, 2.5), 2.5);  // never below the final speed
  EXPECT_LT(max_speed_from_distance(4, 5, 5, 0), max_speed_from_distance(4, 5, 6, 0));
}

TEST(VelocitySmoothing, BrakesFrom6MsInTheTriangularProfile) {
  // From 6 m/s with jerk 4, the acceleration peaks at sqrt(6 * 4) = 4.9 < 5: a triangle of
  // 2 sqrt(6 / 4) = 2.449 s covering 6 * 2.449 / 2 = 7.35 m.
  VelocitySmoothing v;
  v.set_limits(4, 5, 12);
  v.reset(0, 6, 0);
  v.update_durations(0);
  EXPECT_NEAR(v.total_time(), 2.0 * std::sqrt(1.5), 1e-9);
  double min_a = 0;
  for (double t = 0; t < 3.0; t += kDt) {
    v.update_traj(kDt);
    min_a = std::min(min_a, v.state().a);
  }
  EXPECT_NEAR(v.state().x, 6.0 * std::sqrt(1.5), 1e-6);
  EXPECT_NEAR(v.state().v, 0.0, 1e-9);
  EXPECT_NEAR(min_a, -std::sqrt(24.0), 0.02);
}

TEST(VelocitySmoothing, SaturatesAcceleration) {
  VelocitySmoothing v;
  v.set_limits(4, 5, 12);
  v.reset(0, 0, 0);
  v.update_durations(10);
  // Jerk 1.25 s up to 5 m/s^2, then constant, then 1.25 s down: 10 = 5 T2 + 2 * 3.125.
  EXPECT_NEAR(v.total_time(), 2.5 + (10 - 6.25) / 5, 1e-9);
  double max_a = 0;
  for (double t = 0; t < 4.0; t += kDt) {
    v.update_traj(kDt);
    max_a = std::max(max_a, v.state().a);
  }
  EXPECT_NEAR(max_a, 5.0, 1e-9);
  EXPECT_NEAR(v.state().v, 10.0, 1e-9);
}

TEST(VelocitySmoothing, SpeedSetpointIsClampedToMaxVel) {
  VelocitySmoothing v;
  v.set_limits(4, 5, 3);
  v.reset(0, 0, 0);
  v.update_durations(10);
  for (double t = 0; t < 5.0; t += kDt) v.update_traj(kDt);
  EXPECT_NEAR(v.state().v, 3.0, 1e-9);
}

TEST(VelocitySmoothing, TimeSynchronisationKeepsTheVelocityRatio) {
  VelocitySmoothing ax[2];
  for (auto& a : ax) {
    a.set_limits(4, 5, 12);
    a.reset(0, 0, 0);
  }
  ax[0].update_durations(4);
  ax[1].update_durations(1);
  VelocitySmoothing::time_synchronization(ax, 2);
  EXPECT_NEAR(ax[0].total_time(), ax[1].total_time(), 1e-9);
  // Same profile shape on both axes (jerk scaled by the velocity ratio): a straight line.
  for (double t = 0; t < ax[0].total_time() + 0.5; t += kDt) {
    ax[0].update_traj(kDt);
    ax[1].update_traj(kDt);
    EXPECT_NEAR(ax[1].state().v * 4.0, ax[0].state().v, 1e-9);
    EXPECT_NEAR(ax[1].state().x * 4.0, ax[0].state().x, 1e-9);
  }
  EXPECT_NEAR(ax[1].state().v, 1.0, 1e-9);
}

TEST(VelocitySmoothing, TimeSynchronisationFallsBackToFullJerk) {
  // The short axis must first cancel a large acceleration: a scaled-down jerk cannot do that
  // in time, so it keeps the full jerk (PX4's behaviour) and still ends on its setpoint.
  VelocitySmoothing ax[2];
  for (auto& a : ax) a.set_limits(4, 5, 12);
  ax[0].reset(0, 0, 0);
  ax[1].reset(-4, 0, 0);
  ax[0].update_durations(6);
  ax[1].update_durations(0.1);
  VelocitySmoothing::time_synchronization(ax, 2);
  for (double t = 0; t < ax[0].total_time() + 0.5; t += kDt) ax[1].update_traj(kDt);
  EXPECT_NEAR(ax[1].state().v, 0.1, 0.05);
  EXPECT_NEAR(ax[1].state().a, 0.0, 1e-9);
}

TEST(TrajectoryGenerator, MovesOnAStraightLineWithinLimits) {
  TrajectoryLimits lim;  // jerk 4, acc 5, cruise 4
  TrajectoryGenerator g(lim);
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  const Eigen::Vector3d target(40, 20, 0);
  g.set_setpoint(position_setpoint(target));
  const Eigen::Vector3d u = target.normalized();
  double cross = 0;
  for (double t = 0; t < 40.0; t += kDt) {
    const auto s = g.update(kDt, g.sample().position);
    cross = std::max(cross, (s.position - s.position.dot(u) * u).norm());
  }
  EXPECT_LT(cross, 0.01);
  EXPECT_LT((g.sample().position - target).norm(), 0.05);

  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  g.set_setpoint(position_setpoint(target));
  const Extremes r = run(g, 40.0);
  EXPECT_NEAR(r.max_speed_xy, lim.cruise, 0.01);
  EXPECT_LE(r.max_acc_xy, lim.acc_hor * std::sqrt(2.0) + 1e-6);  // per-axis limit
  EXPECT_LE(r.max_jerk, lim.jerk + 1e-9);
}

TEST(TrajectoryGenerator, StopHereFrom6MsTakesAboutTheTriangularDistance) {
  TrajectoryLimits lim;
  lim.cruise = 6.0;
  TrajectoryGenerator g(lim);
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 0, 0), Eigen::Vector3d::Zero(), 0.0);
  g.set_setpoint(position_setpoint({1000, 0, 0}));
  g.update(kDt, g.sample().position);
  const Eigen::Vector3d stop_at = g.sample().position;
  g.set_setpoint(position_setpoint(stop_at));
  double furthest = 0;
  Extremes r;
  TrajectorySample prev = g.sample();
  for (double t = 0; t < 20.0; t += kDt) {
    const auto s = g.update(kDt, g.sample().position);
    furthest = std::max(furthest, s.position.x() - stop_at.x());
    r.max_da = std::max(r.max_da, (s.acceleration - prev.acceleration).norm());
    r.max_dv = std::max(r.max_dv, (s.velocity - prev.velocity).norm());
    prev = s;
  }
  // At most the 7.35 m triangle; the pull back toward the stop point shortens it a little.
  EXPECT_GT(furthest, 6.6);
  EXPECT_LT(furthest, 7.36);
  EXPECT_LT(r.max_da, lim.jerk * kDt * 1.01);  // no jump in acceleration
  EXPECT_LT(r.max_dv, lim.acc_hor * kDt * 1.01);
  EXPECT_LT((g.sample().position - stop_at).norm(), 0.2);  // then returns to the stop point
}

TEST(TrajectoryGenerator, NewSetpointMidFlightIsContinuous) {
  TrajectoryGenerator g;
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  g.set_setpoint(position_setpoint({30, 0, 0}));
  run(g, 4.0);
  const Eigen::Vector3d v_before = g.sample().velocity;
  const Eigen::Vector3d a_before = g.sample().acceleration;
  g.set_setpoint(position_setpoint({10, 30, 0}));  // sharp turn
  const TrajectorySample s = g.update(kDt, g.sample().position);
  EXPECT_LT((s.velocity - v_before).norm(), 5.0 * kDt * 1.5);
  EXPECT_LT((s.acceleration - a_before).norm(), 4.0 * kDt * 2.0);
  const Extremes r = run(g, 30.0);
  EXPECT_LT(r.max_da, 4.0 * kDt * std::sqrt(3.0) + 1e-9);
  EXPECT_LT((r.last.position - Eigen::Vector3d(10, 30, 0)).norm(), 0.1);
}

TEST(TrajectoryGenerator, PerSetpointMaxSpeedAndFeedForward) {
  TrajectoryGenerator g;
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  SetpointCmd c = position_setpoint({100, 0, 0});
  c.max_speed = 2.0;
  g.set_setpoint(c);
  EXPECT_NEAR(run(g, 15.0).max_speed_xy, 2.0, 1e-3);

  c.max_speed = 0.0;  // back to MPC_XY_CRUISE
  g.set_setpoint(c);
  EXPECT_NEAR(run(g, 10.0).max_speed_xy, TrajectoryLimits{}.cruise, 1e-3);

  // A target moving at 1 m/s along y (the master streams it): the trajectory moves with it.
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  c = position_setpoint({0, 0, 0});
  c.has_velocity = true;
  c.velocity = {0, 1, 0};
  for (double t = 0; t < 10.0; t += kDt) {
    c.position += c.velocity * kDt;
    g.set_setpoint(c);
    g.update(kDt, g.sample().position);
  }
  EXPECT_NEAR(g.sample().velocity.y(), 1.0, 0.01);
  EXPECT_LT((g.sample().position - c.position).norm(), 0.1);
}

TEST(TrajectoryGenerator, VerticalLimits) {
  TrajectoryLimits lim;
  TrajectoryGenerator g(lim);
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  g.set_setpoint(position_setpoint({0, 0, 30}));
  Extremes up = run(g, 20.0);
  EXPECT_NEAR(up.max_vz_up, lim.vel_up, 1e-3);
  EXPECT_LE(up.max_az_up, lim.acc_up + 1e-9);
  g.set_setpoint(position_setpoint({0, 0, 0}));
  Extremes down = run(g, 40.0);
  EXPECT_NEAR(down.max_vz_down, lim.vel_down, 1e-3);
  EXPECT_LE(down.max_az_down, lim.acc_up + 1e-9);  // the deceleration of the climb is a down acc
  EXPECT_NEAR(down.last.position.z(), 0.0, 0.05);
}

TEST(TrajectoryGenerator, YawRateIsLimitedAndTakesTheShortWay) {
  TrajectoryLimits lim;
  lim.yaw_rate = 45.0 * std::numbers::pi / 180.0;
  TrajectoryGenerator g(lim);
  const double start = 170.0 * std::numbers::pi / 180.0;
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), start);
  g.set_setpoint(position_setpoint(Eigen::Vector3d::Zero(), -170.0 * std::numbers::pi / 180.0));
  // 20 degrees through +-180 at 45 deg/s: 0.44 s.
  for (double t = 0; t < 0.3; t += kDt) g.update(kDt, Eigen::Vector3d::Zero());
  const double yaw_deg = g.sample().yaw * 180.0 / std::numbers::pi;
  EXPECT_GT(std::abs(yaw_deg), 170.0);  // moved across the +-180 seam, not back through 0
  for (double t = 0; t < 0.3; t += kDt) g.update(kDt, Eigen::Vector3d::Zero());
  EXPECT_NEAR(g.sample().yaw, -170.0 * std::numbers::pi / 180.0, 1e-9);
}

TEST(TrajectoryGenerator, WaitsForAVehicleThatLagsBehind) {
  TrajectoryLimits lim;
  TrajectoryGenerator g(lim);
  g.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  g.set_setpoint(position_setpoint({100, 0, 0}));
  // The vehicle is stuck at the origin: the trajectory may not run away by more than MPC_XY_ERR_MAX.
  for (double t = 0; t < 20.0; t += kDt) g.update(kDt, Eigen::Vector3d::Zero());
  EXPECT_LT(g.sample().position.x(), lim.xy_err_max);
  EXPECT_GT(g.sample().position.x(), 0.5);
}

TEST(TrajectoryGenerator, RandomSetpointsKeepEveryLimit) {
  // Setpoints jumping around at random moments (fixed seed): no NaN, no limit broken.
  TrajectoryLimits lim;
  lim.cruise = 6.0;
  TrajectoryGenerator g(lim);
  g.reset(Eigen::Vector3d(0, 0, 5), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-30, 30), z(2, 10), hold(0.2, 6.0), speed(-1, 8);
  TrajectorySample prev = g.sample();
  double next_change = 0, changed_at = 0, speed_limit = lim.cruise;
  for (double t = 0; t < 300.0; t += kDt) {
    if (t >= next_change) {
      SetpointCmd c = position_setpoint({xy(rng), xy(rng), z(rng)}, xy(rng) / 10);
      c.max_speed = speed(rng);  // <= 0 one time in eight: MPC_XY_CRUISE
      g.set_setpoint(c);
      speed_limit = c.max_speed > 0 ? c.max_speed : lim.cruise;
      changed_at = t;
      next_change = t + hold(rng);
    }
    const TrajectorySample s = g.update(kDt, g.sample().position);
    ASSERT_TRUE(s.position.allFinite() && s.velocity.allFinite() && s.acceleration.allFinite()) << t;
    ASSERT_LE(s.velocity.head<2>().norm(), lim.vel_hor_max) << t;
    // Slowing down from a faster setpoint takes a while; after that the per-setpoint limit holds.
    if (t - changed_at > 3.0) ASSERT_LE(s.velocity.head<2>().norm(), speed_limit * 1.02 + 0.05) << t;
    ASSERT_LE(s.velocity.z(), lim.vel_up + 1e-6) << t;
    ASSERT_GE(s.velocity.z(), -std::max(lim.vel_down, lim.vel_up) - 1e-6) << t;
    ASSERT_LE(s.acceleration.head<2>().cwiseAbs().maxCoeff(), lim.acc_hor + 1e-6) << t;
    ASSERT_LE((s.acceleration - prev.acceleration).cwiseAbs().maxCoeff(), lim.jerk * kDt + 1e-9) << t;
    prev = s;
  }
}

}  // namespace
}  // namespace detour::sim
