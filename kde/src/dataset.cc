// SPDX-License-Identifier: MIT
#include "curio/kde/dataset.h"

#include <fmt/format.h>

#include <zlib.h>

#include <algorithm>
#include <cmath>

#include "curio/core/file.h"
#include "curio/core/json_text.h"
#include "curio/core/rng.h"
#include "curio/core/text.h"

namespace curio::kde {
namespace {

std::vector<std::string_view> Lines(std::string_view text) {
  std::vector<std::string_view> lines = text::Split(text, '\n');
  for (std::string_view& l : lines)
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return lines;
}

Status BadNumber(const std::string& file, int line, const std::string& field, std::string_view v) {
  return InvalidData(fmt::format("expected a finite number, got \"{}\"", text::Printable(v)),
                     Location{file, line, 0, field});
}

Result<Dataset> ParseUci(const std::vector<std::string_view>& lines, const std::string& file,
                         long long n, long long d, const std::vector<std::string_view>& head) {
  Dataset data;
  data.format = "uci";
  if (n < 1 || d < 1 || d > 100000)
    return InvalidData(fmt::format("header: {} rows of {} features; both must be >= 1", n, d),
                       Location{file, 1, 0, ""});
  for (std::size_t i = 2; i < head.size(); ++i)
    data.class_names.emplace_back(text::Trim(head[i]));
  for (long long f = 0; f < d; ++f) data.feature_names.push_back(fmt::format("feature {}", f));
  const auto k = static_cast<long long>(data.class_names.size());
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const int line = static_cast<int>(li) + 1;
    if (text::Trim(lines[li]).empty()) continue;
    const std::vector<std::string_view> f = text::Split(lines[li], ',');
    if (static_cast<long long>(f.size()) != d + 1)
      return InvalidData(fmt::format("expected {} fields ({} features and a class), got {}", d + 1,
                                     d, f.size()),
                         Location{file, line, 0, ""});
    Eigen::VectorXd x(d);
    for (long long j = 0; j < d; ++j) {
      const std::optional<double> v = text::ParseDouble(f[static_cast<std::size_t>(j)]);
      if (!v) return BadNumber(file, line, fmt::format("feature {}", j), f[static_cast<std::size_t>(j)]);
      x(j) = *v;
    }
    const std::optional<long long> c = text::ParseInt(f.back());
    if (!c || *c < 0 || *c >= k)
      return InvalidData(fmt::format("expected a class index in [0, {}), got \"{}\"", k,
                                     text::Printable(f.back())),
                         Location{file, line, 0, "class"});
    data.x.push_back(std::move(x));
    data.y.push_back(static_cast<int>(*c));
  }
  if (static_cast<long long>(data.x.size()) != n)
    return InvalidData(fmt::format("header announces {} rows, the file has {}", n, data.x.size()),
                       Location{file, 1, 0, ""});
  return data;
}

Result<Dataset> ParseHeadered(const std::vector<std::string_view>& lines, const std::string& file,
                              const CsvOptions& options) {
  Dataset data;
  data.format = "csv";
  const std::vector<std::string_view> head = text::Split(lines[0], ',');
  if (head.size() < 2)
    return InvalidData("header needs at least one feature column and a label column",
                       Location{file, 1, 0, ""});
  std::size_t label = head.size() - 1;
  if (!options.label_column.empty()) {
    const auto it = std::find_if(head.begin(), head.end(), [&](std::string_view h) {
      return text::Trim(h) == options.label_column;
    });
    if (it == head.end())
      return InvalidData(fmt::format("no column named \"{}\" in the header",
                                     text::Printable(options.label_column)),
                         Location{file, 1, 0, ""});
    label = static_cast<std::size_t>(it - head.begin());
  }
  // Names and labels end up in the model file (JSON) and must come back unchanged.
  for (std::size_t i = 0; i < head.size(); ++i)
    if (!json::IsUtf8(head[i]))
      return InvalidData(fmt::format("column name {} is not UTF-8 text", i + 1), Location{file, 1, 0, ""});
  std::vector<std::size_t> feature_cols;
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i == label) continue;
    feature_cols.push_back(i);
    data.feature_names.emplace_back(text::Trim(head[i]));
  }
  const std::string label_name(text::Trim(head[label]));
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const int line = static_cast<int>(li) + 1;
    if (text::Trim(lines[li]).empty()) continue;
    const std::vector<std::string_view> f = text::Split(lines[li], ',');
    if (f.size() != head.size())
      return InvalidData(fmt::format("expected {} fields as in the header, got {}", head.size(),
                                     f.size()),
                         Location{file, line, 0, ""});
    Eigen::VectorXd x(static_cast<Eigen::Index>(feature_cols.size()));
    for (std::size_t j = 0; j < feature_cols.size(); ++j) {
      const std::optional<double> v = text::ParseDouble(f[feature_cols[j]]);
      if (!v) return BadNumber(file, line, data.feature_names[j], f[feature_cols[j]]);
      x(static_cast<Eigen::Index>(j)) = *v;
    }
    const std::string name(text::Trim(f[label]));
    if (name.empty())
      return InvalidData("empty label", Location{file, line, 0, label_name});
    if (!json::IsUtf8(name))
      return InvalidData(fmt::format("label \"{}\" is not UTF-8 text", text::Printable(name)),
                         Location{file, line, 0, label_name});
    auto it = std::find(data.class_names.begin(), data.class_names.end(), name);
    if (it == data.class_names.end()) {
      data.class_names.push_back(name);
      it = data.class_names.end() - 1;
    }
    data.x.push_back(std::move(x));
    data.y.push_back(static_cast<int>(it - data.class_names.begin()));
  }
  if (data.x.empty()) return InvalidData("no data rows after the header", Location{file, 1, 0, ""});
  return data;
}

// Headerless numeric CSV (e.g. scikit-learn's digits.csv.gz): every line a row of numbers, the
// label in the last column (or column index `label_column`), class names = the label values.
Result<Dataset> ParseHeaderless(const std::vector<std::string_view>& lines, const std::string& file,
                                const CsvOptions& options) {
  Dataset data;
  data.format = "csv-headerless";
  const std::size_t fields = text::Split(lines[0], ',').size();
  std::size_t label = fields - 1;
  if (!options.label_column.empty()) {
    const std::optional<long long> c = text::ParseInt(options.label_column);
    if (!c || *c < 0 || *c >= static_cast<long long>(fields))
      return InvalidData(fmt::format("label column \"{}\": a file without a header needs a column "
                                     "index in [0, {})",
                                     text::Printable(options.label_column), fields),
                         Location{file, 1, 0, ""});
    label = static_cast<std::size_t>(*c);
  }
  for (std::size_t i = 0; i < fields; ++i)
    if (i != label) data.feature_names.push_back(fmt::format("feature {}", data.feature_names.size()));
  std::vector<std::pair<double, std::string>> seen;  // label value -> name, sorted by value below
  std::vector<double> labels;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const int line = static_cast<int>(li) + 1;
    if (text::Trim(lines[li]).empty()) continue;
    const std::vector<std::string_view> f = text::Split(lines[li], ',');
    if (f.size() != fields)
      return InvalidData(fmt::format("expected {} fields as in the first line, got {}", fields,
                                     f.size()),
                         Location{file, line, 0, ""});
    Eigen::VectorXd x(static_cast<Eigen::Index>(fields - 1));
    Eigen::Index j = 0;
    for (std::size_t i = 0; i < fields; ++i) {
      if (i == label) continue;
      const std::optional<double> v = text::ParseDouble(f[i]);
      if (!v) return BadNumber(file, line, data.feature_names[static_cast<std::size_t>(j)], f[i]);
      x(j++) = *v;
    }
    const std::optional<double> c = text::ParseDouble(f[label]);
    if (!c) return BadNumber(file, line, "label", f[label]);
    data.x.push_back(std::move(x));
    labels.push_back(*c);
  }
  std::vector<double> values = labels;
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  for (double v : values) data.class_names.push_back(fmt::format("{}", v));
  for (double l : labels)
    data.y.push_back(static_cast<int>(std::lower_bound(values.begin(), values.end(), l) - values.begin()));
  return data;
}

bool AllNumbers(const std::vector<std::string_view>& fields) {
  return std::all_of(fields.begin(), fields.end(),
                     [](std::string_view f) { return text::ParseDouble(f).has_value(); });
}

// Inflates a gzip stream (zlib, gzip header detection), refusing more than max_bytes of output.
Result<std::string> Gunzip(std::string_view in, const std::string& file, std::size_t max_bytes) {
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK)
    return IoError("zlib: cannot initialise the decompressor", Location{file, 0, 0, ""});
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  std::string out;
  char buf[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    rc = inflate(&zs, Z_NO_FLUSH);
    const bool starved = rc == Z_BUF_ERROR && zs.avail_in == 0;  // input ended mid-stream
    if (starved || (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0)) {
      inflateEnd(&zs);
      return InvalidData(fmt::format("truncated gzip data ({} compressed bytes)", in.size()),
                         Location{file, 0, 0, ""});
    }
    if (rc != Z_OK && rc != Z_STREAM_END) {
      const std::string msg = zs.msg != nullptr ? zs.msg : "truncated stream";
      inflateEnd(&zs);
      return InvalidData(fmt::format("corrupt gzip data after {} compressed bytes: {}",
                                     zs.total_in, msg),
                         Location{file, 0, 0, ""});
    }
    out.append(buf, sizeof buf - zs.avail_out);
    if (out.size() > max_bytes) {
      inflateEnd(&zs);
      return InvalidData(fmt::format("decompressed data exceeds the limit of {} bytes", max_bytes),
                         Location{file, 0, 0, ""});
    }
  }
  inflateEnd(&zs);
  return out;
}

}  // namespace

Result<Dataset> ParseCsvDataset(std::string_view text, const std::string& file,
                                const CsvOptions& options) {
  const std::vector<std::string_view> lines = Lines(text);
  if (lines.empty() || text::Trim(lines[0]).empty())
    return InvalidData("empty file: expected a header line", Location{file, 1, 0, ""});
  const std::vector<std::string_view> head = text::Split(lines[0], ',');
  if (head.size() >= 2) {
    const std::optional<long long> n = text::ParseInt(head[0]);
    const std::optional<long long> d = text::ParseInt(head[1]);
    // A first line of numbers only, as long as the second, is a data row: no header at all.
    const bool same_width =
        lines.size() >= 2 && text::Split(lines[1], ',').size() == head.size();
    if (AllNumbers(head) && same_width) return ParseHeaderless(lines, file, options);
    if (n && d) return ParseUci(lines, file, *n, *d, head);
  }
  return ParseHeadered(lines, file, options);
}

Result<Dataset> ReadCsvDataset(const std::string& path, const CsvOptions& options) {
  ReadFileOptions ro;
  ro.max_bytes = options.max_bytes;
  CURIO_ASSIGN_OR_RETURN(std::string content, ReadFile(path, ro));
  if (content.size() >= 2 && static_cast<unsigned char>(content[0]) == 0x1f &&
      static_cast<unsigned char>(content[1]) == 0x8b) {
    CURIO_ASSIGN_OR_RETURN(content, Gunzip(content, path, options.max_bytes));
  }
  return ParseCsvDataset(content, path, options);
}

Split StratifiedSplit(const std::vector<int>& y, double test_fraction, std::uint64_t seed) {
  Split s;
  int k = 0;
  for (int c : y) k = std::max(k, c + 1);
  Rng rng(seed);
  for (int c = 0; c < k; ++c) {
    std::vector<int> rows;
    for (std::size_t i = 0; i < y.size(); ++i)
      if (y[i] == c) rows.push_back(static_cast<int>(i));
    rng.Shuffle(rows);
    const auto n_test = static_cast<std::size_t>(std::lround(test_fraction * static_cast<double>(rows.size())));
    for (std::size_t i = 0; i < rows.size(); ++i) (i < n_test ? s.test : s.train).push_back(rows[i]);
  }
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

Standardizer Standardizer::Fit(const Dataset& d, const std::vector<int>& rows) {
  Standardizer s;
  const int dim = d.dim();
  s.mean = Eigen::VectorXd::Zero(dim);
  s.sd = Eigen::VectorXd::Ones(dim);
  if (rows.empty()) return s;
  for (int r : rows) s.mean += d.x[static_cast<std::size_t>(r)];
  s.mean /= static_cast<double>(rows.size());
  Eigen::VectorXd var = Eigen::VectorXd::Zero(dim);
  for (int r : rows) var += (d.x[static_cast<std::size_t>(r)] - s.mean).array().square().matrix();
  var /= static_cast<double>(rows.size());
  for (int i = 0; i < dim; ++i) s.sd(i) = var(i) > 1e-24 ? std::sqrt(var(i)) : 1.0;
  return s;
}

Eigen::VectorXd Standardizer::Apply(const Eigen::VectorXd& x) const {
  return ((x - mean).array() / sd.array()).matrix();
}

}  // namespace curio::kde
