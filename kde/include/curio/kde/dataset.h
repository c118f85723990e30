// SPDX-License-Identifier: MIT
#pragma once
// Labelled feature data for the concept learners: the UCI fixture format
// (`N,D,<class names...>` then N rows of D features and an integer class) and plain headered CSV
// (a header of column names; the label column holds class names). Every problem is reported with
// file:line and the field; nothing is skipped silently.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"

namespace curio::kde {

struct Dataset {
  std::vector<Eigen::VectorXd> x;
  std::vector<int> y;                      // index into class_names
  std::vector<std::string> class_names;
  std::vector<std::string> feature_names;
  std::string format;                      // "uci", "csv" or "csv-headerless"
  int dim() const { return feature_names.empty() ? 0 : static_cast<int>(feature_names.size()); }
  int size() const { return static_cast<int>(x.size()); }
};

struct CsvOptions {
  std::string label_column;  // headered CSV: the label column's name; empty = the last column.
  std::size_t max_bytes = std::size_t{1} << 28;
};

/// Parses `text` (named `file` in messages). The format is detected from the first line: numbers
/// only, as many as on the second line, is a headerless numeric CSV (label = last column, or the
/// 0-based index in label_column; class names are the label values); two integers followed by
/// class names is the UCI fixture format; anything else a header line.
Result<Dataset> ParseCsvDataset(std::string_view text, const std::string& file,
                                const CsvOptions& options = {});
/// Reads a file in any of those formats, gzip-compressed or not (detected by the gzip magic bytes;
/// inflated with zlib, corrupt or truncated streams refused with the path).
Result<Dataset> ReadCsvDataset(const std::string& path, const CsvOptions& options = {});

/// Stratified split: per class, a seeded shuffle, the first round(n_c * test_fraction) go to test.
struct Split {
  std::vector<int> train, test;
};
Split StratifiedSplit(const std::vector<int>& y, double test_fraction, std::uint64_t seed);

/// Per-feature mean and standard deviation of the rows `rows` (sd 1 for constant features).
struct Standardizer {
  Eigen::VectorXd mean, sd;
  static Standardizer Fit(const Dataset& d, const std::vector<int>& rows);
  Eigen::VectorXd Apply(const Eigen::VectorXd& x) const;
};

}  // namespace curio::kde
