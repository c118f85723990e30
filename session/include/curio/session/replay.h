// SPDX-License-Identifier: MIT
#pragma once

// The open-loop world: a recording replayed through the agent's World interface (agent/world.h).
// Frames and the tutor's transcript lines arrive at their recorded times; every frame runs through
// bottom-up attention (perception3d: supporting plane -> SOIs -> tracking) and the stable tracks
// become percepts with persistent ids ("t3") and the features the concept learners consume. Robot
// actions are only logged and acknowledged; the clock advances by the durations of the simulator's
// action table, and frames that arrive while the robot is busy are still tracked (George's
// perception runs concurrently with acting, §2.8).
//
// Percept features (the same layout as the simulator's, so that models learned in closed loop
// apply here): colour = median (hue / 360, saturation, lightness) of the SOI's pixels; shape =
// PCA extents sorted longest first (metres) and the ratio longest / middle; type = colour ++ shape.
// Positions are in the robot base frame when the frames carry the camera's pose (FrameEntry::pose,
// written by the simulator from the pan-tilt state); the tracker then works in that frame so that
// objects keep their ids while the camera turns. Without poses a camera-centred base frame is used
// (x forward = camera z, y left = -camera x, z up = -camera y).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "curio/agent/world.h"
#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/perception3d/pipeline.h"
#include "curio/perception3d/tracking.h"
#include "curio/session/recording.h"

namespace curio::session {

struct ReplayOptions {
  perception3d::AttentionOptions attention = DefaultAttention();
  perception3d::TrackOptions tracking;
  /// Seconds an Observe() may advance the clock without an event, so the agent can act between
  /// recorded events (exploration after inactivity). > 0.
  double tick = 0.5;
  /// Seconds the session continues after the last recorded event (answers still due). >= 0.
  double tail = 10.0;
  /// A percept is foveated when its image box centre is within this many pixels of the principal
  /// point and the box does not touch the image border.
  double foveal_radius_px = 100.0;
  /// Report only stable tracks (proto-objects), as George does (§2.2). Else every SOI.
  bool stable_only = true;
  /// Matches before a track is stable; 0 = from the recording: the tracker's k (tracking.
  /// stable_after) at >= 5 frames per second, else 1 (a recorder that writes frames only on change
  /// writes settled views).
  int stable_after = 0;
  /// The recording's own robot lines are not replayed (the agent speaks for itself); they are
  /// counted.
  Status Validate() const;
  /// Attention defaults for replay: no colour splitting of SOIs (printed labels would split an
  /// object), no GrabCut (the median colour of the raw SOI is robust, and frames must be processed
  /// at the recording rate).
  static perception3d::AttentionOptions DefaultAttention();
  /// The tracker options used for recording `r`.
  static perception3d::TrackOptions TrackingFor(const Recording& r, const ReplayOptions& o);
};

struct ReplayStats {
  std::int64_t frames = 0;           // frames processed by perception
  std::int64_t frames_cached = 0;    // frames whose percepts came from the cache (resume)
  std::int64_t frames_missing = 0;   // frame files that could not be read (skipped, warned)
  std::int64_t frames_no_plane = 0;  // frames without a supporting plane (no percepts)
  std::int64_t sois = 0;             // SOIs over all frames
  std::int64_t percepts = 0;         // percepts delivered (stable tracks) over all frames
  std::int64_t tutor_lines = 0;
  std::int64_t robot_lines = 0;      // recorded robot lines (not replayed)
  std::int64_t bad_lines = 0;        // malformed transcript lines (skipped, warned)
  std::int64_t actions = 0;          // robot actions logged
  double perception_seconds = 0.0;   // CPU-independent wall time spent in perception
  std::string Summary() const;
  json::OrderedJson ToJson() const;
};

/// The percepts perception produced for one frame (the resume cache's record).
struct FramePercepts {
  int frame = 0;  // position in the manifest
  bool plane = true;
  int sois = 0;
  std::vector<agent::Percept> percepts;
};

json::OrderedJson ToJson(const agent::Percept& p);
Result<agent::Percept> PerceptFromJson(const json::Json& j, const Location& where);
json::OrderedJson ToJson(const FramePercepts& f);
Result<FramePercepts> FramePerceptsFromJson(const json::Json& j, const Location& where);
/// Reads a perception.jsonl written by a previous run (one FramePercepts per line). A truncated
/// last line (a killed run) is dropped; any other malformed line is InvalidData naming it.
Result<std::vector<FramePercepts>> ReadPerceptCache(const std::string& path);

class ReplayWorld : public agent::World {
 public:
  /// Opens the recording in `dir` (ReadRecording); malformed transcript lines are skipped and
  /// returned by the first TakeWarnings(). InvalidArgument for invalid options.
  static Result<ReplayWorld> Open(const std::string& dir, ReplayOptions options);

  double Now() const override { return now_; }
  /// Next observation. A frame that cannot be read gives an observation with frame_missing set
  /// and a warning in TakeWarnings() (the run goes on).
  Result<agent::Observation> Observe() override;
  /// Logs the action; kSucceeded with the simulator's duration for its kind.
  Result<agent::ActionResult> Execute(const agent::RobotAction& action) override;
  bool Finished() const override;
  bool ClosedLoop() const override { return false; }

  const Recording& recording() const { return recording_; }
  const ReplayStats& stats() const { return stats_; }
  /// Percepts of every frame processed so far, in order (to write the resume cache).
  const std::vector<FramePercepts>& perceived() const { return perceived_; }
  /// Frames whose percepts are taken from `cache` instead of running perception (resume). The
  /// tracker is not run for them, so the cache must come from a run with the same options.
  void UseCache(std::vector<FramePercepts> cache);
  /// Warnings (unreadable frames) since the last call.
  std::vector<Status> TakeWarnings();
  /// Time of the last recorded event (frame or tutor line).
  double last_event_time() const { return last_event_; }

 private:
  ReplayWorld(Recording recording, ReplayOptions options);
  Result<FramePercepts> Perceive(int frame);

  Recording recording_;
  ReplayOptions options_;
  perception3d::SoiTracker tracker_;
  std::vector<std::size_t> tutor_;  // indices of tutor lines in the transcript, time order
  std::size_t next_frame_ = 0;
  std::size_t next_line_ = 0;
  double now_ = 0.0;
  double last_event_ = 0.0;
  ReplayStats stats_;
  std::vector<FramePercepts> perceived_;
  std::vector<agent::Percept> current_;  // percepts of the latest frame with a plane
  bool seen_plane_ = false;
  std::map<int, FramePercepts> cache_;
  std::vector<Status> warnings_;
};

}  // namespace curio::session
