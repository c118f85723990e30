// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>

namespace curio {

/// Monotonic wall-clock stopwatch (std::chrono::steady_clock); starts on construction.
class Timer {
 public:
  Timer() : start_(Clock::now()) {}
  void Reset() { start_ = Clock::now(); }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double ElapsedMicroseconds() const { return ElapsedSeconds() * 1e6; }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

/// A point in time after which work should stop; a default Deadline never expires.
class Deadline {
 public:
  Deadline() = default;
  static Deadline After(double seconds) {
    Deadline d;
    d.has_limit_ = seconds > 0.0;
    d.end_ = Clock::now() +
             std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return d;
  }
  bool Expired() const { return has_limit_ && Clock::now() >= end_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool has_limit_ = false;
  Clock::time_point end_{};
};

}  // namespace curio
