// The run's phases and its children's: one test per transition of each table, the first outcome
// standing, and an unlisted transition aborting (in-process; test/ flies whole runs).
#include "supervisor/run_phases.hpp"

#include <gtest/gtest.h>

namespace detour::supervisor {
namespace {

RunPhases awaiting_ready() {
  RunPhases p;
  p.spawned();
  return p;
}

RunPhases flying(double sim_s = 2.0, double now_s = 5.0) {
  RunPhases p = awaiting_ready();
  p.start_mission(sim_s, now_s);
  return p;
}

TEST(RunPhasesTest, SpawningToAwaitingReady) {
  RunPhases p;
  EXPECT_EQ(p.kind(), RunPhaseKind::kSpawning);
  p.spawned();
  EXPECT_EQ(p.kind(), RunPhaseKind::kAwaitingReady);
  EXPECT_FALSE(p.finished());
  EXPECT_EQ(p.mission(), nullptr);
}

TEST(RunPhasesTest, AwaitingReadyToFlying) {
  const RunPhases p = flying(2.0, 5.0);
  EXPECT_EQ(p.kind(), RunPhaseKind::kFlying);
  ASSERT_NE(p.mission(), nullptr);
  EXPECT_EQ(p.mission()->start_sim_s, 2.0);
  EXPECT_EQ(p.mission()->start_sent_s, 5.0);
  EXPECT_TRUE(p.outcome().empty());
}

TEST(RunPhasesTest, AwaitingReadyToEndingBeforeTheMission) {
  RunPhases p = awaiting_ready();
  EXPECT_TRUE(p.end("fault", "not ready within 60 s: mapper"));
  EXPECT_EQ(p.kind(), RunPhaseKind::kEnding);
  EXPECT_TRUE(p.finished());
  EXPECT_EQ(p.outcome(), "fault");
  EXPECT_EQ(p.mission(), nullptr) << "the mission never started";
}

TEST(RunPhasesTest, FlyingToEndingKeepsTheStartAndTheFirstOutcomeStands) {
  RunPhases p = flying(2.0, 5.0);
  p.mission()->start_sent_s = 7.0;  // the start repeated
  EXPECT_TRUE(p.end("completed", ""));
  EXPECT_FALSE(p.end("collided", "pillar 3"));
  EXPECT_EQ(p.kind(), RunPhaseKind::kEnding);
  EXPECT_EQ(p.outcome(), "completed");
  EXPECT_EQ(p.detail(), "");
  ASSERT_NE(p.mission(), nullptr) << "messages after the outcome still belong to the mission";
  EXPECT_EQ(p.mission()->start_sent_s, 7.0);
}

TEST(RunPhasesTest, EndingToEnded) {
  RunPhases p = flying();
  p.end("timed_out", "mission not done after 300 s sim time");
  p.ended();
  EXPECT_EQ(p.kind(), RunPhaseKind::kEnded);
  EXPECT_TRUE(p.finished());
  EXPECT_EQ(p.outcome(), "timed_out");
  EXPECT_EQ(p.detail(), "mission not done after 300 s sim time");
  EXPECT_FALSE(p.end("fault", "late"));
  EXPECT_EQ(p.mission(), nullptr);
}

TEST(RunPhasesTest, UnlistedTransitionsAbort) {
  EXPECT_DEATH(RunPhases().start_mission(0.0, 0.0), "invariant broken");  // before every component was spawned
  EXPECT_DEATH(RunPhases().end("fault", "x"), "invariant broken");        // nothing can end while spawning
  EXPECT_DEATH(flying().ended(), "invariant broken");                      // no report before an outcome
  EXPECT_DEATH(awaiting_ready().end("", ""), "invariant broken");          // an outcome is never empty
  for (const auto& tr : kRunTransitions) EXPECT_NE(tr.from, RunPhaseKind::kEnded) << run_phase_name(tr.from);
}

TEST(ChildStateTest, StartingToReadyOnce) {
  ChildState c;
  EXPECT_EQ(c.kind(), ChildPhaseKind::kStarting);
  EXPECT_TRUE(c.became_ready());
  EXPECT_TRUE(c.ready());
  EXPECT_FALSE(c.became_ready()) << "a second READY heartbeat changes nothing";
  EXPECT_FALSE(c.respawn_at());
}

TEST(ChildStateTest, StartingToAwaitingRespawn) {
  ChildState c;
  c.killed(3.5);
  EXPECT_EQ(c.kind(), ChildPhaseKind::kAwaitingRespawn);
  EXPECT_EQ(c.respawn_at(), 3.5);
  EXPECT_FALSE(c.became_ready()) << "a dead incarnation's late heartbeat does not make it ready";
}

TEST(ChildStateTest, ReadyToAwaitingRespawnToStarting) {
  ChildState c;
  c.became_ready();
  c.killed(1.0);
  EXPECT_FALSE(c.ready());
  EXPECT_EQ(c.respawn_at(), 1.0);
  c.respawned();
  EXPECT_EQ(c.kind(), ChildPhaseKind::kStarting);
  EXPECT_FALSE(c.respawn_at());
}

TEST(ChildStateTest, UnlistedTransitionsAbort) {
  EXPECT_DEATH(ChildState().respawned(), "invariant broken");  // nothing to respawn
  EXPECT_DEATH(
      {
        ChildState c;
        c.killed(1.0);
        c.killed(2.0);
      },
      "invariant broken");
  EXPECT_STREQ(child_phase_name(ChildPhaseKind::kAwaitingRespawn), "awaiting respawn");
}

}  // namespace
}  // namespace detour::supervisor
