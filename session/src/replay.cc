// SPDX-License-Identifier: MIT
// The recording replayer (replay.h): recorded frames and tutor lines in time order, perception on
// every frame, robot actions logged.
#include "curio/session/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "curio/core/file.h"
#include "curio/core/timer.h"
#include "curio/perception3d/features.h"
#include "curio/session/tutor.h"
#include "curio/session/writer.h"

namespace curio::session {
namespace {

constexpr double kPi = 3.14159265358979323846;

json::OrderedJson Vec(const std::vector<double>& v) {
  json::OrderedJson a = json::OrderedJson::array();
  for (double x : v) a.push_back(x);
  return a;
}

Result<std::vector<double>> NumberArray(const json::Json& j, const Location& where) {
  if (!j.is_array())
    return InvalidData(fmt::format("expected array of numbers, got {}", json::TypeName(j)), where);
  std::vector<double> v;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) {
      Location at = where;
      at.field = fmt::format("{}[{}]", where.field, i);
      return InvalidData(fmt::format("expected number, got {}", json::TypeName(j[i])), at);
    }
    v.push_back(j[i].get<double>());
  }
  return v;
}

Location At(const Location& where, std::string_view key) {
  Location l = where;
  l.field = json::Field(where.field, key);
  return l;
}

}  // namespace

perception3d::TrackOptions ReplayOptions::TrackingFor(const Recording& r, const ReplayOptions& o) {
  perception3d::TrackOptions t = o.tracking;
  if (o.stable_after > 0) {
    t.stable_after = o.stable_after;
    return t;
  }
  // A recorder that writes frames only when the scene or the view changed (curio simulate without
  // --every-tick) writes settled views, so one sighting makes a proto-object; at video rates the
  // tracker's k matches filter out transient SOIs (a hand, an object being put down).
  const auto& f = r.manifest.frames;
  const double span = f.size() > 1 ? f.back().time - f.front().time : 0.0;
  const double rate = span > 0 ? static_cast<double>(f.size() - 1) / span : 0.0;
  t.stable_after = rate >= 5.0 ? o.tracking.stable_after : 1;
  return t;
}

// ---- options and summary ------------------------------------------------------------------------

perception3d::AttentionOptions ReplayOptions::DefaultAttention() {
  perception3d::AttentionOptions a;
  // No colour splitting: the catalogue's printed labels would split one object into body and
  // label; the simulated places keep objects apart. No GrabCut: the median colour of the raw SOI
  // is robust, and frames must keep up with the recording rate.
  a.refine_masks = false;
  a.split_sois = false;
  return a;
}

Status ReplayOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(attention.Validate());
  CURIO_RETURN_IF_ERROR(tracking.Validate());
  if (!(tick > 0.0) || !std::isfinite(tick))
    return InvalidArgument(fmt::format("ReplayOptions::tick = {}; must be > 0", tick));
  if (!(tail >= 0.0) || !std::isfinite(tail))
    return InvalidArgument(fmt::format("ReplayOptions::tail = {}; must be >= 0", tail));
  if (stable_after < 0)
    return InvalidArgument(fmt::format("ReplayOptions::stable_after = {}; must be >= 0", stable_after));
  if (!(foveal_radius_px > 0.0))
    return InvalidArgument(
        fmt::format("ReplayOptions::foveal_radius_px = {}; must be > 0", foveal_radius_px));
  return Status::Ok();
}

std::string ReplayStats::Summary() const {
  return fmt::format(
      "replay: {} frames perceived ({} from cache, {} missing, {} without a supporting plane), "
      "{} SOIs, {} percepts; {} tutor lines ({} recorded robot lines not replayed, {} malformed "
      "lines skipped); {} robot actions logged; perception {:.1f} ms per frame",
      frames, frames_cached, frames_missing, frames_no_plane, sois, percepts, tutor_lines,
      robot_lines, bad_lines, actions, frames > 0 ? 1000.0 * perception_seconds / static_cast<double>(frames) : 0.0);
}

json::OrderedJson ReplayStats::ToJson() const {
  json::OrderedJson j;
  j["frames"] = frames;
  j["frames_cached"] = frames_cached;
  j["frames_missing"] = frames_missing;
  j["frames_no_plane"] = frames_no_plane;
  j["sois"] = sois;
  j["percepts"] = percepts;
  j["tutor_lines"] = tutor_lines;
  j["robot_lines"] = robot_lines;
  j["bad_lines"] = bad_lines;
  j["actions"] = actions;
  return j;
}

// ---- percept (de)serialisation (the resume cache) ----------------------------------------------

json::OrderedJson ToJson(const agent::Percept& p) {
  json::OrderedJson j;
  j["id"] = p.id;
  j["position"] = Vec({p.position.x, p.position.y, p.position.z});
  j["direction"] = Vec({p.direction.pan, p.direction.tilt});
  j["size"] = p.size;
  j["foveated"] = p.foveated;
  json::OrderedJson f = json::OrderedJson::object();
  for (const auto& [c, v] : p.features) f[c] = Vec(v);
  j["features"] = std::move(f);
  return j;
}

Result<agent::Percept> PerceptFromJson(const json::Json& j, const Location& where) {
  agent::Percept p;
  CURIO_ASSIGN_OR_RETURN(p.id, json::GetString(j, "id", where));
  CURIO_ASSIGN_OR_RETURN(const json::Json* pos, json::Member(j, "position", where));
  CURIO_ASSIGN_OR_RETURN(std::vector<double> xyz, NumberArray(*pos, At(where, "position")));
  if (xyz.size() != 3) return InvalidData("expected 3 numbers", At(where, "position"));
  p.position = {xyz[0], xyz[1], xyz[2]};
  CURIO_ASSIGN_OR_RETURN(const json::Json* dir, json::Member(j, "direction", where));
  CURIO_ASSIGN_OR_RETURN(std::vector<double> pt, NumberArray(*dir, At(where, "direction")));
  if (pt.size() != 2) return InvalidData("expected 2 numbers", At(where, "direction"));
  p.direction = {pt[0], pt[1]};
  CURIO_ASSIGN_OR_RETURN(p.size, json::GetNumber(j, "size", where));
  CURIO_ASSIGN_OR_RETURN(p.foveated, json::GetBool(j, "foveated", where));
  CURIO_ASSIGN_OR_RETURN(const json::Json* f, json::Member(j, "features", where));
  if (!f->is_object())
    return InvalidData(fmt::format("expected object, got {}", json::TypeName(*f)), At(where, "features"));
  for (auto it = f->begin(); it != f->end(); ++it) {
    CURIO_ASSIGN_OR_RETURN(p.features[it.key()],
                           NumberArray(it.value(), At(At(where, "features"), it.key())));
  }
  return p;
}

json::OrderedJson ToJson(const FramePercepts& f) {
  json::OrderedJson j;
  j["frame"] = f.frame;
  j["plane"] = f.plane;
  j["sois"] = f.sois;
  json::OrderedJson ps = json::OrderedJson::array();
  for (const auto& p : f.percepts) ps.push_back(ToJson(p));
  j["percepts"] = std::move(ps);
  return j;
}

Result<FramePercepts> FramePerceptsFromJson(const json::Json& j, const Location& where) {
  FramePercepts f;
  CURIO_ASSIGN_OR_RETURN(std::int64_t frame, json::GetInteger(j, "frame", where));
  f.frame = static_cast<int>(frame);
  CURIO_ASSIGN_OR_RETURN(f.plane, json::GetBool(j, "plane", where));
  CURIO_ASSIGN_OR_RETURN(std::int64_t sois, json::GetInteger(j, "sois", where));
  f.sois = static_cast<int>(sois);
  CURIO_ASSIGN_OR_RETURN(const json::Json* ps, json::Member(j, "percepts", where));
  if (!ps->is_array())
    return InvalidData(fmt::format("expected array, got {}", json::TypeName(*ps)), At(where, "percepts"));
  for (std::size_t i = 0; i < ps->size(); ++i) {
    Location at = where;
    at.field = fmt::format("percepts[{}]", i);
    CURIO_ASSIGN_OR_RETURN(agent::Percept p, PerceptFromJson((*ps)[i], at));
    f.percepts.push_back(std::move(p));
  }
  return f;
}

Result<std::vector<FramePercepts>> ReadPerceptCache(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  // A run killed while appending leaves a last line without its newline: drop it.
  if (!text.empty() && text.back() != '\n') {
    const std::size_t nl = text.rfind('\n');
    text.resize(nl == std::string::npos ? 0 : nl + 1);
  }
  std::vector<FramePercepts> out;
  CURIO_RETURN_IF_ERROR(json::ForEachLine(text, path, [&](const json::Json& j, int line) -> Status {
    Location where;
    where.file = path;
    where.line = line;
    CURIO_ASSIGN_OR_RETURN(FramePercepts f, FramePerceptsFromJson(j, where));
    out.push_back(std::move(f));
    return Status::Ok();
  }));
  return out;
}

// ---- the world ----------------------------------------------------------------------------------

ReplayWorld::ReplayWorld(Recording recording, ReplayOptions options)
    : recording_(std::move(recording)),
      options_(std::move(options)),
      tracker_(ReplayOptions::TrackingFor(recording_, options_)) {
  for (std::size_t i = 0; i < recording_.transcript.size(); ++i) {
    if (recording_.transcript[i].speaker == "tutor")
      tutor_.push_back(i);
    else
      ++stats_.robot_lines;
  }
  std::stable_sort(tutor_.begin(), tutor_.end(), [&](std::size_t a, std::size_t b) {
    return recording_.transcript[a].time < recording_.transcript[b].time;
  });
  for (const FrameEntry& f : recording_.manifest.frames) last_event_ = std::max(last_event_, f.time);
  if (!tutor_.empty()) last_event_ = std::max(last_event_, recording_.transcript[tutor_.back()].time);
}

Result<ReplayWorld> ReplayWorld::Open(const std::string& dir, ReplayOptions options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  std::vector<Status> skipped;
  CURIO_ASSIGN_OR_RETURN(Recording r, ReadRecording(dir, &skipped));
  ReplayWorld w(std::move(r), std::move(options));
  w.warnings_ = std::move(skipped);  // garbage transcript lines: skipped, reported, counted
  w.stats_.bad_lines = static_cast<std::int64_t>(w.warnings_.size());
  return w;
}

void ReplayWorld::UseCache(std::vector<FramePercepts> cache) {
  cache_.clear();
  for (auto& f : cache) cache_[f.frame] = std::move(f);
}

std::vector<Status> ReplayWorld::TakeWarnings() {
  std::vector<Status> w;
  w.swap(warnings_);
  return w;
}

bool ReplayWorld::Finished() const {
  return next_frame_ >= recording_.manifest.frames.size() && next_line_ >= tutor_.size() &&
         now_ >= last_event_ + options_.tail;
}

Result<FramePercepts> ReplayWorld::Perceive(int frame) {
  FramePercepts out;
  out.frame = frame;
  CURIO_ASSIGN_OR_RETURN(perception3d::OrganizedCloud cloud, LoadFrameCloud(recording_, frame));
  Timer timer;
  auto attended = perception3d::Attend(options_.attention, cloud);
  if (!attended.ok()) {
    // No supporting plane (e.g. the camera looks away from the table): nothing to report. Other
    // errors mean an unusable frame.
    if (attended.status().code() != StatusCode::kFailedPrecondition) return attended.status();
    out.plane = false;
    ++stats_.frames_no_plane;
    stats_.perception_seconds += timer.ElapsedSeconds();
    return out;
  }
  const perception3d::AttentionResult& a = *attended;
  // With the camera's pose the tracker works in the base frame, so objects keep their ids when
  // the pan-tilt camera turns; without it, in the camera frame.
  const FrameEntry& entry = recording_.manifest.frames[static_cast<std::size_t>(frame)];
  Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
  if (entry.pose) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose(r, c) = static_cast<float>((*entry.pose)[static_cast<std::size_t>(4 * r + c)]);
  } else {
    // Camera-centred base frame: x forward = camera z, y left = -camera x, z up = -camera y.
    pose.block<3, 3>(0, 0) << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  }
  const Eigen::Matrix3f rot = pose.block<3, 3>(0, 0);
  const Eigen::Vector3f origin = pose.block<3, 1>(0, 3);
  std::vector<perception3d::Soi> in_base = a.sois;  // the tracker gates on the centroids
  for (auto& soi : in_base) soi.centroid = rot * soi.centroid + origin;
  CURIO_ASSIGN_OR_RETURN(std::vector<int> ids, tracker_.Update(cloud, in_base));
  out.sois = static_cast<int>(a.sois.size());
  const std::vector<int> stable = tracker_.StableIds();
  const perception3d::CameraIntrinsics& k = recording_.manifest.sensor.intrinsics;
  for (std::size_t s = 0; s < a.sois.size(); ++s) {
    if (options_.stable_only && std::find(stable.begin(), stable.end(), ids[s]) == stable.end())
      continue;
    const perception3d::Soi& soi = a.sois[s];
    auto features = perception3d::ComputeFeatures(cloud, soi, *a.planes.support());
    if (!features.ok()) continue;  // too few valid points for features: not an object yet
    agent::Percept p;
    p.id = fmt::format("t{}", ids[s]);
    const Eigen::Vector3f c = rot * soi.centroid + origin;
    p.position = {c.x(), c.y(), c.z()};
    // The pan and tilt that look at it from the camera's position.
    const Eigen::Vector3f v = c - origin;
    p.direction = {std::atan2(v.y(), v.x()), std::atan2(-v.z(), std::hypot(v.x(), v.y()))};
    p.size = 0.5 * static_cast<double>(soi.box.size.norm());
    const double cu = 0.5 * (soi.x0 + soi.x1), cv = 0.5 * (soi.y0 + soi.y1);
    const bool border = soi.x0 <= 0 || soi.y0 <= 0 || soi.x1 >= cloud.width - 1 || soi.y1 >= cloud.height - 1;
    p.foveated = std::hypot(cu - k.cx, cv - k.cy) < options_.foveal_radius_px && !border;
    const perception3d::SoiFeatures& f = *features;
    const std::vector<double> colour = {f.hue_deg / 360.0, f.saturation, f.lightness};
    std::array<double, 3> e{f.extents_m.x(), f.extents_m.y(), f.extents_m.z()};
    std::sort(e.begin(), e.end(), std::greater<>());
    const std::vector<double> shape = {e[0], e[1], e[2], e[1] > 1e-6 ? e[0] / e[1] : 1.0};
    p.features["colour"] = colour;
    p.features["shape"] = shape;
    std::vector<double> type = colour;
    type.insert(type.end(), shape.begin(), shape.end());
    p.features["type"] = std::move(type);
    out.percepts.push_back(std::move(p));
  }
  std::sort(out.percepts.begin(), out.percepts.end(),
            [](const agent::Percept& x, const agent::Percept& y) { return x.id < y.id; });
  stats_.perception_seconds += timer.ElapsedSeconds();
  return out;
}

Result<agent::Observation> ReplayWorld::Observe() {
  if (Finished()) return FailedPrecondition("the recording has been replayed to its end");
  const auto& frames = recording_.manifest.frames;
  // The next recorded event, or a tick when the next one is further away.
  double next = now_ + options_.tick;
  if (next_frame_ < frames.size()) next = std::min(next, frames[next_frame_].time);
  if (next_line_ < tutor_.size()) next = std::min(next, recording_.transcript[tutor_[next_line_]].time);
  now_ = std::max(now_, next);

  agent::Observation obs;
  obs.time = now_;
  // Every frame up to now goes through perception (tracking needs them all); the latest one's
  // percepts are what the robot sees now.
  while (next_frame_ < frames.size() && frames[next_frame_].time <= now_ + 1e-9) {
    const int index = static_cast<int>(next_frame_++);
    Result<FramePercepts> fp = [&]() -> Result<FramePercepts> {
      auto hit = cache_.find(index);
      if (hit != cache_.end()) {
        ++stats_.frames_cached;
        return hit->second;
      }
      return Perceive(index);
    }();
    if (!fp.ok()) {
      obs.frame_missing = true;
      ++stats_.frames_missing;
      warnings_.push_back(fp.status());
      continue;
    }
    ++stats_.frames;
    stats_.sois += fp->sois;
    stats_.percepts += static_cast<std::int64_t>(fp->percepts.size());
    if (fp->plane) {
      current_ = fp->percepts;
      seen_plane_ = true;
    }
    perceived_.push_back(std::move(*fp));
  }
  // The camera does not move in open loop: what the latest frame showed is still in view.
  if (seen_plane_) {
    obs.percepts_given = true;
    obs.percepts = current_;
  }
  while (next_line_ < tutor_.size() && recording_.transcript[tutor_[next_line_]].time <= now_ + 1e-9) {
    const std::size_t i = tutor_[next_line_++];
    const Utterance& u = recording_.transcript[i];
    obs.utterances.push_back({u.time, u.text, static_cast<std::int64_t>(i + 1)});
    ++stats_.tutor_lines;
  }
  return obs;
}

Result<agent::ActionResult> ReplayWorld::Execute(const agent::RobotAction& action) {
  agent::ActionResult r;
  r.outcome = agent::ActionOutcome::kSucceeded;
  r.duration = SimWorld::Duration(action.kind);
  ++stats_.actions;
  now_ += r.duration;
  return r;
}

}  // namespace curio::session
