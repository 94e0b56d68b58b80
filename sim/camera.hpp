// Forward depth camera (D435-like): pinhole intrinsics from the field of view, depth along the
// optical axis by ray casting the world's primitives, optional stereo-like noise.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "components/core/depth_codec.hpp"  // the DEPTH_IMAGE encodings camera.encoding names
#include "sim/world.hpp"

namespace detour::sim {

// Stereo depth noise σ(z) = z²·subpixel / (fx·baseline), Gaussian, off by default.
struct CameraNoiseOptions {
  bool enabled = false;     // add noise to every return
  double subpixel = 0.08;   // disparity error, pixels
  double baseline_m = 0.05; // stereo baseline
  int seed = 1;             // fixed so runs repeat

  template <class V>
  void visit(V& v) {
    v.param("enabled", enabled, "add depth noise");
    v.param("subpixel", subpixel, 0.0, 2.0, "px", "disparity error s in sigma = z^2 s / (f B)");
    v.param("baseline_m", baseline_m, 0.001, 1.0, "m", "stereo baseline B");
    v.param("seed", seed, 0, 2147483647, "", "noise random seed");
  }
};

// The `camera` section.
struct CameraOptions {
  std::string backend = "exact";  // exact | bullet | embree (see sim/camera_bench.cpp)
  int width = 424;                // pixels
  int height = 240;               // pixels
  double hfov_deg = 87.0;         // horizontal field of view
  double vfov_deg = 58.0;         // vertical field of view
  double rate_hz = 30.0;          // frames per second (the simulator schedules render())
  double min_range_m = 0.2;       // closer returns read 0
  double max_range_m = 10.0;      // farther returns read 0
  std::vector<double> mount_xyz_m{0.1, 0.0, 0.0};  // optical centre in the body frame (x fwd, y left, z up)
  double mount_pitch_deg = 0.0;   // tilt, positive looks down
  double mount_yaw_deg = 0.0;     // pan, positive looks left
  int threads = 1;                // ray-casting threads (rows interleaved)
  int embree_cylinder_segments = 0;  // embree: 0 = exact user geometry, else a prism of N sides
  std::string encoding = "uint16_mm_zstd";  // DEPTH_IMAGE bytes: uint16_mm_zstd | uint16_mm | float32_m
  CameraNoiseOptions noise;

  template <class V>
  void visit(V& v) {
    v.choice("backend", backend, {"exact", "bullet", "embree"},
             "ray caster: exact analytic (culled), Bullet rayTest, or Embree");
    v.param("width", width, 8, 4096, "px", "image width");
    v.param("height", height, 8, 4096, "px", "image height");
    v.param("hfov_deg", hfov_deg, 10.0, 170.0, "deg", "horizontal field of view");
    v.param("vfov_deg", vfov_deg, 10.0, 170.0, "deg", "vertical field of view");
    v.param("rate_hz", rate_hz, 0.1, 1000.0, "Hz", "frame rate");
    v.param("min_range_m", min_range_m, 0.0, 100.0, "m", "minimum depth; closer pixels read 0");
    v.param("max_range_m", max_range_m, 0.1, 1000.0, "m", "maximum depth; pixels with no return within it read 0");
    v.vec("mount_xyz_m", mount_xyz_m, 3, 3, -10.0, 10.0, "m", "camera position in the body frame");
    v.param("mount_pitch_deg", mount_pitch_deg, -90.0, 90.0, "deg", "camera tilt, positive looks down");
    v.param("mount_yaw_deg", mount_yaw_deg, -180.0, 180.0, "deg", "camera pan, positive looks left");
    v.param("threads", threads, 1, 8, "", "ray-casting threads");
    v.param("embree_cylinder_segments", embree_cylinder_segments, 0, 4096, "",
            "embree only: 0 = exact cylinders (user geometry), N = triangulated with N sides");
    v.choice("encoding", encoding, mapper::encoding_names(),
             "DEPTH_IMAGE bytes: millimetres compressed losslessly with zstd (smallest), raw millimetres, or float metres");
    v.section("noise", noise);
  }
  std::string check() const;
};

// Pinhole model: pixel (u, v) (integer indices, row v) looks along ((u - cx)/fx, (v - cy)/fy, 1)
// in the camera frame (x right, y down, z forward).
struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};
Intrinsics intrinsics_from_fov(int width, int height, double hfov_deg, double vfov_deg);

struct DepthFrame {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double min_range = 0, max_range = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();                 // camera origin, world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();    // world_from_camera
  std::vector<float> depth_m;  // row-major, z along the optical axis; 0 = no return
  float at(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
};

// The frame-to-frame part of a ray casting backend (sim/raycast_*.cpp).
class RayCaster {
 public:
  struct Frame {
    Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
    Intrinsics k;
    double max_range = 10.0;
  };
  virtual ~RayCaster() = default;
  // Once per frame, before any cast_rows, from the rendering thread.
  virtual void begin_frame(const Frame& f) = 0;
  // Fills rows slot, slot + stride, ... of `depth` (width × height) with the optical-axis depth of
  // the nearest hit within max_range, else 0. Distinct slots (< the threads given at
  // construction) may run at the same time.
  virtual void cast_rows(int slot, int stride, float* depth) = 0;
};

// Throws config::Error for a backend this build lacks (embree without Embree).
std::unique_ptr<RayCaster> make_ray_caster(const std::string& backend, const World& world, int threads,
                                           int embree_cylinder_segments = 0);
bool embree_available();

class DepthCamera {
 public:
  // `world` must outlive the camera; its obstacles are copied into the backend at construction.
  DepthCamera(const CameraOptions& options, const World& world);
  ~DepthCamera();

  const CameraOptions& options() const { return options_; }
  const Intrinsics& intrinsics() const { return k_; }
  const Eigen::Isometry3d& body_from_camera() const { return body_from_camera_; }
  double period_s() const { return 1.0 / options_.rate_hz; }

  // Renders one frame seen from the body pose (world_from_body, body x forward, z up).
  void render(const Eigen::Isometry3d& world_from_body, DepthFrame* frame);

 private:
  CameraOptions options_;
  Intrinsics k_;
  Eigen::Isometry3d body_from_camera_;
  std::unique_ptr<RayCaster> caster_;
  std::mt19937_64 rng_;
  class Workers;  // threads kept across frames: spawning per frame costs more than a small frame
  std::unique_ptr<Workers> workers_;
};

// Camera frame (x right, y down, z forward) expressed in a body frame (x forward, y left, z up),
// before any mount tilt.
Eigen::Matrix3d body_from_optical();

}  // namespace detour::sim
