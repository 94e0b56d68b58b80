// World: YAML schema and its errors, the paper's world files, true clearance, reference rays,
// and the Bullet bodies with their names.
#include "sim/world.hpp"

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

namespace detour::sim {
namespace {

std::string source_dir() {
  const char* env = std::getenv("DETOUR_SOURCE_DIR");
  return env ? env : DETOUR_SOURCE_DIR_FALLBACK;
}

WorldSpec spec_of(const std::string& yaml) {
  config::Document doc = config::Document::from_string(yaml, "w.yaml");
  WorldSpec spec;
  config::load(doc.section("world"), spec);
  return spec;
}

std::string error_of(const std::string& yaml) {
  try {
    spec_of(yaml);
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

TEST(WorldSpec, DefaultsAreValid) {
  WorldSpec spec;
  EXPECT_NO_THROW(config::validate(spec));
  EXPECT_TRUE(spec.ground);
}

TEST(WorldSpec, ParsesTheIssueSchema) {
  WorldSpec spec = spec_of(R"(
world:
  ground: true
  obstacles:
    - {type: cylinder, center: [25, -3.5], radius: 1.0, height: 20}
    - {type: box, center: [30, 0, 10], size: [0.5, 42, 20], yaw_deg: 0}
)");
  ASSERT_EQ(spec.obstacles.size(), 2u);
  World w(spec);
  const Obstacle& cyl = w.obstacles()[0];
  EXPECT_EQ(cyl.shape, Obstacle::Shape::kCylinder);
  EXPECT_DOUBLE_EQ(cyl.center.z(), 10.0);  // standing on the ground: z = height / 2
  EXPECT_DOUBLE_EQ(cyl.half_extents.x(), 1.0);
  const Obstacle& box = w.obstacles()[1];
  EXPECT_EQ(box.shape, Obstacle::Shape::kBox);
  EXPECT_TRUE(box.half_extents.isApprox(Eigen::Vector3d(0.25, 21, 10)));
  EXPECT_EQ(box.name, "obstacle 1 (box)");
}

TEST(WorldSpec, TwoElementBoxCentreStandsOnTheGround) {
  World w(spec_of("world: {obstacles: [{type: box, center: [1, 2], size: [1, 1, 4]}]}"));
  EXPECT_TRUE(w.obstacles()[0].center.isApprox(Eigen::Vector3d(1, 2, 2)));
}

TEST(WorldSpec, UnknownTypeNamesFileLineAndKey) {
  std::string e = error_of("world:\n  obstacles:\n    - {type: cone, center: [1, 2], radius: 1}\n");
  EXPECT_NE(e.find("w.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("world.obstacles[0].type"), std::string::npos) << e;
  EXPECT_NE(e.find("cone"), std::string::npos) << e;
}

TEST(WorldSpec, NegativeRadiusNamesFileLineAndKey) {
  std::string e = error_of(
      "world:\n  obstacles:\n    - {type: box, center: [0, 0], size: [1, 1, 1]}\n"
      "    - type: cylinder\n      center: [1, 2]\n      radius: -1\n      height: 3\n");
  EXPECT_NE(e.find("w.yaml:6"), std::string::npos) << e;
  EXPECT_NE(e.find("world.obstacles[1].radius"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

TEST(WorldSpec, WrongSizesAreErrors) {
  std::string e = error_of("world:\n  obstacles:\n    - {type: box, center: [0, 0], size: [1, 1]}\n");
  EXPECT_NE(e.find("w.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("world.obstacles[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("size"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: box, center: [0, 0], size: [1, 1, 1, 1]}]}");
  EXPECT_NE(e.find("size"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: box, center: [0, 0], size: [1, -1, 1]}]}");
  EXPECT_NE(e.find("world.obstacles[0].size"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: box, center: [0], size: [1, 1, 1]}]}");
  EXPECT_NE(e.find("center"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: cylinder, center: [0, 0], radius: 1}]}");
  EXPECT_NE(e.find("height"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: cylinder, center: [0, 0], radius: 1, height: 2, size: [1, 1, 1]}]}");
  EXPECT_NE(e.find("size"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: box, center: [0, 0], size: [1, 1, 1], radius: 2}]}");
  EXPECT_NE(e.find("radius"), std::string::npos) << e;
  e = error_of("world: {obstacles: [{type: box, center: [0, 0], size: [1, 1, 1], colour: red}]}");
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(WorldFiles, PaperWorldsLoad) {
  WorldSpec w1 = load_world_file(source_dir() + "/config/worlds/world1.yaml");
  EXPECT_EQ(w1.name, "world1");
  ASSERT_EQ(w1.obstacles.size(), 4u);
  World world1(w1);
  for (const Obstacle& o : world1.obstacles()) {
    EXPECT_TRUE(o.half_extents.isApprox(Eigen::Vector3d(1.0, 0.5, 12.5))) << o.name;
    EXPECT_DOUBLE_EQ(o.center.z(), 12.5);
  }
  EXPECT_TRUE(world1.obstacles()[0].center.isApprox(Eigen::Vector3d(17.5, 0, 12.5)));

  World world2(load_world_file(source_dir() + "/config/worlds/world2.yaml"));
  // The U-wall's outer extents: back wall x 34.0–34.2, arms from x 22 to 39.2, y −22.2 … 22.
  Eigen::AlignedBox3d all;
  for (const Obstacle& o : world2.obstacles()) all.extend(o.aabb());
  EXPECT_NEAR(all.min().x(), 22.0, 1e-9);
  EXPECT_NEAR(all.max().x(), 39.2, 1e-9);
  EXPECT_NEAR(all.min().y(), -22.2, 1e-9);
  EXPECT_NEAR(all.max().y(), 22.0, 1e-9);
  EXPECT_NEAR(all.max().z(), 25.0, 1e-9);
  // Inside the U, on the centre line, the back wall is 34 m ahead of the start.
  EXPECT_NEAR(world2.raycast({0, 0, 5}, {1, 0, 0}, 100.0), 34.0, 1e-9);
  EXPECT_NEAR(world2.clearance({30, 20, 5}), 0.8, 1e-9);   // thin arm's inner face y = 20.8
  EXPECT_NEAR(world2.clearance({24, 20, 5}), 0.8, 1e-9);   // thick part adds outside only

  World full(load_world_file(source_dir() + "/config/worlds/world1_full.yaml"));
  EXPECT_EQ(full.obstacles().size(), 9u);
}

TEST(WorldFiles, MissingWorldKeyIsAnError) {
  EXPECT_THROW(load_world_file(source_dir() + "/config/camera.yaml"), config::Error);
}

World pillar_world() {
  return World(spec_of(R"(
world:
  obstacles:
    - {type: box, center: [17.5, 0], size: [2, 1, 25]}
    - {type: cylinder, center: [7, 0], radius: 1.5, height: 2}
    - {type: box, center: [0, 20, 0.5], size: [2, 1, 1], yaw_deg: 90}
    - {type: sphere, center: [0, -20, 5], radius: 2}
)"));
}

TEST(Clearance, KnownPoints) {
  World w = pillar_world();
  int nearest = -9;
  EXPECT_NEAR(w.clearance({10, 0, 12}, &nearest), 6.5, 1e-12);  // pillar face at x = 16.5
  EXPECT_EQ(nearest, 0);
  EXPECT_NEAR(w.clearance({15.5, 1.5, 5}), std::sqrt(2.0), 1e-12);  // edge at (16.5, 0.5)
  EXPECT_NEAR(w.clearance({17.5, 0, 5}), -0.5, 1e-12);              // inside: half the y size
  EXPECT_NEAR(w.clearance({17.5, 0, 30}), 5.0, 1e-12);              // above the top
  EXPECT_NEAR(w.clearance({10, 0, 1}, &nearest), 1.5, 1e-12);       // fountain side
  EXPECT_EQ(nearest, 1);
  EXPECT_NEAR(w.clearance({7, 0, 3}), 1.0, 1e-12);                  // fountain top
  EXPECT_NEAR(w.clearance({9.5, 0, 4}), std::hypot(1.0, 2.0), 1e-12);  // fountain rim
  EXPECT_NEAR(w.clearance({0, 22, 0.5}), 1.0, 1e-12);               // yawed box: 1 m along y now
  EXPECT_NEAR(w.clearance({0.75, 20, 0.5}), 0.25, 1e-12);
  EXPECT_NEAR(w.clearance({0, -20, 9}), 2.0, 1e-12);                // sphere
  EXPECT_EQ(World(WorldSpec{}).clearance({0, 0, 0}), kInf);
}

TEST(Clearance, HorizontalSlice) {
  World w = pillar_world();
  EXPECT_NEAR(w.clearance_2d(10, 0, 5), 6.5, 1e-12);
  EXPECT_EQ(w.clearance_2d(17.5, 0, 30), kInf);  // above every obstacle
  EXPECT_NEAR(w.clearance_2d(17.5, 3, 24), 2.5, 1e-12);  // the pillar's slice near its top
  EXPECT_NEAR(w.clearance_2d(7, 3, 1), 1.5, 1e-12);
  EXPECT_NEAR(w.clearance_2d(3, -20, 5), 1.0, 1e-12);           // sphere's equator
  EXPECT_NEAR(w.clearance_2d(0, -23, 6.2), 3.0 - 1.6, 1e-12);   // slice radius sqrt(4 − 1.44)
}

TEST(Raycast, HitsTheNearestPrimitive) {
  World w = pillar_world();
  int hit = -9;
  EXPECT_NEAR(w.raycast({0, 0, 5}, {1, 0, 0}, 100, &hit), 16.5, 1e-12);
  EXPECT_EQ(hit, 0);
  EXPECT_NEAR(w.raycast({0, 0, 1}, {1, 0, 0}, 100, &hit), 5.5, 1e-12);  // fountain first
  EXPECT_EQ(hit, 1);
  EXPECT_NEAR(w.raycast({0, 0, 1}, {2, 0, 0}, 100), 2.75, 1e-12);       // t in units of |d|
  EXPECT_EQ(w.raycast({0, 0, 1}, {1, 0, 0}, 5.0), kInf);                // beyond t_max
  EXPECT_NEAR(w.raycast({50, 0, 4}, {0, 0, -1}, 100, &hit), 4.0, 1e-12);  // ground
  EXPECT_EQ(hit, -1);
  EXPECT_NEAR(w.raycast({7, 0, 10}, {0, 0, -1}, 100, &hit), 8.0, 1e-12);  // fountain top cap
  EXPECT_EQ(hit, 1);
  EXPECT_NEAR(w.raycast({0, -10, 5}, {0, -1, 0}, 100), 8.0, 1e-12);     // sphere
  EXPECT_EQ(w.raycast({17.5, 0, 5}, {1, 0, 0}, 0.5 + 1e-9), kInf);       // from inside: nothing
  // Grazing the pillar's side face exactly still counts (closed solids).
  EXPECT_NEAR(w.raycast({0, 0.5, 5}, {1, 0, 0}, 100), 16.5, 1e-12);
  EXPECT_EQ(w.raycast({0, 0.5 + 1e-9, 5}, {1, 0, 0}, 40), kInf);
}

TEST(Bullet, StaticBodiesCarryTheirNames) {
  World w = pillar_world();
  btDiscreteDynamicsWorld& dyn = w.dynamics();
  ASSERT_EQ(dyn.getNumCollisionObjects(), 5);  // four obstacles + the ground
  std::vector<std::string> names;
  for (int i = 0; i < dyn.getNumCollisionObjects(); ++i) names.push_back(w.name_of(dyn.getCollisionObjectArray()[i]));
  EXPECT_EQ(names[0], "obstacle 0 (box)");
  EXPECT_EQ(names[1], "obstacle 1 (cylinder)");
  EXPECT_EQ(names[3], "obstacle 3 (sphere)");
  EXPECT_EQ(names[4], "ground");
  btCollisionObject stranger;
  EXPECT_EQ(w.name_of(&stranger), "");
  EXPECT_EQ(w.index_of(&stranger), -2);
}

TEST(Bullet, ContactWithAnObstacleIsReportedByName) {
  World w = pillar_world();
  btSphereShape ball(0.3);
  btRigidBody::btRigidBodyConstructionInfo info(1.0, nullptr, &ball);
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(btVector3(16.4, 0, 5));  // 0.2 m into the pillar's face
  btRigidBody body(info);
  w.dynamics().addRigidBody(&body);
  w.dynamics().performDiscreteCollisionDetection();
  std::vector<std::string> touched;
  btDispatcher* d = w.dynamics().getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    const btCollisionObject* other = m->getBody0() == &body ? m->getBody1() : m->getBody0();
    touched.push_back(w.name_of(other));
  }
  w.dynamics().removeRigidBody(&body);
  ASSERT_EQ(touched.size(), 1u);
  EXPECT_EQ(touched[0], "obstacle 0 (box)");
}

}  // namespace
}  // namespace detour::sim
