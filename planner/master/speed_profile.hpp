// A time-parametrised, curvature-aware speed profile along a polyline (the master's way ahead): corners
// become tangent arcs that cut them by at most corner_cut_m, each arc's speed is the highest the PX4-like
// limits allow there, corners too sharp for the forward camera are stops, and a jerk-limited 1-D
// trajectory (sim::VelocitySmoothing, the vehicle's own smoothing) runs along the arc length.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <vector>

#include "sim/trajectory.hpp"

namespace detour {

struct SpeedLimits {
  double cruise = 4.0;          // m/s
  double accel = 5.0;           // MPC_ACC_HOR, m/s^2: |tangential + centripetal| stays below it
  double jerk = 4.0;            // MPC_JERK_AUTO, m/s^3
  double yaw_rate = 0.785398;   // MPC_YAWRAUTO_MAX, rad/s: the heading follows the arc
  double lateral_share = 0.6;   // share of accel and jerk the arcs may use; the rest is tangential
  double corner_cut_m = 0.5;    // an arc passes at most this far inside its corner
  double look_first_rad = 0.0;  // corners deflecting more than this are stops (turn in place); 0: none
  // The heading may lead (before an arc) and lag (after it) the way by up to this, so that it turns over a
  // longer stretch than the arc and the yaw rate allows a faster arc; 0: the heading follows the tangent.
  double heading_slack_rad = 0.0;
  // The tangential limits: what the arcs leave, so that the vector sums stay within accel and jerk.
  double accel_t() const;
  double jerk_t() const;
};

// One corner of the polyline, rounded (radius > 0), a stop (the camera must look first), or straight.
struct Corner {
  Eigen::Vector2d vertex = Eigen::Vector2d::Zero();
  Eigen::Vector2d out_dir = Eigen::Vector2d::UnitX();  // direction of the leg after it
  double deflection = 0.0;  // rad
  double radius = 0.0;      // m; 0: a sharp vertex (stop) or no turn
  bool stop = false;
  double s_in = 0.0, s_out = 0.0;  // arc length where the arc (or the stop) begins and ends
  // Where the heading turns for it (heading_slack_rad: up to slack before s_in and after s_out); the corner's
  // speed holds over this stretch. The arc's own s_in, s_out without slack.
  double s_turn_in = 0.0, s_turn_out = 0.0;
  double speed = 0.0;              // the highest speed through it (0 at a stop)
};

// The distance a jerk-limited stop from v takes at the tangential limits (an upper bound: from zero acceleration).
double stopping_distance(double v, const SpeedLimits& lim);

// The highest speed on an arc of radius r: centripetal acceleration and its jerk within the lateral share,
// the heading's turn rate within yaw_rate, and never above cruise.
double corner_speed(double radius, const SpeedLimits& lim);

// The polyline with its corners replaced by tangent arcs. Each segment lends half its length to each of
// its corners (the first one all of it, the drone being at its start).
class RoundedPath {
 public:
  struct Pose {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();
    double curvature = 0.0;  // 1/m, 0 on straights
  };

  // Where the drone may be (the master: below the map's blocked value); empty: anywhere.
  using FreeFn = std::function<bool(const Eigen::Vector2d&)>;
  // Where the camera has already looked (the master: its seen cells); empty: nowhere.
  using SeenFn = std::function<bool(const Eigen::Vector2d&)>;

  RoundedPath() = default;
  // An arc that would cross a point `free` rejects is halved until it does not (or the corner stays
  // sharp, passed at rest). A corner sharper than look_first_rad is a stop unless `seen` holds along its arc
  // and along the leg after it up to the stopping distance from the arc's speed (or the leg's end): the
  // camera need not look first where it has looked already.
  RoundedPath(const std::vector<Eigen::Vector2d>& points, const SpeedLimits& lim, const FreeFn& free = {},
              const SeenFn& seen = {});
  double length() const { return length_; }
  Pose at(double s) const;
  // The heading (rad) at s: the tangent's direction, turning linearly in s over each rounded corner's
  // [s_turn_in, s_turn_out] (within heading_slack_rad of the tangent there); at a stop, the leg's direction.
  double heading(double s) const;
  const std::vector<Corner>& corners() const { return corners_; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }

 private:
  struct Piece {
    double s0 = 0.0, len = 0.0;
    Eigen::Vector2d a = Eigen::Vector2d::Zero();  // start (line) or centre (arc)
    Eigen::Vector2d dir = Eigen::Vector2d::UnitX();  // line direction, or the arc's start radius direction
    double radius = 0.0;  // 0: a line
    double sign = 1.0;    // arc: +1 counter-clockwise
  };
  std::vector<Eigen::Vector2d> points_;
  std::vector<Corner> corners_;
  std::vector<Piece> pieces_;
  struct Turn {
    double s0 = 0.0, s1 = 0.0, yaw0 = 0.0, dyaw = 0.0;  // the heading turns linearly by dyaw over [s0, s1]
  };
  std::vector<Turn> turns_;
  double length_ = 0.0;

  // Spreads each yaw-rate-bound arc's heading turn over the straights beside it (heading_slack_rad).
  void spread_turns(const SpeedLimits& lim);
};

// The jerk-limited motion along a RoundedPath: speed at most cruise, each corner's speed from where its arc
// begins to where it ends, a stop at each stop corner and at the end; it brakes for each as late as the
// jerk and acceleration limits allow (the plan to the lower speed is computed from the current state). step() advances it in time.
class SpeedProfile {
 public:
  SpeedProfile() = default;
  // Starts at the path's beginning with speed v0 and acceleration a0 along it.
  SpeedProfile(RoundedPath path, const SpeedLimits& lim, double v0 = 0.0, double a0 = 0.0);

  // Advances dt seconds (time_stretch in [0, 1] slows its clock, as PX4's for a lagging vehicle).
  void step(double dt, double time_stretch = 1.0);

  double s() const { return smooth_.state().x; }
  double speed() const { return smooth_.state().v; }
  double accel() const { return smooth_.state().a; }
  double jerk() const { return smooth_.jerk(); }
  RoundedPath::Pose pose() const { return path_.at(s()); }
  Eigen::Vector2d velocity() const { return pose().tangent * speed(); }
  bool finished() const { return s() >= path_.length() - 0.02 && speed() < 0.02; }
  // Corners before this index have been passed (a stop among them made).
  int corners_passed() const { return stops_made_; }
  // Whether braking from the current state, begun now, still meets the speed of every corner ahead up to
  // (and with) the first stop; false: the path turns (or stops) too close for the limits at this speed. The
  // path's end is no constraint here (the master's way moves on as the drone does).
  bool corners_reachable() const;
  const RoundedPath& path() const { return path_; }
  const SpeedLimits& limits() const { return lim_; }

 private:
  RoundedPath path_;
  SpeedLimits lim_;
  sim::VelocitySmoothing smooth_;
  int stops_made_ = 0;

  // The speed to plan for now (cruise, or a constraint's speed from the latest moment to brake for it).
  double command(double dt) const;
};

}  // namespace detour
