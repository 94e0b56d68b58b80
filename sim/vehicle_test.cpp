// Tests of the simulated vehicle in its own Bullet world: the paper's braking distances, hover,
// step response, ground contact, gusts, tilt and yaw limits, failsafe hold and the config.
#include "sim/vehicle.hpp"

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <set>

#include "components/core/config.hpp"

namespace detour::sim {
namespace {

constexpr double kDt = 0.004;  // the simulator's default 250 Hz
constexpr double kDeg = std::numbers::pi / 180.0;

std::string source_dir() {
  const char* env = std::getenv("DETOUR_SOURCE_DIR");
  return env ? env : DETOUR_SOURCE_DIR_FALLBACK;
}

double tilt_of(const VehicleState& s) {
  return std::acos(std::clamp(s.orientation.toRotationMatrix()(2, 2), -1.0, 1.0));
}

// ---- configuration -----------------------------------------------------------------------

TEST(VehicleParams, DefaultsAreValid) {
  VehicleParams p;
  EXPECT_NO_THROW(config::validate(p, "vehicle"));
  EXPECT_EQ(p.mpc_jerk_auto, 4.0);  // the paper's values
  EXPECT_EQ(p.mpc_acc_hor, 5.0);
  EXPECT_EQ(p.mpc_xy_cruise, 4.0);
}

TEST(VehicleParams, LoadsPx4NamesAndRejectsBadValues) {
  auto doc = config::Document::from_string("vehicle:\n  MPC_XY_CRUISE: 6\n  mass_kg: 2.0\n", "v.yaml");
  const auto p = config::load<VehicleParams>(doc, "vehicle");
  EXPECT_EQ(p.mpc_xy_cruise, 6.0);
  EXPECT_EQ(p.mass_kg, 2.0);
  EXPECT_THROW(config::load<VehicleParams>(config::Document::from_string("vehicle:\n  MPC_JERK: 4\n"), "vehicle"),
               config::Error);  // unknown key
  EXPECT_THROW(
      config::load<VehicleParams>(config::Document::from_string("vehicle:\n  MPC_ACC_HOR: -1\n"), "vehicle"),
      config::Error);  // out of range
  EXPECT_THROW(
      config::load<VehicleParams>(config::Document::from_string("vehicle:\n  MPC_XY_CRUISE: 15\n"), "vehicle"),
      config::Error);  // cruise above MPC_XY_VEL_MAX (check())
  EXPECT_THROW(config::load<VehicleParams>(config::Document::from_string("vehicle:\n  size_m: [1, 1]\n"), "vehicle"),
               config::Error);
}

TEST(VehicleParams, ConfigFileHasEveryKeyWithTheDefaults) {
  const auto path = std::filesystem::path(source_dir()) / "config" / "vehicle.yaml";
  const auto doc = config::Document::load_file(path.string());
  const auto loaded = config::load<VehicleParams>(doc, "vehicle");
  VehicleParams defaults;
  std::set<std::string> in_file;
  for (const auto& k : doc.section("vehicle").keys()) in_file.insert(k);
  VehicleParams copy = loaded;
  in_file.insert("MPC_XY_CRUISE");  // left out on purpose: detour-sim takes mission.cruise_speed
  for (const auto& info : config::describe(defaults)) EXPECT_TRUE(in_file.count(info.key)) << info.key;
  EXPECT_EQ(YAML::Dump(config::dump(copy)), YAML::Dump(config::dump(defaults)))
      << "config/vehicle.yaml differs from the defaults";
}

TEST(Vehicle, RejectsInvalidParams) {
  StandaloneWorld w;
  VehicleParams p;
  p.mpc_thr_hover = 0.05;  // below MPC_THR_MIN
  EXPECT_THROW(Vehicle(w.world(), p, Eigen::Vector3d(0, 0, 5), 0.0), config::Error);
}

// ---- the paper's figures -------------------------------------------------------------------

TEST(Vehicle, BrakingFrom6MsTakesAbout7Point3Metres) {
  const BrakingResult r = measure_braking(VehicleParams{}, 6.0, kDt);
  EXPECT_TRUE(r.reached_speed);
  EXPECT_NEAR(r.speed_mps, 6.0, 0.05);
  EXPECT_NEAR(r.distance_m, 7.3, 0.73);
  EXPECT_GT(r.duration_s, 1.5);  // a jerk-limited ramp, not an instant stop
  EXPECT_LT(r.duration_s, 2.6);
}

TEST(Vehicle, BrakingFrom4MsTakesAbout4Metres) {
  const BrakingResult r = measure_braking(VehicleParams{}, 4.0, kDt);
  EXPECT_TRUE(r.reached_speed);
  EXPECT_NEAR(r.distance_m, 4.0, 0.4);
}

TEST(Vehicle, BrakingIsTheSameAt1000Hz) {
  const BrakingResult fast = measure_braking(VehicleParams{}, 6.0, 0.001);
  const BrakingResult slow = measure_braking(VehicleParams{}, 6.0, kDt);
  EXPECT_NEAR(fast.distance_m, slow.distance_m, 0.1);
}

TEST(Vehicle, HardBrakingNeedsAHigherJerkToStopShorter) {
  VehicleParams p;
  p.mpc_jerk_auto = 20.0;  // the limit really is the jerk (sanity check of the figure above)
  EXPECT_LT(measure_braking(p, 6.0, kDt).distance_m, 5.5);
}

TEST(Vehicle, HoversInPlace) {
  EXPECT_LT(measure_hover_error(VehicleParams{}, 10.0, kDt), 0.1);
  EXPECT_LT(measure_hover_error(VehicleParams{}, 5.0, 0.001), 0.1);
}

TEST(Vehicle, TenMetreStepSettlesWithoutOvershoot) {
  const StepResult x = measure_step(VehicleParams{}, {10, 0, 0}, kDt, 25.0);
  EXPECT_LT(x.overshoot_m, 0.3);
  EXPECT_GE(x.settle_s, 0.0);
  EXPECT_LT(x.final_error_m, 0.2);
  const StepResult z = measure_step(VehicleParams{}, {0, 0, 10}, kDt, 25.0);
  EXPECT_LT(z.overshoot_m, 0.3);
  EXPECT_GE(z.settle_s, 0.0);
}

// ---- dynamics and limits -------------------------------------------------------------------

TEST(Vehicle, FliesAStraightLineAtCruiseSpeed) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  const Eigen::Vector3d target(40, 20, 5);
  v.set_setpoint(position_setpoint(target));
  const Eigen::Vector3d u = Eigen::Vector3d(40, 20, 0).normalized();
  double cross = 0, max_speed = 0, max_dz = 0;
  for (double t = 0; t < 25.0; t += kDt) {
    w.step(v, kDt);
    const VehicleState s = v.state();
    const Eigen::Vector3d rel = s.position - Eigen::Vector3d(0, 0, 5);
    cross = std::max(cross, (rel - rel.dot(u) * u).norm());
    max_speed = std::max(max_speed, s.velocity.norm());
    max_dz = std::max(max_dz, std::abs(rel.z()));
  }
  EXPECT_LT(cross, 0.1);
  EXPECT_NEAR(max_speed, 4.0, 0.15);
  EXPECT_LT(max_dz, 0.1);
  EXPECT_LT((v.state().position - target).norm(), 0.2);
}

TEST(Vehicle, TiltStaysWithinTheLimitUnderAStrongGust) {
  StandaloneWorld w;
  VehicleParams p;
  p.mpc_tiltmax_air = 30.0;
  Vehicle v(w.world(), p, Eigen::Vector3d(0, 0, 5), 0.0);
  double max_tilt = 0;
  for (double t = 0; t < 4.0; t += kDt) {
    w.step(v, kDt, Eigen::Vector3d(12, 0, 0));  // needs ~40 deg to hold against
    max_tilt = std::max(max_tilt, tilt_of(v.state()));
  }
  EXPECT_GT(max_tilt, 25.0 * kDeg);
  EXPECT_LT(max_tilt, 32.0 * kDeg);
}

TEST(Vehicle, RecoversFromAGust) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  double max_off = 0;
  for (double t = 0; t < 3.0; t += kDt) {
    w.step(v, kDt, Eigen::Vector3d(0, 4, 0));  // 4 N sideways for 3 s
    max_off = std::max(max_off, v.state().position.y());
  }
  EXPECT_GT(max_off, 0.1);  // the gust does push
  EXPECT_LT(max_off, 2.0);
  for (double t = 0; t < 15.0; t += kDt) w.step(v, kDt);
  EXPECT_LT((v.state().position - Eigen::Vector3d(0, 0, 5)).norm(), 0.1);
  EXPECT_TRUE(v.stable());
}

TEST(Vehicle, YawFollowsAtTheAutoYawRate) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  v.set_setpoint(position_setpoint({0, 0, 5}, 90.0 * kDeg));
  double max_rate = 0;
  for (double t = 0; t < 4.0; t += kDt) {
    w.step(v, kDt);
    max_rate = std::max(max_rate, std::abs(v.state().angular_velocity.z()));
    if (std::abs(t - 1.0) < kDt / 2) {
      // The setpoint ramps at 45 deg/s; the attitude follows it yaw_tau_s behind.
      EXPECT_NEAR(v.trajectory().yaw, 45.0 * kDeg, 1.0 * kDeg);
      EXPECT_NEAR(v.state().yaw, (45.0 - 45.0 * 0.3) * kDeg, 4.0 * kDeg);
    }
  }
  EXPECT_LT(max_rate, 45.0 * kDeg * 1.05);
  EXPECT_NEAR(v.state().yaw, 90.0 * kDeg, 1.0 * kDeg);
  EXPECT_LT((v.state().position - Eigen::Vector3d(0, 0, 5)).norm(), 0.05);
}

TEST(Vehicle, LandsWithoutSinkingOrBouncing) {
  StandaloneWorld w;
  VehicleParams p;
  const double half_h = p.size_m[2] / 2;
  Vehicle v(w.world(), p, Eigen::Vector3d(0, 0, 1.5), 0.0);
  v.set_setpoint(position_setpoint({0, 0, -3}));  // below the ground: it has to sit down
  bool touched = false;
  double min_z = 10, max_z_after = 0;
  for (double t = 0; t < 10.0; t += kDt) {
    w.step(v, kDt);
    const VehicleState s = v.state();
    min_z = std::min(min_z, s.position.z());
    if (s.position.z() < half_h + 0.002) touched = true;
    if (touched) max_z_after = std::max(max_z_after, s.position.z());
  }
  // Touching down at 1 m/s (MPC_Z_VEL_MAX_DN) sinks in a few millimetres at most, and the
  // contact only pushes it back out: it never lifts off again.
  EXPECT_TRUE(touched);
  EXPECT_GT(min_z, half_h - 0.005);
  EXPECT_LT(max_z_after, half_h + 0.005);
  EXPECT_NEAR(v.state().position.z(), half_h, 0.002);
  EXPECT_LT(tilt_of(v.state()), 2.0 * kDeg);
}

TEST(Vehicle, SpawnedOnTheGroundStaysThereAndTakesOff) {
  StandaloneWorld w;
  VehicleParams p;
  const Eigen::Vector3d start(0, 0, p.size_m[2] / 2);
  Vehicle v(w.world(), p, start, 0.0);
  for (double t = 0; t < 2.0; t += kDt) w.step(v, kDt);
  EXPECT_LT((v.state().position - start).norm(), 0.02);
  EXPECT_TRUE(v.stable());
  v.set_setpoint(position_setpoint({0, 0, 5}));
  for (double t = 0; t < 10.0; t += kDt) w.step(v, kDt);
  EXPECT_NEAR(v.state().position.z(), 5.0, 0.1);
}

TEST(Vehicle, HoldStopsAndKeepsThePosition) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  v.set_setpoint(position_setpoint({100, 0, 5}));
  for (double t = 0; t < 8.0; t += kDt) w.step(v, kDt);
  EXPECT_FALSE(v.stable());
  const Eigen::Vector3d at_hold = v.state().position;
  v.hold();
  double furthest = 0;
  for (double t = 0; t < 20.0; t += kDt) {
    w.step(v, kDt);
    furthest = std::max(furthest, v.state().position.x() - at_hold.x());
  }
  EXPECT_NEAR(furthest, 4.0, 0.4);  // the 4 m/s braking distance
  EXPECT_LT((v.state().position - at_hold).norm(), 0.2);
  EXPECT_TRUE(v.stable());
}

TEST(Vehicle, NewSetpointKeepsTheTrajectoryContinuous) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  v.set_setpoint(position_setpoint({50, 0, 5}));
  double max_dv = 0, max_da = 0;
  TrajectorySample prev = v.trajectory();
  for (int k = 0; k < 4000; ++k) {
    if (k == 1500) v.set_setpoint(position_setpoint({20, 20, 6}));  // turn while at speed
    w.step(v, kDt);
    max_dv = std::max(max_dv, (v.trajectory().velocity - prev.velocity).norm());
    max_da = std::max(max_da, (v.trajectory().acceleration - prev.acceleration).norm());
    prev = v.trajectory();
  }
  EXPECT_LT(max_dv, 5.0 * std::sqrt(3.0) * kDt * 1.01);
  EXPECT_LT(max_da, 4.0 * std::sqrt(3.0) * kDt * 1.01);
}

TEST(Vehicle, StateIsConsistent) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(1, 2, 5), 30.0 * kDeg);
  EXPECT_NEAR(v.state().yaw, 30.0 * kDeg, 1e-6);
  EXPECT_EQ(v.body()->getMass() > 0, true);
  v.set_setpoint(position_setpoint({20, 2, 5}, 30.0 * kDeg));
  for (double t = 0; t < 2.0; t += kDt) w.step(v, kDt);
  const VehicleState a = v.state();
  w.step(v, kDt);
  const VehicleState b = v.state();
  // Velocity is the derivative of position, acceleration that of velocity (one physics step).
  EXPECT_LT(((b.position - a.position) / kDt - b.velocity).norm(), 1e-3);
  EXPECT_LT(((b.velocity - a.velocity) / kDt - b.acceleration).norm(), 1e-3);
  EXPECT_GT(b.velocity.x(), 1.0);
}

TEST(Vehicle, RefusesNonFiniteSetpoints) {
  StandaloneWorld w;
  Vehicle v(w.world(), VehicleParams{}, Eigen::Vector3d(0, 0, 5), 0.0);
  EXPECT_TRUE(v.set_setpoint(position_setpoint({10, 0, 5})));
  SetpointCmd bad = position_setpoint({std::nan(""), 0, 5});
  EXPECT_FALSE(v.set_setpoint(bad));
  bad = position_setpoint({1, 1, 5});
  bad.has_velocity = true;
  bad.velocity.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(v.set_setpoint(bad));
  bad.has_velocity = false;  // an unused velocity does not matter
  EXPECT_TRUE(v.set_setpoint(bad));
  EXPECT_EQ(v.setpoint().position, Eigen::Vector3d(1, 1, 5));
  for (double t = 0; t < 1.0; t += kDt) w.step(v, kDt);
  EXPECT_TRUE(v.state().position.allFinite());
}

TEST(Vehicle, CrashIntoAWallStopsAtTheWall) {
  // The paper's 6 m/s crash: the body must hit a thin wall, not pass through it or explode.
  StandaloneWorld w;
  btBoxShape wall_shape(btVector3(0.1f, 10.0f, 10.0f));  // 0.2 m thick, like the U-wall
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, &wall_shape);
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(btVector3(30, 0, 5));
  btRigidBody wall(info);
  w.world().addRigidBody(&wall);
  VehicleParams p;
  p.mpc_xy_cruise = 6.0;
  Vehicle v(w.world(), p, Eigen::Vector3d(0, 0, 5), 0.0);
  v.set_setpoint(position_setpoint({100, 0, 5}));
  double max_x = 0, speed_at_contact = 0;
  for (double t = 0; t < 15.0; t += kDt) {
    w.step(v, kDt);
    const VehicleState s = v.state();
    ASSERT_TRUE(s.position.allFinite());
    if (speed_at_contact == 0 && s.position.x() > 29.9 - p.size_m[0] / 2 - 0.05) speed_at_contact = s.velocity.x();
    max_x = std::max(max_x, s.position.x());
  }
  w.world().removeRigidBody(&wall);
  EXPECT_GT(speed_at_contact, 5.5);
  EXPECT_LT(max_x, 29.9 - p.size_m[0] / 2 + 0.05);  // front face of the body at the wall
}

}  // namespace
}  // namespace detour::sim
