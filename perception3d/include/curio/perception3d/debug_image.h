// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include "curio/perception3d/image.h"
#include "curio/perception3d/pipeline.h"

namespace curio::perception3d {

/// Draws the supporting plane (blue tint), each SOI mask (a distinct colour per id, outlined)
/// and its id (or `labels[k]` when given, e.g. track ids) over the cloud's colour image (grey
/// from depth when the cloud has no colour).
ColorImage RenderDebugImage(const OrganizedCloud& cloud, const AttentionResult& result,
                            const std::vector<int>& labels = {});

}  // namespace curio::perception3d
