// Factories of the depth camera's ray casting backends (one sim/raycast_<name>.cpp each).
#pragma once

#include <memory>

#include "sim/camera.hpp"

namespace detour::sim {

// Exact analytic intersection; obstacles culled per frame by range and by their image rectangle.
std::unique_ptr<RayCaster> make_exact_caster(const World& world);
// Stock btCollisionWorld::rayTest; one collision world per thread (Bullet is not thread-safe).
std::unique_ptr<RayCaster> make_bullet_caster(const World& world, int threads);
#ifdef DETOUR_HAVE_EMBREE
// Embree BVH: boxes and the ground as triangles, cylinders/spheres as exact user geometry.
std::unique_ptr<RayCaster> make_embree_caster(const World& world, int cylinder_segments);
#endif

}  // namespace detour::sim
