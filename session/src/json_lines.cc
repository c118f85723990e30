// SPDX-License-Identifier: MIT
#include "json_lines.h"

#include <fmt/format.h>

#include <cctype>
#include <cstring>

namespace curio::session::internal {
namespace {

struct Frame {
  bool is_object = false;
  std::string path;       // path of the container itself
  std::string key;        // current key (objects)
  int index = -1;         // current index (arrays)
  bool expect_key = true; // objects: next string is a key
};

std::string ChildPath(const Frame& f) {
  if (f.is_object) return f.path.empty() ? f.key : f.path + "." + f.key;
  return fmt::format("{}[{}]", f.path, f.index);
}

}  // namespace

JsonLineIndex::JsonLineIndex(std::string_view text) {
  std::vector<Frame> stack;
  int line = 1;
  auto value_start = [&]() -> std::string {
    if (stack.empty()) return std::string();
    Frame& top = stack.back();
    if (!top.is_object) ++top.index;
    std::string p = ChildPath(top);
    lines_.emplace(p, line);
    return p;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '{' || c == '[') {
      std::string p = value_start();
      Frame f;
      f.is_object = (c == '{');
      f.path = std::move(p);
      stack.push_back(std::move(f));
    } else if (c == '}' || c == ']') {
      if (stack.empty()) return;
      stack.pop_back();
    } else if (c == ',') {
      if (!stack.empty() && stack.back().is_object) stack.back().expect_key = true;
    } else if (c == '"') {
      std::string s;
      std::size_t j = i + 1;
      for (; j < text.size() && text[j] != '"'; ++j) {
        if (text[j] == '\\' && j + 1 < text.size()) {
          ++j;
        }
        if (text[j] == '\n') return;  // not valid JSON
        s.push_back(text[j]);
      }
      if (j >= text.size()) return;
      if (!stack.empty() && stack.back().is_object && stack.back().expect_key) {
        stack.back().key = std::move(s);
        stack.back().expect_key = false;
      } else {
        value_start();
      }
      i = j;
    } else if (c == '-' || (c >= '0' && c <= '9') || c == 't' || c == 'f' || c == 'n') {
      value_start();
      while (i + 1 < text.size() && text[i + 1] != ',' && text[i + 1] != '}' &&
             text[i + 1] != ']' && text[i + 1] != '\n' && text[i + 1] != ' ')
        ++i;
    }
  }
}

Status CheckJsonNesting(std::string_view text, const std::string& file, int max_depth) {
  int depth = 0, line = 1, column = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
    }
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (!std::isalnum(static_cast<unsigned char>(c)) && std::strchr("[]{}:,.+- \t\r\n", c) == nullptr) {
      return Status::Ok();  // not JSON from here on: json::Parse reports this byte
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        return ResourceExhausted(fmt::format("JSON nested deeper than {} levels", max_depth),
                                 Location{file, line, column, {}});
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return Status::Ok();
}

int JsonLineIndex::LineOf(std::string_view field) const {
  std::string f(field);
  while (!f.empty()) {
    auto it = lines_.find(f);
    if (it != lines_.end()) return it->second;
    const std::size_t cut = f.find_last_of(".[");
    if (cut == std::string::npos) break;
    f.resize(cut);
  }
  return 0;
}

Status JsonLineIndex::Locate(const Status& status) const {
  if (status.ok() || status.location().line != 0 || status.location().field.empty()) return status;
  Location where = status.location();
  where.line = LineOf(where.field);
  return Status(status.code(), status.message(), where);
}

}  // namespace curio::session::internal
