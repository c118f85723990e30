// SPDX-License-Identifier: MIT
#pragma once

// The simulated world with the robot's view-based type models (issue 11; seed 002 §2.4): a
// SimWorld whose perception also learns one perception3d::ObjectModel per object from textured
// renders of the object as it lies, and reports its completeness, gaps and best next view through
// agent::TypeModels. The agent asks to be shown a gap (askToShow); the simulated tutor turns the
// object in its place so that the asked side faces the robot; learnView adds the new view.
//
//   update(o, type, v)   (after the inner world's action) the first view of o as it lies now
//                        starts the model of type v (a new label starts it again);
//   askToShow(o, side)   the tutor turns o about the vertical until `side` (model frame) faces
//                        the camera; failed when o is not on the table or has no model;
//   learnView(o, v)      the current view of o is registered (RANSAC) and bundle-adjusted into
//                        the model; failed, with the reason, when it cannot be registered.
// Everything else goes to the inner world unchanged, so with no such actions the run is the
// inner world's run.
//
// The models see the package print (Renderer::set_textured), as the catalogue study does; the
// colour / shape / type percepts of the inner world keep the plain albedo.

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "curio/agent/world.h"
#include "curio/core/result.h"
#include "curio/perception3d/object_model.h"
#include "curio/session/tutor.h"
#include "curio/session/world.h"

namespace curio::session {

struct TypeWorldOptions {
  perception3d::ObjectModelOptions model;  // view registration and bundle adjustment
  perception3d::CompletenessOptions completeness;
  /// Turns the tutor can make, k * 360° / turn_steps for k = 1 .. turn_steps - 1; >= 2.
  int turn_steps = 24;
  int max_gaps = 5;  // gaps listed in a report (largest gain first); >= 0
  Status Validate() const;
};

class TypeModelWorld : public agent::World, public agent::TypeModels {
 public:
  /// `inner` must outlive this world. `seed` drives the sensor noise of the models' views.
  TypeModelWorld(SimWorld& inner, TypeWorldOptions options, std::uint64_t seed);

  double Now() const override { return inner_.Now(); }
  Result<agent::Observation> Observe() override { return inner_.Observe(); }
  Result<agent::ActionResult> Execute(const agent::RobotAction& action) override;
  bool Finished() const override { return inner_.Finished(); }
  bool ClosedLoop() const override { return true; }
  agent::TypeModels* type_models() override { return this; }

  /// Completeness p̂(o), the gaps, and the best turn: over the turns the tutor can make, the one
  /// with the largest expected gain g(θ) · p(o|θ) (θ = the camera's direction in the model frame
  /// after the turn). Cached until the model or the object's orientation changes.
  Result<std::optional<agent::TypeModelReport>> Report(const std::string& object,
                                                       const std::string& type) override;

  /// The model learned from `object`; null before its first view.
  const perception3d::ObjectModel* model(const std::string& object) const;
  /// Views that could not be learned, "<object> (<type>) at <time> s: <reason>".
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  struct Entry {
    perception3d::ObjectModel model;
    Eigen::Matrix3d base_R_model0 = Eigen::Matrix3d::Identity();  // at the first view
    double yaw0 = 0.0;                                            // the object's yaw then
    std::optional<agent::TypeModelReport> cached;
    int cached_views = -1;
    double cached_yaw = 0.0;
  };
  /// Renders `object` as it lies now and adds the view to its model (a new one for a new label).
  Status LearnView(const std::string& object, const std::string& type);
  /// The model frame's axes in the base frame now (the object may have been turned since).
  Eigen::Matrix3d BaseRModel(const Entry& e, const PlacedObject& o) const;
  const PlacedObject* Placed(const std::string& id) const;

  SimWorld& inner_;
  TypeWorldOptions options_;
  std::uint64_t seed_;
  std::uint64_t frames_ = 0;
  Renderer renderer_;
  std::map<std::string, Entry> models_;
  std::vector<std::string> problems_;
};

}  // namespace curio::session
