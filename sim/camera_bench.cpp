// Depth camera benchmark (`tools/bench camera`): frames/s and rays/s of every ray casting backend
// at three resolutions with 1 and 2 threads, and each backend's depth error against the exact
// brute-force reference (World::raycast), over world1 pillars + world2 U-wall + fountain + ground.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sim/camera.hpp"
#include "sim/camera_testkit.hpp"

namespace {

using detour::sim::CameraOptions;
using detour::sim::DepthCamera;
using detour::sim::DepthFrame;
using detour::sim::World;
using detour::sim::WorldSpec;

constexpr double kTargetFps = 60.0;       // at 424 × 240 on one thread
constexpr double kTargetP99Mm = 5.0;      // against exact intersection
constexpr double kMinSeconds = 0.6;       // timing window per configuration

std::string source_dir() {
  const char* env = std::getenv("DETOUR_SOURCE_DIR");
  return env ? env : DETOUR_SOURCE_DIR_FALLBACK;
}

WorldSpec scene() {
  WorldSpec s = detour::sim::load_world_file(source_dir() + "/config/worlds/world1.yaml");
  for (const auto& o : detour::sim::load_world_file(source_dir() + "/config/worlds/world2.yaml").obstacles)
    s.obstacles.push_back(o);
  detour::sim::ObstacleSpec fountain;  // world1_full's fountain: the one cylinder
  fountain.type = "cylinder";
  fountain.name = "fountain";
  fountain.center = {7, 0};
  fountain.radius = 1.5;
  fountain.height = 2;
  s.obstacles.push_back(fountain);
  s.name = "world1+world2+fountain";
  return s;
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw_deg, double pitch_deg = 0) {
  return detour::sim::testkit::body_pose(x, y, z, yaw_deg, pitch_deg);
}

// Views along the missions: fountain, pillars head-on and oblique, the U-wall's corners and
// arms, and two pitched views where the ground fills the lower image.
const std::vector<Eigen::Isometry3d>& poses() {
  static const std::vector<Eigen::Isometry3d> p{
      pose(0, 0, 1.5, 0),       pose(10, 0, 5, 0),          pose(20, 2, 5, 25, 8),
      pose(28, 15, 4, 60, 10),  pose(30, -12, 6, -45, 25), pose(26, 0, 5, 5, 15),
  };
  return p;
}

struct Errors {
  double p99_mm = 0, max_mm = 0;
  double mismatch_pct = 0;  // pixels where exactly one of backend and reference has a return
};

Errors errors_of(const World& world, const CameraOptions& opts) {
  DepthCamera cam(opts, world);
  DepthFrame f;
  std::vector<double> err;
  long mismatched = 0, total = 0;
  for (const auto& p : poses()) {
    cam.render(p, &f);
    const Eigen::Matrix3d r = f.orientation.toRotationMatrix();
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u) {
        double ref = detour::sim::testkit::reference_depth(world, f, r, u, v);
        double got = f.at(u, v);
        ++total;
        if ((ref > 0) != (got > 0)) ++mismatched;
        else if (ref > 0) err.push_back(std::abs(got - ref) * 1000.0);
      }
  }
  Errors e;
  if (!err.empty()) {
    std::sort(err.begin(), err.end());
    e.p99_mm = err[static_cast<std::size_t>(0.99 * (err.size() - 1))];
    e.max_mm = err.back();
  }
  e.mismatch_pct = 100.0 * mismatched / std::max(1L, total);
  return e;
}

double fps_of(const World& world, const CameraOptions& opts) {
  DepthCamera cam(opts, world);
  DepthFrame f;
  cam.render(poses()[0], &f);  // warm-up
  using clock = std::chrono::steady_clock;
  auto start = clock::now();
  int frames = 0;
  double elapsed = 0;
  while (elapsed < kMinSeconds || frames < static_cast<int>(poses().size())) {
    cam.render(poses()[frames % poses().size()], &f);
    ++frames;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  }
  return frames / elapsed;
}

struct Result {
  double fps1 = 0, fps2 = 0;
  Errors err;
};

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = std::string(DETOUR_BIN_DIR_FALLBACK) + "/bench/camera.json";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else {
      std::fprintf(stderr, "usage: camera_bench [--out FILE]\n");
      return 2;
    }
  }

  World world(scene());
  std::vector<std::string> backends{"bullet", "exact"};
  if (detour::sim::embree_available()) backends.push_back("embree");
  const std::vector<std::pair<int, int>> sizes{{848, 480}, {424, 240}, {212, 120}};

  std::map<std::string, std::map<std::string, Result>> results;
  for (const auto& b : backends)
    for (const auto& [w, h] : sizes) {
      CameraOptions o;
      o.backend = b;
      o.width = w;
      o.height = h;
      Result r;
      r.err = errors_of(world, o);
      o.threads = 1;
      r.fps1 = fps_of(world, o);
      o.threads = 2;
      r.fps2 = fps_of(world, o);
      results[b][std::to_string(w) + "x" + std::to_string(h)] = r;
      std::fprintf(stderr, "camera_bench: %s %dx%d done\n", b.c_str(), w, h);
    }

  // The default is the first backend (in order of preference: no optional dependency first)
  // that meets the target.
  std::string chosen = "none";
  for (const std::string& b : {std::string("exact"), std::string("embree"), std::string("bullet")}) {
    auto it = results.find(b);
    if (it == results.end()) continue;
    const Result& r = it->second.at("424x240");
    if (r.fps1 >= kTargetFps && r.err.p99_mm <= kTargetP99Mm) {
      chosen = b;
      break;
    }
  }

  std::printf("## Depth camera ray casting (%s, %zu poses, range 10 m, FOV 87x58)\n\n", world.name().c_str(),
              poses().size());
  std::printf("| backend | resolution | 1 thread fps | 1 thread Mrays/s | 2 threads fps | 2 threads Mrays/s | "
              "p99 err mm | max err mm | return mismatch %% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& b : backends)
    for (const auto& [w, h] : sizes) {
      const Result& r = results[b][std::to_string(w) + "x" + std::to_string(h)];
      double rays = static_cast<double>(w) * h / 1e6;
      std::printf("| %s | %dx%d | %s | %s | %s | %s | %s | %s | %s |\n", b.c_str(), w, h, fmt(r.fps1, 1).c_str(),
                  fmt(r.fps1 * rays, 2).c_str(), fmt(r.fps2, 1).c_str(), fmt(r.fps2 * rays, 2).c_str(),
                  fmt(r.err.p99_mm, 3).c_str(), fmt(r.err.max_mm, 3).c_str(), fmt(r.err.mismatch_pct, 3).c_str());
    }
  std::printf("\nTarget: >= %.0f frames/s at 424x240 on one thread with p99 error <= %.0f mm. Default backend: %s.\n",
              kTargetFps, kTargetP99Mm, chosen.c_str());
  if (results.count("embree")) {
    double e = results["embree"]["424x240"].fps1, x = results["exact"]["424x240"].fps1;
    std::printf("Embree (reference fast ray caster) vs exact at 424x240, 1 thread: %.2fx.\n", e / x);
    // Embree's triangulated cylinders are approximate: measure that option too.
    for (int segments : {16, 64}) {
      CameraOptions o;
      o.backend = "embree";
      o.embree_cylinder_segments = segments;
      Errors err = errors_of(world, o);
      std::printf("Embree with the fountain cylinder as a %d-sided prism: p99 %.3f mm, max %.3f mm, mismatch %.3f %%.\n",
                  segments, err.p99_mm, err.max_mm, err.mismatch_pct);
    }
  }

  std::ostringstream js;
  js << "{";
  for (const auto& b : backends) {
    js << "\"" << b << "\": {";
    bool first = true;
    for (const auto& [w, h] : sizes) {
      const Result& r = results[b][std::to_string(w) + "x" + std::to_string(h)];
      js << (first ? "" : ", ") << "\"" << w << "x" << h << "\": {\"threads1_fps\": " << fmt(r.fps1, 2)
         << ", \"threads2_fps\": " << fmt(r.fps2, 2) << ", \"p99_err_mm\": " << fmt(r.err.p99_mm, 4)
         << ", \"max_err_mm\": " << fmt(r.err.max_mm, 4) << "}";
      first = false;
    }
    js << "}, ";
  }
  js << "\"default_backend\": \"" << chosen << "\"}\n";
  std::filesystem::path p(out);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream(out) << js.str();
  std::fprintf(stderr, "camera_bench: wrote %s\n", out.c_str());
  return 0;
}
