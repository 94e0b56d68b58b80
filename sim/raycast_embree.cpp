// `embree` backend: an Embree 3 BVH built from the same primitives. Boxes and the ground are
// triangles (planar, so exact up to float rounding); cylinders and spheres are user geometry that
// calls the analytic tests, or, with embree_cylinder_segments = N, cylinders become N-sided prisms
// (inscribed: depth errors up to r·(1 − cos(π/N)) — measured by camera_bench).
#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "sim/raycast_backends.hpp"
#include "sim/raycast_primitives.hpp"

namespace detour::sim {
namespace {

constexpr float kGroundHalfSize = 1000.0f;  // the ground quad, centred on the obstacles

struct Analytic {
  std::vector<Obstacle> prims;  // cylinders and spheres, by primID
};

void analytic_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* a = static_cast<const Analytic*>(args->geometryUserPtr);
  Eigen::AlignedBox3d b = a->prims[args->primID].aabb();
  RTCBounds* out = args->bounds_o;
  out->lower_x = std::nextafter(static_cast<float>(b.min().x()), -INFINITY);
  out->lower_y = std::nextafter(static_cast<float>(b.min().y()), -INFINITY);
  out->lower_z = std::nextafter(static_cast<float>(b.min().z()), -INFINITY);
  out->upper_x = std::nextafter(static_cast<float>(b.max().x()), INFINITY);
  out->upper_y = std::nextafter(static_cast<float>(b.max().y()), INFINITY);
  out->upper_z = std::nextafter(static_cast<float>(b.max().z()), INFINITY);
}

void analytic_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* a = static_cast<const Analytic*>(args->geometryUserPtr);
  const Obstacle& ob = a->prims[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned n = args->N;
    Eigen::Vector3d o(RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i));
    Eigen::Vector3d d(RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i));
    float tfar = RTCRayN_tfar(ray, n, i);
    double t = ob.intersect(o, d, tfar);
    if (!(t >= RTCRayN_tnear(ray, n, i) && t < tfar)) continue;
    RTCRayN_tfar(ray, n, i) = static_cast<float>(t);
    RTCHitN_Ng_x(hit, n, i) = 0.0f;  // no shading here: the normal is not needed
    RTCHitN_Ng_y(hit, n, i) = 0.0f;
    RTCHitN_Ng_z(hit, n, i) = 1.0f;
    RTCHitN_u(hit, n, i) = 0.0f;
    RTCHitN_v(hit, n, i) = 0.0f;
    RTCHitN_primID(hit, n, i) = args->primID;
    RTCHitN_geomID(hit, n, i) = args->geomID;
    RTCHitN_instID(hit, n, i, 0) = args->context->instID[0];
  }
}

class EmbreeCaster final : public RayCaster {
 public:
  EmbreeCaster(const World& world, int cylinder_segments) {
    device_ = rtcNewDevice("threads=1,verbose=0");
    if (!device_) throw std::runtime_error("embree: rtcNewDevice failed");
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);

    std::vector<Eigen::Vector3f> verts;
    std::vector<std::array<unsigned, 3>> tris;
    Eigen::AlignedBox3d all;
    for (const Obstacle& o : world.obstacles()) {
      all.extend(o.aabb());
      if (o.shape == Obstacle::Shape::kBox) {
        add_box(o, &verts, &tris);
      } else if (o.shape == Obstacle::Shape::kCylinder && cylinder_segments > 0) {
        add_prism(o, cylinder_segments, &verts, &tris);
      } else {
        analytic_.prims.push_back(o);
      }
    }
    if (world.has_ground()) {
      Eigen::Vector2f c = Eigen::Vector2f::Zero();
      if (!all.isEmpty()) c = all.center().head<2>().cast<float>();
      unsigned b = static_cast<unsigned>(verts.size());
      const float h = kGroundHalfSize;
      verts.push_back({c.x() - h, c.y() - h, 0.0f});
      verts.push_back({c.x() + h, c.y() - h, 0.0f});
      verts.push_back({c.x() + h, c.y() + h, 0.0f});
      verts.push_back({c.x() - h, c.y() + h, 0.0f});
      tris.push_back({b, b + 1, b + 2});
      tris.push_back({b, b + 2, b + 3});
    }
    if (!tris.empty()) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), verts.size()));
      for (std::size_t i = 0; i < verts.size(); ++i)
        for (int j = 0; j < 3; ++j) vb[3 * i + j] = verts[i][j];
      auto* ib = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
      for (std::size_t i = 0; i < tris.size(); ++i)
        for (int j = 0; j < 3; ++j) ib[3 * i + j] = tris[i][j];
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    if (!analytic_.prims.empty()) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(analytic_.prims.size()));
      rtcSetGeometryUserData(g, &analytic_);
      rtcSetGeometryBoundsFunction(g, analytic_bounds, nullptr);
      rtcSetGeometryIntersectFunction(g, analytic_intersect);
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
    if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw std::runtime_error("embree: scene build failed");
  }

  ~EmbreeCaster() override {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }

  void begin_frame(const Frame& f) override { f_ = f; }

  void cast_rows(int slot, int stride, float* depth) override {
    const Intrinsics& k = f_.k;
    const Eigen::Vector3f o = f_.world_from_camera.translation().cast<float>();
    const Eigen::Matrix3d r = f_.world_from_camera.linear();
    const float t_max = static_cast<float>(f_.max_range);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    const Eigen::Vector3f col0 = (r.col(0) / k.fx).cast<float>();
    for (int v = slot; v < k.height; v += stride) {
      const double y = (v - k.cy) / k.fy;
      // Direction of pixel u: row + u·col0, with row holding the −cx/fx term.
      const Eigen::Vector3f row = (r.col(1) * y + r.col(2) - r.col(0) * (k.cx / k.fx)).cast<float>();
      float* out = depth + static_cast<std::size_t>(v) * k.width;
      for (int u0 = 0; u0 < k.width; u0 += 16) {
        for (int i = 0; i < 16; ++i) {
          const int u = u0 + i;
          valid[i] = u < k.width ? -1 : 0;
          const float fu = static_cast<float>(u);
          rh.ray.org_x[i] = o.x(), rh.ray.org_y[i] = o.y(), rh.ray.org_z[i] = o.z();
          rh.ray.dir_x[i] = row.x() + fu * col0.x();
          rh.ray.dir_y[i] = row.y() + fu * col0.y();
          rh.ray.dir_z[i] = row.z() + fu * col0.z();
          rh.ray.tnear[i] = 0.0f;
          rh.ray.tfar[i] = t_max;
          rh.ray.time[i] = 0.0f;
          rh.ray.mask[i] = 0xFFFFFFFFu;
          rh.ray.id[i] = static_cast<unsigned>(i);
          rh.ray.flags[i] = 0;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene_, &context, &rh);
        const int n = std::min(16, k.width - u0);
        for (int i = 0; i < n; ++i) out[u0 + i] = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar[i] : 0.0f;
      }
    }
  }

 private:
  static void add_box(const Obstacle& o, std::vector<Eigen::Vector3f>* verts, std::vector<std::array<unsigned, 3>>* tris) {
    const unsigned b = static_cast<unsigned>(verts->size());
    const Eigen::Matrix3d r = o.rotation();
    for (int i = 0; i < 8; ++i) {
      Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
      verts->push_back((o.center + r * s.cwiseProduct(o.half_extents)).cast<float>());
    }
    // Two triangles per face; winding does not matter (no back-face culling).
    static const unsigned kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                          {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& f : kFaces) {
      tris->push_back({b + f[0], b + f[1], b + f[2]});
      tris->push_back({b + f[0], b + f[2], b + f[3]});
    }
  }

  static void add_prism(const Obstacle& o, int n, std::vector<Eigen::Vector3f>* verts,
                        std::vector<std::array<unsigned, 3>>* tris) {
    const unsigned b = static_cast<unsigned>(verts->size());
    const double r = o.half_extents.x(), h = o.half_extents.z();
    for (int i = 0; i < n; ++i) {
      double a = 2.0 * M_PI * i / n;
      for (double z : {-h, h}) verts->push_back((o.center + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z)).cast<float>());
    }
    verts->push_back((o.center - Eigen::Vector3d(0, 0, h)).cast<float>());
    verts->push_back((o.center + Eigen::Vector3d(0, 0, h)).cast<float>());
    const unsigned bottom = b + 2 * n, top = bottom + 1;
    for (int i = 0; i < n; ++i) {
      unsigned j = (i + 1) % n;
      unsigned lo_i = b + 2 * i, hi_i = lo_i + 1, lo_j = b + 2 * j, hi_j = lo_j + 1;
      tris->push_back({lo_i, lo_j, hi_j});
      tris->push_back({lo_i, hi_j, hi_i});
      tris->push_back({bottom, lo_j, lo_i});
      tris->push_back({top, hi_i, hi_j});
    }
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  Analytic analytic_;
  Frame f_;
};

}  // namespace

std::unique_ptr<RayCaster> make_embree_caster(const World& world, int cylinder_segments) {
  return std::make_unique<EmbreeCaster>(world, cylinder_segments);
}

}  // namespace detour::sim
