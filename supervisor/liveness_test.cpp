// The supervisor's kill rule: silence, or progress standing still while inputs arrive.
#include "supervisor/liveness.hpp"

#include <gtest/gtest.h>

namespace detour::supervisor {
namespace {

// Heartbeats at 5 Hz from t0 to t1 with progress p(t), inputs i(t) published meanwhile; the first
// verdict that is not "" (or "").
template <class P, class I>
std::string beat(LivenessWatch& w, double t0, double t1, P p, I i, double* at = nullptr) {
  for (double t = t0; t <= t1 + 1e-9; t += 0.2) {
    w.heartbeat(t, p(t));
    w.inputs(t, i(t));
    if (std::string v = w.verdict(t); !v.empty()) {
      if (at) *at = t;
      return v;
    }
  }
  return "";
}

TEST(Liveness, SilenceBeyondTheTimeoutIsDeath) {
  LivenessWatch w;
  w.start(0.0);
  EXPECT_EQ(w.verdict(9.9), "");  // grace from the spawn: a slow start is not death either
  EXPECT_NE(w.verdict(10.1).find("no heartbeat since its start for 10.1 s"), std::string::npos);
  w.heartbeat(10.2, 3.0);
  EXPECT_EQ(w.verdict(11.1), "");
  EXPECT_NE(w.verdict(11.3).find("silent for 1.1 s"), std::string::npos);
}

TEST(Liveness, ASlowComponentWhoseProgressMovesIsNeverKilled) {
  LivenessWatch w;
  w.start(0.0);
  // A mapper 20x too slow: 60 frames/s arrive, one is integrated every 2 s, for a minute.
  EXPECT_EQ(beat(w, 0.0, 60.0, [](double t) { return std::optional<double>(static_cast<int>(t / 2.0)); },
                 [](double t) { return 60.0 * t; }),
            "");
}

TEST(Liveness, ProgressStandingStillWhileInputsArriveIsDeath) {
  LivenessWatch w;
  w.start(0.0);
  double at = 0.0;
  // Integrates until t = 10 s, then hangs in a frame while frames keep coming.
  const std::string v = beat(w, 0.0, 30.0, [](double t) { return std::optional<double>(t < 10.0 ? 30.0 * t : 300.0); },
                             [](double t) { return 30.0 * t; }, &at);
  EXPECT_NE(v.find("no progress for"), std::string::npos) << v;
  EXPECT_GT(at, 10.0 + 5.0);
  EXPECT_LT(at, 10.0 + 5.0 + 0.5);
}

TEST(Liveness, NoInputNoWorkIsNotDeath) {
  LivenessWatch w;
  w.start(0.0);
  // Frames stop at t = 10 s (the camera stopped, the planner has no request): progress stops too.
  EXPECT_EQ(beat(w, 0.0, 60.0, [](double t) { return std::optional<double>(t < 10.0 ? 30.0 * t : 300.0); },
                 [](double t) { return t < 10.0 ? 30.0 * t : 300.0; }),
            "");
  // An input published just before the last progress but reported after it (the publisher's heartbeat
  // came later) is not an input left unhandled.
  LivenessWatch late;
  late.start(0.0);
  late.heartbeat(0.0, 10.0);
  late.inputs(0.0, 9.0);
  late.inputs(0.3, 10.0);
  EXPECT_EQ(beat(late, 0.4, 30.0, [](double) { return std::optional<double>(10.0); }, [](double) { return 10.0; }), "");
}

TEST(Liveness, WithoutAProgressCounterOnlySilenceCounts) {
  LivenessWatch w;
  w.start(0.0);
  EXPECT_EQ(beat(w, 0.0, 30.0, [](double) { return std::optional<double>(); }, [](double t) { return 30.0 * t; }), "");
  LivenessOptions off;
  off.progress_timeout_s = 0.0;
  LivenessWatch never(off);
  never.start(0.0);
  EXPECT_EQ(beat(never, 0.0, 30.0, [](double) { return std::optional<double>(1.0); }, [](double t) { return 30.0 * t; }), "");
}

TEST(Liveness, ASilentProcessThatRunsOrWaitsForACpuIsStarvedNotDead) {
  LivenessWatch w;
  w.start(0.0);
  w.heartbeat(0.0, 1.0);
  // Its heartbeats stop coming (a loaded machine), but its threads keep running or waiting to run.
  for (double t = 0.0; t <= 3.0; t += 0.1) w.activity(t, 0.5 * t);
  EXPECT_EQ(w.verdict(3.0), "");
  for (double t = 3.1; t <= 10.5; t += 0.1) w.activity(t, 0.5 * t);
  EXPECT_NE(w.verdict(10.5).find("silent for 10.5 s"), std::string::npos);  // but not for ever
  // SIGSTOP at 0.1 s: neither runs nor waits from then on; dead at the heartbeat timeout as before.
  LivenessWatch stopped;
  stopped.start(0.0);
  stopped.heartbeat(0.0, 1.0);
  for (double t = 0.0; t <= 1.1; t += 0.1) stopped.activity(t, t < 0.1 ? t : 0.1);
  EXPECT_EQ(stopped.verdict(0.95), "");
  EXPECT_NE(stopped.verdict(1.05).find("silent for"), std::string::npos);
  // No samples of its activity: silence alone decides.
  LivenessWatch unknown;
  unknown.start(0.0);
  unknown.heartbeat(0.0, 1.0);
  EXPECT_NE(unknown.verdict(1.05).find("silent"), std::string::npos);
}

TEST(Liveness, TheSimulatorsInputIsTheWallClock) {
  EXPECT_TRUE(component_inputs("sim").wall_clock);
  EXPECT_EQ(component_inputs("mapper").channels, std::vector<std::string>{"DEPTH_IMAGE"});
  LivenessWatch w;
  w.start(0.0);
  EXPECT_NE(beat(w, 0.0, 30.0, [](double) { return std::optional<double>(7.0); }, [](double t) { return t; }).find("no progress"),
            std::string::npos);
}

}  // namespace
}  // namespace detour::supervisor
