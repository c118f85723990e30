// SPDX-License-Identifier: MIT
#pragma once

// The whole bottom-up attention step on one frame: supporting plane -> SOIs -> splitting of
// touching objects (colour + convexity) -> GrabCut mask refinement.

#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/attention.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/plane.h"
#include "curio/perception3d/refine.h"

namespace curio::perception3d {

struct AttentionOptions {
  PlaneFitOptions plane;
  SoiOptions soi;
  SplitOptions split;
  RefineOptions refine;
  bool split_sois = true;    // split SOIs holding several objects (needs colour).
  bool refine_masks = true;  // GrabCut refinement of each SOI mask (needs colour).
  Status Validate() const;
};

struct AttentionSummary {
  double plane_seconds = 0;
  double soi_seconds = 0;
  double split_seconds = 0;
  double refine_seconds = 0;
  int raw_sois = 0;  // before splitting.
  double total_seconds() const { return plane_seconds + soi_seconds + split_seconds + refine_seconds; }
};

struct AttentionResult {
  PlaneFitResult planes;
  std::vector<Soi> sois;
  std::vector<std::uint8_t> table_mask;  // support inliers inside the hull, minus SOI pixels.
  AttentionSummary summary;
};

/// Runs the attention pipeline. FailedPrecondition "no supporting plane: <reason>" when no
/// supporting plane is found (exit 65 in the CLI); InvalidData for unusable clouds.
Result<AttentionResult> Attend(const AttentionOptions& options, const OrganizedCloud& cloud);

}  // namespace curio::perception3d
