// The `supervisor` section: which components a run starts, how long it may take, how faults are
// handled (respawn policy), and what is recorded.
#pragma once

#include <string>
#include <vector>

#include "components/core/config.hpp"

namespace detour::supervisor {

struct SupervisorOptions {
  std::vector<std::string> components{"sim", "mapper", "planner", "master"};  // started in this order
  std::vector<std::string> respawn{"mapper", "planner", "master"};  // restarted after a fault; others end the run
  double timeout_s = 180.0;           // sim time from mission start to "timed_out"
  double ready_timeout_s = 60.0;      // wall time for every component to report ready
  double heartbeat_timeout_s = 1.0;   // a component silent this long (wall) is a fault
  double progress_timeout_s = 5.0;    // ... or whose progress stands still this long (wall) while its inputs arrive
  int max_respawns = 3;               // per component
  double respawn_backoff_s = 0.5;     // wall time before a respawn, doubled each time
  double end_grace_s = 0.5;           // wall time the recorder keeps running after the outcome (lockstep: at most, until the simulator has paused)
  bool record = true;                 // record every channel into bus.lcmlog
  bool record_depth_images = true;    // include DEPTH_IMAGE in the recording (zstd frames: ~7 KB each in world 1)
  bool plots = true;                  // draw the PNG plots at the end
  bool export_mcap = false;           // also write run.mcap (Foxglove / Rerun) from bus.lcmlog

  template <class V>
  void visit(V& v) {
    v.strings("components", components, "components started, in order (sim, mapper, planner, master)");
    v.strings("respawn", respawn, "components restarted after a fault (others end the run)");
    v.param("timeout_s", timeout_s, 1.0, 1e5, "s", "sim time from mission start until the run times out");
    v.param("ready_timeout_s", ready_timeout_s, 1.0, 600.0, "s", "wall time allowed for every component to be ready");
    v.param("heartbeat_timeout_s", heartbeat_timeout_s, 0.2, 60.0, "s", "silence (wall) that counts as a fault");
    v.param("progress_timeout_s", progress_timeout_s, 0.0, 3600.0, "s",
            "a component whose progress counter stands still this long (wall) while its inputs keep arriving is a "
            "fault (0: only silence is)");
    v.param("max_respawns", max_respawns, 0, 100, "", "respawns per component before the run ends as a fault");
    v.param("respawn_backoff_s", respawn_backoff_s, 0.0, 60.0, "s", "wait before a respawn, doubled each time");
    v.param("end_grace_s", end_grace_s, 0.0, 10.0, "s", "recording continues this long after the outcome");
    v.param("record", record, "record every channel into bus.lcmlog");
    v.param("record_depth_images", record_depth_images, "include DEPTH_IMAGE in the recording");
    v.param("plots", plots, "draw the PNG plots");
    v.param("export_mcap", export_mcap, "write run.mcap (every channel as JSON + Foxglove schemas) beside bus.lcmlog");
  }
  std::string check() const {
    static const std::vector<std::string> known{"sim", "mapper", "planner", "master"};
    for (const auto& c : components)
      if (std::find(known.begin(), known.end(), c) == known.end()) return "unknown component '" + c + "'";
    for (const auto& c : respawn)
      if (std::find(known.begin(), known.end(), c) == known.end()) return "unknown component '" + c + "' in respawn";
    return "";
  }
};

}  // namespace detour::supervisor
