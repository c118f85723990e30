// SPDX-License-Identifier: MIT
// The closed-loop simulated world (tutor.h): scene + camera + renderer + scripted tutor behind the
// agent's World interface.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "curio/session/tutor.h"
#include "curio/session/writer.h"

namespace curio::session {
namespace {

/// HSL of an sRGB pixel, each in [0, 1].
std::array<double, 3> Hsl(const perception3d::Rgb8& p) {
  const double r = p.r / 255.0, g = p.g / 255.0, b = p.b / 255.0;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const double l = 0.5 * (mx + mn);
  double h = 0.0, s = 0.0;
  const double d = mx - mn;
  if (d > 1e-9) {
    s = l > 0.5 ? d / (2.0 - mx - mn) : d / (mx + mn);
    if (mx == r)
      h = (g - b) / d + (g < b ? 6.0 : 0.0);
    else if (mx == g)
      h = (b - r) / d + 2.0;
    else
      h = (r - g) / d + 4.0;
    h /= 6.0;
  }
  return {h, s, l};
}

double Median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Status SimWorldOptions::Validate() const {
  if (!(tick > 0.0)) return InvalidArgument(fmt::format("SimWorldOptions::tick = {}; must be > 0", tick));
  if (!(max_time > 0.0))
    return InvalidArgument(fmt::format("SimWorldOptions::max_time = {}; must be > 0", max_time));
  if (!std::isfinite(brightness) || std::abs(brightness) > 255.0)
    return InvalidArgument(fmt::format("SimWorldOptions::brightness = {}; must be in [-255, 255]", brightness));
  return Status::Ok();
}

SimWorld::SimWorld(ScenarioDraw draw, TutorOptions tutor, SimWorldOptions options,
                   SensorModel sensor, std::uint64_t seed)
    : tutor_options_(tutor),
      options_(options),
      renderer_([&] {
        sensor.brightness += options.brightness;
        return sensor;
      }()),
      tutor_(std::move(draw), tutor, Rng(seed, 1)),
      noise_rng_(seed, 2) {
  // The robot starts looking at p1, so o1 is in view and o2 (far away) is not (§4.2.3).
  const PlacedObject& o1 = tutor_.draw().objects[0];
  camera_.view = camera_.LookAt({o1.xy.x(), o1.xy.y(), 0.05});
  ApplyTutorEvents();
}

double SimWorld::Duration(agent::ActionKind kind) {
  using K = agent::ActionKind;
  switch (kind) {
    case K::kAttend: return 1.0;
    case K::kLookAround: return 2.0;
    case K::kPoint: return 3.0;
    case K::kRetractArm: return 1.5;
    case K::kUpdate:
    case K::kUnlearn: return 0.5;
    default: return 1.5;  // speech acts
  }
}

void SimWorld::ApplyTutorEvents() {
  for (TutorEvent& e : tutor_.TakeEvents(now_)) {
    if (e.act == "put") {
      const PlacedObject* o = tutor_.draw().Object(e.object);
      if (o != nullptr) {
        scene_.objects.erase(std::remove_if(scene_.objects.begin(), scene_.objects.end(),
                                            [&](const PlacedObject& x) { return x.id == e.object; }),
                             scene_.objects.end());
        scene_.objects.push_back(*o);
        dirty_ = true;
      }
    } else if (e.act == "remove") {
      scene_.objects.erase(std::remove_if(scene_.objects.begin(), scene_.objects.end(),
                                          [&](const PlacedObject& x) { return x.id == e.object; }),
                           scene_.objects.end());
      dirty_ = true;
    } else if (!e.text.empty()) {
      pending_utterances_.push_back({e.time, e.text, e.script_line});
    }
    tutor_log_.push_back(std::move(e));
  }
}

agent::Percept SimWorld::MakePercept(const PlacedObject& o, const RenderedFrame& frame,
                                     std::size_t k) const {
  agent::Percept p;
  p.id = o.id;
  const ObjectModel& m = Catalogue().at(o.model);
  p.position = {o.xy.x(), o.xy.y(), m.size.z() / 2};
  const PanTilt dir = camera_.LookAt({o.xy.x(), o.xy.y(), m.size.z() / 2});
  p.direction = {dir.pan, dir.tilt};
  p.size = 0.5 * m.size.norm();
  // Foveated: the object's box centre is near the image centre.
  const RenderedObject& ro = frame.objects[k];
  const double cu = 0.5 * (ro.box[0] + ro.box[2]), cv = 0.5 * (ro.box[1] + ro.box[3]);
  p.foveated = std::hypot(cu - camera_.intrinsics.cx, cv - camera_.intrinsics.cy) < 100.0 &&
               !ro.touches_border;
  // Colour feature: median H, S, L of the object's pixels in the noisy colour image.
  std::vector<double> hs, ss, ls;
  for (std::size_t i = 0; i < frame.labels.size(); ++i) {
    if (frame.labels[i] != k + 1) continue;
    const auto hsl = Hsl(frame.color.pixels[i]);
    hs.push_back(hsl[0]), ss.push_back(hsl[1]), ls.push_back(hsl[2]);
  }
  const std::vector<double> colour = {Median(hs), Median(ss), Median(ls)};
  // Shape feature: extents sorted (longest, middle, shortest) and the elongation ratio.
  std::array<double, 3> d{m.size.x(), m.size.y(), m.size.z()};
  std::sort(d.begin(), d.end());
  const std::vector<double> shape = {d[2], d[1], d[0], d[2] / d[1]};
  p.features["colour"] = colour;
  p.features["shape"] = shape;
  std::vector<double> type = colour;
  type.insert(type.end(), shape.begin(), shape.end());
  p.features["type"] = type;
  return p;
}

Result<agent::Observation> SimWorld::Observe() {
  if (Finished()) return FailedPrecondition("the simulated session has finished");
  now_ += options_.tick;
  tutor_.Tick(now_);
  ApplyTutorEvents();
  agent::Observation obs;
  obs.time = now_;
  obs.view = {camera_.view.pan, camera_.view.tilt};
  if (dirty_ || !options_.frames_on_change_only || !last_frame_) {
    last_frame_ = renderer_.Render(scene_, camera_, noise_rng_);
    dirty_ = false;
    FrameImages images{last_frame_->color, last_frame_->depth};
    obs.frame = ToAgentFrame(images, camera_.intrinsics, frame_index_++, obs.view);
  }
  if (options_.give_percepts && last_frame_) {
    obs.percepts_given = true;
    for (std::size_t k = 0; k < scene_.objects.size() && k < last_frame_->objects.size(); ++k)
      if (last_frame_->objects[k].visible_pixels > 0)
        obs.percepts.push_back(MakePercept(scene_.objects[k], *last_frame_, k));
  }
  auto split = std::stable_partition(
      pending_utterances_.begin(), pending_utterances_.end(),
      [&](const agent::TutorUtterance& u) { return u.time <= now_ + 1e-9; });
  obs.utterances.assign(pending_utterances_.begin(), split);
  pending_utterances_.erase(pending_utterances_.begin(), split);
  return obs;
}

Result<agent::ActionResult> SimWorld::Execute(const agent::RobotAction& a) {
  using K = agent::ActionKind;
  agent::ActionResult result;
  result.duration = Duration(a.kind);
  if (a.kind == K::kAttend || a.kind == K::kPoint) {
    auto it = std::find_if(scene_.objects.begin(), scene_.objects.end(),
                           [&](const PlacedObject& o) { return o.id == a.object; });
    if (it == scene_.objects.end()) {
      result.outcome = agent::ActionOutcome::kFailed;
      result.message = fmt::format("no object \"{}\" on the table", a.object);
    } else if (a.kind == K::kAttend) {
      const double h = Catalogue().at(it->model).size.z() / 2;
      camera_.view = camera_.LookAt({it->xy.x(), it->xy.y(), h});
      dirty_ = true;
    }
  } else if (a.kind == K::kLookAround) {
    PanTilt next{a.view.pan, a.view.tilt};
    if (next.pan == camera_.view.pan && next.tilt == camera_.view.tilt) {
      // No direction given: sweep the pan over the table (left, centre, right).
      next.pan = camera_.view.pan > 0.3 ? 0.0 : (camera_.view.pan > -0.3 ? -0.6 : 0.6);
    }
    if (next.tilt == 0.0) next.tilt = camera_.view.tilt;
    camera_.view = next;
    dirty_ = true;
  }
  tutor_.OnRobotAction(a, now_);
  now_ += result.duration;
  ApplyTutorEvents();
  return result;
}

bool SimWorld::TurnObject(const std::string& id, double yaw_rad) {
  for (PlacedObject& o : scene_.objects) {
    if (o.id != id) continue;
    o.yaw = std::remainder(o.yaw + yaw_rad, 2.0 * std::numbers::pi);
    dirty_ = true;
    return true;
  }
  return false;
}

bool SimWorld::Finished() const { return tutor_.Finished() || now_ >= options_.max_time; }

}  // namespace curio::session
