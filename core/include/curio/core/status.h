// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace curio {

/// What went wrong, coarse enough to choose a process exit code (cli/exit_codes.h).
enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,     // bad option or usage: exit 64
  kInvalidData,         // malformed or inconsistent input data: exit 65
  kNotFound,            // input file or record missing: exit 66
  kResourceExhausted,   // input exceeds a configured limit (grounding size, line length): exit 65
  kUnsupported,         // valid input using a construct curio does not implement: exit 65
  kFailedPrecondition,  // e.g. "no supporting plane": the data is valid, the answer is "none": 65
  kIoError,             // cannot write output: exit 73
  kCancelled,           // interrupted by the user (SIGINT) after flushing: exit 130
  kDeadlineExceeded,    // time limit hit where the caller asked for failure rather than best-so-far
  kInternal,            // a bug in curio: exit 70
};

/// Lower-case name of a code, e.g. "invalid data".
std::string_view StatusCodeName(StatusCode code);

/// Where in an input a problem was found. Empty fields are omitted when printed; line and column
/// are 1-based, 0 means unknown.
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
  std::string field;

  bool empty() const { return file.empty() && line == 0 && column == 0 && field.empty(); }
  /// Compiler-style prefix without the trailing ": ", e.g. `a.mln:3:7: field "w"`.
  std::string ToString() const;
  friend bool operator==(const Location&, const Location&) = default;
};

/// The outcome of an operation: ok, or a code, a message and an optional location.
/// Cheap to move; copying copies the strings.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message, Location location = {})
      : code_(code), message_(std::move(message)), location_(std::move(location)) {}

  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const Location& location() const { return location_; }

  /// Returns a copy whose location fields that are still empty are taken from `where`.
  Status WithLocation(const Location& where) const;
  /// Returns a copy with `context + ": "` prepended to the message.
  Status WithContext(std::string_view context) const;

  /// Compiler-style text: `file:line:col: field "f": message`, or just the message.
  std::string ToString() const;

  friend bool operator==(const Status&, const Status&) = default;
  friend std::ostream& operator<<(std::ostream& os, const Status& s) { return os << s.ToString(); }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  Location location_;
};

// Factory helpers, one per code, e.g. `return InvalidData("expected number", {path, line})`.
Status InvalidArgument(std::string message, Location where = {});
Status InvalidData(std::string message, Location where = {});
Status NotFound(std::string message, Location where = {});
Status ResourceExhausted(std::string message, Location where = {});
Status Unsupported(std::string message, Location where = {});
Status FailedPrecondition(std::string message, Location where = {});
Status IoError(std::string message, Location where = {});
Status Cancelled(std::string message, Location where = {});
Status DeadlineExceeded(std::string message, Location where = {});
Status Internal(std::string message, Location where = {});

/// Thrown by CURIO_CHECK: a broken invariant inside curio (a bug), never bad input.
class InternalError : public std::logic_error {
 public:
  InternalError(const std::string& what, std::string file, int line)
      : std::logic_error(what), file_(std::move(file)), line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

/// Lets CURIO_RETURN_IF_ERROR take a Status or a Result<T> (overload in result.h).
inline const Status& ToStatus(const Status& s) { return s; }

namespace internal {
/// Collects the streamed message of a failed CURIO_CHECK and throws InternalError when the full
/// expression ends. Throwing from this destructor is intended; it only exists on the failure path.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  ~CheckFailure() noexcept(false);
  std::ostream& stream() { return stream_; }

 private:
  const char* file_;
  int line_;
  std::ostringstream stream_;
};
}  // namespace internal

}  // namespace curio

/// CURIO_CHECK(cond) << "context";  throws curio::InternalError (never aborts) when cond is false.
#define CURIO_CHECK(cond) \
  if (cond) {             \
  } else                  \
    ::curio::internal::CheckFailure(__FILE__, __LINE__, #cond).stream()

#ifdef NDEBUG
#define CURIO_DCHECK(cond) \
  if (true) {              \
  } else                   \
    ::curio::internal::CheckFailure(__FILE__, __LINE__, #cond).stream()
#else
#define CURIO_DCHECK(cond) CURIO_CHECK(cond)
#endif

#define CURIO_INTERNAL_CONCAT2(a, b) a##b
#define CURIO_INTERNAL_CONCAT(a, b) CURIO_INTERNAL_CONCAT2(a, b)

/// Returns the Status of `expr` from the enclosing function when it is not ok.
#define CURIO_RETURN_IF_ERROR(expr)                          \
  do {                                                       \
    ::curio::Status curio_status_ = ::curio::ToStatus(expr); \
    if (!curio_status_.ok()) return curio_status_;           \
  } while (false)
