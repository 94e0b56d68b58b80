// master_bench: the master in the kinematic closed loop (point mass, revealed map, A* stand-in planner)
// on the paper's worlds at 4 and 6 m/s; prints a Markdown table and writes JSON (--out FILE).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "planner/master/master_testkit.hpp"

namespace {

using detour::Mode;
using detour::PhotoRecord;
using detour::testkit::Box;
using detour::testkit::LoopConfig;
using detour::testkit::LoopResult;

struct Case {
  std::string world;
  double cruise;
  std::string yaw_mode;
  double fov_deg;
  bool refly;
};

std::vector<Box> world_boxes(const std::string& w) {
  // Geometry from the authors' repository (shared/paper.md): pillars 2 m along x, 1 m along y.
  auto pillar = [](double x, double y) { return Box{x - 1.0, x + 1.0, y - 0.5, y + 0.5}; };
  if (w == "box") return {{24, 26, -1, 1}};
  if (w == "world1") return {pillar(17.5, 0), pillar(35.5, 0), pillar(26, 6), pillar(26, -6)};
  if (w == "world2")
    return {{34.0, 34.2, -21.0, 20.8}, {22.0, 39.2, 20.8, 21.0}, {22.0, 39.2, -21.2, -21.0},
            {22.0, 27.0, 21.0, 22.0},  {22.0, 27.0, -22.2, -21.2}};
  return {};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path = "build/bench/master.json";
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--out") == 0) out_path = argv[i + 1];

  std::vector<Case> cases;
  for (const std::string w : {"box", "world1", "world2"})
    for (double v : {4.0, 6.0}) cases.push_back({w, v, "flight_direction", 87.0, false});
  cases.push_back({"world1", 4.0, "mission", 87.0, false});
  cases.push_back({"world1", 6.0, "mission", 87.0, false});
  cases.push_back({"box", 4.0, "flight_direction", 87.0, true});
  cases.push_back({"world1", 4.0, "flight_direction", 87.0, true});

  std::printf("| world | cruise | yaw | refly | done | time (s) | D_trv (m) | V_max | V̄ avoid | photos taken/reflown/missed | "
              "requests | paths acc/rej | steps in safety | collisions | step µs mean / p99 |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::string json = "{\n  \"name\": \"master\",\n  \"note\": \"kinematic point mass (accel 5 m/s^2), map revealed within 10 m "
                     "and an 87 deg forward field of view, grid A* stand-in planner replanning at 2 Hz; 20 Hz steps\",\n  \"cases\": [\n";
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const Case& c = cases[ci];
    LoopConfig cfg;
    detour::MissionSpec spec;
    spec.cruise_speed = c.cruise;
    spec.photo_spacing_m = 5.0;
    cfg.mission = detour::build_mission(spec);
    cfg.boxes = world_boxes(c.world);
    cfg.frame = detour::Grid2D(-10.0, -30.0, 0.2, 350, 300);
    cfg.fov_deg = c.fov_deg;
    cfg.opts.yaw_mode = c.yaw_mode;
    cfg.opts.refly_missed = c.refly;
    cfg.t_max = 400.0;
    const LoopResult r = detour::testkit::run_loop(cfg);
    int taken = 0, reflown = 0, missed = 0;
    for (const auto& p : r.photos) {
      taken += p.state == PhotoRecord::State::kTaken;
      reflown += p.state == PhotoRecord::State::kReflown;
      missed += p.state == PhotoRecord::State::kMissed;
    }
    const double mean_us = r.step_us.empty() ? 0.0
                                             : std::accumulate(r.step_us.begin(), r.step_us.end(), 0.0) / r.step_us.size();
    const double p99_us = percentile(r.step_us, 0.99);
    const double v_avoid = r.avoid_time > 0 ? r.avoid_distance / r.avoid_time : 0.0;
    std::printf("| %s | %.0f | %s | %s | %s | %.1f | %.1f | %.2f | %.2f | %d/%d/%d | %d | %d/%d | %d | %d | %.1f / %.1f |\n",
                c.world.c_str(), c.cruise, c.yaw_mode.c_str(), c.refly ? "yes" : "no", r.done ? "yes" : "NO", r.t,
                r.distance, r.max_speed, v_avoid, taken, reflown, missed, r.requests, r.paths_accepted, r.paths_rejected,
                r.steps_safety, r.steps_occupied, mean_us, p99_us);
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "    {\"world\": \"%s\", \"cruise\": %.1f, \"yaw_mode\": \"%s\", \"fov_deg\": %.0f, \"refly\": %s, "
                  "\"done\": %s, \"time_s\": %.2f, \"distance_m\": %.2f, \"v_max\": %.3f, \"v_mean_avoiding\": %.3f, "
                  "\"photos_taken\": %d, \"photos_reflown\": %d, \"photos_missed\": %d, \"requests\": %d, "
                  "\"paths_accepted\": %d, \"paths_rejected\": %d, \"steps_in_safety_zone\": %d, \"collisions\": %d, "
                  "\"step_us_mean\": %.2f, \"step_us_p99\": %.2f}%s\n",
                  c.world.c_str(), c.cruise, c.yaw_mode.c_str(), c.fov_deg, c.refly ? "true" : "false",
                  r.done ? "true" : "false", r.t, r.distance, r.max_speed, v_avoid, taken, reflown, missed, r.requests,
                  r.paths_accepted, r.paths_rejected, r.steps_safety, r.steps_occupied, mean_us, p99_us,
                  ci + 1 < cases.size() ? "," : "");
    json += buf;
  }
  json += "  ]\n}\n";
  const std::filesystem::path p(out_path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream(out_path) << json;
  std::printf("\nwrote %s\n", out_path.c_str());
  return 0;
}
