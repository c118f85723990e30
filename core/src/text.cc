// SPDX-License-Identifier: MIT
#include "curio/core/text.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>

#include "curio/core/json_text.h"

namespace curio::text {

std::string_view Trim(std::string_view s) {
  const char* ws = " \t\r\n\f\v";
  auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    auto pos = s.find(sep, start);
    if (pos == std::string_view::npos) {
      out.push_back(s.substr(start));
      break;
    }
    out.push_back(s.substr(start, pos - start));
    start = pos + 1;
  }
  return out;
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<long long> ParseInt(std::string_view s) {
  s = Trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  long long value = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

std::string Printable(std::string_view s, std::size_t max_chars) {
  std::string out;
  // Bytes of text that is not UTF-8 are escaped too, so that a message can always be shown (and
  // kept in a --json document) as it is.
  const bool utf8 = json::IsUtf8(s);
  for (std::size_t i = 0; i < s.size();) {
    const auto u = static_cast<unsigned char>(s[i]);
    // A UTF-8 character is kept whole (its length from the lead byte): a cut inside it would
    // leave invalid UTF-8 in the message.
    const std::size_t len = !utf8 ? 1 : u >= 0xf0 ? 4 : u >= 0xe0 ? 3 : u >= 0xc0 ? 2 : 1;
    if (out.size() >= max_chars || (len > 1 && out.size() + len > max_chars)) {
      out += "...";
      break;
    }
    if (u < 0x20 || u == 0x7f || (!utf8 && u >= 0x80)) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += s.substr(i, len);
    }
    i += len;
  }
  return out;
}

}  // namespace curio::text
