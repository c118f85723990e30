// SPDX-License-Identifier: MIT
#include "curio/belief/json_util.h"

#include <fmt/format.h>

namespace curio::belief {

Location At(const Location& where, std::string_view key) {
  Location loc = where;
  loc.field = json::Field(where.field, key);
  return loc;
}

Result<std::string> OptionalString(const json::Json& j, std::string_view key,
                                   const Location& where, const std::string& fallback) {
  if (!j.contains(key)) return fallback;
  return json::GetString(j, key, where);
}

Result<std::vector<std::string>> StringList(const json::Json& j, std::string_view key,
                                            const Location& where) {
  std::vector<std::string> out;
  if (!j.contains(key)) return out;
  const json::Json& a = j[std::string(key)];
  if (!a.is_array())
    return InvalidData(fmt::format("expected array of strings, got {}", json::TypeName(a)),
                       At(where, key));
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_string())
      return InvalidData(fmt::format("expected string, got {}", json::TypeName(a[i])),
                         At(At(where, key), fmt::format("[{}]", i)));
    out.push_back(a[i].get<std::string>());
  }
  return out;
}

}  // namespace curio::belief
