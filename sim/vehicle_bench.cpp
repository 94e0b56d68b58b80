// vehicle_bench: the PX4-likeness figures of the simulated vehicle (braking distance from 4 and
// 6 m/s, hover error, 10 m step overshoot and settling) as a Markdown table and JSON.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "sim/vehicle.hpp"

namespace {

using detour::sim::VehicleParams;

struct Row {
  std::string metric;
  double value;
  std::string target;
  bool pass;
};

std::string fmt(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "build/bench/vehicle.json";
  double rate_hz = 250.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      out = argv[++i];
    } else if (!std::strcmp(argv[i], "--rate") && i + 1 < argc) {
      rate_hz = std::stod(argv[++i]);
    } else {
      std::cerr << "usage: vehicle_bench [--out FILE] [--rate HZ]\n";
      return 2;
    }
  }
  const double dt = 1.0 / rate_hz;
  const VehicleParams p;  // the paper's values: jerk 4, accel 5

  const auto b4 = detour::sim::measure_braking(p, 4.0, dt);
  const auto b6 = detour::sim::measure_braking(p, 6.0, dt);
  const double hover = detour::sim::measure_hover_error(p, 20.0, dt);
  const auto step = detour::sim::measure_step(p, Eigen::Vector3d(10, 0, 0), dt, 30.0);

  // Wall-clock cost of one control + physics step, on a hovering vehicle.
  double us_per_step = 0.0;
  {
    detour::sim::StandaloneWorld w;
    detour::sim::Vehicle v(w.world(), p, Eigen::Vector3d(0, 0, 5), 0.0);
    const int n = 20000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) w.step(v, dt);
    us_per_step = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n;
  }

  const Row rows[] = {
      {"braking distance from 4 m/s (m)", b4.distance_m, "4.0 ± 10 %", std::abs(b4.distance_m - 4.0) <= 0.4},
      {"braking time from 4 m/s (s)", b4.duration_s, "info (PX4 triangle to rest: 2.0)", true},
      {"braking distance from 6 m/s (m)", b6.distance_m, "7.3 ± 10 %", std::abs(b6.distance_m - 7.3) <= 0.73},
      {"braking time from 6 m/s (s)", b6.duration_s, "info (PX4 triangle to rest: 2.45)", true},
      {"hover error, 20 s (m)", hover, "< 0.1", hover < 0.1},
      {"10 m step overshoot (m)", step.overshoot_m, "< 0.3", step.overshoot_m < 0.3},
      {"10 m step settling to 0.2 m (s)", step.settle_s, "settles", step.settle_s >= 0.0},
      {"wall time per control+physics step (µs)", us_per_step, "info", true},
  };
  std::cout << "## vehicle_bench (physics " << fmt(rate_hz, 0) << " Hz, MPC_JERK_AUTO " << p.mpc_jerk_auto
            << ", MPC_ACC_HOR " << p.mpc_acc_hor << ")\n\n"
            << "| metric | value | target | ok |\n|---|---|---|---|\n";
  bool all = true;
  for (const Row& r : rows) {
    std::cout << "| " << r.metric << " | " << fmt(r.value) << " | " << r.target << " | " << (r.pass ? "yes" : "NO")
              << " |\n";
    all = all && r.pass;
  }
  if (!b4.reached_speed || !b6.reached_speed) std::cout << "\nwarning: cruise speed not reached before braking\n";

  const std::filesystem::path out_path(out);
  if (out_path.has_parent_path()) std::filesystem::create_directories(out_path.parent_path());
  std::ofstream f(out_path);
  f << "{\n  \"braking_distance_m\": {\"4\": " << fmt(b4.distance_m, 4) << ", \"6\": " << fmt(b6.distance_m, 4)
    << "},\n  \"hover_error_m\": " << fmt(hover, 5) << ",\n  \"step_overshoot_m\": " << fmt(step.overshoot_m, 4)
    << ",\n  \"step_settle_s\": " << fmt(step.settle_s, 3) << "\n}\n";
  if (!f) {
    std::cerr << "vehicle_bench: cannot write " << out << "\n";
    return 1;
  }
  std::cout << "\nJSON written to " << out << "\n";
  return all ? 0 : 1;
}
