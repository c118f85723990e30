// SPDX-License-Identifier: MIT
#pragma once

// Importers from the layouts people already have into the curio recording format:
//  - TUM RGB-D (Sturm et al., IROS 2012): rgb.txt / depth.txt ("timestamp path" lines, '#'
//    comments), 16-bit depth PNG with factor 5000 (depth_scale 1/5000 m), pairs associated by
//    nearest timestamp within max_dt; intrinsics default to fx = fy = 525, cx = 319.5, cy = 239.5;
//  - a PCD sequence: every organized *.pcd of a folder in name order, kept as PCD frames; the
//    timestamps come from PCL grabber names (frame_YYYYMMDDTHHMMSS.ffffff.pcd) or 30 Hz, the
//    intrinsics are fitted to the points (u = fx x/z + cx, least squares);
//  - PCL ImageGrabber frames: frame_<ts>_rgb.tiff + frame_<ts>_depth.tiff (16-bit mm) + an
//    intrinsics XML (frame_<ts>.xml or frame_<ts>_intrinsics.xml).
// Every imported frame is decoded and re-encoded, so a bad input file is reported, never copied.

#include <string>
#include <vector>

#include "curio/core/progress.h"
#include "curio/core/result.h"

namespace curio::session {

enum class ImportLayout { kAuto, kTum, kPcdSequence, kImageGrabber };

struct ImportOptions {
  ImportLayout layout = ImportLayout::kAuto;
  std::string transcript;   // optional transcript.jsonl to include (validated)
  std::string intrinsics;   // optional override (JSON or PCL XML)
  int max_frames = 0;       // 0 = all
  double max_dt = 0.02;     // TUM association tolerance (seconds)
  bool overwrite = false;
  ProgressFn progress;
  Status Validate() const;
};

struct ImportSummary {
  std::string layout;  // "tum" | "pcd" | "grabber"
  int frames = 0;
  int utterances = 0;
  int skipped = 0;                // input entries left out (each has a warning)
  std::vector<Status> warnings;   // located: file and line
  std::string Summary() const;
};

/// Detects the layout of `input` (a folder): rgb.txt + depth.txt → TUM; *_depth.tiff → grabber;
/// *.pcd → PCD sequence. NotFound / InvalidArgument naming the folder otherwise.
Result<ImportLayout> DetectLayout(const std::string& input);

Result<ImportSummary> Import(const std::string& input, const std::string& out_dir,
                             const ImportOptions& options = {});

/// Seconds since midnight of day 0 (1970-01-01) of a PCL grabber timestamp
/// "YYYYMMDDTHHMMSS.ffffff"; InvalidData when malformed.
Result<double> ParseGrabberTimestamp(const std::string& stamp);

}  // namespace curio::session
