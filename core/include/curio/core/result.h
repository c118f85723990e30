// SPDX-License-Identifier: MIT
#pragma once

#include <optional>
#include <type_traits>
#include <utility>

#include "curio/core/status.h"

namespace curio {

/// A value or an error Status, shaped like std::expected<T, Status> (C++23) so it can be swapped
/// for it later: has_value(), value(), error(), operator*, operator->, value_or().
/// Accessing the value of an error Result is a bug and throws InternalError with the Status text.
template <typename T>
class [[nodiscard]] Result {
  static_assert(!std::is_same_v<T, Status>, "use Status for results without a value");

 public:
  using value_type = T;

  Result(const T& value) : value_(value) {}        // NOLINT(google-explicit-constructor)
  Result(T&& value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  template <typename U>
  requires(std::is_constructible_v<T, U&&> && !std::is_same_v<std::decay_t<U>, T> &&
           !std::is_same_v<std::decay_t<U>, Status> && !std::is_same_v<std::decay_t<U>, Result<T>>)
      Result(U&& value)
      : value_(std::forward<U>(value)) {}             // NOLINT(google-explicit-constructor)
  Result(Status error) : status_(std::move(error)) {  // NOLINT(google-explicit-constructor)
    CURIO_CHECK(!status_.ok()) << "Result<T> constructed from an ok Status without a value";
  }

  bool has_value() const { return value_.has_value(); }
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    Ensure();
    return *value_;
  }
  const T& value() const& {
    Ensure();
    return *value_;
  }
  T&& value() && {
    Ensure();
    return std::move(*value_);
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  template <typename U>
  T value_or(U&& fallback) const& {
    return has_value() ? *value_ : static_cast<T>(std::forward<U>(fallback));
  }

  /// The error; an ok Status when a value is held.
  const Status& error() const { return status_; }
  /// Same as error(), for symmetry with Status-returning functions.
  const Status& status() const { return status_; }

 private:
  void Ensure() const {
    CURIO_CHECK(value_.has_value()) << "value() of an error Result: " << status_.ToString();
  }
  std::optional<T> value_;
  Status status_;
};

template <typename T>
const Status& ToStatus(const Result<T>& r) {
  return r.status();
}

}  // namespace curio

/// CURIO_ASSIGN_OR_RETURN(auto x, Fn());  declares x from the value or returns the error.
#define CURIO_ASSIGN_OR_RETURN(lhs, expr) \
  CURIO_INTERNAL_ASSIGN_OR_RETURN(CURIO_INTERNAL_CONCAT(curio_result_, __LINE__), lhs, expr)
#define CURIO_INTERNAL_ASSIGN_OR_RETURN(tmp, lhs, expr) \
  auto tmp = (expr);                                    \
  if (!tmp.has_value()) return tmp.error();             \
  lhs = std::move(tmp).value()
