// Replay through components (tools/replay): which recorded channels a re-run component replaces,
// the fingerprint check of a log against this build's types, and the diff of a replayed log against
// the original (maps cell by cell, paths point by point, mode changes, first divergence in sim time).
// No LCM here: the player that publishes the log lives in supervisor/replay_player.cpp.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace detour::supervisor {

// The components that can be re-run, and the channels each publishes (its recorded outputs, dropped
// from the playback). Throws std::invalid_argument naming an unknown component.
const std::vector<std::string>& replayable_components();
std::vector<std::string> outputs_of(const std::string& component);
// mapper,planner → {"mapper", "planner"}; throws std::invalid_argument on an unknown or empty name.
std::vector<std::string> parse_rerun(const std::string& list);

// The message type (lcmtypes/ name, e.g. "vehicle_state_t") every detour channel carries.
const std::map<std::string, std::string>& channel_types();

// One channel whose recorded messages do not carry this build's fingerprint of its type.
struct FingerprintMismatch {
  std::string channel, type;
  int64_t expected = 0, found = 0;
  int64_t index = 0;  // first such event in the log
  std::string message() const;  // one line: channel, type, both hashes
};
struct LogCheck {
  std::map<std::string, int64_t> counts;          // events per channel
  std::vector<FingerprintMismatch> mismatches;    // one per channel, in log order
  std::string problem;                            // damaged tail ("" when clean)
  // SIM_STATUS steps (not paused) and the steps missing between them, at the smallest step seen:
  // the recorder (lcm-logger) loses messages on a loaded machine, and a lost step moves the
  // clock stamp that a re-run component puts on what it publishes at the next one.
  int64_t sim_steps = 0, sim_steps_missing = 0;
};
// Reads the whole log (throws inspect::InputError when it is not one).
LogCheck check_log(const std::string& path);

// ---- diff ----
struct ChannelDiff {
  std::string channel;
  int64_t original = 0, replayed = 0;   // messages in each log
  int64_t compared = 0, differing = 0;  // pairs (k-th with k-th) compared / that differ
  // Maps and paths whose content (cells, geometry, source frame; points) is the same and only the
  // publisher's clock stamp (utime) differs: not a divergence, counted apart (see LogCheck).
  int64_t stamp_only = 0;
  std::optional<int64_t> first_divergence_utime;  // sim time of the first differing or missing message
  // Maps: cells compared and differing (over all pairs; a pair of different geometry counts every cell).
  int64_t cells = 0, cells_differing = 0;
  // Paths: largest distance between corresponding points [m] (a different point count: infinity).
  double max_point_distance_m = 0;
};
struct ModeChange {
  int64_t utime;
  int mode;
  std::string reason;
};
struct ReplayDiff {
  std::vector<ChannelDiff> channels;
  std::vector<ModeChange> original_modes, replayed_modes;  // MASTER_STATUS mode changes
  std::optional<int64_t> first_divergence_utime;          // earliest over all channels and modes
  int64_t original_steps_missing = 0;                      // LogCheck::sim_steps_missing of the original
  bool identical() const { return !first_divergence_utime.has_value(); }
  std::string json() const;
  std::string markdown() const;
};
// Compares the given channels of two logs. Messages are paired in order (the k-th LOCAL_MAP of one
// with the k-th of the other): maps by geometry and cells, paths by their points, MASTER_STATUS by
// mode and target, every other channel by its bytes. Mode changes come from MASTER_STATUS.
ReplayDiff diff_logs(const std::string& original, const std::string& replayed,
                     const std::vector<std::string>& channels);

}  // namespace detour::supervisor
