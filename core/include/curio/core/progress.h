// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>

namespace curio {

/// Progress hook of long-running algorithms (an optional field of their Options). Called with work
/// done and total (total 0 = unknown) and a short stage name; returning false requests
/// cancellation, which the algorithm honours at its next safe point and reports as kCancelled or
/// in its Summary.
using ProgressFn =
    std::function<bool(std::int64_t done, std::int64_t total, std::string_view stage)>;

/// Calls `fn` when it is set; true (= go on) when it is not.
inline bool ReportProgress(const ProgressFn& fn,
                           std::int64_t done,
                           std::int64_t total,
                           std::string_view stage) {
  return !fn || fn(done, total, stage);
}

}  // namespace curio
