// Flight maps as planner problems: a recorded LOCAL_MAP round-trips into the bench's grid (every
// cell value, origin, resolution), with the vehicle as start, the request's target as goal and
// the planner's rule for its escalation; trivial maps are left out; the CLI writes the files.
#include "supervisor/flight_problems.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <detour/occupancy_grid_t.hpp>
#include <detour/path_t.hpp>
#include <detour/plan_request_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include "components/grid_msg.hpp"
#include "supervisor/inspect_test_util.hpp"
#include "supervisor/temp_dir_test.hpp"

namespace detour::inspect {
namespace {

namespace fs = std::filesystem;
using testing::encode;
using testing::write_event;

// A 60 × 40 local map at 0.25 m: a square-inflated pillar (100, 80 ring, 30 rim) between start
// and target, a patch of unknown cells, everything else free.
occupancy_grid_t local_map(int64_t utime) {
  Grid2D g(-2.125, -3.3, 0.25, 60, 40, cell::kFree);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int d = std::max(std::abs(ix - 30), std::abs(iy - 20));  // Chebyshev: square inflation
      g.at(ix, iy) = d <= 2 ? cell::kOccupied : d <= 8 ? cell::kSafety : d <= 12 ? cell::kOuterRim : cell::kFree;
    }
  for (int iy = 30; iy < 36; ++iy)
    for (int ix = 5; ix < 12; ++ix) g.at(ix, iy) = cell::kUnknown;
  occupancy_grid_t m = to_message(g);
  m.utime = utime;
  m.d_corner = 6.0;
  m.d_safe = 3.0;
  return m;
}

class FlightProblems : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    log_ = (dir_ / "bus.lcmlog").string();
    record::LogWriter log(log_);
    int64_t t = 1'000'000;
    auto at = [&](int64_t utime) { return t = utime; };
    vehicle_state_t vs{};
    vs.utime = at(1'000'000);
    vs.position[0] = 0.4, vs.position[1] = 1.6;
    write_event(log, "VEHICLE_STATE", t, encode(vs));
    plan_request_t rq{};
    rq.utime = at(1'010'000);
    rq.request_id = 5;
    rq.active = true;
    rq.target[0] = 12.6, rq.target[1] = 1.7;
    write_event(log, "PLAN_REQUEST", t, encode(rq));
    write_event(log, "LOCAL_MAP", at(1'020'000), encode(local_map(1'020'000)));
    path_t sp{};
    sp.utime = at(1'030'000);
    sp.request_id = 5;
    sp.map_utime = 1'020'000;
    write_event(log, "SAFE_PATH", t, encode(sp));
    // Later, escalated to cross the rim, on a new map: its own problem, with blocked_from 80.
    rq.utime = at(4'000'000);
    rq.escalation = plan_request_t::ESCALATION_CROSS_RIM;
    write_event(log, "PLAN_REQUEST", t, encode(rq));
    write_event(log, "LOCAL_MAP", at(4'010'000), encode(local_map(4'010'000)));
    sp.utime = at(4'020'000);
    sp.map_utime = 4'010'000;
    write_event(log, "SAFE_PATH", t, encode(sp));
    // Then the vehicle above the pillar's rim: the straight line to a target beside it is free.
    vs.utime = at(7'000'000);
    vs.position[0] = 1.0, vs.position[1] = 6.0;
    write_event(log, "VEHICLE_STATE", t, encode(vs));
    rq.utime = at(7'000'001);
    rq.request_id = 6;
    rq.escalation = 0;
    rq.target[1] = 6.0;
    write_event(log, "PLAN_REQUEST", t, encode(rq));
    write_event(log, "LOCAL_MAP", at(7'010'000), encode(local_map(7'010'000)));
    sp.utime = at(7'020'000);
    sp.request_id = 6;
    sp.map_utime = 7'010'000;
    write_event(log, "SAFE_PATH", t, encode(sp));
  }
  std::string log_;
};

TEST_F(FlightProblems, ARecordedLocalMapRoundTripsIntoTheBenchGrid) {
  ProblemExtractOptions opt;
  opt.name_prefix = "test";
  ProblemExtractStats st;
  const std::vector<PlannerProblem> got = extract_problems(log_, opt, &st);
  EXPECT_EQ(st.plans, 3);
  EXPECT_EQ(st.trivial, 1);
  EXPECT_EQ(st.unsolvable, 0);
  ASSERT_EQ(got.size(), 2u);
  const Grid2D want = to_grid(local_map(0));
  for (std::size_t k = 0; k < got.size(); ++k) {
    // Through the file, as planner_bench reads it.
    const std::string path = (dir_ / (got[k].name + ".problem")).string();
    save_problem_file(path, got[k]);
    const PlannerProblem p = load_problem_file(path);
    EXPECT_EQ(p.name, k == 0 ? "test-t001.0" : "test-t004.0");
    EXPECT_EQ(p.grid.origin_x, want.origin_x);
    EXPECT_EQ(p.grid.origin_y, want.origin_y);
    EXPECT_EQ(p.grid.resolution, want.resolution);
    EXPECT_EQ(p.grid.width, want.width);
    EXPECT_EQ(p.grid.height, want.height);
    EXPECT_EQ(p.grid.cells, want.cells);  // rim, safety, obstacle and unknown cells as recorded
    EXPECT_EQ(p.start, Eigen::Vector2d(0.4, 1.6));
    EXPECT_EQ(p.goal, Eigen::Vector2d(12.6, 1.7));
    EXPECT_EQ(p.rule.blocked_from, k == 0 ? 30 : 80);
    EXPECT_TRUE(p.rule.unknown_is_free);
    EXPECT_NE(p.source.find("LOCAL_MAP utime " + std::to_string(k == 0 ? 1'020'000 : 4'010'000)), std::string::npos)
        << p.source;
  }
  // The spacing: one problem per every_s of sim time.
  opt.every_s = 5.0;
  EXPECT_EQ(extract_problems(log_, opt).size(), 1u);
}

TEST_F(FlightProblems, TheCommandWritesOneFilePerProblem) {
  const fs::path out = dir_ / "out";
  auto r = testing::run(std::string(DETOUR_INSPECT_EXE) + " problems " + log_ + " --out " + out.string() + " --all");
  ASSERT_EQ(r.code, 0) << r.out;
  int files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.path().extension() == ".problem";
  EXPECT_EQ(files, 3) << r.out;  // --all keeps the trivial one too
  EXPECT_NE(r.out.find("3 problems from 3 plans"), std::string::npos) << r.out;
  r = testing::run(std::string(DETOUR_INSPECT_EXE) + " problems " + log_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("problems needs --out DIR"), std::string::npos) << r.out;
  r = testing::run(std::string(DETOUR_INSPECT_EXE) + " problems " + (dir_ / "missing.lcmlog").string() + " --out " +
                   out.string());
  EXPECT_EQ(r.code, 1) << r.out;
}

}  // namespace
}  // namespace detour::inspect
