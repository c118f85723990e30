// SPDX-License-Identifier: MIT
#pragma once

// JSON text for output. nlohmann's dump throws type_error 316 at the first byte that is not UTF-8,
// and such bytes arrive from other people's files and command lines (a file name, an utterance, a
// CSV label); an output document must not end the program, so they become U+FFFD instead.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace curio::json {

/// `value` as text with `indent` spaces (-1: compact); invalid UTF-8 in strings becomes U+FFFD.
template <class BasicJson>
std::string Dump(const BasicJson& value, int indent = -1) {
  return value.dump(indent, ' ', false, BasicJson::error_handler_t::replace);
}

/// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF), i.e. a JSON string can hold it unchanged. Readers whose text must survive a JSON
/// model or trace unchanged (labels, names) refuse other bytes with a located error.
inline bool IsUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return false;
    }
    if (s.size() - i <= n) return false;
    for (std::size_t k = 1; k <= n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return false;
    }
    i += n + 1;
  }
  return true;
}

}  // namespace curio::json
