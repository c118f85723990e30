// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>

namespace curio::cli {

/// A one-line progress bar on a terminal stream, redrawn at most every 100 ms:
/// `label stage [#########-----------]  45% 450/1000 12.3 s`. Without a known total it shows
/// the count. Finish() ends the line.
class ProgressBar {
 public:
  ProgressBar(std::ostream& err, std::string label, bool terminal);
  ~ProgressBar();
  void Update(std::int64_t done, std::int64_t total, std::string_view stage);
  void Finish();

 private:
  std::ostream& err_;
  std::string label_;
  bool terminal_;
  bool drawn_ = false;
  double start_s_;
  double last_draw_s_ = -1.0;
  int last_percent_ = -1;
};

}  // namespace curio::cli
