// Problem files: a grid with every cell value round-trips exactly; malformed files name the line.
#include "planner/planner_problems.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace detour {
namespace {

TEST(ProblemFile, RoundTripsEveryCellAndField) {
  PlannerProblem p;
  p.name = "flight-t012.3";
  p.source = "runs/x/bus.lcmlog: LOCAL_MAP utime 12300000";
  p.grid = Grid2D(-4.6000000000000005, 9.8, 0.2, 37, 23, cell::kFree);
  const int8_t values[] = {cell::kUnknown, cell::kFree, cell::kOuterRim, cell::kSafety, cell::kOccupied, 7, -128, 127};
  for (std::size_t i = 0; i < p.grid.cells.size(); ++i) p.grid.cells[i] = values[(i * i / 5) % 8];
  p.start = {0.1 + 0.2, -1.0 / 3.0};
  p.goal = {30, 1e-7};
  p.rule = {80, false};
  std::stringstream s;
  write_problem(s, p);
  const PlannerProblem q = read_problem(s, "mem");
  EXPECT_EQ(q.name, p.name);
  EXPECT_EQ(q.source, p.source);
  EXPECT_EQ(q.grid.origin_x, p.grid.origin_x);
  EXPECT_EQ(q.grid.origin_y, p.grid.origin_y);
  EXPECT_EQ(q.grid.resolution, p.grid.resolution);
  EXPECT_EQ(q.grid.width, p.grid.width);
  EXPECT_EQ(q.grid.height, p.grid.height);
  EXPECT_EQ(q.grid.cells, p.grid.cells);
  EXPECT_EQ(q.start, p.start);
  EXPECT_EQ(q.goal, p.goal);
  EXPECT_EQ(q.rule.blocked_from, 80);
  EXPECT_FALSE(q.rule.unknown_is_free);
}

TEST(ProblemFile, MalformedFilesNameTheLine) {
  auto error = [](const std::string& text) {
    std::istringstream in(text);
    try {
      read_problem(in, "f.problem");
    } catch (const ProblemFileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "detour-planner-problem 1\norigin 0 0\nresolution 0.2\nsize 2 2\nstart 0.1 0.1\ngoal 0.3 0.3\n";
  EXPECT_EQ(error("hello\n"), "f.problem:1: not a planner problem (no 'detour-planner-problem' line)");
  EXPECT_EQ(error("detour-planner-problem 2\n"), "f.problem:1: format 2 (this build reads 1)");
  EXPECT_EQ(error(head + "cells\n0:3\n"), "f.problem:8: cells: 3 of 4 given");
  EXPECT_EQ(error(head + "cells\n0:5\n"), "f.problem:8: bad run '0:5' (value:count, value -128..127, no more cells than size)");
  EXPECT_EQ(error(head + "cells\n0:2 x:2\n"), "f.problem:8: bad run 'x:2' (value:count, value -128..127, no more cells than size)");
  EXPECT_EQ(error(head + "colour red\n"), "f.problem:7: unknown key 'colour'");
  EXPECT_EQ(error(head + "rule 0 1\ncells\n0:4\n"), "f.problem:7: rule needs blocked_from (1-127) and unknown_is_free (0 or 1)");
  EXPECT_EQ(error("detour-planner-problem 1\nsize 2 x\n"), "f.problem:2: 'size' needs 2 numbers");
  EXPECT_EQ(error("detour-planner-problem 1\norigin 0 0\n"), "f.problem:2: missing 'resolution'");
  EXPECT_EQ(error(head + "cells\n0:4\n"), "no error");
}

}  // namespace
}  // namespace detour
