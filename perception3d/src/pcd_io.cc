// SPDX-License-Identifier: MIT
// PCD input through PCL's reader (the only PCL I/O translation unit), PCD output written here.
#include <fmt/format.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string_view>
#include <vector>

#include "curio/core/file.h"
#include "curio/core/text.h"
#include "curio/perception3d/io.h"
#include "util.h"

namespace curio::perception3d {
using internal::At;
namespace {

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::string FieldList(const pcl::PCLPointCloud2& blob) {
  std::string s;
  for (const auto& f : blob.fields) {
    if (!s.empty()) s += ' ';
    s += f.name;
  }
  return s;
}

std::size_t FieldBytes(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: return 4;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 0;
  }
}

// Reads one scalar of any PCD datatype as double.
double ReadScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

// Every field's values (its datatype's size x COUNT from its offset) lie inside the record.
Status CheckFieldLayout(const pcl::PCLPointCloud2& blob, const std::string& path) {
  for (const auto& f : blob.fields) {
    const std::size_t bytes = FieldBytes(f.datatype);
    if (bytes != 0 && std::uint64_t{f.offset} + bytes * std::max<std::uint32_t>(f.count, 1) >
                          blob.point_step)
      return InvalidData(fmt::format("field \"{}\" lies outside the point record", f.name),
                         {path, 0, 0, f.name});
  }
  return Status::Ok();
}

Result<OrganizedCloud> Convert(const pcl::PCLPointCloud2& blob, const std::string& path) {
  const pcl::PCLPointField* axes[3] = {FindField(blob, "x"), FindField(blob, "y"),
                                       FindField(blob, "z")};
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    if (axes[k] == nullptr)
      return InvalidData(fmt::format("missing field \"{}\" (fields: {})", names[k], FieldList(blob)),
                         {path, 0, 0, names[k]});
    const std::uint8_t t = axes[k]->datatype;
    if (t != pcl::PCLPointField::FLOAT32 && t != pcl::PCLPointField::FLOAT64)
      return InvalidData(fmt::format("field \"{}\" must be a float (F 4 or F 8)", names[k]),
                         {path, 0, 0, names[k]});
  }
  const pcl::PCLPointField* color = FindField(blob, "rgb");
  if (color == nullptr) color = FindField(blob, "rgba");
  if (color != nullptr && FieldBytes(color->datatype) != 4)
    return InvalidData(fmt::format("field \"{}\" must be 4 bytes (packed colour)", color->name),
                       {path, 0, 0, color->name});
  const pcl::PCLPointField* label = FindField(blob, "label");
  if (label != nullptr && (label->datatype == pcl::PCLPointField::FLOAT32 ||
                           label->datatype == pcl::PCLPointField::FLOAT64 ||
                           FieldBytes(label->datatype) == 0))
    return InvalidData("field \"label\" must be an integer", {path, 0, 0, "label"});

  const std::size_t width = blob.width;
  const std::size_t height = blob.height;
  const std::size_t n = width * height;
  if (width > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      height > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return InvalidData(fmt::format("implausible size {} x {}", width, height), At(path));
  CURIO_RETURN_IF_ERROR(CheckFieldLayout(blob, path));
  if (blob.point_step == 0 || blob.data.size() < n * blob.point_step)
    return InvalidData(fmt::format("truncated data: {} bytes for {} points of {} bytes",
                                   blob.data.size(), n, blob.point_step),
                       At(path));
  OrganizedCloud cloud(static_cast<int>(width), static_cast<int>(height), color != nullptr);
  if (label != nullptr) cloud.labels.assign(n, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = blob.data.data() + i * blob.point_step;
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k)
      p[k] = static_cast<float>(ReadScalar(rec + axes[k]->offset, axes[k]->datatype));
    cloud.points[i] = p.allFinite() ? p : Eigen::Vector3f::Constant(nan);
    if (color != nullptr) {
      std::uint32_t packed = 0;
      std::memcpy(&packed, rec + color->offset, 4);  // float-packed or uint: same bytes.
      cloud.colors[i] = Rgb8{static_cast<std::uint8_t>((packed >> 16) & 0xFFU),
                             static_cast<std::uint8_t>((packed >> 8) & 0xFFU),
                             static_cast<std::uint8_t>(packed & 0xFFU)};
    }
    if (label != nullptr) {
      const double v = ReadScalar(rec + label->offset, label->datatype);
      cloud.labels[i] = v >= 0 && v <= 4294967295.0 ? static_cast<std::uint32_t>(v) : 0U;
    }
  }
  return cloud;
}

// Resource bounds (a frame of a depth sensor is far below them): refused before PCL allocates.
constexpr std::uint64_t kMaxPcdPoints = std::uint64_t{1} << 24;  // 16.8 M points (4096 x 4096).
constexpr std::uint64_t kMaxPcdDataBytes = std::uint64_t{1} << 30;  // decoded point records.
constexpr std::size_t kMaxPcdHeaderBytes = 64 * 1024;

// The header figures that decide how much PCL would allocate, read by us first (PCL's
// readHeader sizes its buffer from POINTS x its record size at the POINTS line, before any check).
// Keys match by prefix and SIZE/COUNT lines replace the earlier ones, as in PCL's readHeader.
struct HeaderSize {
  std::uint64_t width = 0, height = 0, points = 0, point_step = 0, values = 0;
  std::uint64_t allocation = 0;  // the largest POINTS x record size PCL would allocate.
  std::string data;  // ascii, binary, binary_compressed
  std::string bad;   // a SIZE or COUNT value PCL would misread (it reads them as int).
  std::size_t header_bytes = 0;
  bool complete = false;  // a DATA line was found and every figure parsed.
};

HeaderSize ScanHeader(const std::string& head) {
  HeaderSize h;
  std::vector<std::uint64_t> sizes, counts;
  std::uint64_t pcl_step = 0;  // PCL's point_step as its readHeader goes.
  std::size_t pos = 0;
  while (pos < head.size()) {
    // The last line counts without its newline too: PCL's getline reads it (fuzz finding: a
    // final `POINTS.01 427819033` made PCL allocate 5 GB).
    const std::size_t eol = std::min(head.find('\n', pos), head.size());
    std::istringstream line(head.substr(pos, eol - pos));
    pos = eol + 1;
    std::string key;
    line >> key;
    const auto is = [&key](std::string_view k) { return key.compare(0, k.size(), k) == 0; };
    // PCL goes on reading header lines after DATA until one it does not know (fuzz finding: a
    // FIELDS/POINTS block after `DATA#` made it allocate 7.5 GB); so does the scan.
    if (h.header_bytes != 0 && !key.empty() && key[0] != '#' && !is("VERSION") && !is("FIELDS") &&
        !is("COLUMNS") && !is("SIZE") && !is("TYPE") && !is("COUNT") && !is("WIDTH") &&
        !is("HEIGHT") && !is("VIEWPOINT") && !is("POINTS") && !is("DATA"))
      return h;
    // Every value an integer in [1, max] (SIZE: 1, 2, 4 or 8): a value such as
    // 66666666666 made PCL's int read fail and allocate 8 GB (fuzz finding).
    auto numbers = [&](const char* what, std::vector<std::uint64_t>& out, std::uint64_t max,
                       bool power_of_two) {
      out.clear();
      std::string token;
      while (line >> token) {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
        if (ec != std::errc() || end != token.data() + token.size() || v < 1 || v > max ||
            (power_of_two && (v & (v - 1)) != 0)) {
          if (h.bad.empty())
            h.bad = fmt::format("{} value '{}' is not {}", what, text::Printable(token),
                                power_of_two ? "1, 2, 4 or 8" : "an integer in [1, 2^24]");
          v = max;
        }
        out.push_back(v);
      }
    };
    if (is("FIELDS") || is("COLUMNS")) {
      std::string name;
      std::uint64_t fields = 0;
      while (line >> name) ++fields;
      pcl_step = 4 * fields;  // PCL's default: FLOAT32, count 1.
    } else if (is("SIZE")) {
      numbers("SIZE", sizes, 8, true);
      pcl_step = std::accumulate(sizes.begin(), sizes.end(), std::uint64_t{0});
    } else if (is("COUNT")) {
      numbers("COUNT", counts, kMaxPcdPoints, false);
      if (counts.size() == sizes.size())
        pcl_step = std::inner_product(sizes.begin(), sizes.end(), counts.begin(), std::uint64_t{0});
    } else if (is("WIDTH")) {
      line >> h.width;
    } else if (is("HEIGHT")) {
      line >> h.height;
    } else if (is("POINTS")) {
      line >> h.points;
      // Both factors capped at 2^30 + 1, so the product cannot overflow and any excess shows.
      h.allocation = std::max(h.allocation, std::min(h.points, kMaxPcdDataBytes + 1) *
                                                std::min(pcl_step, kMaxPcdDataBytes + 1));
    } else if (is("DATA") && h.header_bytes == 0) {
      line >> h.data;
      h.header_bytes = pos;
      if (counts.empty()) counts.assign(sizes.size(), 1);
      if (sizes.empty() || counts.size() != sizes.size()) continue;
      for (std::size_t k = 0; k < sizes.size(); ++k) {
        h.point_step += sizes[k] * counts[k];
        h.values += counts[k];
      }
      h.complete = h.point_step > 0 && h.point_step < (std::uint64_t{1} << 20);
    }
  }
  return h;
}

// Refuses a header whose point data could not be in the file or exceeds the bounds.
Status CheckDeclaredSize(const std::string& path, std::uintmax_t file_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string head(std::min<std::uintmax_t>(file_bytes, kMaxPcdHeaderBytes), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  const HeaderSize h = ScanHeader(head);
  if (!h.bad.empty()) return InvalidData(h.bad, At(path));
  if (h.allocation > kMaxPcdDataBytes)
    return ResourceExhausted(fmt::format("header declares {} points of {} bytes or more; at most {} "
                                         "bytes are read",
                                         h.points, h.allocation / std::max<std::uint64_t>(h.points, 1),
                                         kMaxPcdDataBytes),
                             {path, 0, 0, "POINTS"});
  if (!h.complete) {
    if (file_bytes > kMaxPcdHeaderBytes)
      return InvalidData(fmt::format("not a valid PCD file (no DATA line in the first {} bytes)",
                                     kMaxPcdHeaderBytes),
                         At(path));
    return Status::Ok();  // PCL's reader gives its own message.
  }
  const std::uint64_t n = h.width * h.height;  // each < 2^32: no overflow.
  if (n > kMaxPcdPoints || h.points > kMaxPcdPoints)
    return ResourceExhausted(
        fmt::format("header declares {} x {} points ({} in all); at most {} points are read",
                    h.width, h.height, std::max(n, h.points), kMaxPcdPoints),
        {path, 0, 0, "WIDTH"});
  if (n * h.point_step > kMaxPcdDataBytes)
    return ResourceExhausted(fmt::format("header declares {} points of {} bytes; at most {} bytes are read",
                                         n, h.point_step, kMaxPcdDataBytes),
                             {path, 0, 0, "SIZE"});
  const std::uint64_t data_bytes = file_bytes - std::min<std::uintmax_t>(file_bytes, h.header_bytes);
  // Binary data is the records themselves; ascii takes at least two characters per value.
  const std::uint64_t needed = h.data == "binary" ? n * h.point_step : h.data == "ascii" ? 2 * n * h.values : 0;
  if (data_bytes < needed)
    return InvalidData(fmt::format("truncated PCD data: the header declares {} points ({} bytes of {} data at "
                                   "least), the file holds {} bytes after the header",
                                   n, needed, h.data, data_bytes),
                       At(path));
  return Status::Ok();
}

}  // namespace

Result<OrganizedCloud> ReadPcd(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFound("no such file", At(path));
  if (std::filesystem::is_directory(path, ec)) return InvalidData("is a directory", At(path));
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return IoError(fmt::format("cannot read: {}", ec.message()), At(path));
  if (file_bytes == 0) return InvalidData("empty file (0 bytes)", At(path));
  CURIO_RETURN_IF_ERROR(CheckDeclaredSize(path, file_bytes));
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = 0;
  try {
    pcl::PCDReader reader;
    int data_type = 0;
    unsigned int data_idx = 0;
    rc = reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx);
    if (rc < 0) return InvalidData("not a valid PCD file (header could not be parsed)", At(path));
    if (blob.fields.empty())
      return InvalidData("not a valid PCD file (no FIELDS in the header)", At(path));
    if (blob.width == 0 || blob.height == 0)
      return InvalidData(fmt::format("cloud is empty (WIDTH {} HEIGHT {})", blob.width,
                                     blob.height),
                         At(path));
    // PCL's readers write each value with its datatype's size at the offset that SIZE gave:
    // `SIZE 1 0 0 0` on (default float) fields made them write past the record and the buffer
    // (fuzz finding; ASan saw the damaged heap later, PCL is not instrumented). Checked first.
    CURIO_RETURN_IF_ERROR(CheckFieldLayout(blob, path));
    // PCL sizes its buffer at the POINTS line with the record size known there; a FIELDS, SIZE or
    // COUNT line after it changes the records but not the buffer, which its readers then overrun.
    if (blob.data.size() < std::uint64_t{blob.width} * blob.height * blob.point_step)
      return InvalidData(fmt::format("not a valid PCD file (the record size changes after POINTS: "
                                     "{} bytes for {} points of {} bytes)",
                                     blob.data.size(), std::uint64_t{blob.width} * blob.height,
                                     blob.point_step),
                         At(path));
    rc = reader.read(path, blob, origin, orientation, version);
  } catch (const std::exception& e) {
    return InvalidData(fmt::format("corrupt PCD file: {}", e.what()), At(path));
  }
  if (rc < 0)
    return InvalidData(
        fmt::format("corrupt or truncated PCD data (PCL reader error {})", rc), At(path));
  return Convert(blob, path);
}

Status WritePcd(const std::string& path, const OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(cloud.CheckConsistent(path));
  const bool lab = cloud.has_labels();
  std::string out = fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb{}\n"
      "SIZE 4 4 4 4{}\nTYPE F F F U{}\nCOUNT 1 1 1 1{}\nWIDTH {}\nHEIGHT {}\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA binary\n",
      lab ? " label" : "", lab ? " 4" : "", lab ? " U" : "", lab ? " 1" : "", cloud.width,
      cloud.height, cloud.size());
  const std::size_t step = lab ? 20 : 16;
  const std::size_t header = out.size();
  out.resize(header + step * cloud.size());
  char* dst = out.data() + header;
  for (std::size_t i = 0; i < cloud.size(); ++i, dst += step) {
    std::memcpy(dst, cloud.points[i].data(), 12);
    std::uint32_t packed = 0;
    if (cloud.has_color()) {
      const Rgb8 c = cloud.colors[i];
      packed = (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | std::uint32_t{c.b};
    }
    std::memcpy(dst + 12, &packed, 4);
    if (lab) std::memcpy(dst + 16, &cloud.labels[i], 4);
  }
  return WriteFileAtomically(path, out);
}

}  // namespace curio::perception3d
