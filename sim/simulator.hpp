// The whole simulated flight: world + vehicle + depth camera + gusts + collisions + stale-setpoint
// failsafe, stepped at a fixed physics rate. No transport: detour-sim wires it to the bus.
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/camera.hpp"
#include "sim/vehicle.hpp"
#include "sim/world.hpp"

namespace detour::sim {

// One gust: a force (or a wind speed, turned into a force through the vehicle's drag) for a while.
struct GustSpec {
  double start_s = 0.0;                        // sim time it begins
  double duration_s = 1.0;                     // how long it blows
  std::vector<double> force_n;                 // [fx, fy, fz] world frame
  std::vector<double> wind_mps;                // or [vx, vy, vz]: force = drag * wind
  template <class V>
  void visit(V& v) {
    v.param("start_s", start_s, 0.0, 1e6, "s", "sim time the gust begins");
    v.param("duration_s", duration_s, 0.0, 1e4, "s", "gust duration");
    v.vec("force_n", force_n, 0, 3, -1e3, 1e3, "N", "force in the world frame [fx, fy, fz]");
    v.vec("wind_mps", wind_mps, 0, 3, -100.0, 100.0, "m/s", "or wind speed [vx, vy, vz] (force = drag * wind)");
  }
  std::string check() const {
    if (force_n.empty() == wind_mps.empty()) return "a gust needs exactly one of force_n or wind_mps";
    if (force_n.size() != 3 && wind_mps.size() != 3) return "force_n / wind_mps need 3 components";
    return "";
  }
};

// The `sim` section.
struct SimOptions {
  double real_time_factor = 1.0;   // sim seconds per wall second (the process runs as fast as it can up to this)
  double physics_hz = 500.0;       // fixed physics step rate
  double state_hz = 100.0;         // VEHICLE_STATE and SIM_STATUS (the clock) rate
  double stale_setpoint_s = 0.5;   // silent setpoint stream -> hold position
  double ready_stable_s = 0.5;     // stable this long after spawn -> ready
  std::vector<double> start;       // spawn point [x, y, z]; empty: the mission's first waypoint
  double start_yaw_deg = 0.0;      // spawn heading
  std::vector<GustSpec> gusts;     // scheduled gusts
  // Lockstep (PX4 SITL's lockstep with Gazebo): step on only when every lockstep component has
  // handled the previous step; as fast as they allow, never paced on the wall clock
  // (real_time_factor is then ignored). Same scenario and seed: the same flight, bit for bit.
  bool lockstep = false;
  std::vector<std::string> lockstep_components{"mapper", "planner", "master"};
  template <class V>
  void visit(V& v) {
    v.param("real_time_factor", real_time_factor, 0.05, 100.0, "", "sim seconds per wall second");
    v.param("lockstep", lockstep, "step only when every lockstep component has handled the last step (deterministic)");
    v.strings("lockstep_components", lockstep_components,
              "components the simulator waits for in lockstep (mapper, planner, master)");
    v.param("physics_hz", physics_hz, 250.0, 2000.0, "Hz", "fixed physics step rate");
    v.param("state_hz", state_hz, 100.0, 1000.0, "Hz", "vehicle state and clock publish rate");
    v.param("stale_setpoint_s", stale_setpoint_s, 0.05, 10.0, "s", "setpoints older than this -> hold");
    v.param("ready_stable_s", ready_stable_s, 0.0, 30.0, "s", "stable time after spawn before ready");
    v.vec("start", start, 0, 3, -1e5, 1e5, "m", "spawn point [x, y, z] (default: first mission waypoint)");
    v.param("start_yaw_deg", start_yaw_deg, -360.0, 360.0, "deg", "spawn heading");
    v.list("gusts", gusts);
  }
  std::string check() const {
    if (!start.empty() && start.size() != 3) return "start needs [x, y, z]";
    if (state_hz > physics_hz) return "state_hz must not exceed physics_hz";
    return "";
  }
};

struct Collision {
  double time_s = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string object;
};

class Simulator {
 public:
  Simulator(const SimOptions& sim, const WorldSpec& world, const VehicleParams& vehicle, const CameraOptions& camera,
            const Eigen::Vector3d& start, double start_yaw);
  ~Simulator();

  // One fixed physics step.
  void step();
  double time_s() const { return static_cast<double>(steps_) * dt_; }
  int64_t time_us() const { return static_cast<int64_t>(steps_) * dt_us_; }
  int64_t steps() const { return steps_; }
  double dt() const { return dt_; }

  void set_setpoint(const SetpointCmd& sp);  // stamped with the current sim time
  void add_gust(const Eigen::Vector3d& force_n, double duration_s);  // from now
  void reset();                               // back to the spawn point, time keeps running

  VehicleState state() const { return vehicle_->state(); }
  const Vehicle& vehicle() const { return *vehicle_; }
  bool holding() const { return holding_; }   // no fresh setpoint stream: holding position
  bool ready() const { return ready_; }
  const std::optional<Collision>& collision() const { return collision_; }
  Eigen::Vector3d wind_force() const { return wind_force_; }

  // Camera: due every 1/rate of sim time; render() draws the frame for the current pose.
  bool camera_due() const { return time_s() + 1e-9 >= next_frame_s_; }
  void render(DepthFrame* frame);
  const DepthCamera& camera() const { return *camera_; }
  const World& world() const { return *world_; }

 private:
  void check_collision();
  Eigen::Vector3d gust_force(double t) const;

  SimOptions opts_;
  VehicleParams vehicle_params_;
  Eigen::Vector3d start_;
  double start_yaw_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Vehicle> vehicle_;
  std::unique_ptr<DepthCamera> camera_;
  double dt_;
  int64_t dt_us_;
  int64_t steps_ = 0;
  double last_setpoint_s_ = -1.0;
  bool holding_ = true;
  bool ready_ = false;
  double stable_since_s_ = -1.0;
  double next_frame_s_ = 0.0;
  std::optional<Collision> collision_;
  struct ActiveGust {
    double until_s;
    Eigen::Vector3d force;
  };
  std::vector<ActiveGust> runtime_gusts_;
  Eigen::Vector3d wind_force_ = Eigen::Vector3d::Zero();
};

}  // namespace detour::sim
