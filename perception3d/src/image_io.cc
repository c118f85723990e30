// SPDX-License-Identifier: MIT
// Image input/output through OpenCV's codecs (decode from memory, encode to memory, then write
// atomically), and RGB-D loading.
#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <utility>

#include "curio/core/file.h"
#include "curio/core/text.h"
#include "curio/perception3d/io.h"
#include "util.h"

namespace curio::perception3d {
using internal::At;
namespace {

std::string DepthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown";
  }
}

// Resource bounds (sensor frames are far below them), checked on the file's header before it is
// read whole or decoded.
constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 24;  // 16.8 M pixels (4096 x 4096).
constexpr std::size_t kMaxImageFileBytes = std::size_t{256} << 20;

std::uint32_t Unsigned(const unsigned char* p, int bytes, bool big_endian) {
  std::uint32_t v = 0;
  for (int k = 0; k < bytes; ++k) {
    const unsigned char b = big_endian ? p[k] : p[bytes - 1 - k];
    v = (v << 8) | b;
  }
  return v;
}

// Width and height from a PNG's IHDR or a TIFF's first IFD (0 x 0 when not found); InvalidData
// when the file is none of the formats read here.
Result<std::pair<std::uint64_t, std::uint64_t>> DeclaredSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[32] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const auto got = static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0));
  if (got == 0) return InvalidData("empty file (0 bytes)", At(path));
  const bool png = got >= 24 && std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool tiff_le = got >= 8 && std::memcmp(head, "II*\0", 4) == 0;
  const bool tiff_be = got >= 8 && std::memcmp(head, "MM\0*", 4) == 0;
  const bool jpeg = got >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF;
  if (!png && !tiff_le && !tiff_be && !jpeg)
    return InvalidData("cannot decode image (not a PNG/TIFF/JPEG file, or corrupt)", At(path));
  if (png) return std::pair<std::uint64_t, std::uint64_t>{Unsigned(head + 16, 4, true), Unsigned(head + 20, 4, true)};
  in.clear();
  if (jpeg) {
    // The first SOFn segment's Y (height) and X (width) (ITU-T T.81 B.2.2). Markers are found
    // as libjpeg's next_marker finds them (bytes before a 0xFF and 0xFF fill bytes skipped), and
    // segments skipped by their lengths. OpenCV allows 2^30 pixels: a 645-byte file declaring
    // 30000 x 30000 made it allocate 2.7 GB (fuzz/regressions/perception3d_image/).
    in.seekg(2);
    for (;;) {
      int c = in.get();
      while (c != EOF && c != 0xFF) c = in.get();
      while (c == 0xFF) c = in.get();
      if (c == EOF || c == 0xD9 || c == 0xDA) break;  // end, EOI, or SOS before any SOFn
      if (c == 0x00 || c == 0x01 || (c >= 0xD0 && c <= 0xD8)) continue;  // no length field
      unsigned char segment[7] = {};
      in.read(reinterpret_cast<char*>(segment), 7);
      const std::streamoff read = in.gcount();
      if (read < 2) break;
      const bool sof = c >= 0xC0 && c <= 0xCF && c != 0xC4 && c != 0xC8 && c != 0xCC;
      if (sof && read == 7)
        return std::pair<std::uint64_t, std::uint64_t>{Unsigned(segment + 5, 2, true),
                                                       Unsigned(segment + 3, 2, true)};
      const auto length = static_cast<std::streamoff>(Unsigned(segment, 2, true));
      if (length < 2) break;
      in.clear();
      in.seekg(length - read, std::ios::cur);
    }
    return std::pair<std::uint64_t, std::uint64_t>{0, 0};  // no SOFn: OpenCV refuses the file.
  }
  // TIFF: the first IFD's ImageWidth (256) and ImageLength (257), SHORT or LONG.
  const bool be = tiff_be;
  in.seekg(Unsigned(head + 4, 4, be));
  unsigned char count_bytes[2] = {};
  in.read(reinterpret_cast<char*>(count_bytes), 2);
  const std::uint32_t entries = in.gcount() == 2 ? std::min<std::uint32_t>(Unsigned(count_bytes, 2, be), 4096) : 0;
  std::uint64_t w = 0, h = 0;
  for (std::uint32_t e = 0; e < entries; ++e) {
    unsigned char entry[12];
    in.read(reinterpret_cast<char*>(entry), 12);
    if (in.gcount() != 12) break;
    const std::uint32_t tag = Unsigned(entry, 2, be), type = Unsigned(entry + 2, 2, be);
    const std::uint32_t value = type == 3 ? Unsigned(entry + 8, 2, be) : Unsigned(entry + 8, 4, be);
    if (tag == 256) w = value;
    if (tag == 257) h = value;
  }
  return std::pair<std::uint64_t, std::uint64_t>{w, h};
}

Result<cv::Mat> Decode(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status) || std::filesystem::is_directory(status))
    return ReadFile(path).status();  // its NotFound / InvalidData message.
  CURIO_ASSIGN_OR_RETURN(const auto size, DeclaredSize(path));
  if (size.first * size.second > kMaxImagePixels)
    return ResourceExhausted(fmt::format("image header declares {} x {} pixels; at most {} pixels are read",
                                         size.first, size.second, kMaxImagePixels),
                             At(path));
  ReadFileOptions limits;
  limits.max_bytes = kMaxImageFileBytes;
  CURIO_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path, limits));
  if (bytes.empty()) return InvalidData("empty file (0 bytes)", At(path));
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data());
    image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return InvalidData(fmt::format("cannot decode image: {}", e.what()), At(path));
  }
  if (image.empty())
    return InvalidData("cannot decode image (not a PNG/TIFF/JPEG file, or corrupt)", At(path));
  return image;
}

bool EndsWithPng(const std::string& path) {
  const std::string lower = text::ToLower(path);
  return lower.size() >= 4 && lower.compare(lower.size() - 4, 4, ".png") == 0;
}

Status Encode(const std::string& path, const cv::Mat& image) {
  if (!EndsWithPng(path))
    return InvalidArgument(fmt::format("{}: output image path must end in .png", path));
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".png", image, bytes)) return Internal(fmt::format("{}: PNG encoding failed", path));
  } catch (const cv::Exception& e) {
    return Internal(fmt::format("{}: PNG encoding failed: {}", path, e.what()));
  }
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

Result<ColorImage> ReadColorImage(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(cv::Mat m, Decode(path));
  if (m.depth() != CV_8U)
    return InvalidData(fmt::format("colour image must be 8-bit, got {} with {} channel(s)",
                                   DepthName(m.depth()), m.channels()),
                       At(path));
  const int channels = m.channels();
  if (channels != 1 && channels != 3 && channels != 4)
    return InvalidData(fmt::format("colour image has {} channels; expected 1, 3 or 4", channels),
                       At(path));
  ColorImage out(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols; ++x) {
      const std::uint8_t* px = row + x * channels;
      // OpenCV decodes to BGR(A) order.
      out.at(x, y) = channels == 1 ? Rgb8{px[0], px[0], px[0]} : Rgb8{px[2], px[1], px[0]};
    }
  }
  return out;
}

Result<DepthImage> ReadDepthImage(const std::string& path, double metres_per_unit) {
  if (!(metres_per_unit > 0) || !std::isfinite(metres_per_unit))
    return InvalidArgument(
        fmt::format("{}: depth scale {} metres per unit; must be > 0", path, metres_per_unit));
  CURIO_ASSIGN_OR_RETURN(cv::Mat m, Decode(path));
  if (m.depth() != CV_16U || m.channels() != 1)
    return InvalidData(
        fmt::format("depth image must be 16-bit unsigned with 1 channel, got {} with {} channel(s)",
                    DepthName(m.depth()), m.channels()),
        At(path));
  DepthImage out(m.cols, m.rows, metres_per_unit);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(out.raw.data() + out.Index(0, y), m.ptr<std::uint16_t>(y),
                static_cast<std::size_t>(m.cols) * sizeof(std::uint16_t));
  return out;
}

Status WritePng(const std::string& path, const ColorImage& image) {
  if (image.empty() || image.size() != static_cast<std::size_t>(image.width) *
                                           static_cast<std::size_t>(image.height))
    return InvalidArgument(fmt::format("{}: cannot write an empty or inconsistent image", path));
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.width; ++x) {
      const Rgb8 c = image.at(x, y);
      row[3 * x] = c.b;
      row[3 * x + 1] = c.g;
      row[3 * x + 2] = c.r;
    }
  }
  return Encode(path, m);
}

Status WritePng(const std::string& path, const DepthImage& image) {
  if (image.empty() || image.size() != static_cast<std::size_t>(image.width) *
                                           static_cast<std::size_t>(image.height))
    return InvalidArgument(fmt::format("{}: cannot write an empty or inconsistent image", path));
  cv::Mat m(image.height, image.width, CV_16UC1);
  for (int y = 0; y < image.height; ++y)
    std::memcpy(m.ptr<std::uint16_t>(y), image.raw.data() + image.Index(0, y),
                static_cast<std::size_t>(image.width) * sizeof(std::uint16_t));
  return Encode(path, m);
}

Result<OrganizedCloud> LoadRgbd(const RgbdSource& source) {
  if (!source.pcd.empty()) {
    CURIO_ASSIGN_OR_RETURN(OrganizedCloud cloud, ReadPcd(source.pcd));
    CURIO_RETURN_IF_ERROR(RequireOrganized(cloud, source.pcd));
    return cloud;
  }
  if (source.depth.empty()) return InvalidArgument("no input: give a PCD or a depth image");
  if (source.intrinsics.empty())
    return NotFound(fmt::format("{}: no camera intrinsics given for this depth image "
                                "(JSON or PCL ImageGrabber XML)",
                                source.depth));
  CURIO_ASSIGN_OR_RETURN(IntrinsicsFile k, ReadIntrinsics(source.intrinsics));
  double scale = source.depth_metres_per_unit;
  if (scale == 0) scale = k.depth_metres_per_unit.value_or(0.001);
  CURIO_ASSIGN_OR_RETURN(DepthImage depth, ReadDepthImage(source.depth, scale));
  std::optional<ColorImage> color;
  if (!source.color.empty()) {
    CURIO_ASSIGN_OR_RETURN(color, ReadColorImage(source.color));
    if (color->width != depth.width || color->height != depth.height)
      return InvalidData(fmt::format("colour image {} is {}x{} but depth image {} is {}x{}",
                                     source.color, color->width, color->height, source.depth,
                                     depth.width, depth.height),
                         At(source.color));
  }
  CURIO_ASSIGN_OR_RETURN(OrganizedCloud cloud, BackProject(depth, k.intrinsics,
                                                           color ? &*color : nullptr, source.depth));
  CURIO_RETURN_IF_ERROR(RequireOrganized(cloud, source.depth));
  return cloud;
}

}  // namespace curio::perception3d
