// Planner benchmark: detour's RRT* against OMPL at its best (RRTstar and InformedRRTstar at
// OMPL's default range and at detour's step, RRTConnect + simplifyMax, BIT*, ABIT*, AIT*) on the
// same grids, the same GridChecker and in the same run; the exact optimum is the yardstick. The
// problems: the synthetic worlds (planner_problems) and the flight maps of planner/flight_maps/
// (`detour-inspect problems`). Markdown on stdout, JSON to --out (default build/bench/planner.json).
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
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
#include <functional>
#include <limits>
#include <regex>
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
  int seeds = 20;           // per planner, synthetic problems
  int flight_seeds = 10;    // per planner, flight maps
  double cap_ms = 1000.0;   // time-to-5 % cap
  double until_ms = 100.0;  // every run lasts at least this long (for the cost checkpoints)
  std::string out = "build/bench/planner.json";
  std::string problems = std::string(DETOUR_SOURCE_DIR_DEFAULT) + "/planner/flight_maps";
  std::string only;         // regex on the problem name ("" = all)
  std::string planners;     // regex on the planner name ("" = all)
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

// What every planner of one problem shares: endpoints (moved out of blocked cells once, for all),
// the checker, the target cost and how long a run lasts.
struct Race {
  const PlannerProblem* problem;
  Eigen::Vector2d start, goal;
  GridChecker* check;
  double target_cost;
  double until_us, cap_us;
};

// ---- detour ----
Run run_detour(const Race& r, RrtStar& planner, int seed) {
  Run run;
  bool reached = false;
  int64_t c0 = 0;
  planner.set_improvement_callback([&](int64_t, double c) {
    run.events.push_back({(now_ns() - c0) / 1e3, c});
    reached |= c <= r.target_cost;
  });
  c0 = now_ns();
  planner.begin(r.problem->grid, r.start, r.goal, static_cast<uint64_t>(seed) + 1);
  if (planner.options().max_iterations > 0) {
    planner.run(planner.options().max_iterations, 0);
  } else {
    planner.run(0, static_cast<int64_t>(r.until_us));
    if (!reached) planner.run(0, static_cast<int64_t>(r.cap_us - r.until_us));
  }
  run.end_us = (now_ns() - c0) / 1e3;
  planner.set_improvement_callback(nullptr);
  return run;
}

// Warm replans as the planner process does them: a plan, then the vehicle 0.5 m further along the
// path and replan() on the unchanged map, stopping at its first path. Returns (µs, cost/optimum).
std::pair<std::vector<double>, std::vector<double>> run_detour_replan(const Race& r, const RrtOptions& o, int seeds) {
  std::vector<double> times, ratios;
  RrtOptions first = o;
  first.stop_at_first_solution = true;
  for (int s = 0; s < seeds; ++s) {
    RrtStar planner(o);
    const PlanResult p = planner.plan(r.problem->grid, r.start, r.goal, static_cast<uint64_t>(s) + 1);
    if (!p.solved()) continue;
    const Eigen::Vector2d moved = p.path[0] + (p.path[1] - p.path[0]).normalized() * 0.5;
    planner.set_options(first);
    const int64_t t0 = now_ns();
    const PlanResult again = planner.replan(r.problem->grid, moved, r.goal, static_cast<uint64_t>(s) + 1001);
    times.push_back(again.solved() ? (now_ns() - t0) / 1e3 : kInf);
    const OptimumResult opt = shortest_path(GridChecker(r.problem->grid, r.problem->rule), moved, r.goal);
    ratios.push_back(again.solved() && opt.found ? again.cost / opt.length : kInf);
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

OmplSetup ompl_setup(const Race& r) {
  const Grid2D& g = r.problem->grid;
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds b(2);
  b.setLow(0, g.origin_x);
  b.setHigh(0, g.max_x());
  b.setLow(1, g.origin_y);
  b.setHigh(1, g.max_y());
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const GridChecker* check = r.check;
  si->setStateValidityChecker([check](const ob::State* s) { return check->point_free(GridMotionValidator::point(s)); });
  si->setMotionValidator(std::make_shared<GridMotionValidator>(si, *check));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  start[0] = r.start.x();
  start[1] = r.start.y();
  goal[0] = r.goal.x();
  goal[1] = r.goal.y();
  pdef->setStartAndGoalStates(start, goal);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  return {si, pdef};
}

double path_cost(const og::PathGeometric& p) { return p.length(); }

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

// An anytime OMPL planner: improvements come from the intermediate-solution callback (RRT*,
// BIT* and ABIT* call it) and, for planners that do not call it (AIT* in 1.5.2), from the
// problem definition's best solution, looked at whenever the planner asks the termination
// condition (every iteration).
Run run_ompl_anytime(const Race& r, const OmplSetup& s, const PlannerFactory& make) {
  Run run;
  bool reached = false;
  r.check->reset(r.problem->grid, r.problem->rule);  // cold: no block summaries from earlier runs
  s.pdef->clearSolutionPaths();
  ob::PlannerPtr planner = make(s.si);
  planner->setProblemDefinition(s.pdef);
  planner->setup();
  int64_t t0 = 0;
  double best = kInf;
  auto improved = [&](double c) {
    if (!(c < best)) return;
    best = c;
    run.events.push_back({(now_ns() - t0) / 1e3, c});
    reached |= c <= r.target_cost;
  };
  s.pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost c) { improved(c.value()); });
  ob::PathPtr seen;
  t0 = now_ns();
  ob::PlannerTerminationCondition ptc([&] {
    if (s.pdef->hasExactSolution()) {
      ob::PathPtr p = s.pdef->getSolutionPath();
      if (p != seen) {
        seen = p;
        improved(path_cost(*p->as<og::PathGeometric>()));
      }
    }
    const double t = (now_ns() - t0) / 1e3;
    return t >= r.cap_us || (reached && t >= r.until_us);
  });
  planner->solve(ptc);
  run.end_us = (now_ns() - t0) / 1e3;
  s.pdef->setIntermediateSolutionCallback(nullptr);
  return run;
}

// RRTConnect, then PathSimplifier::simplifyMax on its path; both count in the time. Two events:
// the raw path (the first solution) and the simplified one.
Run run_ompl_connect_simplified(const Race& r, const OmplSetup& s) {
  Run run;
  r.check->reset(r.problem->grid, r.problem->rule);
  s.pdef->clearSolutionPaths();
  auto planner = std::make_shared<og::RRTConnect>(s.si);
  planner->setProblemDefinition(s.pdef);
  planner->setup();
  og::PathSimplifier simplifier(s.si);
  const int64_t t0 = now_ns();
  const auto status = planner->solve(ob::timedPlannerTerminationCondition(r.cap_us / 1e6));
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    og::PathGeometric path(*s.pdef->getSolutionPath()->as<og::PathGeometric>());
    run.events.push_back({(now_ns() - t0) / 1e3, path_cost(path)});
    simplifier.simplifyMax(path);
    const double c = path_cost(path);
    const double t = (now_ns() - t0) / 1e3;
    if (c < run.events.back().second) run.events.push_back({t, c});
  }
  run.end_us = (now_ns() - t0) / 1e3;
  return run;
}

// ---- the entries ----
struct Entry {
  std::string name;
  bool ompl;
  std::function<Run(const Race&, const OmplSetup&, int seed)> run;
};

template <class P>
PlannerFactory with_range(double range_m) {
  return [range_m](const ob::SpaceInformationPtr& si) {
    auto p = std::make_shared<P>(si);
    if (range_m > 0) p->setRange(range_m);
    return p;
  };
}

template <class P>
PlannerFactory plain() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}

std::vector<Entry> entries(const RrtOptions& detour_opts) {
  auto detour = [](RrtOptions o) {
    auto planner = std::make_shared<RrtStar>(o);  // one object for all seeds, as the planner process keeps it
    return [planner](const Race& r, const OmplSetup&, int seed) { return run_detour(r, *planner, seed); };
  };
  auto anytime = [](PlannerFactory f) {
    return [f](const Race& r, const OmplSetup& s, int) { return run_ompl_anytime(r, s, f); };
  };
  RrtOptions no_visibility = detour_opts;  // what the visibility start buys
  no_visibility.visibility_max_corners = 0;
  RrtOptions authors = authors_rrt_options();
  authors.blocked_from = detour_opts.blocked_from;
  authors.unknown_is_free = detour_opts.unknown_is_free;
  const double step = detour_opts.step_m;
  const std::string st = std::to_string(static_cast<int>(step));
  return {
      {"detour", false, detour(detour_opts)},
      {"detour without visibility start", false, detour(no_visibility)},
      {"detour authors preset (500 it)", false, detour(authors)},
      {"OMPL RRTstar default range", true, anytime(with_range<og::RRTstar>(0))},
      {"OMPL RRTstar range " + st + " m", true, anytime(with_range<og::RRTstar>(step))},
      {"OMPL InformedRRTstar default range", true, anytime(with_range<og::InformedRRTstar>(0))},
      {"OMPL InformedRRTstar range " + st + " m", true, anytime(with_range<og::InformedRRTstar>(step))},
      {"OMPL RRTConnect + simplifyMax", true,
       [](const Race& r, const OmplSetup& s, int) { return run_ompl_connect_simplified(r, s); }},
      {"OMPL BITstar", true, anytime(plain<og::BITstar>())},
      {"OMPL ABITstar", true, anytime(plain<og::ABITstar>())},
      {"OMPL AITstar", true, anytime(plain<og::AITstar>())},
  };
}

// ---- reporting ----
struct Summary {
  std::string planner;
  bool ompl = false;
  double succ10 = 0, succ100 = 0, first_med = kInf, first_p90 = kInf, pct5_med = kInf;
  std::vector<double> ratio_at;  // median cost / optimum at each checkpoint
  double final_ratio = kInf;     // median cost / optimum at the end of the run
  double end_med = kInf;         // median duration of a run
};

Summary summarize(const Entry& e, const std::vector<Run>& runs, double opt, double cap_us) {
  Summary s;
  s.planner = e.name;
  s.ompl = e.ompl;
  std::vector<double> first, pct5, fin, end;
  for (const Run& r : runs) {
    first.push_back(r.first_us());
    pct5.push_back(r.time_to(opt * 1.05, cap_us));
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

// The best OMPL entry: the least median time to 5 %; among those that never got there (at the
// cap), the least median cost at 100 ms.
const Summary* best_ompl(const std::vector<Summary>& rows) {
  const Summary* best = nullptr;
  for (const Summary& s : rows) {
    if (!s.ompl) continue;
    if (!best || s.pct5_med < best->pct5_med ||
        (s.pct5_med == best->pct5_med && s.ratio_at.back() < best->ratio_at.back()))
      best = &s;
  }
  return best;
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

std::string slug(const std::string& name) {
  std::string s;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!s.empty() && s.back() != '_') s += '_';
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s;
}

std::string pct5_text(const Summary& s, double cap_us) {
  if (s.planner.find("authors") != std::string::npos) return "500 it: " + us(s.end_med);
  return s.pct5_med >= cap_us ? "> " + us(cap_us) : us(s.pct5_med);
}

std::string json_summary(const Summary& s) {
  std::ostringstream j;
  j << "{\"first_us\": " << json_num(s.first_med) << ", \"first_p90_us\": " << json_num(s.first_p90)
    << ", \"pct5_us\": " << json_num(s.pct5_med) << ", \"success_10ms\": " << json_num(s.succ10)
    << ", \"success_100ms\": " << json_num(s.succ100);
  for (std::size_t c = 0; c < kCheckpointsMs.size(); ++c)
    j << ", \"cost_ratio_" << kCheckpointsMs[c] << "ms\": " << json_num(s.ratio_at[c]);
  j << ", \"cost_ratio_at_stop\": " << json_num(s.final_ratio) << ", \"run_us\": " << json_num(s.end_med) << "}";
  return j.str();
}

int usage() {
  std::fprintf(stderr,
               "usage: planner_bench [--out FILE] [--seeds N] [--flight-seeds N] [--cap-ms MS] [--problems DIR]\n"
               "                     [--only REGEX] [--planners REGEX]\n"
               "  --problems DIR   flight maps (*.problem, detour-inspect problems); default planner/flight_maps\n"
               "  --only REGEX     problems whose name matches; --planners REGEX: planners (detour always runs)\n");
  return 2;
}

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
    try {
      if (a == "--out") bo.out = next();
      else if (a == "--seeds") bo.seeds = std::stoi(next());
      else if (a == "--flight-seeds") bo.flight_seeds = std::stoi(next());
      else if (a == "--cap-ms") bo.cap_ms = std::stod(next());
      else if (a == "--problems") bo.problems = next();
      else if (a == "--only") bo.only = next();
      else if (a == "--planners") bo.planners = next();
      else return usage();
    } catch (const std::exception&) {
      std::fprintf(stderr, "planner_bench: bad value for %s\n", a.c_str());
      return 2;
    }
  }
  if (bo.seeds < 1 || bo.flight_seeds < 1 || !(bo.cap_ms >= bo.until_ms)) {
    std::fprintf(stderr, "planner_bench: seeds must be >= 1 and --cap-ms >= %.0f\n", bo.until_ms);
    return 2;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl::RNG::setSeed(1);  // before any OMPL RNG exists: every run's derived seeds repeat run to run

  std::vector<PlannerProblem> problems = benchmark_problems();
  const std::size_t n_synthetic = problems.size();
  try {
    for (PlannerProblem& p : load_problem_dir(bo.problems)) problems.push_back(std::move(p));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_bench: %s\n", e.what());
    return 1;
  }
  const std::regex only(bo.only.empty() ? ".*" : bo.only), which(bo.planners.empty() ? ".*" : bo.planners);

  const RrtOptions detour_opts;  // the shipped defaults (config/planner.yaml)
  const double cap_us = bo.cap_ms * 1000;
  std::printf("# planner_bench\n\n%d seeds per planner on the synthetic problems, %d on the %zu flight maps of %s; "
              "time to 5 %% capped at %.0f ms (not reached counts as the cap, shown as \"> cap\"). Times are "
              "wall-clock (steady_clock) from the planner's start (OMPL: from solve(), after setup()); cost/opt is "
              "the median over seeds, — while fewer than half have a path. Runs last 100 ms, longer (to the cap) "
              "until they reach 5 %%; seed by seed, each planner in turn. All start cold: detour runs one RrtStar object over all seeds (its checker "
              "is reset by begin()), OMPL a fresh planner per run with the GridChecker reset before it "
              "(ompl::RNG::setSeed(1) once, so its runs repeat run to run). Start and goal are moved out of "
              "blocked cells once, for every planner, as detour's planner does.\n\n",
              bo.seeds, bo.flight_seeds, problems.size() - n_synthetic, bo.problems.c_str(), bo.cap_ms);
  std::printf("detour: %s. OMPL %s, every planner at its defaults except the range where named (OMPL's default "
              "range: 0.2 × the space's diagonal); RRTConnect's time includes PathSimplifier::simplifyMax; the "
              "same GridChecker as state validity checker and motion validator for all.\n\n",
              detour_opts.variant().c_str(), kOmplVersion.c_str());

  std::ostringstream json;
  json << "{\n  \"ompl_version\": \"" << kOmplVersion << "\",\n  \"detour_variant\": \"" << detour_opts.variant()
       << "\",\n  \"seeds\": " << bo.seeds << ",\n  \"flight_seeds\": " << bo.flight_seeds
       << ",\n  \"cap_ms\": " << bo.cap_ms << ",\n  \"problems\": {";
  std::vector<std::string> replan_rows, best_rows;
  bool first_problem = true;
  for (std::size_t pi = 0; pi < problems.size(); ++pi) {
    const PlannerProblem& p = problems[pi];
    if (!std::regex_search(p.name, only)) continue;
    const bool flight = pi >= n_synthetic;
    const int seeds = flight ? bo.flight_seeds : bo.seeds;
    GridChecker check(p.grid, p.rule);
    const auto fs = check.nearest_free(p.start), fg = check.nearest_free(p.goal);
    if (!fs || !fg) {
      std::fprintf(stderr, "planner_bench: %s has no free cell\n", p.name.c_str());
      return 1;
    }
    const int64_t t0 = now_ns();
    const OptimumResult opt = shortest_path(check, *fs, *fg);
    const double opt_ms = (now_ns() - t0) / 1e6;
    if (!opt.found) {
      std::fprintf(stderr, "planner_bench: %s has no path\n", p.name.c_str());
      return 1;
    }
    const Race race{&p, *fs, *fg, &check, opt.length * 1.05, bo.until_ms * 1000, cap_us};
    const OmplSetup os = ompl_setup(race);
    RrtOptions opts = detour_opts;
    opts.blocked_from = p.rule.blocked_from;
    opts.unknown_is_free = p.rule.unknown_is_free;
    std::vector<Entry> es;
    for (Entry& e : entries(opts))
      if (!e.ompl || std::regex_search(e.name, which)) es.push_back(std::move(e));
    // Seed by seed, every planner in turn: the machine's load changes alike for all of them.
    std::vector<std::vector<Run>> runs(es.size());
    for (int s = 0; s < seeds; ++s)
      for (std::size_t k = 0; k < es.size(); ++k) runs[k].push_back(es[k].run(race, os, s));
    std::vector<Summary> rows;
    for (std::size_t k = 0; k < es.size(); ++k) rows.push_back(summarize(es[k], runs[k], opt.length, cap_us));
    std::printf("\n## %s%s\n\noptimum %.3f m (%d corners, %.1f ms), grid %d × %d%s\n\n", p.name.c_str(),
                flight ? " (flight map)" : "", opt.length, opt.corner_vertices, opt_ms, p.grid.width, p.grid.height,
                p.source.empty() ? "" : (", " + p.source).c_str());
    std::printf("| planner | succ ≤10 ms | succ ≤100 ms | first (median) | first (p90) | ≤5 %% (median) | "
                "cost/opt 1 ms | 5 ms | 20 ms | 100 ms | at stop |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Summary& s : rows) {
      std::printf("| %s | %.0f %% | %.0f %% | %s | %s | %s |", s.planner.c_str(), s.succ10 * 100, s.succ100 * 100,
                  us(s.first_med).c_str(), us(s.first_p90).c_str(), pct5_text(s, cap_us).c_str());
      for (double r : s.ratio_at) std::printf(" %s |", num(r).c_str());
      std::printf(" %s |\n", num(s.final_ratio).c_str());
    }
    const Summary& d = rows[0];
    const Summary* b = best_ompl(rows);
    const double ratio = b ? d.pct5_med / b->pct5_med : kInf;
    const Summary& nv = rows[1];
    if (b)
      best_rows.push_back("| " + p.name + " | " + num(opt.length, "%.2f") + " | " + num(d.succ10 * 100, "%.0f") +
                          " % | " + pct5_text(d, cap_us) + " | " + num(nv.succ10 * 100, "%.0f") + " % | " +
                          pct5_text(nv, cap_us) + " | " + b->planner.substr(5) + " | " +
                          num(b->succ10 * 100, "%.0f") + " % | " + pct5_text(*b, cap_us) + " | " +
                          num(ratio, "%.2f") + " |");
    const auto [replan_us, replan_ratio] = run_detour_replan(race, opts, seeds);
    replan_rows.push_back("| " + p.name + " | " + us(quantile(replan_us, 0.5)) + " | " + us(quantile(replan_us, 0.9)) +
                          " | " + num(quantile(replan_ratio, 0.5)) + " | " + num(quantile(replan_ratio, 0.9)) + " |");
    std::fprintf(stderr, "%s: optimum %.3f m; detour ≤5 %% %s, best OMPL %s %s (ratio %.2f)\n", p.name.c_str(),
                 opt.length, us(d.pct5_med).c_str(), b ? b->planner.c_str() : "-", b ? us(b->pct5_med).c_str() : "-",
                 ratio);
    json << (first_problem ? "" : ",") << "\n    \"" << p.name << "\": {\n      \"flight_map\": " << (flight ? "true" : "false")
         << ",\n      \"optimum_m\": " << json_num(opt.length) << ",\n      \"seeds\": " << seeds
         << ",\n      \"best_ompl\": \"" << (b ? b->planner : "") << "\",\n      \"detour_over_best_ompl_5pct\": "
         << json_num(ratio) << ",\n      \"planners\": {";
    for (std::size_t k = 0; k < rows.size(); ++k)
      json << (k ? "," : "") << "\n        \"" << slug(rows[k].planner) << "\": " << json_summary(rows[k]);
    json << "\n      },\n      \"detour_replan_us\": " << json_num(quantile(replan_us, 0.5))
         << ",\n      \"detour_replan_cost_ratio\": " << json_num(quantile(replan_ratio, 0.5)) << "\n    }";
    first_problem = false;
    std::fflush(stdout);
  }
  std::printf("\n## detour against the best OMPL entry\n\nBest OMPL entry per problem: the least median time to "
              "within 5 %% of the optimum (cold start; RRTConnect with its simplifier's time).\n\n"
              "| problem | optimum (m) | detour succ ≤10 ms | detour ≤5 %% (median) | without visibility start: succ "
              "≤10 ms | ≤5 %% | best OMPL | its succ ≤10 ms | its ≤5 %% (median) | detour / best |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& r : best_rows) std::printf("%s\n", r.c_str());
  std::printf("\nWarm replans (planner process style; not in the race above): after a plan, the vehicle 0.5 m along "
              "the path, replan() on the same map with the still-valid path as the tree's seed, stopping at the "
              "first path.\n\n| problem | time to a path (median) | (p90) | cost/opt (median) | (p90) |\n"
              "|---|---|---|---|---|\n");
  for (const std::string& r : replan_rows) std::printf("%s\n", r.c_str());
  json << "\n  }\n}\n";
  std::filesystem::path out(bo.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  std::ofstream(out) << json.str();
  std::printf("\nJSON: %s\n", bo.out.c_str());
  return 0;
}
