// SPDX-License-Identifier: MIT
#pragma once

// Maps JSON field paths ("frames[3].time", the form json::Field builds) to the 1-based line where
// the value starts, so that problems found on a parsed document can name file, line and field.

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "curio/core/status.h"

namespace curio::session::internal {

class JsonLineIndex {
 public:
  /// Scans `text` (which should be valid JSON; scanning stops quietly at the first oddity).
  explicit JsonLineIndex(std::string_view text);
  /// Line of `field`, or of its longest indexed prefix; 0 when unknown.
  int LineOf(std::string_view field) const;
  /// Fills a missing line of `status` from its field.
  Status Locate(const Status& status) const;

 private:
  std::unordered_map<std::string, int> lines_;
};

/// ResourceExhausted at file:line:column of the first bracket nested deeper than `max_depth` in
/// `text` (outside strings), else ok; the scan stops at the first byte that cannot be JSON
/// (json::Parse then reports it). Run before json::Parse: nlohmann builds every level of
/// "[[[[..." before it finds the error, about 70 bytes per level (7 GB for a 100 MB file).
Status CheckJsonNesting(std::string_view text, const std::string& file, int max_depth);

/// A collector for every problem of a check, in order.
using Problems = std::vector<Status>;

}  // namespace curio::session::internal
