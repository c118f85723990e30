// SPDX-License-Identifier: MIT
#include "curio/core/json.h"

#include <fmt/format.h>

#include <cmath>

#include "curio/core/json_text.h"

namespace curio::json {
namespace {

// Converts a byte offset into 1-based line and column.
void LineColumn(std::string_view text, std::size_t offset, int first_line, int& line, int& column) {
  line = first_line;
  column = 1;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

// nlohmann's messages start with "[json.exception.parse_error.101] parse error at line 1,
// column 5: "; keep only the reason, our location replaces theirs. Its "last read: '...'" quotes
// the input's bytes: control and non-ASCII bytes become \xNN so garbage stays printable.
std::string Reason(const std::string& what) {
  auto pos = what.find(": ");
  std::string reason = pos == std::string::npos ? what : what.substr(pos + 2);
  auto colon = reason.find(": ");
  if (reason.rfind("syntax error", 0) == 0 && colon != std::string::npos) {
    reason = reason.substr(colon + 2);
  }
  std::string printable;
  printable.reserve(reason.size());
  for (char ch : reason) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c >= 0x7f) {
      printable += fmt::format("\\x{:02x}", c);
    } else {
      printable += ch;
    }
  }
  return printable;
}

// Nesting deeper than this is refused before nlohmann parses: its DOM costs ~70 bytes per level
// and a 100 MB "[[[[..." would need gigabytes (found by tests/reliability).
constexpr int kMaxDepth = 512;

// Offset of the bracket that opens level kMaxDepth + 1, or npos. Brackets inside strings do not
// count. The scan gives up (npos) at the first byte that cannot stand outside a JSON string, so
// that garbage is reported by the parser at its first bad byte, not far into the file; unbalanced
// brackets are left to the parser too.
std::size_t TooDeepAt(std::string_view text) {
  static constexpr std::string_view kOutsideStrings = " \t\r\n,:0123456789+-.eEtrufalsn";
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (kOutsideStrings.find(c) == std::string_view::npos) {
      return std::string_view::npos;
    }
  }
  return std::string_view::npos;
}

Location At(const Location& where, std::string_view key) {
  Location loc = where;
  loc.field = Field(where.field, key);
  return loc;
}

}  // namespace

std::string Field(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  if (key.empty()) return std::string(prefix);
  if (key.front() == '[') return fmt::format("{}{}", prefix, key);
  return fmt::format("{}.{}", prefix, key);
}

Result<Json> Parse(std::string_view text, const std::string& file, int first_line) {
  if (const std::size_t deep = TooDeepAt(text); deep != std::string_view::npos) {
    int line = 0, column = 0;
    LineColumn(text, deep, first_line, line, column);
    return ResourceExhausted(fmt::format("JSON nested deeper than {} levels", kMaxDepth),
                             {file, line, column, {}});
  }
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    int line = 0, column = 0;
    // nlohmann reports the byte just past the offending token; point at that token.
    LineColumn(text, e.byte > 0 ? e.byte - 1 : 0, first_line, line, column);
    return InvalidData(fmt::format("invalid JSON: {}", Reason(e.what())), {file, line, column, {}});
  } catch (const Json::exception& e) {
    return InvalidData(fmt::format("invalid JSON: {}", Reason(e.what())),
                       {file, first_line, 0, {}});
  }
}

Result<Json> ReadFile(const std::string& path, const ReadFileOptions& options) {
  CURIO_ASSIGN_OR_RETURN(std::string text, curio::ReadFile(path, options));
  return Parse(text, path);
}

Status ForEachLine(std::string_view text,
                   const std::string& file,
                   const std::function<Status(const Json&, int line)>& fn,
                   std::size_t max_line_bytes) {
  int line = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    std::string_view row = text.substr(start, end - start);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (row.size() > max_line_bytes) {
      return ResourceExhausted(
          fmt::format("line is {} bytes, longer than the limit of {}", row.size(), max_line_bytes),
          {file, line, 0, {}});
    }
    if (row.find_first_not_of(" \t") != std::string_view::npos) {
      CURIO_ASSIGN_OR_RETURN(Json value, Parse(row, file, line));
      CURIO_RETURN_IF_ERROR(fn(value, line));
    }
    if (end == text.size()) break;
    start = end + 1;
  }
  return Status::Ok();
}

Status WriteAtomically(const std::string& path, const Json& value, int indent) {
  return WriteFileAtomically(path, Dump(value, indent) + "\n");
}
Status WriteAtomically(const std::string& path, const OrderedJson& value, int indent) {
  return WriteFileAtomically(path, Dump(value, indent) + "\n");
}

std::string_view TypeName(const Json& value) {
  if (value.is_number()) return "number";
  return value.type_name();
}

Result<const Json*> Member(const Json& object, std::string_view key, const Location& where) {
  if (!object.is_object()) {
    return InvalidData(fmt::format("expected object, got {}", TypeName(object)), where);
  }
  auto it = object.find(std::string(key));
  if (it == object.end()) return InvalidData("missing required field", At(where, key));
  return &*it;
}

Result<double> GetNumber(const Json& object, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(const Json* v, Member(object, key, where));
  if (!v->is_number()) {
    return InvalidData(fmt::format("expected number, got {}", TypeName(*v)), At(where, key));
  }
  double d = v->get<double>();
  if (!std::isfinite(d)) return InvalidData("expected a finite number", At(where, key));
  return d;
}

Result<std::int64_t> GetInteger(const Json& object, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(const Json* v, Member(object, key, where));
  if (!v->is_number_integer()) {
    return InvalidData(
        fmt::format("expected integer, got {}", v->is_number() ? "fraction" : TypeName(*v)),
        At(where, key));
  }
  return v->get<std::int64_t>();
}

Result<std::string> GetString(const Json& object, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(const Json* v, Member(object, key, where));
  if (!v->is_string()) {
    return InvalidData(fmt::format("expected string, got {}", TypeName(*v)), At(where, key));
  }
  return v->get<std::string>();
}

Result<bool> GetBool(const Json& object, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(const Json* v, Member(object, key, where));
  if (!v->is_boolean()) {
    return InvalidData(fmt::format("expected boolean, got {}", TypeName(*v)), At(where, key));
  }
  return v->get<bool>();
}

}  // namespace curio::json
