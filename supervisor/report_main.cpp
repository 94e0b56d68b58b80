// detour-report RUN_DIR: recomputes metrics.json, summary.md and the plots of a run folder from
// RUN_DIR/bus.lcmlog and RUN_DIR/manifest.json.
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "components/core/config.hpp"
#include "sim/world.hpp"
#include "mapper/mapper_options.hpp"
#include "supervisor/report.hpp"
#include "supervisor/run_route.hpp"

namespace fs = std::filesystem;
using namespace detour;

namespace {

constexpr const char* kUsage =
    "usage: detour-report RUN_DIR [--world WORLD.yaml] [--title TEXT] [--set metrics.KEY=VALUE ...]\n"
    "Reads RUN_DIR/bus.lcmlog and RUN_DIR/manifest.json, writes metrics.json, summary.md,\n"
    "trajectory.png and speed.png into RUN_DIR.\n"
    "manifest.json keys used: config.world (the resolved world section) or world_file (a YAML file\n"
    "with a `world:` section, relative to RUN_DIR or the working directory); config.metrics\n"
    "(metrics options); config.mapper (its d_safe_m for the shortest safe route); title, else\n"
    "scenario/seed/outcome, for the heading. --world overrides the\n"
    "manifest. Exit status: 0 written, 1 error, 2 usage.\n";

std::string resolve(const fs::path& run_dir, const std::string& file) {
  fs::path p(file);
  if (p.is_relative() && fs::exists(run_dir / p)) return (run_dir / p).string();
  return p.string();
}

std::string scalar(const config::Section& s, const std::string& key) {
  return s.has(key) && s.child(key).node().IsScalar() ? s.child(key).node().Scalar() : "";
}

}  // namespace

int main(int argc, char** argv) {
  std::string run_dir, world_file, title;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "detour-report: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--world") {
      world_file = value();
    } else if (a == "--title") {
      title = value();
    } else if (a == "--set") {
      sets.push_back(value());
    } else if (run_dir.empty() && a.rfind("--", 0) != 0) {
      run_dir = a;
    } else {
      std::fprintf(stderr, "detour-report: unexpected argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (run_dir.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    const fs::path dir(run_dir);
    config::Document manifest;
    const fs::path manifest_path = dir / "manifest.json";
    if (fs::exists(manifest_path)) manifest = config::Document::load_file(manifest_path.string());
    for (const auto& s : sets) manifest.apply_set("config." + s);
    const config::Section root = manifest.root();

    sim::WorldSpec spec;
    if (!world_file.empty()) {
      spec = sim::load_world_file(world_file);
    } else if (manifest.section("config.world").exists()) {
      config::load(manifest.section("config.world"), spec);
    } else if (std::string f = scalar(root, "world_file"); !f.empty()) {
      spec = sim::load_world_file(resolve(dir, f));
    } else {
      throw config::Error(manifest_path.string() + ": no config.world or world_file; pass --world WORLD.yaml");
    }
    supervisor::MetricsOptions options;
    config::load(manifest.section("config.metrics"), options);

    supervisor::RunInfo info;
    info.title = title.empty() ? scalar(root, "title") : title;
    if (info.title.empty()) {  // as detour-supervisor titles it
      std::string scenario = scalar(root, "scenario"), seed = scalar(root, "seed"), outcome = scalar(root, "outcome");
      info.title = scenario.empty() ? fs::absolute(dir).filename().string() : fs::path(scenario).stem().string();
      if (!seed.empty()) info.title += ", seed " + seed;
      if (!outcome.empty()) info.title += ", outcome " + outcome;
    }
    sim::World world(spec);
    mapper::MapperOptions mapper_options;  // d_safe of the shortest safe route
    config::load(manifest.section("config.mapper"), mapper_options);
    info.shortest_safe = supervisor::shortest_safe_length(world, mapper_options.d_safe_m);
    options.d_safe_m = mapper_options.d_safe_m;  // as load_metrics_options: one source, mapper.d_safe_m
    // The mission (coverage area, camera, geodetic origin) as the run resolved it; a run folder from
    // before the photogrammetry outputs (or a plan that moved) still gets its other outputs.
    if (manifest.section("config.mission").exists()) {
      try {
        info.mission = build_mission(load_mission(manifest, "config.mission"));
      } catch (const config::Error& e) {
        std::fprintf(stderr, "detour-report: no coverage figures: %s\n", e.what());
      }
    }
    supervisor::RunAnalysis a = supervisor::write_run_report(dir.string(), world, options, info);
    const auto& m = a.metrics;
    std::printf("%s: %s%s, metrics.json, summary.md, %s, %s written\n", run_dir.c_str(),
                m.completed ? "completed" : (m.collided ? "collided" : "not completed"), m.partial ? " (partial log)" : "",
                supervisor::kTrajectoryPlot, supervisor::kSpeedPlot);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "detour-report: %s\n", e.what());
    return 1;
  }
}
