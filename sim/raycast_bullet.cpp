// `bullet` backend: the stock btCollisionWorld::rayTest against the obstacles' Bullet shapes.
// Bullet is built without BT_THREADSAFE, so every thread slot casts in its own collision world.
#include <btBulletCollisionCommon.h>

#include "sim/raycast_backends.hpp"

namespace detour::sim {
namespace {

// A static collision world holding only the obstacles and the ground (never the vehicle).
struct BulletScene {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;

  explicit BulletScene(const World& w) {
    for (const Obstacle& o : w.obstacles())
      add(make_bullet_shape(o), btTransform(btQuaternion(btVector3(0, 0, 1), o.yaw_rad),
                                            btVector3(o.center.x(), o.center.y(), o.center.z())));
    if (w.has_ground()) {
      btTransform pose;
      pose.setIdentity();
      add(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0), pose);
    }
    world.updateAabbs();
  }
  ~BulletScene() {
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
  void add(std::unique_ptr<btCollisionShape> shape, const btTransform& pose) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(pose);
    world.addCollisionObject(object.get());
    shapes.push_back(std::move(shape));
    objects.push_back(std::move(object));
  }
};

class BulletCaster final : public RayCaster {
 public:
  BulletCaster(const World& world, int threads) {
    for (int i = 0; i < std::max(1, threads); ++i) scenes_.push_back(std::make_unique<BulletScene>(world));
  }

  void begin_frame(const Frame& f) override { f_ = f; }

  void cast_rows(int slot, int stride, float* depth) override {
    btCollisionWorld& world = scenes_.at(slot)->world;
    const Intrinsics& k = f_.k;
    const Eigen::Vector3d o = f_.world_from_camera.translation();
    const Eigen::Matrix3d r = f_.world_from_camera.linear();
    const btVector3 from(o.x(), o.y(), o.z());
    for (int v = slot; v < k.height; v += stride) {
      const double y = (v - k.cy) / k.fy;
      float* out = depth + static_cast<std::size_t>(v) * k.width;
      for (int u = 0; u < k.width; ++u) {
        // Camera z of the ray is 1 per unit t, so the hit fraction times max_range is the depth.
        Eigen::Vector3d end = o + r * Eigen::Vector3d((u - k.cx) / k.fx, y, 1.0) * f_.max_range;
        btVector3 to(end.x(), end.y(), end.z());
        btCollisionWorld::ClosestRayResultCallback cb(from, to);
        world.rayTest(from, to, cb);
        out[u] = cb.hasHit() ? static_cast<float>(cb.m_closestHitFraction * f_.max_range) : 0.0f;
      }
    }
  }

 private:
  std::vector<std::unique_ptr<BulletScene>> scenes_;
  Frame f_;
};

}  // namespace

std::unique_ptr<RayCaster> make_bullet_caster(const World& world, int threads) {
  return std::make_unique<BulletCaster>(world, threads);
}

}  // namespace detour::sim
