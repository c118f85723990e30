// SPDX-License-Identifier: MIT
#include "curio/session/import.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "curio/core/file.h"
#include "curio/core/text.h"
#include "curio/perception3d/io.h"
#include "curio/session/writer.h"
#include "fields.h"
#include "import_internal.h"
#include "parse.h"

namespace curio::session {

namespace fs = std::filesystem;

Status ImportOptions::Validate() const {
  if (max_frames < 0)
    return InvalidArgument(fmt::format("ImportOptions::max_frames = {}; must be >= 0", max_frames));
  if (!(max_dt > 0.0))
    return InvalidArgument(fmt::format("ImportOptions::max_dt = {}; must be > 0", max_dt));
  return Status::Ok();
}

std::string ImportSummary::Summary() const {
  return fmt::format("imported {} frames ({} layout), {} utterances, {} skipped", frames, layout,
                     utterances, skipped);
}

Result<double> ParseGrabberTimestamp(const std::string& s) {
  // YYYYMMDDTHHMMSS[.ffffff]
  auto bad = [&] {
    return InvalidData(fmt::format("timestamp \"{}\": expected YYYYMMDDTHHMMSS.ffffff",
                                   text::Printable(s)));
  };
  if (s.size() < 15 || s[8] != 'T') return bad();
  for (std::size_t i = 0; i < 15; ++i)
    if (i != 8 && (s[i] < '0' || s[i] > '9')) return bad();
  auto num = [&](std::size_t pos, std::size_t len) { return std::stoi(s.substr(pos, len)); };
  const int y = num(0, 4), mo = num(4, 2), d = num(6, 2);
  const int h = num(9, 2), mi = num(11, 2), sec = num(13, 2);
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec > 60) return bad();
  double frac = 0.0;
  if (s.size() > 15) {
    if (s[15] != '.') return bad();
    auto f = text::ParseDouble("0" + s.substr(15));
    if (!f) return bad();
    frac = *f;
  }
  // Days from civil (Hinnant's algorithm).
  const int yy = y - (mo <= 2 ? 1 : 0);
  const int era = (yy >= 0 ? yy : yy - 399) / 400;
  const int yoe = yy - era * 400;
  const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days = static_cast<double>(era) * 146097.0 + doe - 719468.0;
  return days * 86400.0 + h * 3600.0 + mi * 60.0 + sec + frac;
}

namespace internal {

Intrinsics FromCamera(const perception3d::CameraIntrinsics& c, int w, int h) {
  Intrinsics k = c;
  k.width = c.width > 0 ? c.width : w;
  k.height = c.height > 0 ? c.height : h;
  return k;
}

Status AddTranscript(const ImportOptions& o, RecordingWriter& w, ImportSummary* s) {
  if (o.transcript.empty()) return Status::Ok();
  CURIO_ASSIGN_OR_RETURN(std::vector<Utterance> lines, ReadTranscript(o.transcript));
  for (auto& u : lines) w.AddUtterance(std::move(u));
  s->utterances = static_cast<int>(lines.size());
  return Status::Ok();
}

Result<std::optional<perception3d::IntrinsicsFile>> OverrideIntrinsics(const ImportOptions& o) {
  if (o.intrinsics.empty()) return std::optional<perception3d::IntrinsicsFile>();
  CURIO_ASSIGN_OR_RETURN(perception3d::IntrinsicsFile f, perception3d::ReadIntrinsics(o.intrinsics));
  return std::optional<perception3d::IntrinsicsFile>(f);
}

bool Enough(const ImportOptions& o, const RecordingWriter& w) {
  return o.max_frames > 0 && w.frame_count() >= o.max_frames;
}

std::vector<std::pair<std::size_t, std::size_t>> AssociateNearest(const std::vector<double>& depth,
                                                                  const std::vector<double>& color,
                                                                  double max_dt,
                                                                  std::vector<std::size_t>* unpaired) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  if (color.empty()) {
    for (std::size_t i = 0; i < depth.size(); ++i) unpaired->push_back(i);
    return pairs;
  }
  std::size_t j = 0;
  std::size_t last = static_cast<std::size_t>(-1);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    while (j + 1 < color.size() && std::abs(color[j + 1] - depth[i]) <= std::abs(color[j] - depth[i]))
      ++j;
    if (std::abs(color[j] - depth[i]) > max_dt || j == last) {
      unpaired->push_back(i);
      continue;
    }
    pairs.emplace_back(i, j);
    last = j;
  }
  return pairs;
}

#ifndef CURIO_HAVE_ROSBAG
Result<ImportSummary> ImportRosbag(const std::string& bag, const std::string&,
                                   const ImportOptions&) {
  return Unsupported(fmt::format(
      "{}: this curio was built without ROS bag support (install librosbag-storage-dev, "
      "libsensor-msgs-dev and libstd-msgs-dev — scripts/install-deps — and rebuild)",
      bag));
}
#endif

}  // namespace internal

using internal::AddTranscript;
using internal::Enough;
using internal::FromCamera;
using internal::OverrideIntrinsics;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<fs::path> ListFiles(const fs::path& dir, const std::string& suffix) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && EndsWith(e.path().filename().string(), suffix))
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// Reads a TUM list ("timestamp path" per line, '#' comments).
Result<std::vector<std::pair<double, std::string>>> ReadTumList(const fs::path& path,
                                                                 std::vector<Status>* warnings) {
  CURIO_ASSIGN_OR_RETURN(std::string text, curio::ReadFile(path.string()));
  std::vector<std::pair<double, std::string>> out;
  int line = 0;
  for (std::string_view raw : text::Split(text, '\n')) {
    ++line;
    const std::string_view l = text::Trim(raw);
    if (l.empty() || l[0] == '#') continue;
    const std::size_t sp = l.find_first_of(" \t");
    Location where = internal::Loc(path.filename().string(), line);
    if (sp == std::string_view::npos) {
      warnings->push_back(InvalidData("expected \"timestamp filename\"", where));
      continue;
    }
    auto t = text::ParseDouble(l.substr(0, sp));
    if (!t) {
      where.field = "timestamp";
      warnings->push_back(InvalidData(
          fmt::format("timestamp \"{}\" is not a number", text::Printable(l.substr(0, sp))), where));
      continue;
    }
    if (!out.empty() && *t <= out.back().first) {
      where.field = "timestamp";
      warnings->push_back(InvalidData(
          fmt::format("timestamp {} is not after the previous {}", *t, out.back().first), where));
      continue;
    }
    out.emplace_back(*t, std::string(text::Trim(l.substr(sp))));
  }
  return out;
}

Result<ImportSummary> ImportTum(const fs::path& in, const std::string& out, const ImportOptions& o) {
  ImportSummary s;
  s.layout = "tum";
  CURIO_ASSIGN_OR_RETURN(auto rgb, ReadTumList(in / "rgb.txt", &s.warnings));
  CURIO_ASSIGN_OR_RETURN(auto depth, ReadTumList(in / "depth.txt", &s.warnings));
  s.skipped = static_cast<int>(s.warnings.size());
  if (rgb.empty() || depth.empty())
    return InvalidData(fmt::format("{}: rgb.txt and depth.txt must list at least one image", in.string()));
  CURIO_ASSIGN_OR_RETURN(auto ko, OverrideIntrinsics(o));
  std::vector<double> depth_t, rgb_t;
  for (const auto& e : depth) depth_t.push_back(e.first);
  for (const auto& e : rgb) rgb_t.push_back(e.first);
  std::vector<std::size_t> unpaired;
  const auto pairs = internal::AssociateNearest(depth_t, rgb_t, o.max_dt, &unpaired);
  for (std::size_t i : unpaired) {
    ++s.skipped;
    s.warnings.push_back(InvalidData(fmt::format("no unused colour image within {} s of depth time {}",
                                                 o.max_dt, depth[i].first),
                                     internal::Loc("depth.txt")));
  }
  std::optional<RecordingWriter> writer;
  const double t0 = depth[pairs.empty() ? 0 : pairs.front().first].first;
  for (std::size_t n = 0; n < pairs.size(); ++n) {
    const auto [di, ci] = pairs[n];
    if (!ReportProgress(o.progress, static_cast<std::int64_t>(n), static_cast<std::int64_t>(pairs.size()), "import"))
      return Cancelled("import interrupted");
    CURIO_ASSIGN_OR_RETURN(perception3d::DepthImage d,
                           perception3d::ReadDepthImage((in / depth[di].second).string(), 1.0 / 5000.0));
    CURIO_ASSIGN_OR_RETURN(perception3d::ColorImage c,
                           perception3d::ReadColorImage((in / rgb[ci].second).string()));
    if (!writer) {
      SensorInfo sensor;
      sensor.name = "tum-rgbd";
      sensor.depth_scale = 1.0 / 5000.0;
      perception3d::CameraIntrinsics cam;  // TUM's recommended ROS default
      cam.fx = cam.fy = 525.0, cam.cx = 319.5, cam.cy = 239.5;
      if (ko) cam = ko->intrinsics;
      sensor.intrinsics = FromCamera(cam, d.width, d.height);
      CURIO_ASSIGN_OR_RETURN(RecordingWriter w,
                             RecordingWriter::Create(out, sensor, {o.overwrite}));
      writer.emplace(std::move(w));
    }
    CURIO_RETURN_IF_ERROR(writer->AddFrame(depth[di].first - t0, c, d)
                              .WithContext(fmt::format("{}", depth[di].second)));
    if (Enough(o, *writer)) break;
  }
  if (!writer) return InvalidData(fmt::format("{}: no depth image has a colour partner", in.string()));
  CURIO_RETURN_IF_ERROR(AddTranscript(o, *writer, &s));
  writer->SetSource({{"importer", "tum"}, {"input", in.filename().string()}, {"time_offset", t0}});
  s.frames = writer->frame_count();
  CURIO_RETURN_IF_ERROR(writer->Finish());
  return s;
}

/// The grabber time stamp in a file name "frame_<ts>..." ("" when there is none).
std::string StampOf(const std::string& name) {
  if (!text::StartsWith(name, "frame_")) return "";
  const std::string rest = name.substr(6);
  const std::size_t end = rest.find_first_not_of("0123456789T.");
  std::string stamp = rest.substr(0, end);
  if (!stamp.empty() && stamp.back() == '.') stamp.pop_back();
  return ParseGrabberTimestamp(stamp).ok() ? stamp : "";
}

/// Least-squares fit of u = fx * x/z + cx (and v likewise) over the valid points.
perception3d::CameraIntrinsics FitIntrinsics(const perception3d::OrganizedCloud& c) {
  double sx = 0, su = 0, sxx = 0, sxu = 0, sy = 0, sv = 0, syy = 0, syv = 0;
  double n = 0;
  for (int v = 0; v < c.height; v += 2)
    for (int u = 0; u < c.width; u += 2) {
      const auto& p = c.points[c.Index(u, v)];
      if (!p.allFinite() || p.z() <= 0.0f) continue;
      const double a = p.x() / p.z(), b = p.y() / p.z();
      sx += a, su += u, sxx += a * a, sxu += a * u;
      sy += b, sv += v, syy += b * b, syv += b * v;
      n += 1;
    }
  perception3d::CameraIntrinsics k;
  k.width = c.width, k.height = c.height;
  if (n < 10) return k;
  const double dx = n * sxx - sx * sx, dy = n * syy - sy * sy;
  if (std::abs(dx) > 1e-12 && std::abs(dy) > 1e-12) {
    k.fx = (n * sxu - sx * su) / dx;
    k.cx = (su - k.fx * sx) / n;
    k.fy = (n * syv - sy * sv) / dy;
    k.cy = (sv - k.fy * sy) / n;
    // Round to 1e-3 pixel: the fit is exact up to float noise for grabber clouds.
    k.fx = std::round(k.fx * 1e3) / 1e3, k.fy = std::round(k.fy * 1e3) / 1e3;
    k.cx = std::round(k.cx * 1e3) / 1e3, k.cy = std::round(k.cy * 1e3) / 1e3;
  }
  return k;
}

Result<ImportSummary> ImportPcd(const fs::path& in, const std::string& out, const ImportOptions& o) {
  ImportSummary s;
  s.layout = "pcd";
  std::vector<fs::path> files;
  if (fs::is_regular_file(in))
    files.push_back(in);
  else
    files = ListFiles(in, ".pcd");
  if (files.empty()) return NotFound(fmt::format("{}: no .pcd files", in.string()));
  CURIO_ASSIGN_OR_RETURN(auto ko, OverrideIntrinsics(o));
  std::optional<RecordingWriter> writer;
  int writer_width_ = 0, writer_height_ = 0;
  double t0 = 0.0, last = -1.0;
  for (std::size_t n = 0; n < files.size(); ++n) {
    if (!ReportProgress(o.progress, static_cast<std::int64_t>(n), static_cast<std::int64_t>(files.size()), "import"))
      return Cancelled("import interrupted");
    const std::string name = files[n].filename().string();
    auto cloud = perception3d::ReadPcd(files[n].string());
    Status bad;
    if (!cloud) bad = cloud.error();
    else bad = perception3d::RequireOrganized(*cloud, name);
    if (bad.ok() && writer && (cloud->width != writer_width_ || cloud->height != writer_height_))
      bad = InvalidData(fmt::format("{}: {}x{} differs from the first frame's {}x{}", name,
                                    cloud->width, cloud->height, writer_width_, writer_height_));
    if (!bad.ok()) {
      ++s.skipped;
      s.warnings.push_back(bad.WithLocation(internal::Loc(name)));
      continue;
    }
    const std::string stamp = StampOf(name);
    double t = static_cast<double>(writer ? writer->frame_count() : 0) / 30.0;
    if (!stamp.empty()) {
      const double abs_t = *ParseGrabberTimestamp(stamp);
      if (!writer) t0 = abs_t;
      t = abs_t - t0;
    }
    if (writer && t <= last) {
      ++s.skipped;
      s.warnings.push_back(InvalidData(
          fmt::format("time stamp {} s is not after the previous frame's {} s", t, last),
          internal::Loc(name)));
      continue;
    }
    if (!writer) {
      SensorInfo sensor;
      sensor.name = "pcd-sequence";
      sensor.depth_scale = 0.001;
      const perception3d::CameraIntrinsics cam = ko ? ko->intrinsics : FitIntrinsics(*cloud);
      sensor.intrinsics = FromCamera(cam, cloud->width, cloud->height);
      CURIO_ASSIGN_OR_RETURN(RecordingWriter w, RecordingWriter::Create(out, sensor, {o.overwrite}));
      writer.emplace(std::move(w));
      writer_width_ = cloud->width;
      writer_height_ = cloud->height;
    }
    CURIO_RETURN_IF_ERROR(writer->AddCloudFrame(t, *cloud));
    last = t;
    if (Enough(o, *writer)) break;
  }
  if (!writer) return InvalidData(fmt::format("{}: no usable organized .pcd file", in.string()));
  CURIO_RETURN_IF_ERROR(AddTranscript(o, *writer, &s));
  writer->SetSource({{"importer", "pcd"}, {"time_offset", t0}});
  s.frames = writer->frame_count();
  CURIO_RETURN_IF_ERROR(writer->Finish());
  return s;
}

Result<ImportSummary> ImportGrabber(const fs::path& in, const std::string& out,
                                    const ImportOptions& o) {
  ImportSummary s;
  s.layout = "grabber";
  struct Parts {
    fs::path rgb, depth, xml;
  };
  std::map<std::string, Parts> frames;  // by time stamp (sorts chronologically)
  std::error_code ec;
  std::vector<fs::path> entries;
  for (const auto& e : fs::recursive_directory_iterator(in, ec))
    if (e.is_regular_file()) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    const std::string name = p.filename().string();
    const std::string stamp = StampOf(name);
    if (stamp.empty()) continue;
    if (EndsWith(name, "_rgb.tiff") || EndsWith(name, "_rgb.tif")) frames[stamp].rgb = p;
    else if (EndsWith(name, "_depth.tiff") || EndsWith(name, "_depth.tif")) frames[stamp].depth = p;
    else if (EndsWith(name, ".xml")) frames[stamp].xml = p;
  }
  CURIO_ASSIGN_OR_RETURN(auto ko, OverrideIntrinsics(o));
  std::optional<RecordingWriter> writer;
  double t0 = 0.0;
  std::size_t n = 0;
  for (const auto& [stamp, parts] : frames) {
    if (!ReportProgress(o.progress, static_cast<std::int64_t>(n++), static_cast<std::int64_t>(frames.size()), "import"))
      return Cancelled("import interrupted");
    if (parts.depth.empty()) {
      if (!parts.rgb.empty()) {
        ++s.skipped;
        s.warnings.push_back(InvalidData("colour image without a depth image",
                                         internal::Loc(parts.rgb.filename().string())));
      }
      continue;
    }
    const std::string dname = parts.depth.filename().string();
    if (parts.rgb.empty() || (parts.xml.empty() && !ko)) {
      ++s.skipped;
      s.warnings.push_back(InvalidData(parts.rgb.empty() ? "depth image without a colour image"
                                                         : "no intrinsics XML for this frame",
                                       internal::Loc(dname)));
      continue;
    }
    perception3d::IntrinsicsFile kf;
    if (ko) {
      kf = *ko;
    } else {
      CURIO_ASSIGN_OR_RETURN(kf, perception3d::ReadIntrinsics(parts.xml.string()));
    }
    const double scale = kf.depth_metres_per_unit.value_or(0.001);
    CURIO_ASSIGN_OR_RETURN(perception3d::DepthImage d,
                           perception3d::ReadDepthImage(parts.depth.string(), scale));
    CURIO_ASSIGN_OR_RETURN(perception3d::ColorImage c,
                           perception3d::ReadColorImage(parts.rgb.string()));
    const double abs_t = *ParseGrabberTimestamp(stamp);
    if (!writer) {
      SensorInfo sensor;
      sensor.name = "pcl-image-grabber";
      sensor.depth_scale = scale;
      sensor.intrinsics = FromCamera(kf.intrinsics, d.width, d.height);
      CURIO_ASSIGN_OR_RETURN(RecordingWriter w, RecordingWriter::Create(out, sensor, {o.overwrite}));
      writer.emplace(std::move(w));
      t0 = abs_t;
    }
    CURIO_RETURN_IF_ERROR(writer->AddFrame(abs_t - t0, c, d).WithContext(dname));
    if (Enough(o, *writer)) break;
  }
  if (!writer)
    return NotFound(fmt::format("{}: no frame_<time>_depth.tiff with its _rgb.tiff", in.string()));
  CURIO_RETURN_IF_ERROR(AddTranscript(o, *writer, &s));
  writer->SetSource({{"importer", "grabber"}, {"time_offset", t0}});
  s.frames = writer->frame_count();
  CURIO_RETURN_IF_ERROR(writer->Finish());
  return s;
}

}  // namespace

Result<ImportLayout> DetectLayout(const std::string& input) {
  const fs::path in(input);
  if (fs::is_regular_file(in) && EndsWith(input, ".pcd")) return ImportLayout::kPcdSequence;
  if (fs::is_regular_file(in) && EndsWith(input, ".bag")) return ImportLayout::kRosbag;
  if (fs::is_regular_file(in))
    return InvalidArgument(fmt::format(
        "{}: cannot tell the layout of a single file (expected *.bag or *.pcd); use --layout", input));
  if (!fs::is_directory(in)) return NotFound(fmt::format("{}: no such file or folder", input));
  if (fs::exists(in / "rgb.txt") && fs::exists(in / "depth.txt")) return ImportLayout::kTum;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(in, ec))
    if (EndsWith(e.path().filename().string(), "_depth.tiff")) return ImportLayout::kImageGrabber;
  if (!ListFiles(in, ".pcd").empty()) return ImportLayout::kPcdSequence;
  return InvalidArgument(fmt::format(
      "{}: cannot tell the layout (no rgb.txt + depth.txt, no *_depth.tiff, no *.pcd); use --layout",
      input));
}

Result<ImportSummary> Import(const std::string& input, const std::string& out_dir,
                             const ImportOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  ImportLayout layout = options.layout;
  if (layout == ImportLayout::kAuto) {
    CURIO_ASSIGN_OR_RETURN(layout, DetectLayout(input));
  }
  if (!fs::exists(input)) return NotFound(fmt::format("{}: no such file or folder", input));
  switch (layout) {
    case ImportLayout::kTum: return ImportTum(input, out_dir, options);
    case ImportLayout::kPcdSequence: return ImportPcd(input, out_dir, options);
    case ImportLayout::kImageGrabber: return ImportGrabber(input, out_dir, options);
    case ImportLayout::kRosbag: return internal::ImportRosbag(input, out_dir, options);
    case ImportLayout::kAuto: break;
  }
  return Internal("unreachable import layout");
}

}  // namespace curio::session
