// SPDX-License-Identifier: MIT
#include "curio/cli/progress_bar.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ostream>

namespace curio::cli {
namespace {
double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ProgressBar::ProgressBar(std::ostream& err, std::string label, bool terminal)
    : err_(err), label_(std::move(label)), terminal_(terminal), start_s_(NowSeconds()) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(std::int64_t done, std::int64_t total, std::string_view stage) {
  const double now = NowSeconds();
  const int percent =
      total > 0 ? static_cast<int>(std::clamp(
                      100.0 * static_cast<double>(done) / static_cast<double>(total), 0.0, 100.0))
                : -1;
  // On a terminal redraw at most every 100 ms; elsewhere (--progress into a log) print a line per
  // 10% so logs stay short.
  if (terminal_) {
    if (now - last_draw_s_ < 0.1 && !(total > 0 && done >= total)) return;
  } else {
    if (percent >= 0 && percent / 10 == last_percent_ / 10 && last_percent_ >= 0) return;
    if (percent < 0 && now - last_draw_s_ < 1.0) return;
  }
  last_draw_s_ = now;
  last_percent_ = percent;
  std::string line;
  if (total > 0) {
    constexpr int kWidth = 24;
    const int filled = percent * kWidth / 100;
    line = fmt::format("{} {} [{}{}] {:3d}% {}/{} {:.1f} s",
                       label_,
                       stage,
                       std::string(static_cast<std::size_t>(filled), '#'),
                       std::string(static_cast<std::size_t>(kWidth - filled), '-'),
                       percent,
                       done,
                       total,
                       now - start_s_);
  } else {
    line = fmt::format("{} {} {} {:.1f} s", label_, stage, done, now - start_s_);
  }
  if (terminal_) {
    err_ << "\r\x1b[2K" << line << std::flush;
  } else {
    err_ << line << '\n' << std::flush;
  }
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_ && terminal_) err_ << '\n' << std::flush;
  drawn_ = false;
}

}  // namespace curio::cli
