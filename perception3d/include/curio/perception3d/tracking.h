// SPDX-License-Identifier: MIT
#pragma once

// SOI tracking over frames (spec 002 §3.2.1: SOIs become proto-objects once stable). Gating by
// centroid distance, size ratio and hue-saturation histogram distance; greedy assignment by a
// combined cost; lifecycle new -> stable after `stable_after` matches -> lost after `lost_after`
// misses (then dropped).

#include <Eigen/Core>

#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/attention.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

struct TrackOptions {
  double max_distance_m = 0.05;     // gate: centroid distance < max(this, diameter_fraction * d).
  double diameter_fraction = 0.5;   // of the SOI's footprint diagonal; >= 0.
  double min_size_ratio = 0.5;      // gate: volume and height ratios within [r, 1/r]; (0, 1].
  double max_histogram_distance = 0.4;  // gate: Bhattacharyya distance of HS histograms; (0, 1].
  int stable_after = 3;             // matches in a row (including the first frame); >= 1.
  int lost_after = 5;               // misses in a row; >= 1.
  double smoothing = 0.5;           // exponential averaging of the descriptor; [0, 1).
  Status Validate() const;
};

enum class TrackState { kNew, kStable, kLost };

/// Per-SOI descriptor used for gating and matching.
struct SoiDescriptor {
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  // camera frame, metres.
  Eigen::Vector3f size = Eigen::Vector3f::Zero();      // box size in the plane frame.
  std::vector<float> hs_histogram;                     // 16 hue x 8 saturation, sums to 1 (or 0).
};

/// Descriptor of a SOI; the histogram counts pixels with saturation > 0.15 and lightness in
/// (0.1, 0.9) (hue is unreliable elsewhere). Empty histogram without colour.
SoiDescriptor DescribeSoi(const OrganizedCloud& cloud, const Soi& soi);

/// Bhattacharyya distance sqrt(1 - sum sqrt(p q)) of two normalised histograms (1 if either is
/// empty).
double BhattacharyyaDistance(const std::vector<float>& p, const std::vector<float>& q);

struct Track {
  int id = 0;
  TrackState state = TrackState::kNew;
  int hits = 0;         // consecutive matches.
  int misses = 0;       // consecutive misses.
  int frames_seen = 0;
  SoiDescriptor descriptor;
};

/// Tracks SOIs across frames; one instance per sequence (movable, not copyable state-wise).
class SoiTracker {
 public:
  explicit SoiTracker(TrackOptions options = {});
  /// Associates this frame's SOIs with the tracks; returns the track id of each SOI (new ids for
  /// unmatched SOIs). InvalidArgument for invalid options.
  Result<std::vector<int>> Update(const OrganizedCloud& cloud, const std::vector<Soi>& sois);
  const std::vector<Track>& tracks() const { return tracks_; }
  /// Ids of the stable tracks (proto-objects).
  std::vector<int> StableIds() const;

 private:
  TrackOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

}  // namespace curio::perception3d
