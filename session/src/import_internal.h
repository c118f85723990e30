// SPDX-License-Identifier: MIT
#pragma once

// Helpers shared by the importers of import.cc and the ROS bag importer (import_rosbag.cc, the
// only translation unit that sees ROS headers).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/io.h"
#include "curio/session/import.h"
#include "curio/session/writer.h"

namespace curio::session::internal {

/// The recording's intrinsics from a camera model, width/height filled from the image when unset.
Intrinsics FromCamera(const perception3d::CameraIntrinsics& c, int w, int h);
/// Adds the lines of options.transcript (when set; checked line by line) to the writer.
Status AddTranscript(const ImportOptions& o, RecordingWriter& w, ImportSummary* s);
/// options.intrinsics read (JSON or PCL XML), or nullopt when unset.
Result<std::optional<perception3d::IntrinsicsFile>> OverrideIntrinsics(const ImportOptions& o);
/// True when options.max_frames is set and reached.
bool Enough(const ImportOptions& o, const RecordingWriter& w);

/// Pairs each depth time with the nearest colour time (both increasing) within max_dt, each colour
/// time used once (TUM associate.py rule): (depth index, colour index) pairs in depth order; the
/// depth indexes left without a partner go to `unpaired`.
std::vector<std::pair<std::size_t, std::size_t>> AssociateNearest(
    const std::vector<double>& depth,
    const std::vector<double>& color,
    double max_dt,
    std::vector<std::size_t>* unpaired);

/// Imports a ROS 1 bag (import_rosbag.cc); Unsupported when curio was built without rosbag.
Result<ImportSummary> ImportRosbag(const std::string& bag,
                                   const std::string& out,
                                   const ImportOptions& o);

}  // namespace curio::session::internal
