// SPDX-License-Identifier: MIT
#pragma once

// Writing and loading the frames of a recording (format in recording.h / docs/formats.md).
// Every file is written atomically (temp + fsync + rename); the manifest is written last by
// Finish(), so a reader never sees a manifest that names missing files.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "curio/agent/world.h"
#include "curio/core/result.h"
#include "curio/perception3d/image.h"
#include "curio/session/recording.h"

namespace curio::session {

struct WriterOptions {
  bool overwrite = false;  // allow writing into a folder that already holds a manifest
};

class RecordingWriter {
 public:
  /// Creates `dir` (and frames/). InvalidArgument when `dir` already holds a recording and
  /// overwrite is off, or the sensor is invalid; IoError when the folder cannot be made.
  static Result<RecordingWriter> Create(const std::string& dir, const SensorInfo& sensor,
                                        const WriterOptions& options = {});

  /// Adds a frame as a 16-bit depth PNG + 8-bit colour PNG pair. Sizes must match the
  /// intrinsics and depth.metres_per_unit the sensor's depth_scale; `time` must increase.
  Status AddFrame(double time, const perception3d::ColorImage& color,
                  const perception3d::DepthImage& depth,
                  const std::optional<std::array<double, 16>>& pose = std::nullopt);
  /// Adds a frame as an organized binary PCD.
  Status AddCloudFrame(double time, const perception3d::OrganizedCloud& cloud);
  void AddUtterance(Utterance utterance) { transcript_.push_back(std::move(utterance)); }
  void SetTruth(Truth truth) { truth_ = std::move(truth); has_truth_ = true; }
  void SetSource(json::Json source) { manifest_.source = std::move(source); }
  int frame_count() const { return static_cast<int>(manifest_.frames.size()); }
  const std::string& dir() const { return dir_; }

  /// Writes transcript.jsonl, truth.json (if set) and finally manifest.json.
  Status Finish();

 private:
  Status CheckTime(double time) const;
  std::string dir_;
  Manifest manifest_;
  std::vector<Utterance> transcript_;
  Truth truth_;
  bool has_truth_ = false;
};

/// The images of one frame.
struct FrameImages {
  perception3d::ColorImage color;
  perception3d::DepthImage depth;
};

/// Loads frame `index` of a recording as colour + depth images (a PCD frame is converted: depth
/// from z at the manifest's depth scale, colour from the cloud's colours).
Result<FrameImages> LoadFrameImages(const Recording& recording, int index);
/// Loads frame `index` as an organized cloud (back-projecting a depth/colour pair).
Result<perception3d::OrganizedCloud> LoadFrameCloud(const Recording& recording, int index);
/// Converts images to the agent's frame type (depth in metres, 0 = no reading).
agent::RgbdFrame ToAgentFrame(const FrameImages& images, const Intrinsics& intrinsics,
                              std::int64_t index, agent::ViewDirection view = {});

}  // namespace curio::session
