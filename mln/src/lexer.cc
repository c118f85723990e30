// SPDX-License-Identifier: MIT
#include "lexer.h"

#include <fmt/format.h>

#include <cctype>

#include "curio/core/text.h"

using namespace curio::text;  // NOLINT

namespace curio::mln::internal {
namespace {
bool IsIdentStart(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '?';
}
bool IsIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '?' || c == '-';
}
bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
}  // namespace

Status StripComments(std::string& text, const std::string& file) {
  int line = 1;
  int col = 1;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      col = 1;
      in_string = false;
      continue;
    }
    if (c == '"') in_string = !in_string;
    if (!in_string && c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') text[i++] = ' ';
      --i;
      continue;
    }
    if (!in_string && c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const int start_line = line;
      const int start_col = col;
      std::size_t j = i + 2;
      while (j + 1 < text.size() && !(text[j] == '*' && text[j + 1] == '/')) ++j;
      if (j + 1 >= text.size()) {
        return InvalidData("unterminated /* comment", {file, start_line, start_col, ""});
      }
      for (std::size_t k = i; k <= j + 1; ++k) {
        if (text[k] == '\n') {
          ++line;
          col = 0;
        } else {
          text[k] = ' ';
        }
        ++col;
      }
      i = j + 1;
      continue;
    }
    ++col;
  }
  return Status::Ok();
}

Status Tokenize(std::string_view line, const std::string& file, int line_no,
                std::vector<Token>& out) {
  out.clear();
  if (line.size() > kMaxLineBytes)
    return ResourceExhausted(fmt::format("line is {} bytes, longer than the limit of {}", line.size(), kMaxLineBytes),
                             {file, line_no, 1, ""});
  std::size_t i = 0;
  auto push = [&](Token::Kind kind, std::size_t start, std::size_t end) {
    out.push_back({kind, std::string(line.substr(start, end - start)), static_cast<int>(start) + 1});
  };
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    const std::size_t start = i;
    if (IsDigit(c)) {
      while (i < line.size() && IsDigit(line[i])) ++i;
      if (i + 1 < line.size() && line[i] == '.' && IsDigit(line[i + 1])) {
        ++i;
        while (i < line.size() && IsDigit(line[i])) ++i;
      }
      if (i < line.size() && (line[i] == 'e' || line[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < line.size() && (line[j] == '+' || line[j] == '-')) ++j;
        if (j < line.size() && IsDigit(line[j])) {
          i = j;
          while (i < line.size() && IsDigit(line[i])) ++i;
        }
      }
      if (i < line.size() && IsIdentStart(line[i]) && line[i] != '?') {
        while (i < line.size() && IsIdentChar(line[i])) ++i;
        push(Token::Kind::kIdent, start, i);  // e.g. 1st, 2b: constants
      } else {
        push(Token::Kind::kNumber, start, i);
      }
      continue;
    }
    if (c == '.' && i + 1 < line.size() && IsDigit(line[i + 1]) &&
        (out.empty() || out.back().kind == Token::Kind::kPunct)) {
      ++i;
      while (i < line.size() && IsDigit(line[i])) ++i;
      push(Token::Kind::kNumber, start, i);
      continue;
    }
    if (IsIdentStart(c)) {
      ++i;
      while (i < line.size() && IsIdentChar(line[i])) {
        // `-` inside an identifier only when followed by an identifier character (a-b), never
        // as the start of `->`.
        if (line[i] == '-' && (i + 1 >= line.size() || !IsIdentChar(line[i + 1]) ||
                               line[i + 1] == '-'))
          break;
        ++i;
      }
      push(Token::Kind::kIdent, start, i);
      continue;
    }
    if (c == '"') {
      ++i;
      while (i < line.size() && line[i] != '"') ++i;
      if (i >= line.size()) {
        return InvalidData("unterminated string", {file, line_no, static_cast<int>(start) + 1, ""});
      }
      ++i;
      push(Token::Kind::kString, start, i);
      continue;
    }
    static constexpr std::string_view kMulti[] = {"<=>", "=/=", "...", "=>", "!=", ":=", ":-",
                                                   "++", "==", "<=", ">=", "->"};
    bool matched = false;
    for (std::string_view m : kMulti) {
      if (line.substr(i, m.size()) == m) {
        i += m.size();
        push(Token::Kind::kPunct, start, i);
        matched = true;
        break;
      }
    }
    if (matched) continue;
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
      return InvalidData("unexpected character " + Printable(std::string_view(&line[i], 1)),
                         {file, line_no, static_cast<int>(start) + 1, ""});
    }
    ++i;
    push(Token::Kind::kPunct, start, i);
  }
  out.push_back({Token::Kind::kEnd, "", static_cast<int>(line.size()) + 1});
  return Status::Ok();
}

}  // namespace curio::mln::internal
