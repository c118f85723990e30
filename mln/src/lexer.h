// SPDX-License-Identifier: MIT
// Tokeniser shared by the .mln, .db and query readers (internal).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/status.h"

namespace curio::mln::internal {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kPunct, kEnd };
  Kind kind = Kind::kEnd;
  std::string text;
  int column = 0;  // 1-based
};

/// Replaces `//` and `/* */` comments by spaces (keeping newlines, so positions stay valid).
/// Fails on an unterminated block comment (location of its start).
Status StripComments(std::string& text, const std::string& file);

/// Longest line Tokenize accepts (a token costs about 40 bytes: a longer line is refused with a
/// located ResourceExhausted rather than tokenised into hundreds of megabytes).
inline constexpr std::size_t kMaxLineBytes = std::size_t{8} << 20;

/// Tokenises one line. Identifiers: [A-Za-z_?][A-Za-z0-9_'?-]*, numbers start with a digit,
/// strings are "..."; punctuation: <=> => =/= != := :- ... and single characters.
Status Tokenize(std::string_view line, const std::string& file, int line_no,
                std::vector<Token>& out);

}  // namespace curio::mln::internal
