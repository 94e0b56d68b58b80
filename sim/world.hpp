// The simulated world: obstacle primitives from the scenario's `world` section, the Bullet
// dynamics world holding them as static bodies, and exact geometry (true clearance, reference rays).
#pragma once

#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "components/core/config.hpp"

class btCollisionObject;
class btCollisionShape;
class btDiscreteDynamicsWorld;

namespace detour::sim {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One `world.obstacles[i]` entry. Which keys apply depends on the type (see check()).
struct ObstacleSpec {
  std::string type = "box";     // box | cylinder (vertical axis) | sphere
  std::string name;             // for reports: "obstacle <i> (<type>: <name>)"
  std::vector<double> center;   // [x, y] stands on the ground, or [x, y, z] for the centre
  std::vector<double> size;     // box only: [x, y, z] full edge lengths before yaw
  double radius = 0.0;          // cylinder, sphere
  double height = 0.0;          // cylinder only
  double yaw_deg = 0.0;         // box, cylinder: rotation about +z

  template <class V>
  void visit(V& v) {
    v.choice("type", type, {"box", "cylinder", "sphere"}, "primitive shape");
    v.param("name", name, "label added to collision reports: obstacle <index> (<type>: <name>)");
    v.vec("center", center, 0, 3, -1e5, 1e5, "m",
          "[x, y] stands on the ground (z centre = half height), or [x, y, z]");
    v.vec("size", size, 0, 3, 1e-3, 1e4, "m", "box: edge lengths [x, y, z] (before yaw)");
    v.param("radius", radius, 0.0, 1e4, "m", "cylinder or sphere radius");
    v.param("height", height, 0.0, 1e4, "m", "cylinder height");
    v.param("yaw_deg", yaw_deg, -360.0, 360.0, "deg", "rotation about +z");
  }
  std::string check() const;
};

// The scenario's `world` section.
struct WorldSpec {
  bool ground = true;                   // infinite ground plane z = 0
  std::vector<ObstacleSpec> obstacles;  // static primitives
  std::string name;                     // e.g. "world1"; load_world_file uses the file stem when empty

  template <class V>
  void visit(V& v) {
    v.param("ground", ground, "infinite ground plane at z = 0");
    v.param("name", name, "world name for reports");
    v.list("obstacles", obstacles);
  }
};

// Reads the `world:` section of a YAML file (config::Error names file, line and key).
WorldSpec load_world_file(const std::string& path);

// A resolved obstacle in world coordinates.
struct Obstacle {
  enum class Shape { kBox, kCylinder, kSphere };
  Shape shape = Shape::kBox;
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // Box: half edge lengths; cylinder: (r, r, h/2); sphere: (r, r, r).
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;

  Eigen::Matrix3d rotation() const;  // world_from_obstacle
  Eigen::AlignedBox3d aabb() const;
  // Exact signed distance to the surface (negative inside).
  double signed_distance(const Eigen::Vector3d& p) const;
  // Signed distance within the horizontal slice at p.z (the cross-section), +inf when the slice
  // misses the obstacle.
  double signed_distance_2d(const Eigen::Vector3d& p) const;
  // Smallest t in (0, t_max] where o + t·d enters the solid from outside; +inf when none.
  // d need not be normalised; a ray starting inside sees nothing of this obstacle.
  double intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const;
};

const char* shape_name(Obstacle::Shape s);
// Resolves a checked spec; `index` names it when the spec has no name.
Obstacle make_obstacle(const ObstacleSpec& spec, int index);
// A new Bullet shape for the obstacle, in its own frame (pose: center + yaw).
std::unique_ptr<btCollisionShape> make_bullet_shape(const Obstacle& o);

// The Bullet dynamics world with every obstacle (and the ground) as a static body, plus the
// exact geometry the supervisor and the camera use. Not copyable: Bullet keeps raw pointers.
class World {
 public:
  explicit World(const WorldSpec& spec);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Gravity is (0, 0, -9.80665); the vehicle adds its own bodies here.
  btDiscreteDynamicsWorld& dynamics() { return *dynamics_; }
  const btDiscreteDynamicsWorld& dynamics() const { return *dynamics_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  bool has_ground() const { return ground_; }
  const std::string& name() const { return name_; }

  // "obstacle 2 (box)" ("obstacle 2 (box: <name>)" when named), "ground", or "" for bodies not ours.
  std::string name_of(const btCollisionObject* object) const;
  // Index into obstacles() of a static body, -1 for the ground, -2 for bodies not ours.
  int index_of(const btCollisionObject* object) const;

  // True clearance: exact distance from p to the nearest obstacle surface (ground excluded),
  // negative inside an obstacle, +inf without obstacles. `nearest` gets the obstacle index.
  double clearance(const Eigen::Vector3d& p, int* nearest = nullptr) const;
  // Horizontal clearance at altitude z: only obstacles whose vertical extent contains z count.
  double clearance_2d(double x, double y, double z, int* nearest = nullptr) const;

  // Reference ray cast, brute force over every primitive in double precision: smallest t in
  // (0, t_max] of o + t·d hitting an obstacle or the ground, +inf when none. `hit` gets the
  // obstacle index, -1 for the ground.
  double raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int* hit = nullptr) const;

 private:
  struct Bullet;
  std::vector<Obstacle> obstacles_;
  bool ground_ = true;
  std::string name_;
  std::unique_ptr<Bullet> bullet_;
  btDiscreteDynamicsWorld* dynamics_ = nullptr;
};

}  // namespace detour::sim
