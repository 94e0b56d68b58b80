// The simulated world: spec parsing, exact primitive geometry and the Bullet static bodies.
#include "sim/world.hpp"

#include "sim/raycast_primitives.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace detour::sim {

std::string ObstacleSpec::check() const {
  if (center.size() < 2) return "center: needs [x, y] (standing on the ground) or [x, y, z]";
  if (type == "box") {
    if (size.size() != 3) return "size: a box needs 3 edge lengths [x, y, z], got " + std::to_string(size.size());
    if (radius != 0.0) return "radius: not used by a box (use size)";
    if (height != 0.0) return "height: not used by a box (use size)";
  } else if (type == "cylinder") {
    if (radius <= 0.0) return "radius: a cylinder needs radius > 0";
    if (height <= 0.0) return "height: a cylinder needs height > 0";
    if (!size.empty()) return "size: not used by a cylinder (use radius and height)";
  } else {  // sphere
    if (radius <= 0.0) return "radius: a sphere needs radius > 0";
    if (height != 0.0) return "height: not used by a sphere";
    if (!size.empty()) return "size: not used by a sphere (use radius)";
  }
  return "";
}

WorldSpec load_world_file(const std::string& path) {
  config::Document doc = config::Document::load_file(path);
  WorldSpec spec;
  config::Section s = doc.section("world");
  if (!s.exists()) s.fail("", "missing top-level key 'world'");
  config::load(s, spec);
  if (spec.name.empty()) spec.name = std::filesystem::path(path).stem().string();
  return spec;
}

const char* shape_name(Obstacle::Shape s) {
  switch (s) {
    case Obstacle::Shape::kBox: return "box";
    case Obstacle::Shape::kCylinder: return "cylinder";
    case Obstacle::Shape::kSphere: return "sphere";
  }
  return "?";
}

Obstacle make_obstacle(const ObstacleSpec& spec, int index) {
  if (std::string p = spec.check(); !p.empty()) throw config::Error("obstacle " + std::to_string(index) + ": " + p);
  Obstacle o;
  if (spec.type == "box") {
    o.shape = Obstacle::Shape::kBox;
    o.half_extents = 0.5 * Eigen::Vector3d(spec.size[0], spec.size[1], spec.size[2]);
  } else if (spec.type == "cylinder") {
    o.shape = Obstacle::Shape::kCylinder;
    o.half_extents = Eigen::Vector3d(spec.radius, spec.radius, 0.5 * spec.height);
  } else {
    o.shape = Obstacle::Shape::kSphere;
    o.half_extents = Eigen::Vector3d::Constant(spec.radius);
  }
  double z = spec.center.size() == 3 ? spec.center[2] : o.half_extents.z();
  o.center = Eigen::Vector3d(spec.center[0], spec.center[1], z);
  o.yaw_rad = spec.yaw_deg * M_PI / 180.0;
  // The index matches the config path world.obstacles[i]; a spec name is kept beside it.
  o.name = "obstacle " + std::to_string(index) + " (" + shape_name(o.shape) +
           (spec.name.empty() ? std::string() : ": " + spec.name) + ")";
  return o;
}

Eigen::Matrix3d Obstacle::rotation() const { return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix(); }

Eigen::AlignedBox3d Obstacle::aabb() const {
  Eigen::Vector3d ext;
  if (shape == Shape::kBox) {
    ext = rotation().cwiseAbs() * half_extents;
  } else {
    ext = half_extents;  // yaw does not change a vertical cylinder's or a sphere's box
  }
  return Eigen::AlignedBox3d(center - ext, center + ext);
}

namespace {

// Signed distance of a point q given per-axis "distance past the face" values.
template <int N>
double sdf_from_excess(const Eigen::Matrix<double, N, 1>& q) {
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

}  // namespace

double Obstacle::signed_distance(const Eigen::Vector3d& p) const {
  Eigen::Vector3d l = rotation().transpose() * (p - center);
  switch (shape) {
    case Shape::kBox: return sdf_from_excess<3>(l.cwiseAbs() - half_extents);
    case Shape::kCylinder:
      return sdf_from_excess<2>(Eigen::Vector2d(std::hypot(l.x(), l.y()) - half_extents.x(),
                                                std::abs(l.z()) - half_extents.z()));
    case Shape::kSphere: return l.norm() - half_extents.x();
  }
  return kInf;
}

double Obstacle::signed_distance_2d(const Eigen::Vector3d& p) const {
  Eigen::Vector3d l = rotation().transpose() * (p - center);
  if (std::abs(l.z()) > half_extents.z()) return kInf;
  switch (shape) {
    case Shape::kBox: return sdf_from_excess<2>(l.head<2>().cwiseAbs() - half_extents.head<2>());
    case Shape::kCylinder: return l.head<2>().norm() - half_extents.x();
    case Shape::kSphere: {
      double r = half_extents.x();
      return l.head<2>().norm() - std::sqrt(std::max(0.0, r * r - l.z() * l.z()));
    }
  }
  return kInf;
}

double Obstacle::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const {
  Eigen::Matrix3d rt = rotation().transpose();
  Eigen::Vector3d lo = rt * (o - center), ld = rt * d;
  switch (shape) {
    case Shape::kBox: return intersect_box(lo, ld, half_extents, t_max);
    case Shape::kCylinder: return intersect_cylinder_z(lo, ld, half_extents.x(), half_extents.z(), t_max);
    case Shape::kSphere: return intersect_sphere(lo, ld, half_extents.x(), t_max);
  }
  return kInf;
}

std::unique_ptr<btCollisionShape> make_bullet_shape(const Obstacle& o) {
  const Eigen::Vector3d& h = o.half_extents;
  switch (o.shape) {
    case Obstacle::Shape::kBox: return std::make_unique<btBoxShape>(btVector3(h.x(), h.y(), h.z()));
    case Obstacle::Shape::kCylinder: return std::make_unique<btCylinderShapeZ>(btVector3(h.x(), h.y(), h.z()));
    case Obstacle::Shape::kSphere: return std::make_unique<btSphereShape>(h.x());
  }
  return nullptr;
}

// ---- World ----

struct World::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // obstacle i at i; the ground last, if any

  ~Bullet() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }
  void add_static(std::unique_ptr<btCollisionShape> shape, const btTransform& pose, int index) {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
    info.m_startWorldTransform = pose;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(index);
    world.addRigidBody(body.get());
    shapes.push_back(std::move(shape));
    bodies.push_back(std::move(body));
  }
};

World::World(const WorldSpec& spec) : ground_(spec.ground), name_(spec.name), bullet_(std::make_unique<Bullet>()) {
  for (std::size_t i = 0; i < spec.obstacles.size(); ++i)
    obstacles_.push_back(make_obstacle(spec.obstacles[i], static_cast<int>(i)));
  dynamics_ = &bullet_->world;
  dynamics_->setGravity(btVector3(0, 0, -9.80665));
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const Obstacle& o = obstacles_[i];
    btTransform pose(btQuaternion(btVector3(0, 0, 1), o.yaw_rad), btVector3(o.center.x(), o.center.y(), o.center.z()));
    bullet_->add_static(make_bullet_shape(o), pose, static_cast<int>(i));
  }
  if (ground_) {
    btTransform pose;
    pose.setIdentity();
    bullet_->add_static(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0), pose, -1);
  }
}

World::~World() = default;

int World::index_of(const btCollisionObject* object) const {
  for (std::size_t i = 0; i < bullet_->bodies.size(); ++i)
    if (bullet_->bodies[i].get() == object) return i < obstacles_.size() ? static_cast<int>(i) : -1;
  return -2;
}

std::string World::name_of(const btCollisionObject* object) const {
  int i = index_of(object);
  if (i >= 0) return obstacles_[i].name;
  return i == -1 ? "ground" : "";
}

double World::clearance(const Eigen::Vector3d& p, int* nearest) const {
  double best = kInf;
  int best_i = -1;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    double d = obstacles_[i].signed_distance(p);
    if (d < best) best = d, best_i = static_cast<int>(i);
  }
  if (nearest) *nearest = best_i;
  return best;
}

double World::clearance_2d(double x, double y, double z, int* nearest) const {
  double best = kInf;
  int best_i = -1;
  Eigen::Vector3d p(x, y, z);
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    double d = obstacles_[i].signed_distance_2d(p);
    if (d < best) best = d, best_i = static_cast<int>(i);
  }
  if (nearest) *nearest = best_i;
  return best;
}

double World::raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int* hit) const {
  double best = ground_ ? intersect_ground(o, d, t_max) : kInf;
  int best_i = std::isfinite(best) ? -1 : -2;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    double t = obstacles_[i].intersect(o, d, std::min(best, t_max));
    if (t < best) best = t, best_i = static_cast<int>(i);
  }
  if (hit) *hit = best_i;
  return best;
}

}  // namespace detour::sim
