// SPDX-License-Identifier: MIT
#include "curio/session/validate.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "curio/core/file.h"
#include "curio/perception3d/io.h"
#include "fields.h"
#include "parse.h"

namespace curio::session {

namespace fs = std::filesystem;
using internal::Element;
using internal::JsonLineIndex;
using internal::Loc;
using internal::Problems;

std::string ValidationReport::Summary() const {
  return fmt::format("recording {}: {} frames ({} image files decoded), {} utterances, truth: {}; "
                     "{} problem{}",
                     dir, frames, images_checked, utterances, has_truth ? "yes" : "no",
                     problems.size(), problems.size() == 1 ? "" : "s");
}

namespace {

Location FieldAt(const std::string& file, const std::string& field, const JsonLineIndex& index) {
  Location l = Loc(file, index.LineOf(field));
  l.field = field;
  return l;
}

/// A path named by the manifest must stay inside the recording.
bool SafeRelative(const std::string& p) {
  if (p.empty()) return false;
  const fs::path path(p);
  if (path.is_absolute()) return false;
  return std::none_of(path.begin(), path.end(), [](const fs::path& part) { return part == ".."; });
}

void CheckImage(const fs::path& root, const std::string& rel, bool depth, const Manifest& m,
                const Location& where, const ValidateOptions& options, ValidationReport* report) {
  if (!SafeRelative(rel)) {
    report->problems.push_back(
        InvalidData(fmt::format("path \"{}\" must be relative and inside the recording", rel), where));
    return;
  }
  const fs::path full = root / rel;
  if (!fs::is_regular_file(full)) {
    report->problems.push_back(NotFound(fmt::format("missing frame file {}", rel), where));
    return;
  }
  if (!options.check_images) return;
  ++report->images_checked;
  int w = 0, h = 0;
  Status st;
  if (depth) {
    auto img = perception3d::ReadDepthImage(full.string(), m.sensor.depth_scale);
    if (img) w = img->width, h = img->height;
    else st = img.error();
  } else {
    auto img = perception3d::ReadColorImage(full.string());
    if (img) w = img->width, h = img->height;
    else st = img.error();
  }
  if (!st.ok()) {
    report->problems.push_back(Status(st.code(), st.message(), Loc(rel)));
    return;
  }
  const Intrinsics& k = m.sensor.intrinsics;
  if (w != k.width || h != k.height)
    report->problems.push_back(InvalidData(
        fmt::format("{} image is {}x{}, the intrinsics say {}x{}", depth ? "depth" : "colour", w,
                    h, k.width, k.height),
        Loc(rel)));
}

void CheckCloud(const fs::path& root, const std::string& rel, const Manifest& m,
                const Location& where, const ValidateOptions& options, ValidationReport* report) {
  if (!SafeRelative(rel)) {
    report->problems.push_back(
        InvalidData(fmt::format("path \"{}\" must be relative and inside the recording", rel), where));
    return;
  }
  if (!fs::is_regular_file(root / rel)) {
    report->problems.push_back(NotFound(fmt::format("missing frame file {}", rel), where));
    return;
  }
  if (!options.check_images) return;
  ++report->images_checked;
  auto cloud = perception3d::ReadPcd((root / rel).string());
  if (!cloud) {
    report->problems.push_back(Status(cloud.error().code(), cloud.error().message(), Loc(rel)));
    return;
  }
  const Intrinsics& k = m.sensor.intrinsics;
  if (cloud->width != k.width || cloud->height != k.height)
    report->problems.push_back(InvalidData(
        fmt::format("cloud is {}x{}, the intrinsics say {}x{} (clouds must be organized)",
                    cloud->width, cloud->height, k.width, k.height),
        Loc(rel)));
}

}  // namespace

ValidationReport Validate(const std::string& dir, const ValidateOptions& options) {
  ValidationReport report;
  report.dir = dir;
  const fs::path root(dir);
  if (!fs::is_directory(root)) {
    report.problems.push_back(NotFound(fmt::format("{}: no such recording folder", dir)));
    return report;
  }
  // Manifest.
  std::string text;
  Problems p;
  const json::Json doc =
      internal::ReadJsonInto((root / kManifestFile).string(), kManifestFile, &p, &text);
  if (!p.empty()) {
    report.problems = std::move(p);
    return report;
  }
  const JsonLineIndex mindex(text);
  Manifest m = internal::ParseManifestInto(doc, kManifestFile, &p);
  for (auto& s : p) report.problems.push_back(mindex.Locate(s));
  report.frames = static_cast<int>(m.frames.size());

  // Frames.
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const FrameEntry& f = m.frames[i];
    const std::string base = Element("frames", i);
    if (!f.depth.empty() && !f.color.empty()) {
      CheckImage(root, f.depth, true, m, FieldAt(kManifestFile, base + ".depth", mindex), options,
                 &report);
      CheckImage(root, f.color, false, m, FieldAt(kManifestFile, base + ".color", mindex), options,
                 &report);
    } else if (!f.cloud.empty()) {
      CheckCloud(root, f.cloud, m, FieldAt(kManifestFile, base + ".cloud", mindex), options,
                 &report);
    }
  }

  // Transcript.
  int transcript_lines = 0;
  if (!SafeRelative(m.transcript)) {
    report.problems.push_back(InvalidData(
        fmt::format("path \"{}\" must be relative and inside the recording", m.transcript),
        FieldAt(kManifestFile, "transcript", mindex)));
  } else {
    auto t = curio::ReadFile((root / m.transcript).string());
    if (!t) {
      report.problems.push_back(Status(t.error().code(), t.error().message(), Loc(m.transcript)));
    } else {
      Problems tp;
      report.utterances = static_cast<int>(
          internal::ParseTranscriptInto(*t, m.transcript, &tp).size());
      transcript_lines = static_cast<int>(std::count(t->begin(), t->end(), '\n'));
      if (!t->empty() && t->back() != '\n') ++transcript_lines;
      for (auto& s : tp) report.problems.push_back(std::move(s));
    }
  }

  // Truth.
  if (m.truth.empty()) return report;
  report.has_truth = true;
  if (!SafeRelative(m.truth)) {
    report.problems.push_back(
        InvalidData(fmt::format("path \"{}\" must be relative and inside the recording", m.truth),
                    FieldAt(kManifestFile, "truth", mindex)));
    return report;
  }
  std::string ttext;
  Problems tp;
  const json::Json tdoc = internal::ReadJsonInto((root / m.truth).string(), m.truth, &tp, &ttext);
  if (!tp.empty()) {
    for (auto& s : tp) report.problems.push_back(std::move(s));
    return report;
  }
  const JsonLineIndex tindex(ttext);
  const Truth truth = internal::ParseTruthInto(tdoc, m.truth, &tp);
  const Intrinsics& k = m.sensor.intrinsics;
  const std::size_t pixels = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    const FrameTruth& ft = truth.frames[i];
    const std::string base = Element("frames", i);
    if (ft.frame < 0 || ft.frame >= report.frames)
      tp.push_back(InvalidData(fmt::format("frame {} is not in the manifest ({} frames)", ft.frame,
                                           report.frames),
                               FieldAt(m.truth, base + ".frame", tindex)));
    for (std::size_t j = 0; j < ft.objects.size(); ++j) {
      const ObjectInFrame& o = ft.objects[j];
      const std::string ob = Element(base + ".objects", j);
      if (o.box[0] < 0 || o.box[1] < 0 || o.box[2] > k.width || o.box[3] > k.height)
        tp.push_back(InvalidData(fmt::format("box [{}, {}, {}, {}] leaves the {}x{} image",
                                             o.box[0], o.box[1], o.box[2], o.box[3], k.width,
                                             k.height),
                                 FieldAt(m.truth, ob + ".box", tindex)));
      if (!o.mask_rle.empty()) {
        auto mask = DecodeMaskRle(o.mask_rle, pixels);
        if (!mask)
          tp.push_back(InvalidData(mask.error().message(),
                                   FieldAt(m.truth, ob + ".mask_rle", tindex)));
      }
    }
  }
  for (std::size_t i = 0; i < truth.utterances.size(); ++i) {
    const UtteranceTruth& u = truth.utterances[i];
    if (u.line > transcript_lines)
      tp.push_back(InvalidData(fmt::format("line {} is past the end of {} ({} lines)", u.line,
                                           m.transcript, transcript_lines),
                               FieldAt(m.truth, Element("utterances", i) + ".line", tindex)));
  }
  for (auto& s : tp) report.problems.push_back(tindex.Locate(s));
  return report;
}

}  // namespace curio::session
