// SPDX-License-Identifier: MIT
#pragma once

// Field access on a parsed JSON object that records every problem instead of stopping at the
// first, for the validator (each problem names file and field; JsonLineIndex adds the line).

#include <string>
#include <string_view>

#include "curio/core/json.h"
#include "json_lines.h"

namespace curio::session::internal {

class Fields {
 public:
  /// `where.field` is the path of `object` itself (empty for the document root).
  Fields(const json::Json& object, Location where, Problems* problems);

  bool ok() const { return object_ok_; }
  Location At(std::string_view key) const;
  const Location& where() const { return where_; }
  bool Has(std::string_view key) const;

  double Number(std::string_view key, double fallback, bool required = true);
  int Integer(std::string_view key, int fallback, bool required = true);
  std::string String(std::string_view key, bool required = true);
  /// A member that must be an array (nullptr and a problem otherwise; nullptr alone if absent and
  /// not required).
  const json::Json* Array(std::string_view key, bool required = true);
  const json::Json* Object(std::string_view key, bool required = true);

  void Problem(std::string_view key, std::string message);

 private:
  const json::Json* Get(std::string_view key, bool required);
  const json::Json& object_;
  Location where_;
  Problems* problems_;
  bool object_ok_ = true;
};

/// A location naming a file (and line).
inline Location Loc(std::string file, int line = 0) {
  Location l;
  l.file = std::move(file);
  l.line = line;
  return l;
}

/// Path of element `i` of array field `field`: "frames[3]".
std::string Element(std::string_view field, std::size_t i);

}  // namespace curio::session::internal
