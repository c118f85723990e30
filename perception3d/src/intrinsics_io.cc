// SPDX-License-Identifier: MIT
// Camera intrinsics files: Open3D / curio JSON and PCL ImageGrabber XML.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/core/text.h"
#include "curio/perception3d/io.h"
#include "util.h"

namespace curio::perception3d {
using internal::At;
namespace {

int LineOf(std::string_view text, std::size_t offset) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(
                                                                          std::min(offset, text.size())),
                                         '\n'));
}

// The text between <tag> and </tag> within [begin, end), or npos when absent.
struct Span {
  std::size_t begin = std::string::npos;
  std::size_t end = std::string::npos;
  bool found() const { return begin != std::string::npos; }
};

Span FindElement(std::string_view text, std::string_view tag, Span within) {
  const std::string open = fmt::format("<{}>", tag);
  const std::string close = fmt::format("</{}>", tag);
  const std::size_t b = text.find(open, within.begin);
  if (b == std::string::npos || b >= within.end) return {};
  const std::size_t e = text.find(close, b + open.size());
  if (e == std::string::npos || e > within.end) return {};
  return {b + open.size(), e};
}

Result<double> XmlNumber(std::string_view text, const std::string& path, Span block,
                         std::string_view block_name, std::string_view tag, bool required,
                         double fallback) {
  const Span s = FindElement(text, tag, block);
  const std::string field = fmt::format("{}.{}", block_name, tag);
  if (!s.found()) {
    if (required)
      return InvalidData(fmt::format("missing element <{}>", tag),
                         {path, LineOf(text, block.begin), 0, field});
    return fallback;
  }
  const std::string_view value = text::Trim(text.substr(s.begin, s.end - s.begin));
  const std::optional<double> v = text::ParseDouble(value);
  if (!v || !std::isfinite(*v))
    return InvalidData(fmt::format("expected a number, got \"{}\"", text::Printable(value)),
                       {path, LineOf(text, s.begin), 0, field});
  return *v;
}

Result<IntrinsicsFile> ParseXml(std::string_view text, const std::string& path) {
  const Span all{0, text.size()};
  std::string_view block_name = "depth";
  Span block = FindElement(text, "depth", all);
  if (!block.found()) {
    block_name = "rgb";
    block = FindElement(text, "rgb", all);
  }
  if (!block.found())
    return InvalidData("no <depth> or <rgb> element (expected a PCL ImageGrabber intrinsics file)",
                       {path, 1, 0, ""});
  IntrinsicsFile out;
  CameraIntrinsics& k = out.intrinsics;
  CURIO_ASSIGN_OR_RETURN(k.fx, XmlNumber(text, path, block, block_name, "focal_length_x", true, 0));
  CURIO_ASSIGN_OR_RETURN(k.fy, XmlNumber(text, path, block, block_name, "focal_length_y", true, 0));
  CURIO_ASSIGN_OR_RETURN(k.cx, XmlNumber(text, path, block, block_name, "principal_point_x", true, 0));
  CURIO_ASSIGN_OR_RETURN(k.cy, XmlNumber(text, path, block, block_name, "principal_point_y", true, 0));
  k.width = 0;
  k.height = 0;
  CURIO_ASSIGN_OR_RETURN(const double z, XmlNumber(text, path, block, block_name,
                                                   "z_multiplication_factor", false, 0));
  if (z < 0)
    return InvalidData(fmt::format("z_multiplication_factor {} must be > 0", z),
                       {path, 0, 0, fmt::format("{}.z_multiplication_factor", block_name)});
  if (z > 0) out.depth_metres_per_unit = z;
  return out;
}

Result<IntrinsicsFile> ParseJson(std::string_view text, const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(const json::Json doc, json::Parse(text, path));
  const Location where{path, 0, 0, ""};
  if (!doc.is_object())
    return InvalidData(fmt::format("expected a JSON object, got {}", json::TypeName(doc)), where);
  IntrinsicsFile out;
  CameraIntrinsics& k = out.intrinsics;
  CURIO_ASSIGN_OR_RETURN(const std::int64_t w, json::GetInteger(doc, "width", where));
  CURIO_ASSIGN_OR_RETURN(const std::int64_t h, json::GetInteger(doc, "height", where));
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000)
    return InvalidData(fmt::format("image size {} x {} must be positive", w, h),
                       {path, 0, 0, "width"});
  k.width = static_cast<int>(w);
  k.height = static_cast<int>(h);
  if (doc.contains("intrinsic_matrix")) {
    const json::Json& m = doc["intrinsic_matrix"];
    if (!m.is_array() || m.size() != 9)
      return InvalidData("expected an array of 9 numbers (column-major 3x3)",
                         {path, 0, 0, "intrinsic_matrix"});
    double v[9];
    for (std::size_t i = 0; i < 9; ++i) {
      if (!m[i].is_number())
        return InvalidData(fmt::format("expected number, got {}", json::TypeName(m[i])),
                           {path, 0, 0, fmt::format("intrinsic_matrix[{}]", i)});
      v[i] = m[i].get<double>();
    }
    // Column-major: [fx 0 0 | s fy 0 | cx cy 1].
    k.fx = v[0];
    k.fy = v[4];
    k.cx = v[6];
    k.cy = v[7];
  } else {
    CURIO_ASSIGN_OR_RETURN(k.fx, json::GetNumber(doc, "fx", where));
    CURIO_ASSIGN_OR_RETURN(k.fy, json::GetNumber(doc, "fy", where));
    CURIO_ASSIGN_OR_RETURN(k.cx, json::GetNumber(doc, "cx", where));
    CURIO_ASSIGN_OR_RETURN(k.cy, json::GetNumber(doc, "cy", where));
  }
  if (doc.contains("depth_metres_per_unit")) {
    CURIO_ASSIGN_OR_RETURN(const double s, json::GetNumber(doc, "depth_metres_per_unit", where));
    if (!(s > 0))
      return InvalidData(fmt::format("must be > 0, got {}", s),
                         {path, 0, 0, "depth_metres_per_unit"});
    out.depth_metres_per_unit = s;
  }
  Status valid = k.Validate();
  if (!valid.ok()) return InvalidData(valid.message(), At(path));
  return out;
}

}  // namespace

Result<IntrinsicsFile> ReadIntrinsics(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(const std::string text, ReadFile(path, ReadFileOptions{1 << 20}));
  const std::string lower = text::ToLower(path);
  const bool xml = lower.size() >= 4 && lower.compare(lower.size() - 4, 4, ".xml") == 0;
  if (xml) {
    CURIO_ASSIGN_OR_RETURN(IntrinsicsFile out, ParseXml(text, path));
    Status valid = out.intrinsics.Validate();
    if (!valid.ok()) return InvalidData(valid.message(), At(path));
    return out;
  }
  return ParseJson(text, path);
}

Status WriteIntrinsicsJson(const std::string& path, const IntrinsicsFile& file) {
  CURIO_RETURN_IF_ERROR(file.intrinsics.Validate());
  json::OrderedJson doc;
  doc["width"] = file.intrinsics.width;
  doc["height"] = file.intrinsics.height;
  doc["fx"] = file.intrinsics.fx;
  doc["fy"] = file.intrinsics.fy;
  doc["cx"] = file.intrinsics.cx;
  doc["cy"] = file.intrinsics.cy;
  if (file.depth_metres_per_unit) doc["depth_metres_per_unit"] = *file.depth_metres_per_unit;
  return json::WriteAtomically(path, doc);
}

}  // namespace curio::perception3d
