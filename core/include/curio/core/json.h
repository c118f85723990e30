// SPDX-License-Identifier: MIT
#pragma once

// JSON helpers over nlohmann::json with located errors: parse failures give file:line:column, and
// typed field access names the field and what was expected, in compiler style.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "curio/core/file.h"
#include "curio/core/result.h"

namespace curio::json {

using Json = nlohmann::json;
/// Keeps object keys in insertion order, for human-friendly output (schema_version first).
using OrderedJson = nlohmann::ordered_json;

/// Parses `text`; on failure InvalidData at file:line:column with nlohmann's reason.
Result<Json> Parse(std::string_view text, const std::string& file = "<input>", int first_line = 1);
/// ReadFile + Parse.
Result<Json> ReadFile(const std::string& path, const ReadFileOptions& options = {});

/// Calls `fn(json, line_number)` for each non-blank line of a JSON-lines text. Stops at the first
/// non-ok Status from `fn` and returns it; a line that is not JSON gives InvalidData at file:line.
Status ForEachLine(std::string_view text,
                   const std::string& file,
                   const std::function<Status(const Json&, int line)>& fn,
                   std::size_t max_line_bytes = 1 << 20);

/// Writes `value` with `indent` spaces (-1: compact) and a final newline, atomically.
Status WriteAtomically(const std::string& path, const Json& value, int indent = 2);
Status WriteAtomically(const std::string& path, const OrderedJson& value, int indent = 2);

/// The JSON type name of a value ("number", "string", ...), for messages.
std::string_view TypeName(const Json& value);

/// Typed access to a member of an object, with messages like
/// `scene.json:12: field "objects[2].colour": expected string, got number`.
/// `where` carries file and line; its field is the path prefix (e.g. "objects[2]").
Result<const Json*> Member(const Json& object, std::string_view key, const Location& where);
Result<double> GetNumber(const Json& object, std::string_view key, const Location& where);
Result<std::int64_t> GetInteger(const Json& object, std::string_view key, const Location& where);
Result<std::string> GetString(const Json& object, std::string_view key, const Location& where);
Result<bool> GetBool(const Json& object, std::string_view key, const Location& where);
/// Joins a field path: Field("objects[2]", "colour") == "objects[2].colour".
std::string Field(std::string_view prefix, std::string_view key);

}  // namespace curio::json
