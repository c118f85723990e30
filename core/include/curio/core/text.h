// SPDX-License-Identifier: MIT
#pragma once

// Small text utilities shared by curio's line-oriented parsers (.mln/.db, abduction KBs, CSV).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace curio::text {

std::string_view Trim(std::string_view s);
/// Splits on `sep`, keeping empty fields.
std::vector<std::string_view> Split(std::string_view s, char sep);
bool StartsWith(std::string_view s, std::string_view prefix);
std::string ToLower(std::string_view s);
/// Strict number parsing of the whole (trimmed) string: no trailing garbage, finite values only.
std::optional<double> ParseDouble(std::string_view s);
std::optional<long long> ParseInt(std::string_view s);
/// For quoting input in messages: control characters (and every byte >= 0x80 when `s` is not
/// valid UTF-8) become \xNN; cut to about `max_chars` bytes with "..." appended, never inside a
/// UTF-8 character, so the result is always valid UTF-8.
std::string Printable(std::string_view s, std::size_t max_chars = 40);

}  // namespace curio::text
