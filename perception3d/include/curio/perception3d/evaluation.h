// SPDX-License-Identifier: MIT
#pragma once

// Segmentation scoring against mOSD / OSD ground truth labels (Richtsfeld et al., IROS 2012):
// label 0 = none, 1-9 = supporting table (parts), >= 10: object id = label / 10.

#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

struct ObjectScore {
  int object_id = 0;     // label / 10.
  std::size_t pixels = 0;
  double best_iou = 0;   // with the best-overlapping segment.
  int best_segment = -1;
  bool matched = false;  // best_iou >= the match threshold.
};

struct SceneScore {
  int objects = 0;            // ground-truth objects.
  int matched = 0;            // objects with a segment at IoU >= threshold (one-to-one).
  int over_segmented = 0;     // objects split: >= 2 segments each hold >= 20 % of the object.
  int under_segmented = 0;    // segments holding >= 20 % of each of >= 2 objects.
  int segments = 0;           // predicted segments.
  double table_iou = 0;       // predicted table mask vs labels 1-9.
  std::vector<ObjectScore> per_object;
};

/// Scores predicted object segments (pixel index lists on the cloud's grid) and a table mask
/// (1 = table, may be empty: IoU 0) against the cloud's labels. InvalidData when the cloud has no
/// labels or a mask does not fit the grid. Threshold: IoU >= match_iou (0.5 in the issue).
Result<SceneScore> ScoreSegmentation(const OrganizedCloud& labelled,
                                     const std::vector<std::vector<int>>& segments,
                                     const std::vector<std::uint8_t>& table_mask,
                                     double match_iou = 0.5);

}  // namespace curio::perception3d
