// Forward depth camera: mount, intrinsics, threads, range limits and noise around a RayCaster.
#include "sim/camera.hpp"

#include <cmath>
#include <cstdio>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "sim/raycast_backends.hpp"

namespace detour::sim {

std::string CameraOptions::check() const {
  if (min_range_m >= max_range_m) return "min_range_m must be < max_range_m";
  // Millimetres in 16 bits end at 65.535 m: a longer range would be clamped without a word.
  if (encoding != "float32_m" && max_range_m > 65.535) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "max_range_m %g m is beyond the 65.535 m of encoding %s (use float32_m)", max_range_m,
                  encoding.c_str());
    return buf;
  }
  return "";
}

Intrinsics intrinsics_from_fov(int width, int height, double hfov_deg, double vfov_deg) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  // The FOV spans the outer pixel edges; pixel centres sit at integer indices.
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  k.fy = 0.5 * height / std::tan(0.5 * vfov_deg * M_PI / 180.0);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitY();  // right
  r.col(1) = -Eigen::Vector3d::UnitZ();  // down
  r.col(2) = Eigen::Vector3d::UnitX();   // forward
  return r;
}

bool embree_available() {
#ifdef DETOUR_HAVE_EMBREE
  return true;
#else
  return false;
#endif
}

std::unique_ptr<RayCaster> make_ray_caster(const std::string& backend, const World& world, int threads,
                                           int embree_cylinder_segments) {
  if (backend == "exact") return make_exact_caster(world);
  if (backend == "bullet") return make_bullet_caster(world, threads);
  if (backend == "embree") {
#ifdef DETOUR_HAVE_EMBREE
    return make_embree_caster(world, embree_cylinder_segments);
#else
    throw config::Error("camera.backend: 'embree' is not available (detour was built without Embree)");
#endif
  }
  throw config::Error("camera.backend: unknown backend '" + backend + "'");
}

// Runs job(0) on the caller and job(1 .. n-1) on n-1 parked threads, and waits for all.
class DepthCamera::Workers {
 public:
  explicit Workers(int n) {
    for (int slot = 1; slot < n; ++slot) threads_.emplace_back([this, slot] { loop(slot); });
  }
  ~Workers() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    start_.notify_all();
    for (auto& t : threads_) t.join();
  }
  void run(const std::function<void(int)>& job) {
    {
      std::lock_guard<std::mutex> lock(m_);
      job_ = &job;
      pending_ = static_cast<int>(threads_.size());
      ++generation_;
    }
    start_.notify_all();
    job(0);
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
  }

 private:
  void loop(int slot) {
    std::uint64_t seen = 0;
    for (;;) {
      const std::function<void(int)>* job;
      {
        std::unique_lock<std::mutex> lock(m_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        job = job_;
      }
      (*job)(slot);
      std::lock_guard<std::mutex> lock(m_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
  std::mutex m_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

DepthCamera::DepthCamera(const CameraOptions& options, const World& world)
    : options_(options),
      k_(intrinsics_from_fov(options.width, options.height, options.hfov_deg, options.vfov_deg)),
      caster_(make_ray_caster(options.backend, world, options.threads, options.embree_cylinder_segments)),
      rng_(static_cast<std::uint64_t>(options.noise.seed)),
      workers_(options.threads > 1 ? std::make_unique<Workers>(options.threads) : nullptr) {
  if (std::string p = options.check(); !p.empty()) throw config::Error("camera: " + p);
  // Pan about body z, then tilt about the panned y axis (positive pitch about +y looks down).
  Eigen::Matrix3d mount = (Eigen::AngleAxisd(options.mount_yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(options.mount_pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()))
                              .matrix();
  body_from_camera_.setIdentity();
  body_from_camera_.linear() = mount * body_from_optical();
  body_from_camera_.translation() =
      Eigen::Vector3d(options.mount_xyz_m[0], options.mount_xyz_m[1], options.mount_xyz_m[2]);
}

DepthCamera::~DepthCamera() = default;

void DepthCamera::render(const Eigen::Isometry3d& world_from_body, DepthFrame* frame) {
  RayCaster::Frame f;
  f.world_from_camera = world_from_body * body_from_camera_;
  f.k = k_;
  f.max_range = options_.max_range_m;

  mapper::copy_pinhole(k_, *frame);
  frame->min_range = options_.min_range_m;
  frame->max_range = options_.max_range_m;
  frame->position = f.world_from_camera.translation();
  frame->orientation = Eigen::Quaterniond(f.world_from_camera.linear()).normalized();
  frame->depth_m.assign(static_cast<std::size_t>(k_.width) * k_.height, 0.0f);

  caster_->begin_frame(f);
  float* depth = frame->depth_m.data();
  int n = options_.threads;
  if (!workers_) {
    caster_->cast_rows(0, 1, depth);
  } else {
    workers_->run([&](int slot) { caster_->cast_rows(slot, n, depth); });
  }

  // Range limits and noise run here, in one thread, so a seed gives the same frames whatever
  // the thread count.
  const float lo = static_cast<float>(options_.min_range_m), hi = static_cast<float>(options_.max_range_m);
  const bool noisy = options_.noise.enabled;
  const double noise_scale = options_.noise.subpixel / (k_.fx * options_.noise.baseline_m);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (float& z : frame->depth_m) {
    if (z <= 0.0f) continue;
    if (noisy) z = static_cast<float>(z + gauss(rng_) * z * z * noise_scale);
    if (z < lo || z > hi) z = 0.0f;
  }
}

}  // namespace detour::sim
