// SPDX-License-Identifier: MIT
#include "curio/session/writer.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "curio/core/file.h"
#include "curio/core/json_text.h"
#include "curio/perception3d/io.h"

namespace curio::session {

namespace fs = std::filesystem;

Result<RecordingWriter> RecordingWriter::Create(const std::string& dir, const SensorInfo& sensor,
                                                const WriterOptions& options) {
  CURIO_RETURN_IF_ERROR(sensor.Validate());
  if (fs::exists(fs::path(dir) / kManifestFile) && !options.overwrite)
    return InvalidArgument(fmt::format(
        "{}: already holds a recording ({}); pass overwrite to replace it", dir, kManifestFile));
  CURIO_RETURN_IF_ERROR(EnsureDirectory((fs::path(dir) / "frames").string()));
  RecordingWriter w;
  w.dir_ = dir;
  w.manifest_.sensor = sensor;
  return w;
}

Status RecordingWriter::CheckTime(double time) const {
  if (!std::isfinite(time) || time < 0.0)
    return InvalidArgument(fmt::format("frame time {} must be finite and >= 0", time));
  if (!manifest_.frames.empty() && !(time > manifest_.frames.back().time))
    return InvalidArgument(fmt::format("frame time {} is not after the previous frame's {}", time,
                                       manifest_.frames.back().time));
  return Status::Ok();
}

Status RecordingWriter::AddFrame(double time, const perception3d::ColorImage& color,
                                 const perception3d::DepthImage& depth,
                                 const std::optional<std::array<double, 16>>& pose) {
  CURIO_RETURN_IF_ERROR(CheckTime(time));
  const Intrinsics& k = manifest_.sensor.intrinsics;
  if (color.width != k.width || color.height != k.height || depth.width != k.width ||
      depth.height != k.height)
    return InvalidArgument(fmt::format(
        "frame {}: colour {}x{} and depth {}x{} must both be {}x{} (the intrinsics)",
        manifest_.frames.size(), color.width, color.height, depth.width, depth.height, k.width,
        k.height));
  if (std::abs(depth.metres_per_unit - manifest_.sensor.depth_scale) >
      1e-12 * manifest_.sensor.depth_scale)
    return InvalidArgument(fmt::format("frame {}: depth scale {} differs from the sensor's {}",
                                       manifest_.frames.size(), depth.metres_per_unit,
                                       manifest_.sensor.depth_scale));
  FrameEntry e;
  e.index = frame_count();
  e.time = time;
  e.depth = fmt::format("frames/{:06d}_depth.png", e.index);
  e.color = fmt::format("frames/{:06d}_color.png", e.index);
  e.pose = pose;
  CURIO_RETURN_IF_ERROR(perception3d::WritePng((fs::path(dir_) / e.depth).string(), depth));
  CURIO_RETURN_IF_ERROR(perception3d::WritePng((fs::path(dir_) / e.color).string(), color));
  manifest_.frames.push_back(std::move(e));
  return Status::Ok();
}

Status RecordingWriter::AddCloudFrame(double time, const perception3d::OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(CheckTime(time));
  const Intrinsics& k = manifest_.sensor.intrinsics;
  if (cloud.width != k.width || cloud.height != k.height)
    return InvalidArgument(fmt::format("frame {}: cloud {}x{} must be {}x{} (the intrinsics)",
                                       manifest_.frames.size(), cloud.width, cloud.height, k.width,
                                       k.height));
  FrameEntry e;
  e.index = frame_count();
  e.time = time;
  e.cloud = fmt::format("frames/{:06d}.pcd", e.index);
  CURIO_RETURN_IF_ERROR(perception3d::WritePcd((fs::path(dir_) / e.cloud).string(), cloud));
  manifest_.frames.push_back(std::move(e));
  return Status::Ok();
}

Status RecordingWriter::Finish() {
  std::string lines;
  for (const auto& u : transcript_) lines += json::Dump(ToJson(u)) + "\n";
  manifest_.transcript = kTranscriptFile;
  CURIO_RETURN_IF_ERROR(WriteFileAtomically((fs::path(dir_) / kTranscriptFile).string(), lines));
  if (has_truth_) {
    manifest_.truth = kTruthFile;
    CURIO_RETURN_IF_ERROR(
        json::WriteAtomically((fs::path(dir_) / kTruthFile).string(), ToJson(truth_), 1));
  }
  return json::WriteAtomically((fs::path(dir_) / kManifestFile).string(), ToJson(manifest_), 2);
}

// ---- loading ------------------------------------------------------------------------------------

namespace {

Result<const FrameEntry*> Entry(const Recording& r, int index) {
  if (index < 0 || index >= static_cast<int>(r.manifest.frames.size()))
    return NotFound(fmt::format("{}: no frame {} (the recording has {})", r.dir, index,
                                r.manifest.frames.size()));
  return &r.manifest.frames[static_cast<std::size_t>(index)];
}

}  // namespace

Result<FrameImages> LoadFrameImages(const Recording& r, int index) {
  CURIO_ASSIGN_OR_RETURN(const FrameEntry* e, Entry(r, index));
  const fs::path root(r.dir);
  FrameImages out;
  if (e->cloud.empty()) {
    CURIO_ASSIGN_OR_RETURN(out.depth, perception3d::ReadDepthImage((root / e->depth).string(),
                                                                   r.manifest.sensor.depth_scale));
    CURIO_ASSIGN_OR_RETURN(out.color, perception3d::ReadColorImage((root / e->color).string()));
    return out;
  }
  CURIO_ASSIGN_OR_RETURN(perception3d::OrganizedCloud cloud,
                         perception3d::ReadPcd((root / e->cloud).string()));
  const double scale = r.manifest.sensor.depth_scale;
  out.depth = perception3d::DepthImage(cloud.width, cloud.height, scale);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.IsValid(i)) continue;
    const double units = std::round(static_cast<double>(cloud.points[i].z()) / scale);
    if (units >= 1.0 && units <= 65535.0) out.depth.raw[i] = static_cast<std::uint16_t>(units);
  }
  out.color = cloud.has_color() ? cloud.ToColorImage()
                                : perception3d::ColorImage(cloud.width, cloud.height);
  return out;
}

Result<perception3d::OrganizedCloud> LoadFrameCloud(const Recording& r, int index) {
  CURIO_ASSIGN_OR_RETURN(const FrameEntry* e, Entry(r, index));
  if (!e->cloud.empty()) return perception3d::ReadPcd((fs::path(r.dir) / e->cloud).string());
  CURIO_ASSIGN_OR_RETURN(FrameImages images, LoadFrameImages(r, index));
  return perception3d::BackProject(images.depth, r.manifest.sensor.intrinsics,
                                   &images.color, e->depth);
}

agent::RgbdFrame ToAgentFrame(const FrameImages& images, const Intrinsics& k, std::int64_t index,
                              agent::ViewDirection view) {
  agent::RgbdFrame f;
  f.index = index;
  f.width = images.depth.width;
  f.height = images.depth.height;
  f.rgb.resize(images.color.pixels.size() * 3);
  for (std::size_t i = 0; i < images.color.pixels.size(); ++i) {
    f.rgb[3 * i] = images.color.pixels[i].r;
    f.rgb[3 * i + 1] = images.color.pixels[i].g;
    f.rgb[3 * i + 2] = images.color.pixels[i].b;
  }
  f.depth.resize(images.depth.raw.size());
  for (std::size_t i = 0; i < images.depth.raw.size(); ++i)
    f.depth[i] = static_cast<float>(images.depth.raw[i] * images.depth.metres_per_unit);
  f.fx = k.fx, f.fy = k.fy, f.cx = k.cx, f.cy = k.cy;
  f.view = view;
  return f;
}

}  // namespace curio::session
