// Test fixture: a synthetic LCM log of a straight flight at 4 m/s past one box, with a detour in
// AVOIDING mode, SAFE_PATHs, setpoints, depth frames and photo triggers, whose metrics are known;
// and the identity of a hand-made sweep run for the report and sweep tests.
#pragma once

#include <cstdint>
#include <string>

#include "sim/world.hpp"
#include "supervisor/report.hpp"

namespace detour::supervisor::testing {

// One 2 × 1 × 25 m box standing at (20, 0).
sim::WorldSpec synthetic_world();

struct SyntheticOptions {
  bool master = true;       // MASTER_STATUS, MISSION, SAFE_PATH, SETPOINT, triggers, events
  bool collide = false;     // SIM_STATUS reports a collision at t = 8 s
  bool garbage = true;      // one undecodable VEHICLE_STATE and one event on an unknown channel
};

// Flight (sim time, 100 Hz VEHICLE_STATE):
//   0–1 s     climb 0 → 5 m at (0, 0)                       IDLE
//   1–3.5 s   (0,0) → (10,0) at 4 m/s                       MISSION (starts at 1 s)
//   3.5–6 s   (10,0) → (14,3) at 2 m/s                      AVOIDING
//   6–10 s    (14,3) → (26,3) at 3 m/s, passes the box      AVOIDING
//   10–12.5 s (26,3) → (30,0) at 2 m/s                      RETURNING
//   12.5–17.5 s (30,0) → (50,0) at 4 m/s                    MISSION, DONE at 17.5 s
//   17.5–18.5 s descend 5 → 0 m                             DONE
// The constants below are what the metrics must find.
struct Expected {
  static constexpr double kMissionStart = 1.0;
  static constexpr double kMissionTime = 16.5;
  static constexpr double kDistance = 10 + 5 + 12 + 5 + 20;
  static constexpr double kVMax = 4.0;
  // "During the path planning" = AVOIDING + RETURNING (3.5–12.5 s).
  static constexpr double kVMeanRrt = (250 * 2.0 + 400 * 3.0 + 250 * 2.0) / 900;
  static constexpr double kAvoidingTime = 6.5;
  static constexpr double kPlanningTime = 9.0;
  static constexpr int kSafePathsAvoiding = 32;  // every 0.2 s from 3.6 to 9.8 s
  static constexpr int kSafePaths = 34;          // plus one path and one failure (NO_SOLUTION) while RETURNING
  static constexpr int kPathsFound = 33;
  static constexpr double kMinClearance = 2.5;   // y = 3 past the box face at y = 0.5
  static constexpr int kPhotosPlanned = 6;
  static constexpr int kPhotosTaken = 5;         // index 2 is skipped by the detour
  static constexpr int kReflown = 1;
  static constexpr double kPhotoErrorMax = 0.2;
  static constexpr double kSeenS = 2.3;          // frame at 3.3 s: box face 9.8 m ahead
  static constexpr double kToPathMs = 300;       // SAFE_PATH at 3.6 s
  static constexpr double kToTurnMs = 375;       // setpoint at 3.675 s is 0.33 m off the line
  static constexpr double kCpuSim = 3.5;
  static constexpr double kCpuPlanner = 12.25;
  static constexpr double kPeakRssPlannerMb = 64.0;
  static constexpr int kStates = 1851;           // 0 … 18.5 s at 100 Hz
};

void write_synthetic_log(const std::string& path, const SyntheticOptions& options = {});

// A run of the generated line world KIND-line-w1 at 5 m (label: the world; no folder, seed 0).
inline RunIdentity line_world_run(const std::string& kind) {
  RunIdentity r;
  r.world = kind + "-line-w1";
  r.kind = kind;
  r.mission = "line";
  r.altitude = 5.0;
  r.label = r.world;
  return r;
}

}  // namespace detour::supervisor::testing
