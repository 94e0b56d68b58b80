// The fault suite's scheduler (pool_starts): alone runs alone, timed runs `jobs` at a time, lockstep
// runs beside them at nice 19 and at full width once the timed runs are done; --jobs 1 is serial.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "supervisor/child_process.hpp"
#include "supervisor/fault_suite.hpp"
#include "supervisor/temp_dir_test.hpp"

namespace detour::supervisor {
namespace {

std::string starts(const PoolCounts& c, int jobs = 2, int lockstep_jobs = 3) {
  std::string s;
  for (const PoolStart& p : pool_starts(c, jobs, lockstep_jobs))
    s += std::string(s.empty() ? "" : " ") + "ATL"[p.kind] + std::to_string(p.nice);
  return s;
}

TEST(FaultPool, AloneRunsHaveTheMachineToThemselves) {
  PoolCounts c;
  c.alone_left = 5, c.timed_left = 10, c.lockstep_left = 10;
  EXPECT_EQ(starts(c), "A0");
  c.alone_left = 4, c.alone_active = 1;
  EXPECT_EQ(starts(c), "");
  c.alone_left = 0;  // the last alone run still flies: nothing beside it
  EXPECT_EQ(starts(c), "");
}

TEST(FaultPool, TimedRunsJobsAtATimeWithLockstepRunsNicedBesideThem) {
  PoolCounts c;
  c.timed_left = 10, c.lockstep_left = 10;
  EXPECT_EQ(starts(c), "T0 T0 L19 L19");
  c.timed_left = 8, c.timed_active = 2, c.lockstep_left = 8, c.lockstep_active = 2;
  EXPECT_EQ(starts(c), "");
  c.timed_active = 1, c.lockstep_active = 1;
  EXPECT_EQ(starts(c), "T0 L19");
}

TEST(FaultPool, LockstepRunsTakeTheWholeMachineOnceTheTimedOnesAreDone) {
  PoolCounts c;
  c.timed_left = 0, c.timed_active = 1, c.lockstep_left = 5, c.lockstep_active = 1;
  EXPECT_EQ(starts(c), "L19");  // still beside a timed run
  c.timed_active = 0;
  EXPECT_EQ(starts(c), "L0 L0");
  c.lockstep_left = 1;
  EXPECT_EQ(starts(c), "L0");
}

TEST(FaultPool, OneJobIsOneRunAtATimeOfAnyKind) {
  PoolCounts c;
  c.timed_left = 2, c.lockstep_left = 2;
  EXPECT_EQ(starts(c, 1), "T0");
  c.timed_active = 1;
  EXPECT_EQ(starts(c, 1), "");
  c.timed_left = 0, c.timed_active = 0;
  EXPECT_EQ(starts(c, 1), "L0");
  c.lockstep_active = 1;
  EXPECT_EQ(starts(c, 1), "");
}

TEST(FaultPool, ANicedRunAndItsChildrenRunAtTheLowerPriority) {
  const std::string file = "/tmp/fault_pool_test_nice_" + std::to_string(getpid());
  SpawnOptions so;
  so.nice = 7;
  ChildProcess p = ChildProcess::spawn({"/bin/sh", "-c", "sh -c nice > " + file}, so);  // a grandchild reports
  ASSERT_TRUE(p.wait(10.0));
  int niceness = -100;
  std::ifstream(file) >> niceness;
  std::remove(file.c_str());
  EXPECT_EQ(niceness, std::min(19, getpriority(PRIO_PROCESS, 0) + 7));
}

TEST(FaultPool, NothingLeftStartsNothing) { EXPECT_EQ(starts(PoolCounts{}), ""); }

// The suite's command line: a name --only does not know, or a speed that is not one, is an error that
// says so (it once ran an unknown name as nothing, silently); nothing is flown.
class FaultSuiteArgs : public TempDirTest {
 protected:
  std::string error_of(std::vector<std::string> args) {
    args.insert(args.begin(), {"detour-supervisor", "faults", "--out", (dir_ / "out").string()});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    const std::atomic<bool> stop{true};
    try {
      faults_main(static_cast<int>(argv.size()), argv.data(), stop);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(FaultSuiteArgs, AnUnknownFaultNameIsAnErrorThatListsTheKnownOnes) {
  const std::string e = error_of({"--only", "kill_mapper,stale_map"});
  EXPECT_NE(e.find("unknown fault 'stale_map'"), std::string::npos) << e;
  EXPECT_NE(e.find("kill_mapper"), std::string::npos) << e;
}

TEST_F(FaultSuiteArgs, ASpeedThatIsNotANumberIsAnError) {
  EXPECT_NE(error_of({"--speed", "fast"}).find("--speed must be"), std::string::npos);
  EXPECT_NE(error_of({"--speed", "-2"}).find("--speed must be"), std::string::npos);
}

}  // namespace
}  // namespace detour::supervisor
