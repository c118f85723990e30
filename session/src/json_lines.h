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

/// A collector for every problem of a check, in order.
using Problems = std::vector<Status>;

}  // namespace curio::session::internal
