// SPDX-License-Identifier: MIT
// The simulated world with view-based type models (type_world.h).
#include "curio/session/type_world.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace curio::session {
namespace {

namespace p3 = perception3d;

double Wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

Eigen::Matrix3d Yaw(double rad) { return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

agent::Point3 ToPoint(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d Centre(const PlacedObject& o) {
  return {o.xy.x(), o.xy.y(), Catalogue().at(o.model).size.z() / 2};
}

}  // namespace

Status TypeWorldOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(model.Validate());
  CURIO_RETURN_IF_ERROR(completeness.Validate());
  if (turn_steps < 2)
    return InvalidArgument(fmt::format("TypeWorldOptions::turn_steps = {}; must be >= 2", turn_steps));
  if (max_gaps < 0)
    return InvalidArgument(fmt::format("TypeWorldOptions::max_gaps = {}; must be >= 0", max_gaps));
  return Status::Ok();
}

TypeModelWorld::TypeModelWorld(SimWorld& inner, TypeWorldOptions options, std::uint64_t seed)
    : inner_(inner), options_(std::move(options)), seed_(seed) {
  renderer_.set_textured(true);
}

const PlacedObject* TypeModelWorld::Placed(const std::string& id) const {
  for (const PlacedObject& o : inner_.scene().objects)
    if (o.id == id) return &o;
  return nullptr;
}

const p3::ObjectModel* TypeModelWorld::model(const std::string& object) const {
  auto it = models_.find(object);
  return it == models_.end() ? nullptr : &it->second.model;
}

Eigen::Matrix3d TypeModelWorld::BaseRModel(const Entry& e, const PlacedObject& o) const {
  return Yaw(o.yaw - e.yaw0) * e.base_R_model0;
}

Status TypeModelWorld::LearnView(const std::string& object, const std::string& type) {
  const PlacedObject* placed = Placed(object);
  if (placed == nullptr) return FailedPrecondition(fmt::format("no object \"{}\" on the table", object));
  const auto& objects = inner_.scene().objects;
  const auto k = static_cast<std::size_t>(placed - objects.data());
  // The robot foveates the object for the view (as attend does).
  Camera camera = inner_.camera();
  camera.view = camera.LookAt(Centre(*placed));
  Rng rng(seed_, 0x7E57ULL + frames_++);
  const RenderedFrame f = renderer_.Render(inner_.scene(), camera, rng);
  CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud,
                         p3::BackProject(f.depth, camera.intrinsics, &f.color, "type-model view"));
  std::vector<std::uint8_t> mask(f.labels.size());
  for (std::size_t i = 0; i < f.labels.size(); ++i) mask[i] = f.labels[i] == k + 1 ? 1 : 0;
  auto it = models_.find(object);
  const bool fresh = it == models_.end() || it->second.model.label != type;
  Entry e;
  if (fresh) {
    e.model.label = type;
    Eigen::Vector3d right, down, forward;
    camera.Axes(&right, &down, &forward);
    // The first view defines the model frame with the camera's axes (object_model.h AddView).
    e.base_R_model0.col(0) = right;
    e.base_R_model0.col(1) = down;
    e.base_R_model0.col(2) = forward;
    e.yaw0 = placed->yaw;
  } else {
    e = it->second;
  }
  auto added = p3::AddView(options_.model, p3::ObjectObservation{&cloud, mask, camera.intrinsics},
                           e.model);
  if (!added.ok()) return added.error();
  if (!added->registered) {
    // The model keeps the view for later (AddView); the action still failed to add knowledge.
    const std::string why = added->why_unregistered;
    models_[object] = std::move(e);
    return FailedPrecondition(why);
  }
  if (fresh) e.base_R_model0 = e.base_R_model0 * e.model.views.front().model_T_camera.linear().transpose();
  e.cached.reset();
  e.cached_views = -1;
  models_[object] = std::move(e);
  return Status::Ok();
}

Result<agent::ActionResult> TypeModelWorld::Execute(const agent::RobotAction& a) {
  using K = agent::ActionKind;
  if (a.kind == K::kAskToShow) {
    // The tutor turns the object so that the asked side faces the robot.
    const PlacedObject* placed = Placed(a.object);
    auto it = models_.find(a.object);
    double turn = 0.0;
    bool can = placed != nullptr && it != models_.end();
    if (can) {
      const Eigen::Vector3d side =
          BaseRModel(it->second, *placed) * Eigen::Vector3d(a.side.x, a.side.y, a.side.z);
      const Eigen::Vector3d to_camera = inner_.camera().position - Centre(*placed);
      can = side.head<2>().norm() > 1e-6;  // a side straight above / below cannot be turned to
      turn = Wrap(std::atan2(to_camera.y(), to_camera.x()) - std::atan2(side.y(), side.x()));
    }
    CURIO_ASSIGN_OR_RETURN(agent::ActionResult r, inner_.Execute(a));
    if (!can) {
      r.outcome = agent::ActionOutcome::kFailed;
      r.message = placed == nullptr ? fmt::format("no object \"{}\" on the table", a.object)
                                    : fmt::format("no side of \"{}\" to turn to", a.object);
    } else {
      inner_.TurnObject(a.object, turn);
    }
    return r;
  }
  CURIO_ASSIGN_OR_RETURN(agent::ActionResult r, inner_.Execute(a));
  const bool learns_view = (a.kind == K::kUpdate && a.concept_name == "type") || a.kind == K::kLearnView;
  if (!learns_view || r.outcome != agent::ActionOutcome::kSucceeded) return r;
  if (a.kind == K::kUpdate) {
    // The first view only: the kde type model learns the features, the view-based model starts.
    auto it = models_.find(a.object);
    if (it != models_.end() && it->second.model.label == a.value) return r;
  }
  Status learned = LearnView(a.object, a.value);
  if (!learned.ok()) {
    problems_.push_back(fmt::format("{} ({}) at {:.3f} s: {}", a.object, a.value, inner_.Now(),
                                    learned.message()));
    // A refused view is the action's failure (learnView), not the world's; an update still
    // taught the concept models.
    if (a.kind == K::kLearnView) {
      r.outcome = agent::ActionOutcome::kFailed;
      r.message = learned.message();
    }
  }
  return r;
}

Result<std::optional<agent::TypeModelReport>> TypeModelWorld::Report(const std::string& object,
                                                                     const std::string& type) {
  auto it = models_.find(object);
  const PlacedObject* placed = Placed(object);
  if (it == models_.end() || it->second.model.label != type || placed == nullptr)
    return std::optional<agent::TypeModelReport>{};
  Entry& e = it->second;
  const int views = static_cast<int>(e.model.views.size());
  if (e.cached && e.cached_views == views && e.cached_yaw == placed->yaw) return e.cached;
  CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport c,
                         p3::AssessCompleteness(options_.completeness, e.model));
  agent::TypeModelReport r;
  r.type = type;
  r.views = views;
  r.completeness = c.completeness;
  r.covered_fraction = c.covered_fraction;
  for (std::size_t g = 0; g < c.gaps.size() && g < static_cast<std::size_t>(options_.max_gaps); ++g)
    r.gaps.push_back({ToPoint(c.gaps[g].direction), c.gaps[g].detection, c.gaps[g].gain});
  // The views the tutor can show: the camera's direction in the model frame after a turn Δ of
  // the object, θ(Δ) = base_R_model(now)ᵀ R_z(−Δ) (camera − centre).
  const Eigen::Matrix3d base_R_model = BaseRModel(e, *placed);
  const Eigen::Vector3d to_camera = (inner_.camera().position - Centre(*placed)).normalized();
  r.best_expected_gain = -1.0;
  for (int k = 1; k < options_.turn_steps; ++k) {
    const double turn = Wrap(2.0 * std::numbers::pi * k / options_.turn_steps);
    const Eigen::Vector3d theta = base_R_model.transpose() * Yaw(-turn) * to_camera;
    const double gain =
        p3::CompletenessWithView(options_.completeness, e.model, theta) - c.completeness;
    const double expected = gain * p3::PredictedDetection(e.model, theta);
    if (expected > r.best_expected_gain) {
      r.best_expected_gain = expected;
      r.best_gain = gain;
      r.best_turn_rad = turn;
      r.best_side = ToPoint(theta);
    }
  }
  r.best_expected_gain = std::max(0.0, r.best_expected_gain);
  e.cached = r;
  e.cached_views = views;
  e.cached_yaw = placed->yaw;
  return e.cached;
}

}  // namespace curio::session
