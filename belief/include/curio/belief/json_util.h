// SPDX-License-Identifier: MIT
#pragma once

// Small JSON helpers shared by the belief readers (located errors with field paths).

#include <string>
#include <vector>

#include "curio/belief/belief.h"
#include "curio/core/json.h"

namespace curio::belief {

/// `where` with `key` appended to its field path.
Location At(const Location& where, std::string_view key);
/// The string member `key`, or `fallback` when absent; InvalidData when not a string.
Result<std::string> OptionalString(const json::Json& j, std::string_view key,
                                   const Location& where, const std::string& fallback);
/// The array-of-strings member `key` (empty when absent).
Result<std::vector<std::string>> StringList(const json::Json& j, std::string_view key,
                                            const Location& where);
/// Parses {feature: {value: p}}.
Result<Content> ContentFromJson(const json::Json& j, const Location& where);
/// Each probability in [0,1], mass <= 1.
Status ValidateDistribution(const Distribution& d, const Location& where);

}  // namespace curio::belief
