// Planner benchmark: detour's RRT* against OMPL's RRTstar (and RRTConnect for reference) on the
// same grids, with the same validity rule and segment check, in one run; the exact optimum is
// the yardstick. Markdown on stdout, JSON to --out (default build/bench/planner.json).
#include <ompl/base/MotionValidator.h>
#include <ompl/config.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "planner/optimum.hpp"
#include "planner/planner_problems.hpp"
#include "planner/rrt_star.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace detour;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<double> kCheckpointsMs{1, 5, 20, 100};
// Debian's ompl/config.h leaves OMPL_VERSION empty; the numeric parts are set.
const std::string kOmplVersion = std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
                                 std::to_string(OMPL_PATCH_VERSION);

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// One run: every improvement of the best cost, in microseconds since the planner started.
struct Run {
  std::vector<std::pair<double, double>> events;  // (t_us, cost)
  double end_us = 0;                               // when the run stopped
  double first_us() const { return events.empty() ? kInf : events.front().first; }
  double time_to(double cost, double cap_us) const {
    for (auto [t, c] : events)
      if (c <= cost) return std::min(t, cap_us);
    return cap_us;
  }
  double cost_at(double t_us) const {
    double best = kInf;
    for (auto [t, c] : events)
      if (t <= t_us) best = std::min(best, c);
    return best;
  }
};

struct Options {
  int seeds = 50;
  double cap_ms = 1000.0;   // time-to-5 % cap
  double until_ms = 100.0;  // every run lasts at least this long (for the cost checkpoints)
  std::string out = "build/bench/planner.json";
};

// Quantile by linear interpolation; +inf entries (never happened) propagate.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kInf;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  if (i + 1 >= v.size()) return v.back();
  if (std::isinf(v[i]) || std::isinf(v[i + 1])) return f == 0.0 ? v[i] : kInf;
  return v[i] + f * (v[i + 1] - v[i]);
}

// ---- detour ----
std::vector<Run> run_detour(const PlannerProblem& p, const RrtOptions& o, const Options& bo, double target_cost) {
  std::vector<Run> runs;
  RrtStar planner(o);  // one object for all seeds, as the planner process keeps it
  for (int s = 0; s < bo.seeds; ++s) {
    Run run;
    bool reached = false;
    int64_t c0 = 0;
    planner.set_improvement_callback([&](int64_t, double c) {
      run.events.push_back({(now_ns() - c0) / 1e3, c});
      reached |= c <= target_cost;
    });
    c0 = now_ns();
    planner.begin(p.grid, p.start, p.goal, static_cast<uint64_t>(s) + 1);
    if (o.max_iterations > 0) {
      planner.run(o.max_iterations, 0);
    } else {
      planner.run(0, static_cast<int64_t>(bo.until_ms * 1000));
      if (!reached) planner.run(0, static_cast<int64_t>((bo.cap_ms - bo.until_ms) * 1000));
    }
    run.end_us = (now_ns() - c0) / 1e3;
    runs.push_back(std::move(run));
  }
  return runs;
}

// Warm replans as the planner process does them: a plan, then the vehicle 0.5 m further along the
// path and replan() on the unchanged map, stopping at its first path. Returns (µs, cost/optimum).
std::pair<std::vector<double>, std::vector<double>> run_detour_replan(const PlannerProblem& p, const RrtOptions& o,
                                                                      const Options& bo) {
  std::vector<double> times, ratios;
  RrtOptions first = o;
  first.stop_at_first_solution = true;
  for (int s = 0; s < bo.seeds; ++s) {
    RrtStar planner(o);
    const PlanResult r = planner.plan(p.grid, p.start, p.goal, static_cast<uint64_t>(s) + 1);
    if (!r.solved()) continue;
    const Eigen::Vector2d moved = r.path[0] + (r.path[1] - r.path[0]).normalized() * 0.5;
    planner.set_options(first);
    const int64_t t0 = now_ns();
    const PlanResult again = planner.replan(p.grid, moved, p.goal, static_cast<uint64_t>(s) + 1001);
    times.push_back(again.solved() ? (now_ns() - t0) / 1e3 : kInf);
    const OptimumResult opt = shortest_path(GridChecker(p.grid, o.rule()), moved, p.goal);
    ratios.push_back(again.solved() ? again.cost / opt.length : kInf);
  }
  return {times, ratios};
}

// ---- OMPL ----
class GridMotionValidator : public ob::MotionValidator {
 public:
  GridMotionValidator(const ob::SpaceInformationPtr& si, const GridChecker& c) : ob::MotionValidator(si), c_(c) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = c_.segment_free(point(a), point(b));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    if (checkMotion(a, b)) return true;
    // Last valid point by bisection on the same check.
    const Eigen::Vector2d pa = point(a), pb = point(b);
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 20; ++k) {
      const double m = 0.5 * (lo + hi);
      (c_.segment_free(pa, pa + m * (pb - pa)) ? lo : hi) = m;
    }
    if (last.first) si_->getStateSpace()->interpolate(a, b, lo, last.first);
    last.second = lo;
    return false;
  }
  static Eigen::Vector2d point(const ob::State* s) {
    const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
    return {r->values[0], r->values[1]};
  }

 private:
  const GridChecker& c_;
};

struct OmplSetup {
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
};

OmplSetup ompl_setup(const PlannerProblem& p, const GridChecker& check) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds b(2);
  b.setLow(0, p.grid.origin_x);
  b.setHigh(0, p.grid.max_x());
  b.setLow(1, p.grid.origin_y);
  b.setHigh(1, p.grid.max_y());
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&check](const ob::State* s) { return check.point_free(GridMotionValidator::point(s)); });
  si->setMotionValidator(std::make_shared<GridMotionValidator>(si, check));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  start[0] = p.start.x();
  start[1] = p.start.y();
  goal[0] = p.goal.x();
  goal[1] = p.goal.y();
  pdef->setStartAndGoalStates(start, goal);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  return {si, pdef};
}

std::vector<Run> run_ompl_rrtstar(const OmplSetup& s, double goal_bias, const Options& bo, double target_cost) {
  std::vector<Run> runs;
  for (int k = 0; k < bo.seeds; ++k) {
    Run run;
    bool reached = false;
    s.pdef->clearSolutionPaths();
    auto planner = std::make_shared<og::RRTstar>(s.si);
    planner->setRange(2.0);
    planner->setGoalBias(goal_bias);
    planner->setProblemDefinition(s.pdef);
    planner->setup();
    int64_t t0 = 0;
    s.pdef->setIntermediateSolutionCallback(
        [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost c) {
          run.events.push_back({(now_ns() - t0) / 1e3, c.value()});
          reached |= c.value() <= target_cost;
        });
    const double until_ns = bo.until_ms * 1e6, cap_ns = bo.cap_ms * 1e6;
    t0 = now_ns();
    ob::PlannerTerminationCondition ptc([&] {
      const double t = static_cast<double>(now_ns() - t0);
      return t >= cap_ns || (reached && t >= until_ns);
    });
    planner->solve(ptc);
    run.end_us = (now_ns() - t0) / 1e3;
    runs.push_back(std::move(run));
  }
  s.pdef->setIntermediateSolutionCallback(nullptr);
  return runs;
}

std::vector<double> run_ompl_connect(const OmplSetup& s, const Options& bo) {
  std::vector<double> first;
  for (int k = 0; k < bo.seeds; ++k) {
    s.pdef->clearSolutionPaths();
    auto planner = std::make_shared<og::RRTConnect>(s.si);
    planner->setRange(2.0);
    planner->setProblemDefinition(s.pdef);
    planner->setup();
    const int64_t c0 = now_ns();
    const auto status = planner->solve(ob::timedPlannerTerminationCondition(bo.cap_ms / 1e3));
    const double t = (now_ns() - c0) / 1e3;
    first.push_back(status == ob::PlannerStatus::EXACT_SOLUTION ? t : kInf);
  }
  return first;
}

// ---- reporting ----
struct Summary {
  std::string planner;
  double succ10 = 0, succ100 = 0, first_med = kInf, first_p90 = kInf, pct5_med = kInf;
  std::vector<double> ratio_at;  // median cost / optimum at each checkpoint
  double final_ratio = kInf;     // median cost / optimum at the end of the run
  double end_med = kInf;         // median duration of a run
};

Summary summarize(const std::string& name, const std::vector<Run>& runs, double opt, const Options& bo) {
  Summary s;
  s.planner = name;
  std::vector<double> first, pct5, fin, end;
  for (const Run& r : runs) {
    first.push_back(r.first_us());
    pct5.push_back(r.time_to(opt * 1.05, bo.cap_ms * 1000));
    fin.push_back(r.events.empty() ? kInf : r.events.back().second / opt);
    end.push_back(r.end_us);
  }
  const double n = static_cast<double>(runs.size());
  s.succ10 = std::count_if(first.begin(), first.end(), [](double t) { return t <= 10000; }) / n;
  s.succ100 = std::count_if(first.begin(), first.end(), [](double t) { return t <= 100000; }) / n;
  s.first_med = quantile(first, 0.5);
  s.first_p90 = quantile(first, 0.9);
  s.pct5_med = quantile(pct5, 0.5);
  s.final_ratio = quantile(fin, 0.5);
  s.end_med = quantile(end, 0.5);
  for (double ms : kCheckpointsMs) {
    std::vector<double> r;
    for (const Run& run : runs) r.push_back(run.cost_at(ms * 1000) / opt);
    s.ratio_at.push_back(quantile(r, 0.5));
  }
  return s;
}

std::string us(double v) {
  if (std::isinf(v)) return "—";
  char b[32];
  if (v < 10) std::snprintf(b, sizeof b, "%.2f µs", v);
  else if (v < 1000) std::snprintf(b, sizeof b, "%.0f µs", v);
  else std::snprintf(b, sizeof b, "%.2f ms", v / 1000);
  return b;
}

std::string num(double v, const char* f = "%.3f") {
  if (std::isinf(v) || std::isnan(v)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string json_num(double v) { return std::isinf(v) || std::isnan(v) ? "null" : num(v, "%.6g"); }

}  // namespace

int main(int argc, char** argv) {
  Options bo;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "planner_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") bo.out = next();
    else if (a == "--seeds") bo.seeds = std::stoi(next());
    else if (a == "--cap-ms") bo.cap_ms = std::stod(next());
    else {
      std::fprintf(stderr, "usage: planner_bench [--out FILE] [--seeds N] [--cap-ms MS]\n");
      return 2;
    }
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl::RNG::setSeed(1);  // before any OMPL RNG exists: every run's derived seeds repeat run to run

  const RrtOptions detour_opts;  // the shipped defaults (config/planner.yaml)
  const RrtOptions authors = authors_rrt_options();
  std::ostringstream json;
  json << "{\n";
  std::printf("# planner_bench\n\n%d seeds per planner and problem; 0.2 m grid, obstacles inflated round by 3 m; "
              "time to 5 %% capped at %.0f ms (not reached counts as the cap). Times are wall-clock (steady_clock; "
              "thread CPU clocks cost µs here) from the planner's start; cost/opt is the median over seeds, — while fewer than half "
              "have a path. Runs last 100 ms, longer (to the cap) until they reach 5 %%; detour runs one RrtStar "
              "object over all seeds (cold start each), OMPL a fresh planner per run (ompl::RNG::setSeed(1) once, so "
              "its runs repeat run to run).\n\n",
              bo.seeds, bo.cap_ms);
  std::printf("detour: %s. OMPL %s RRTstar: range 2 m, its default rewiring; the same GridChecker as state "
              "validity checker and motion validator.\n\n",
              detour_opts.variant().c_str(), kOmplVersion.c_str());
  std::printf("| problem | planner | succ ≤10 ms | succ ≤100 ms | first (median) | first (p90) | ≤5 %% (median) | "
              "cost/opt 1 ms | 5 ms | 20 ms | 100 ms | at stop |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  bool first_problem = true;
  std::vector<std::string> replan_rows;
  for (const PlannerProblem& p : benchmark_problems()) {
    GridChecker check(p.grid, detour_opts.rule());
    const int64_t t0 = now_ns();
    const OptimumResult opt = shortest_path(check, p.start, p.goal);
    const double opt_ms = (now_ns() - t0) / 1e6;
    if (!opt.found) {
      std::fprintf(stderr, "planner_bench: %s has no path\n", p.name.c_str());
      return 1;
    }
    const double target = opt.length * 1.05;
    const OmplSetup os = ompl_setup(p, check);
    std::vector<Summary> rows;
    rows.push_back(summarize("detour", run_detour(p, detour_opts, bo, target), opt.length, bo));
    rows.push_back(summarize("detour authors preset (500 it)", run_detour(p, authors, bo, target), opt.length, bo));
    rows.push_back(summarize("OMPL RRTstar gb 0.05", run_ompl_rrtstar(os, 0.05, bo, target), opt.length, bo));
    rows.push_back(summarize("OMPL RRTstar gb 0.2", run_ompl_rrtstar(os, 0.2, bo, target), opt.length, bo));
    const std::vector<double> connect = run_ompl_connect(os, bo);
    const double connect_med = quantile(connect, 0.5);
    for (const Summary& s : rows) {
      std::printf("| %s | %s | %.0f %% | %.0f %% | %s | %s | %s |", p.name.c_str(), s.planner.c_str(), s.succ10 * 100,
                  s.succ100 * 100, us(s.first_med).c_str(), us(s.first_p90).c_str(),
                  s.planner.find("authors") != std::string::npos ? ("500 it: " + us(s.end_med)).c_str()
                                                                  : us(s.pct5_med).c_str());
      for (double r : s.ratio_at) std::printf(" %s |", num(r).c_str());
      std::printf(" %s |\n", num(s.final_ratio).c_str());
    }
    std::printf("| %s | OMPL RRTConnect | | | %s | %s | | | | | | |\n", p.name.c_str(), us(connect_med).c_str(),
                us(quantile(connect, 0.9)).c_str());
    const Summary &d = rows[0], &a = rows[1], &o5 = rows[2], &o2 = rows[3];
    const auto [replan_us, replan_ratio] = run_detour_replan(p, detour_opts, bo);
    replan_rows.push_back("| " + p.name + " | " + us(quantile(replan_us, 0.5)) + " | " + us(quantile(replan_us, 0.9)) +
                          " | " + num(quantile(replan_ratio, 0.5)) + " | " + num(quantile(replan_ratio, 0.9)) + " |");
    std::fprintf(stderr, "%s: optimum %.3f m (%d corners, %.1f ms); first-solution speed-up vs RRTstar gb 0.05: %.1f×\n",
                 p.name.c_str(), opt.length, opt.corner_vertices, opt_ms, o5.first_med / d.first_med);
    json << (first_problem ? "" : ",\n") << "  \"" << p.name << "\": {\n"
         << "    \"optimum_m\": " << json_num(opt.length) << ",\n"
         << "    \"seeds\": " << bo.seeds << ",\n"
         << "    \"ompl_version\": \"" << kOmplVersion << "\",\n"
         << "    \"detour_variant\": \"" << detour_opts.variant() << "\",\n"
         << "    \"detour_first_us\": " << json_num(d.first_med) << ",\n"
         << "    \"detour_first_p90_us\": " << json_num(d.first_p90) << ",\n"
         << "    \"detour_5pct_us\": " << json_num(d.pct5_med) << ",\n"
         << "    \"detour_success_10ms\": " << json_num(d.succ10) << ",\n"
         << "    \"detour_success_100ms\": " << json_num(d.succ100) << ",\n"
         << "    \"ompl_first_us\": " << json_num(o5.first_med) << ",\n"
         << "    \"ompl_first_p90_us\": " << json_num(o5.first_p90) << ",\n"
         << "    \"ompl_5pct_us\": " << json_num(o5.pct5_med) << ",\n"
         << "    \"ompl_success_10ms\": " << json_num(o5.succ10) << ",\n"
         << "    \"ompl_gb02_first_us\": " << json_num(o2.first_med) << ",\n"
         << "    \"ompl_gb02_5pct_us\": " << json_num(o2.pct5_med) << ",\n"
         << "    \"ompl_rrtconnect_first_us\": " << json_num(connect_med) << ",\n"
         << "    \"authors_first_us\": " << json_num(a.first_med) << ",\n"
         << "    \"authors_cost_ratio_500it\": " << json_num(a.final_ratio) << ",\n"
         << "    \"authors_500it_us\": " << json_num(a.end_med) << ",\n"
         << "    \"first_speedup_vs_ompl\": " << json_num(o5.first_med / d.first_med) << ",\n";
    const char* names[] = {"detour", "ompl", "ompl_gb02"};
    const Summary* rs[] = {&d, &o5, &o2};
    for (int k = 0; k < 3; ++k)
      for (std::size_t c = 0; c < kCheckpointsMs.size(); ++c)
        json << "    \"" << names[k] << "_cost_ratio_" << kCheckpointsMs[c] << "ms\": " << json_num(rs[k]->ratio_at[c])
             << ",\n";
    json << "    \"authors_success_10ms\": " << json_num(a.succ10) << "\n  }";
    first_problem = false;
    std::fflush(stdout);
  }
  std::printf("\nWarm replans (planner process style): after a plan, the vehicle 0.5 m along the path, replan() on "
              "the same map with the still-valid path as the tree's seed, stopping at the first path.\n\n"
              "| problem | time to a path (median) | (p90) | cost/opt (median) | (p90) |\n|---|---|---|---|---|\n");
  for (const std::string& r : replan_rows) std::printf("%s\n", r.c_str());
  json << "\n}\n";
  std::filesystem::path out(bo.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  std::ofstream(out) << json.str();
  std::printf("\nJSON: %s\n", bo.out.c_str());
  return 0;
}
