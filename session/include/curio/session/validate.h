// SPDX-License-Identifier: MIT
#pragma once

// `curio validate DIR`: checks a recording completely and reports every problem (not only the
// first) with file, line and field: manifest fields and timestamps, every frame file (present,
// decodable, 16-bit depth / 8-bit colour, size = intrinsics), every transcript line, and the truth
// (known objects and places, utterance lines inside the transcript, boxes and masks inside the
// image, frames that exist).

#include <string>
#include <vector>

#include "curio/core/status.h"

namespace curio::session {

struct ValidateOptions {
  bool check_images = true;  // decode every frame file (slower; off: only check they exist)
};

struct ValidationReport {
  std::string dir;
  int frames = 0;          // frames listed in the manifest
  int images_checked = 0;  // frame files decoded
  int utterances = 0;
  bool has_truth = false;
  std::vector<Status> problems;  // in file order: manifest, frames, transcript, truth
  bool ok() const { return problems.empty(); }
  /// "recording DIR: 12 frames, 30 utterances, truth: yes; 2 problems".
  std::string Summary() const;
};

ValidationReport Validate(const std::string& dir, const ValidateOptions& options = {});

}  // namespace curio::session
