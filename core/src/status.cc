// SPDX-License-Identifier: MIT
#include "curio/core/status.h"

#include <fmt/format.h>

namespace curio {

std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kInvalidData: return "invalid data";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kResourceExhausted: return "resource exhausted";
    case StatusCode::kUnsupported: return "unsupported";
    case StatusCode::kFailedPrecondition: return "failed precondition";
    case StatusCode::kIoError: return "i/o error";
    case StatusCode::kCancelled: return "cancelled";
    case StatusCode::kDeadlineExceeded: return "deadline exceeded";
    case StatusCode::kInternal: return "internal error";
  }
  return "unknown";
}

std::string Location::ToString() const {
  std::string out = file;
  if (line > 0) {
    out += fmt::format("{}{}", out.empty() ? "line " : ":", line);
    if (column > 0) out += fmt::format(":{}", column);
  }
  if (!field.empty()) {
    if (!out.empty()) out += ": ";
    out += fmt::format("field \"{}\"", field);
  }
  return out;
}

Status Status::WithLocation(const Location& where) const {
  Status copy = *this;
  if (copy.location_.file.empty()) copy.location_.file = where.file;
  if (copy.location_.line == 0) {
    copy.location_.line = where.line;
    if (copy.location_.column == 0) copy.location_.column = where.column;
  }
  if (copy.location_.field.empty()) copy.location_.field = where.field;
  return copy;
}

Status Status::WithContext(std::string_view context) const {
  Status copy = *this;
  copy.message_ = fmt::format("{}: {}", context, message_);
  return copy;
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  if (location_.empty()) return message_;
  return fmt::format("{}: {}", location_.ToString(), message_);
}

Status InvalidArgument(std::string m, Location w) {
  return {StatusCode::kInvalidArgument, std::move(m), std::move(w)};
}
Status InvalidData(std::string m, Location w) {
  return {StatusCode::kInvalidData, std::move(m), std::move(w)};
}
Status NotFound(std::string m, Location w) {
  return {StatusCode::kNotFound, std::move(m), std::move(w)};
}
Status ResourceExhausted(std::string m, Location w) {
  return {StatusCode::kResourceExhausted, std::move(m), std::move(w)};
}
Status Unsupported(std::string m, Location w) {
  return {StatusCode::kUnsupported, std::move(m), std::move(w)};
}
Status FailedPrecondition(std::string m, Location w) {
  return {StatusCode::kFailedPrecondition, std::move(m), std::move(w)};
}
Status IoError(std::string m, Location w) {
  return {StatusCode::kIoError, std::move(m), std::move(w)};
}
Status Cancelled(std::string m, Location w) {
  return {StatusCode::kCancelled, std::move(m), std::move(w)};
}
Status DeadlineExceeded(std::string m, Location w) {
  return {StatusCode::kDeadlineExceeded, std::move(m), std::move(w)};
}
Status Internal(std::string m, Location w) {
  return {StatusCode::kInternal, std::move(m), std::move(w)};
}

namespace internal {
CheckFailure::CheckFailure(const char* file, int line, const char* condition)
    : file_(file), line_(line) {
  stream_ << file << ":" << line << ": CURIO_CHECK(" << condition << ") failed: ";
}
CheckFailure::~CheckFailure() noexcept(false) {
  std::string text = stream_.str();
  if (text.size() >= 2 && text.compare(text.size() - 2, 2, ": ") == 0) text.resize(text.size() - 2);
  throw InternalError(text, file_, line_);
}
}  // namespace internal

}  // namespace curio
