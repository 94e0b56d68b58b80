// Markdown for one run (summary.md) and for a sweep (the paper's table, ours beside theirs).
#include "supervisor/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "supervisor/coverage.hpp"
#include "supervisor/geotags.hpp"
#include "supervisor/plots.hpp"

namespace detour::supervisor {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string opt(const std::optional<double>& v, const char* f = "%.3f") { return v ? fmt(f, *v) : "–"; }
std::string opt(const std::optional<int>& v) { return v ? std::to_string(*v) : "–"; }
std::string yes_no(bool b) { return b ? "yes" : "no"; }

// The paper's result table (paper.md), values as printed there.
struct PaperRow {
  int world;
  double cruise;
  const char* v_max;
  const char* v_rrt;
  const char* rate;
  const char* distance;
  const char* completed;
};
constexpr PaperRow kPaper[] = {
    {1, 4, "3.81 ± 0.025", "0.94 ± 0.53", "459 ± 79.9", "86.6 ± 5.4", "10/10"},
    {1, 6, "5.54 ± 0.04", "0.97 ± 0.55", "390 ± 110", "84.7 ± 2.8", "10/10"},
    {2, 4, "3.89 ± 0.01", "1.98 ± 1.17", "222 ± 132.7", "117.4 ± 4.7", "10/10"},
    {2, 6, "5.68 ± 0.004", "1.93 ± 1.45", "144 ± 61.4", "122.4 ± 10.5", "9/10"},
};

const PaperRow* paper_row(const std::string& world, double cruise) {
  int w = world == "world1" || world == "1" ? 1 : world == "world2" || world == "2" ? 2 : 0;
  for (const auto& r : kPaper)
    if (r.world == w && std::abs(r.cruise - cruise) < 0.05) return &r;
  return nullptr;
}

// "mean ± σ" over the runs that have the value; "(k/n)" when some lack it.
std::string mean_sd(const std::vector<RunRow>& runs, const std::function<std::optional<double>(const RunMetrics&)>& get,
                    const char* f) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (auto x = get(r.metrics)) v.push_back(*x);
  if (v.empty()) return "–";
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  std::string s = fmt(f, mean);
  if (v.size() > 1) {
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    s += " ± " + fmt(f, std::sqrt(ss / static_cast<double>(v.size() - 1)));
  }
  if (v.size() < runs.size()) s += " (" + std::to_string(v.size()) + "/" + std::to_string(runs.size()) + ")";
  return s;
}

std::string min_of(const std::vector<const RunRow*>& runs, const std::function<std::optional<double>(const RunMetrics&)>& get) {
  std::optional<double> best;
  for (const RunRow* r : runs)
    if (auto x = get(r->metrics)) best = best ? std::min(*best, *x) : *x;
  return opt(best, "%.2f");
}

std::string outcome(const RunMetrics& m) {
  std::string s;
  if (m.completed) {
    s = "completed";
    if (m.mission_time_s) s += " in " + fmt("%.1f", *m.mission_time_s) + " s";
  } else if (m.collided) {
    s = "collided";
    if (m.collision_object) s += " with " + *m.collision_object;
    if (m.collision_point) {
      const auto& p = *m.collision_point;
      s += " at (" + fmt("%.2f", p.x()) + ", " + fmt("%.2f", p.y()) + ", " + fmt("%.2f", p.z()) + ")";
    }
  } else {
    s = "not completed";
  }
  if (m.last_reason && !m.completed) s += " — master's last reason: " + *m.last_reason;
  if (m.partial) s += " — log cut short (partial)";
  if (m.decode_errors_total > 0) s += " — undecodable messages: " + std::to_string(m.decode_errors_total);
  return s;
}

}  // namespace

std::string summary_markdown(const RunMetrics& m, const RunInfo& info) {
  const ReactionLatency& rl = m.reaction_latency;
  struct Line {
    std::string name, value, unit;
  };
  std::vector<Line> lines = {
      {"completed", yes_no(m.completed), ""},
      {"collided", yes_no(m.collided), ""},
      {"cruise speed", opt(m.cruise_speed, "%.2f"), "m/s"},
      {"V_max (horizontal)", opt(m.v_max), "m/s"},
      {"mean speed during RRT* (AVOIDING + RETURNING)", opt(m.v_mean_rrt), "m/s"},
      {"RRT* rate (paths found while planning)", opt(m.rrt_rate_hz, "%.1f"), "Hz"},
      {"SAFE_PATH rate (published while planning, failures too)", opt(m.safe_path_rate_hz, "%.1f"), "Hz"},
      {"plan failures (no path) while planning", opt(m.plan_failure_pct, "%.1f"), "%"},
      {"time AVOIDING", opt(m.avoiding_time_s, "%.2f"), "s"},
      {"time planning (AVOIDING + RETURNING)", opt(m.planning_time_s, "%.2f"), "s"},
      {"travelled distance D_trv", opt(m.distance_m, "%.2f"), "m"},
      {"mission time", opt(m.mission_time_s, "%.2f"), "s"},
      {"min clearance (vehicle centre)", opt(m.min_clearance_m), "m"},
      {"min clearance (airframe)", opt(m.min_clearance_airframe_m), "m"},
      {"shortest safe route through the waypoints", opt(m.shortest_safe_m, "%.2f"), "m"},
      {"D_trv / shortest safe route", opt(m.dtrv_ratio), ""},
      {"time inside d_safe = " + fmt("%g", m.d_safe_m) + " m", opt(m.time_inside_dsafe_s, "%.2f"), "s"},
      {"photos planned", opt(m.photos_planned), ""},
      {"photos taken", std::to_string(m.photos_taken), ""},
      {"photos missed", opt(m.photos_missed), ""},
      {"photos reflown", std::to_string(m.photos_reflown), ""},
      {"max photo position error", opt(m.photo_error_max_m), "m"},
      {"photos given up (unreachable)", opt(m.photos_unreachable), ""},
      {"coverage (>= 1 photo)", opt(m.coverage_pct, "%.1f"), "%"},
      {"area with the planned overlap", opt(m.overlap_ok_pct, "%.1f"), "%"},
      {"obstacle-free area the plan overlaps, overlapped", opt(m.overlap_vs_plan_pct, "%.1f"), "%"},
      {"obstacle-free area with the planned overlap", opt(m.obstacle_free_overlap_ok_pct, "%.1f"), "%"},
      {"obstacle-free area with the planned overlap, photos exactly as planned", opt(m.obstacle_free_overlap_ok_plan_pct, "%.1f"), "%"},
      {"the same, photos taken as if exactly where planned", opt(m.obstacle_free_overlap_ok_taken_as_planned_pct, "%.1f"), "%"},
      {"obstacle-free area a photo from a free position sees (a line's ceiling)", opt(m.obstacle_free_seeable_pct, "%.1f"), "%"},
      {"photos within 1 m of their position", std::to_string(m.photos_within_1m), ""},
      {"photos replaced by their substitute set", opt(m.photos_substituted), ""},
      {"largest uncovered region", opt(m.largest_gap_m2, "%.2f"), "m²"},
      {"re-fly distance", opt(m.refly_extra_m, "%.1f"), "m"},
      {"re-fly time", opt(m.refly_extra_s, "%.1f"), "s"},
      {"first obstacle seen", rl.obstacle ? *rl.obstacle : "–", ""},
      {"seen after mission start", opt(rl.seen_s, "%.2f"), "s"},
      {"reaction: seen → first SAFE_PATH", opt(rl.to_path_ms, "%.0f"), "ms (sim)"},
      {"reaction: seen → setpoint off the line", opt(rl.to_turn_ms, "%.0f"), "ms (sim)"},
      {"SAFE_PATH messages", std::to_string(m.safe_paths), ""},
      {"planner time p50", opt(m.planner_time_p50_ms), "ms (wall)"},
      {"planner time p95", opt(m.planner_time_p95_ms), "ms (wall)"},
      {"sim duration of the log", opt(m.sim_duration_s, "%.2f"), "s"},
      {"undecodable messages", std::to_string(m.decode_errors_total), ""},
  };
  for (const auto& [component, cpu] : m.cpu_s) lines.push_back({"CPU " + component, fmt("%.2f", cpu), "s"});
  for (const auto& [component, mb] : m.peak_rss_mb) lines.push_back({"peak RSS " + component, fmt("%.1f", mb), "MiB"});

  std::ostringstream o;
  o << "# " << (info.title.empty() ? "Run" : info.title) << "\n\n";
  o << "**Outcome:** " << outcome(m) << "\n\n";
  o << "| metric | value | unit |\n|---|---|---|\n";
  for (const auto& l : lines) o << "| " << l.name << " | " << l.value << " | " << l.unit << " |\n";
  o << "\n## Messages\n\n| channel | messages | undecodable |\n|---|---|---|\n";
  for (const auto& [ch, n] : m.messages) {
    auto e = m.decode_errors.find(ch);
    o << "| " << ch << " | " << n << " | " << (e == m.decode_errors.end() ? 0 : e->second) << " |\n";
  }
  if (!info.plots.empty()) {
    o << "\n## Plots\n\n";
    for (const auto& p : info.plots) o << "![" << p << "](" << p << ")\n\n";
  }
  return o.str();
}

std::string paper_table(const std::vector<RunRow>& rows) {
  // Groups in (world, cruise) order.
  std::vector<std::pair<std::string, double>> keys;
  for (const auto& r : rows) {
    std::pair<std::string, double> k(r.world, r.cruise);
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  std::ostringstream o;
  // V̄ and both rates over AVOIDING + RETURNING (a plan request active); RRT* rate counts found paths,
  // SAFE_PATH rate every published answer. Clearances are the least over the runs.
  o << "| world | cruise | runs | V_max (m/s) | paper | V̄ during RRT* (m/s) | paper | RRT* rate (Hz) | paper "
       "| SAFE_PATH rate (Hz) | plan failures (%) | D_trv (m) | paper | completed | paper "
       "| min clearance centre / airframe (m) | straight legs ≥ L (L m): count, least V_max (m/s) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [world, cruise] : keys) {
    std::vector<RunRow> runs;
    for (const auto& r : rows)
      if (r.world == world && r.cruise == cruise) runs.push_back(r);
    int completed = 0;
    std::vector<const RunRow*> ptrs;
    for (const auto& r : runs) completed += r.metrics.completed, ptrs.push_back(&r);
    auto least = [&](const std::function<std::optional<double>(const RunMetrics&)>& get) { return min_of(ptrs, get); };
    const PaperRow* p = paper_row(world, cruise);
    auto paper = [&](const char* PaperRow::*field) { return p ? std::string(p->*field) : std::string("–"); };
    o << "| " << world << " | " << fmt("%g", cruise) << " m/s | " << runs.size() << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.v_max; }, "%.2f") << " | " << paper(&PaperRow::v_max)
      << " | " << mean_sd(runs, [](const RunMetrics& m) { return m.v_mean_rrt; }, "%.2f") << " | "
      << paper(&PaperRow::v_rrt) << " | " << mean_sd(runs, [](const RunMetrics& m) { return m.rrt_rate_hz; }, "%.0f")
      << " | " << paper(&PaperRow::rate) << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.safe_path_rate_hz; }, "%.0f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.plan_failure_pct; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.distance_m; }, "%.1f") << " | "
      << paper(&PaperRow::distance) << " | " << completed << "/" << runs.size() << " | "
      << paper(&PaperRow::completed) << " | " << least([](const RunMetrics& m) { return m.min_clearance_m; })
      << " / " << least([](const RunMetrics& m) { return m.min_clearance_airframe_m; }) << " | ";
    // Legs long enough to reach 90 % of cruise from rest (and stop): how many over the runs, and the least V_max.
    int legs = 0;
    for (const auto& r : runs) legs += r.metrics.long_legs;
    const std::optional<double> leg_m = runs.empty() ? std::nullopt : runs.front().metrics.long_leg_m;
    o << legs << " (L " << (leg_m ? fmt("%.1f", leg_m.value_or(0.0)) : std::string("–")) << "), "
      << least([](const RunMetrics& m) { return m.v_max_long_legs; }) << " |\n";
  }
  return o.str();
}

namespace {

// Outcomes with a column of their own in kind_table even when no run ended so.
const std::vector<std::string>& main_outcomes() {
  static const std::vector<std::string> k{"completed", "completed_with_skips", "aborted", "collided", "timed_out"};
  return k;
}

std::vector<double> values_of(const std::vector<const RunRow*>& runs,
                              const std::function<std::optional<double>(const RunMetrics&)>& get) {
  std::vector<double> v;
  for (const RunRow* r : runs)
    if (auto x = get(r->metrics)) v.push_back(*x);
  return v;
}

// "value (k/n)" when only k of the n runs have the value.
std::string counted(const std::string& s, std::size_t have, std::size_t of) {
  return have < of && have > 0 ? s + " (" + std::to_string(have) + "/" + std::to_string(of) + ")" : s;
}

}  // namespace

std::string kind_table(const std::vector<RunRow>& rows) {
  std::vector<std::string> outcomes = main_outcomes();
  for (const auto& r : rows)
    if (std::find(outcomes.begin(), outcomes.end(), r.outcome) == outcomes.end()) outcomes.push_back(r.outcome);
  std::sort(outcomes.begin() + static_cast<long>(main_outcomes().size()), outcomes.end());

  using Key = std::tuple<std::string, std::string, double, double>;  // kind, mission, altitude, cruise
  auto key_of = [](const RunRow& r) { return Key(r.kind, r.mission, r.altitude.value_or(-1.0), r.cruise); };
  std::vector<Key> keys;
  for (const auto& r : rows)
    if (std::find(keys.begin(), keys.end(), key_of(r)) == keys.end()) keys.push_back(key_of(r));
  std::sort(keys.begin(), keys.end());

  std::ostringstream o;
  o << "| kind | mission | altitude | cruise | runs |";
  for (const auto& oc : outcomes) o << " " << oc << " |";
  o << " min clearance centre (m) | min clearance airframe (m) | D_trv / shortest safe, median | max "
       "| mission time median (s) |\n|";
  for (std::size_t i = 0; i < 5 + outcomes.size() + 5; ++i) o << "---|";
  o << "\n";
  auto line = [&](const std::vector<const RunRow*>& runs, const std::string& head) {
    o << head << " | " << runs.size() << " |";
    for (const auto& oc : outcomes)
      o << " " << std::count_if(runs.begin(), runs.end(), [&](const RunRow* r) { return r->outcome == oc; }) << " |";
    std::vector<double> ratio = values_of(runs, [](const RunMetrics& m) { return m.dtrv_ratio; });
    std::vector<double> time = values_of(runs, [](const RunMetrics& m) { return m.mission_time_s; });
    o << " " << min_of(runs, [](const RunMetrics& m) { return m.min_clearance_m; }) << " | "
      << min_of(runs, [](const RunMetrics& m) { return m.min_clearance_airframe_m; }) << " | "
      << counted(opt(percentile(ratio, 0.5), "%.2f"), ratio.size(), runs.size()) << " | "
      << (ratio.empty() ? std::string("–") : fmt("%.2f", *std::max_element(ratio.begin(), ratio.end()))) << " | "
      << counted(opt(percentile(time, 0.5), "%.1f"), time.size(), runs.size()) << " |\n";
  };
  std::vector<const RunRow*> all;
  for (const auto& r : rows) all.push_back(&r);
  for (const auto& k : keys) {
    std::vector<const RunRow*> runs;
    for (const auto& r : rows)
      if (key_of(r) == k) runs.push_back(&r);
    const auto& [kind, mission, altitude, cruise] = k;
    line(runs, "| " + kind + " | " + (mission.empty() ? "–" : mission) + " | " +
                   (altitude < 0 ? std::string("–") : fmt("%g m", altitude)) + " | " + fmt("%g m/s", cruise));
  }
  line(all, "| **total** | | |");
  return o.str();
}

std::string photo_table(const std::vector<RunRow>& rows) {
  using Key = std::tuple<std::string, std::string, double>;  // kind (or world), mission, cruise
  auto key_of = [](const RunRow& r) { return Key(r.kind.empty() ? r.world : r.kind, r.mission, r.cruise); };
  std::vector<Key> keys;
  for (const auto& r : rows)
    if (std::find(keys.begin(), keys.end(), key_of(r)) == keys.end()) keys.push_back(key_of(r));
  std::sort(keys.begin(), keys.end());
  std::ostringstream o;
  // Runs that never flew (no MISSION on the bus: a fault before the start) have no photo figures.
  o << "| world | cruise | runs flown | photos taken / planned | within 1 m or substituted / reachable | shifted | unreachable | re-flown "
       "| coverage % | overlap ok % | overlap vs plan %, mean | min | obstacle-free overlap ok %, mean | min "
       "| as planned | taken, as planned | refly extra (m) | refly extra (s) | D_trv (m) "
       "| mission time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : keys) {
    std::vector<RunRow> runs;
    for (const auto& r : rows)
      if (key_of(r) == k && r.metrics.photos_planned) runs.push_back(r);
    int planned = 0, taken = 0, within = 0, unreachable = 0, reflown = 0, flown_anyway = 0;
    for (const auto& r : runs) {
      const RunMetrics& m = r.metrics;
      planned += m.photos_planned.value_or(0);
      taken += m.photos_taken;
      within += m.photos_within_1m + m.photos_substituted.value_or(0);  // a set flown whole counts as the photo
      unreachable += m.photos_unreachable.value_or(0);
      flown_anyway += m.photos_unreachable_flown.value_or(0);  // unreachable, triggered by a partial set: not shifted
      reflown += m.photos_reflown;
    }
    const int shifted = taken - within - flown_anyway;
    auto min_of = [&](std::optional<double> RunMetrics::*field) {
      std::optional<double> lo;
      for (const auto& r : runs)
        if (const auto& v = r.metrics.*field; v) lo = std::min(lo.value_or(*v), *v);
      return lo ? fmt("%.1f", *lo) : std::string("–");
    };
    const auto& [kind, mission, cruise] = k;
    o << "| " << kind << (mission.empty() ? "" : " " + mission) << " | " << fmt("%g m/s", cruise) << " | "
      << runs.size() << " | " << taken << " / " << planned << " | " << within << " / "
      << planned - unreachable - shifted << " | " << shifted << " | " << unreachable << " | " << reflown << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.coverage_pct; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.overlap_ok_pct; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.overlap_vs_plan_pct; }, "%.1f") << " | "
      << min_of(&RunMetrics::overlap_vs_plan_pct) << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.obstacle_free_overlap_ok_pct; }, "%.1f") << " | "
      << min_of(&RunMetrics::obstacle_free_overlap_ok_pct) << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.obstacle_free_overlap_ok_plan_pct; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.obstacle_free_overlap_ok_taken_as_planned_pct; }, "%.1f")
      << " | " << mean_sd(runs, [](const RunMetrics& m) { return m.refly_extra_m; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.refly_extra_s; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.distance_m; }, "%.1f") << " | "
      << mean_sd(runs, [](const RunMetrics& m) { return m.mission_time_s; }, "%.1f") << " |\n";
  }
  return o.str();
}

std::string incomplete_runs(const std::vector<RunRow>& rows) {
  std::ostringstream o;
  for (const auto& r : rows) {
    if (r.outcome == "completed") continue;
    o << "- `" << r.dir << "` (" << r.label << "): **" << r.outcome << "**";
    if (!r.detail.empty()) o << " — " << r.detail;
    o << "\n";
  }
  return o.str().empty() ? "Every run completed.\n" : o.str();
}

RunAnalysis write_run_report(const std::string& run_dir, const sim::World& world, const MetricsOptions& options,
                             RunInfo info) {
  namespace fs = std::filesystem;
  const fs::path dir(run_dir);
  RunAnalysis a = analyse_log((dir / kLogFile).string(), world, options);
  if (info.shortest_safe && !a.trace.mission_waypoints.empty())
    set_shortest_safe(a.metrics, info.shortest_safe(a.trace.mission_waypoints));
  const std::string title = info.title.empty() ? world.name() : info.title;
  info.plots = {kTrajectoryPlot, kSpeedPlot};
  const Mission mission = info.mission.value_or(Mission{});
  if (!mission.coverage_area.empty()) {
    std::vector<Quad> quads;
    for (const auto& s : a.trace.shots)
      quads.push_back(footprint(s.actual, s.yaw, mission.footprint_side_per_m, mission.footprint_front_per_m));
    const Coverage c = compute_coverage(mission.coverage_area, quads,
                                        required_views(mission.front_overlap_pct, mission.side_overlap_pct));
    a.metrics.coverage_pct = c.coverage_pct;
    a.metrics.overlap_ok_pct = c.overlap_ok_pct;
    a.metrics.largest_gap_m2 = c.largest_gap_m2;
    // The reference the flight is judged against: the planned photos (planned position and altitude, along
    // their leg), each footprint less the trigger tolerance (kPhotoTargetM) on every side, i.e. the overlap
    // the plan guarantees for photos taken anywhere within that tolerance, over the ground no obstacle stands on.
    std::vector<Quad> exact, planned;  // the planned photos' footprints, and those less the tolerance
    for (const auto& p : a.trace.photo_positions) {
      exact.push_back(footprint(p, nearest_leg_yaw(a.trace.mission_waypoints, p), mission.footprint_side_per_m,
                                mission.footprint_front_per_m));
      planned.push_back(inset_rectangle(exact.back(), kPhotoTargetM));
    }
    const Coverage plan = compute_coverage(mission.coverage_area, planned, c.required);
    const double z_fly = a.trace.photo_positions.empty() ? 0.1 : a.trace.photo_positions.front().z();
    auto ground_free = [&](const Eigen::Vector2d& q) {
      return world.clearance_2d(q.x(), q.y(), 0.1) > 0.0 && world.clearance_2d(q.x(), q.y(), z_fly) > 0.0;
    };
    a.metrics.overlap_vs_plan_pct = overlap_vs_plan_pct(c, plan, ground_free);
    a.metrics.obstacle_free_overlap_ok_pct = obstacle_free_overlap_ok_pct(c, ground_free);
    a.metrics.obstacle_free_overlap_ok_plan_pct =
        obstacle_free_overlap_ok_pct(compute_coverage(mission.coverage_area, exact, c.required), ground_free);
    std::vector<Quad> taken_as_planned;
    for (std::size_t i = 0; i < exact.size(); ++i)
      if (std::any_of(a.trace.shots.begin(), a.trace.shots.end(), [&](const auto& s) { return s.index == int(i); }))
        taken_as_planned.push_back(exact[i]);
    a.metrics.obstacle_free_overlap_ok_taken_as_planned_pct =
        obstacle_free_overlap_ok_pct(compute_coverage(mission.coverage_area, taken_as_planned, c.required), ground_free);
    if (mission.footprint_m <= 0.0 && !a.trace.photo_positions.empty()) {
      const double z = a.trace.photo_positions.front().z(), d_safe = options.d_safe_m;
      a.metrics.obstacle_free_seeable_pct = obstacle_free_seeable_pct(
          c, ground_free, [&](const Eigen::Vector2d& p) { return world.clearance_2d(p.x(), p.y(), z) > d_safe; },
          [&](const Eigen::Vector2d& q) { return nearest_leg_yaw(a.trace.mission_waypoints, Eigen::Vector3d(q.x(), q.y(), 0.0)); },
          0.5 * mission.footprint_front_per_m * z, 0.5 * mission.footprint_side_per_m * z);
    }
    plot_coverage(c, mission.coverage_area, quads, (dir / kCoveragePlot).string(), title + " - coverage");
    info.plots.push_back(kCoveragePlot);
  }
  write_metrics_json(a.metrics, (dir / kMetricsFile).string());
  write_geotags(run_dir, a.trace, mission);
  plot_trajectory(a.trace, world, (dir / kTrajectoryPlot).string(), title + " — trajectory");
  plot_speed(a.trace, world, (dir / kSpeedPlot).string(), title + " — horizontal speed");
  std::ofstream f(dir / kSummaryFile);
  f << summary_markdown(a.metrics, info);
  if (!f) throw std::runtime_error("cannot write '" + (dir / kSummaryFile).string() + "'");
  return a;
}

}  // namespace detour::supervisor
