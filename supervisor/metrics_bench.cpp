// metrics_bench: how fast a run's report is made — log analysis throughput and plot drawing time,
// on the synthetic test log and, with --log LOG --world WORLD.yaml, on a real run's log.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "supervisor/metrics.hpp"
#include "supervisor/plots.hpp"
#include "supervisor/synthetic_run.hpp"

namespace fs = std::filesystem;
using namespace detour;
using namespace detour::supervisor;

namespace {

struct Case {
  std::string name;
  double ms = 0;        // median over the repetitions
  int64_t events = 0;   // 0 for plots
  double mb = 0;
};

double median_ms(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return *percentile(t, 0.5);
}

void bench_log(const std::string& label, const std::string& log, const sim::World& world, int reps,
               const fs::path& tmp, std::vector<Case>& out) {
  RunAnalysis a;
  Case c{label + ": analyse_log", median_ms(reps, [&] { a = analyse_log(log, world, MetricsOptions{}); })};
  for (const auto& [ch, n] : a.metrics.messages) c.events += n;
  c.mb = static_cast<double>(fs::file_size(log)) / 1e6;
  out.push_back(c);
  out.push_back({label + ": plot_trajectory",
                 median_ms(reps, [&] { plot_trajectory(a.trace, world, (tmp / "t.png").string(), label); })});
  out.push_back({label + ": plot_speed", median_ms(reps, [&] { plot_speed(a.trace, world, (tmp / "s.png").string(), label); })});
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path = DETOUR_BENCH_DEFAULT_OUT, log, world_file;
  int reps = 5;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_path = argv[++i];
    else if (a == "--log" && i + 1 < argc) log = argv[++i];
    else if (a == "--world" && i + 1 < argc) world_file = argv[++i];
    else if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: metrics_bench [--out FILE] [--reps N] [--log LOG --world WORLD.yaml]\n");
      return 2;
    }
  }
  try {
    fs::path tmp = fs::temp_directory_path() / ("detour_metrics_bench_" + std::to_string(::getpid()));
    fs::create_directories(tmp);
    std::vector<Case> cases;
    const std::string synthetic = (tmp / "synthetic.lcmlog").string();
    testing::write_synthetic_log(synthetic);
    sim::World synthetic_world(testing::synthetic_world());
    bench_log("synthetic 18.5 s", synthetic, synthetic_world, reps, tmp, cases);
    if (!log.empty()) {
      if (world_file.empty()) throw std::runtime_error("--log needs --world");
      sim::World world(sim::load_world_file(world_file));
      bench_log(fs::path(log).parent_path().filename().string(), log, world, std::min(reps, 3), tmp, cases);
    }
    fs::remove_all(tmp);

    std::printf("| case | median ms | events | MB | events/s | MB/s |\n|---|---|---|---|---|---|\n");
    std::string json = "{\n  \"bench\": \"metrics\",\n  \"reps\": " + std::to_string(reps) + ",\n  \"cases\": [\n";
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const Case& c = cases[i];
      double s = c.ms / 1e3;
      if (c.events > 0)
        std::printf("| %s | %.1f | %lld | %.1f | %.3g | %.1f |\n", c.name.c_str(), c.ms, static_cast<long long>(c.events),
                    c.mb, c.events / s, c.mb / s);
      else
        std::printf("| %s | %.1f | | | | |\n", c.name.c_str(), c.ms);
      char buf[512];
      std::snprintf(buf, sizeof buf, "    {\"case\": \"%s\", \"median_ms\": %.3f, \"events\": %lld, \"mb\": %.3f}%s\n",
                    c.name.c_str(), c.ms, static_cast<long long>(c.events), c.mb, i + 1 < cases.size() ? "," : "");
      json += buf;
    }
    json += "  ]\n}\n";
    fs::path out(out_path);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    std::ofstream(out) << json;
    std::fprintf(stderr, "metrics_bench: wrote %s\n", out_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metrics_bench: %s\n", e.what());
    return 1;
  }
}
