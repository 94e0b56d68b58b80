// The benchmark worlds (see planner_problems.hpp).
#include "planner/planner_problems.hpp"

#include "mapper/mapper_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace detour {

namespace {
constexpr double kResolution = 0.2;  // [m]
const double kInflate = mapper::MapperOptions{}.d_safe_m;  // [m] the mapper's d_safe (the paper's 3 m)
}  // namespace

Grid2D make_box_grid(const Box2& bounds, const std::vector<Box2>& boxes, double resolution, double inflate_m) {
  const int w = static_cast<int>(std::lround((bounds.x1 - bounds.x0) / resolution));
  const int h = static_cast<int>(std::lround((bounds.y1 - bounds.y0) / resolution));
  Grid2D g(bounds.x0, bounds.y0, resolution, w, h, cell::kFree);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const double cx = g.center_x(ix), cy = g.center_y(iy);
      int8_t v = cell::kFree;
      for (const Box2& b : boxes) {
        const double dx = std::max({b.x0 - cx, 0.0, cx - b.x1}), dy = std::max({b.y0 - cy, 0.0, cy - b.y1});
        const double d2 = dx * dx + dy * dy;
        if (d2 == 0.0) {
          v = cell::kOccupied;
          break;
        }
        if (d2 <= inflate_m * inflate_m) v = cell::kSafety;
      }
      g.at(ix, iy) = v;
    }
  }
  return g;
}

std::vector<Box2> world1_boxes() {
  // Pillars 2 m along x × 1 m along y.
  std::vector<Box2> out;
  for (auto [x, y] : {std::pair{17.5, 0.0}, {35.5, 0.0}, {26.0, 6.0}, {26.0, -6.0}})
    out.push_back({x - 1.0, y - 0.5, x + 1.0, y + 0.5});
  return out;
}

std::vector<Box2> world2_boxes() {
  return {
      {34.0, -21.0, 34.2, 20.8},   // back wall
      {22.0, 20.8, 39.2, 21.0},    // thin arms
      {22.0, -21.2, 39.2, -21.0},
      {22.0, 21.0, 27.0, 22.0},    // 1 m thick part of the arms
      {22.0, -22.2, 27.0, -21.2},
  };
}

PlannerProblem world1_problem() {
  return {"world1", make_box_grid({-5, -25, 55, 25}, world1_boxes(), kResolution, kInflate), {0, 0}, {50, 0}};
}

PlannerProblem world2_problem() {
  return {"world2", make_box_grid({-5, -35, 55, 35}, world2_boxes(), kResolution, kInflate), {0, 0}, {50, 0}};
}

PlannerProblem world2_inside_problem() {
  PlannerProblem p = world2_problem();
  p.name = "world2_inside";
  p.start = {25, 0};
  return p;
}

PlannerProblem local_problem() {
  // Box of start and goal grown by 10 m; the cell edges coincide with world1's grid.
  return {"local", make_box_grid({2, -10, 40, 10}, world1_boxes(), kResolution, kInflate), {12, 0}, {30, 0}};
}

std::vector<PlannerProblem> benchmark_problems() {
  return {world1_problem(), world2_problem(), world2_inside_problem(), local_problem()};
}

// ---- problem files ----

namespace {

constexpr const char* kMagic = "detour-planner-problem";
constexpr int kFormat = 1;
constexpr int64_t kMaxCells = 50'000'000;  // as grid_problem() allows for a map message

std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

void write_problem(std::ostream& out, const PlannerProblem& p) {
  const Grid2D& g = p.grid;
  out << kMagic << " " << kFormat << "\n"
      << "name " << p.name << "\n";
  if (!p.source.empty()) out << "source " << p.source << "\n";
  out << "origin " << exact(g.origin_x) << " " << exact(g.origin_y) << "\n"
      << "resolution " << exact(g.resolution) << "\n"
      << "size " << g.width << " " << g.height << "\n"
      << "start " << exact(p.start.x()) << " " << exact(p.start.y()) << "\n"
      << "goal " << exact(p.goal.x()) << " " << exact(p.goal.y()) << "\n"
      << "rule " << p.rule.blocked_from << " " << (p.rule.unknown_is_free ? 1 : 0) << "\ncells\n";
  std::size_t col = 0;
  for (std::size_t i = 0; i < g.cells.size();) {
    std::size_t j = i;
    while (j < g.cells.size() && g.cells[j] == g.cells[i]) ++j;
    const std::string tok = std::to_string(static_cast<int>(g.cells[i])) + ":" + std::to_string(j - i);
    if (col > 0 && col + tok.size() >= 100) {
      out << "\n";
      col = 0;
    }
    out << (col > 0 ? " " : "") << tok;
    col += tok.size() + 1;
    i = j;
  }
  out << "\n";
}

PlannerProblem read_problem(std::istream& in, const std::string& what) {
  PlannerProblem p;
  int line_no = 0;
  auto fail = [&](const std::string& why) -> ProblemFileError {
    return ProblemFileError(what + ":" + std::to_string(line_no) + ": " + why);
  };
  std::string line;
  bool have[6] = {};  // origin, resolution, size, start, goal, cells
  int64_t w = 0, h = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    auto numbers = [&](int n, double* v) {
      for (int k = 0; k < n; ++k)
        if (!(ls >> v[k]) || !std::isfinite(v[k])) throw fail("'" + key + "' needs " + std::to_string(n) + " numbers");
      std::string extra;
      if (ls >> extra) throw fail("'" + key + "': unexpected '" + extra + "'");
    };
    double v[2];
    if (line_no == 1) {
      int format = 0;
      if (key != kMagic || !(ls >> format)) throw fail(std::string("not a planner problem (no '") + kMagic + "' line)");
      if (format != kFormat) throw fail("format " + std::to_string(format) + " (this build reads " + std::to_string(kFormat) + ")");
      continue;
    }
    if (key.empty() || key[0] == '#') continue;
    if (key == "name") {
      std::getline(ls >> std::ws, p.name);
    } else if (key == "source") {
      std::getline(ls >> std::ws, p.source);
    } else if (key == "origin") {
      numbers(2, v);
      p.grid.origin_x = v[0], p.grid.origin_y = v[1], have[0] = true;
    } else if (key == "resolution") {
      numbers(1, v);
      if (!(v[0] > 0.0) || v[0] > 100.0) throw fail("resolution must be in (0, 100] m");
      p.grid.resolution = v[0], have[1] = true;
    } else if (key == "size") {
      numbers(2, v);
      if (v[0] < 1 || v[1] < 1 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] * v[1] > kMaxCells)
        throw fail("size must be two whole numbers >= 1 with at most " + std::to_string(kMaxCells) + " cells");
      w = static_cast<int64_t>(v[0]), h = static_cast<int64_t>(v[1]), have[2] = true;
    } else if (key == "start") {
      numbers(2, v);
      p.start = {v[0], v[1]}, have[3] = true;
    } else if (key == "goal") {
      numbers(2, v);
      p.goal = {v[0], v[1]}, have[4] = true;
    } else if (key == "rule") {
      numbers(2, v);
      if (v[0] < 1 || v[0] > 127 || v[0] != std::floor(v[0]) || (v[1] != 0 && v[1] != 1))
        throw fail("rule needs blocked_from (1-127) and unknown_is_free (0 or 1)");
      p.rule = {static_cast<int>(v[0]), v[1] == 1};
    } else if (key == "cells") {
      if (!have[2]) throw fail("'cells' before 'size'");
      p.grid.width = static_cast<int>(w);
      p.grid.height = static_cast<int>(h);
      p.grid.cells.clear();
      p.grid.cells.reserve(static_cast<std::size_t>(w * h));
      std::string tok;
      while (std::getline(in, line)) {
        ++line_no;
        std::istringstream cs(line);
        while (cs >> tok) {
          char* end = nullptr;
          const long value = std::strtol(tok.c_str(), &end, 10);
          const bool colon = end != tok.c_str() && *end == ':';
          const long long count = colon ? std::strtoll(end + 1, &end, 10) : 0;
          if (!colon || *end != '\0' || value < -128 || value > 127 || count < 1 ||
              static_cast<int64_t>(p.grid.cells.size()) + count > w * h)
            throw fail("bad run '" + tok + "' (value:count, value -128..127, no more cells than size)");
          p.grid.cells.insert(p.grid.cells.end(), static_cast<std::size_t>(count), static_cast<int8_t>(value));
        }
      }
      if (static_cast<int64_t>(p.grid.cells.size()) != w * h)
        throw fail("cells: " + std::to_string(p.grid.cells.size()) + " of " + std::to_string(w * h) + " given");
      have[5] = true;
    } else {
      throw fail("unknown key '" + key + "'");
    }
  }
  if (line_no == 0) throw fail("empty file");
  const char* names[] = {"origin", "resolution", "size", "start", "goal", "cells"};
  for (int k = 0; k < 6; ++k)
    if (!have[k]) throw fail(std::string("missing '") + names[k] + "'");
  return p;
}

PlannerProblem load_problem_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ProblemFileError(path + ": cannot open");
  PlannerProblem p = read_problem(in, path);
  if (p.name.empty()) p.name = std::filesystem::path(path).stem().string();
  return p;
}

void save_problem_file(const std::string& path, const PlannerProblem& p) {
  std::ofstream out(path);
  write_problem(out, p);
  if (!out) throw ProblemFileError(path + ": cannot write");
}

std::vector<PlannerProblem> load_problem_dir(const std::string& dir) {
  std::vector<std::string> paths;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return {};
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".problem") paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  std::vector<PlannerProblem> out;
  for (const std::string& p : paths) out.push_back(load_problem_file(p));
  return out;
}

}  // namespace detour
