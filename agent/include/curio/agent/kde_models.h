// SPDX-License-Identifier: MIT
#pragma once

// The agent's concept models backed by curio::kde: one ConceptLearner (odKDE per value with an
// explicit "unknown" model) per concept set, created on first use with the dimension of the first
// feature vector seen (paper §2.3; SYSTEM.md learner settings). An optional feature space per
// concept maps the percept's features into the learner's space first (hue as a circular
// quantity, per-feature units).

#include <map>
#include <string>
#include <vector>

#include "curio/agent/agent.h"
#include "curio/kde/concept_learner.h"

namespace curio::agent {

/// How one concept's percept features enter its learner.
struct FeatureSpace {
  /// Index of a hue in [0, 1) (circular: 0.99 and 0.01 are both red) followed by its saturation
  /// in [0, 1]; the pair (h, s) becomes the chroma coordinates (s cos 2πh, s sin 2πh) of the HSL
  /// bicone, so the red hues on both sides of 0 are neighbours and a grey's meaningless hue has
  /// no weight. -1: no hue.
  int hue = -1;
  /// Per feature (after the chroma mapping, which keeps the dimension): divide by this, so that
  /// one learner unit is about the difference between two neighbouring values and the learner's
  /// unit prior variance fits every feature. Empty: 1 for every feature.
  std::vector<double> unit;
  Status Validate() const;
  /// The learner's features of `x`; InvalidArgument when `x` is too short for `hue` or `unit`.
  Result<std::vector<double>> Map(const std::vector<double>& x) const;
};

/// The feature spaces of the simulator's and the replayer's percepts (docs/formats.md: colour =
/// [h, s, l], shape = [e1, e2, e3, e1/e2] in metres, type = colour ++ shape): chroma for the hue;
/// units 0.1 for chroma and lightness, 0.5 for the elongation ratio, and for extents 0.05 m in
/// the shape space but 0.01 m in the type space (neighbouring types differ by 1-3 cm).
std::map<std::string, FeatureSpace> PerceptFeatureSpaces();

/// The learner settings for percepts in PerceptFeatureSpaces(): the concept learner's defaults
/// with George's null-space regulariser (OnlineKdeOptions::null_regularizer 0.2, as George;
/// docs/kde.md) instead of curio's 1, which was chosen on 13-D UCI data (wine). In these 3-7 D
/// spaces curio's 1 gives a new value's kernel the spread of the whole concept set in its unseen
/// directions, so neighbouring types blur into each other (docs/agent.md, learning curves).
kde::ConceptLearnerOptions PerceptLearnerOptions();

class KdeModels : public ConceptModels {
 public:
  explicit KdeModels(kde::ConceptLearnerOptions options = {},
                     std::map<std::string, FeatureSpace> spaces = {})
      : options_(std::move(options)), spaces_(std::move(spaces)) {}
  Result<Recognition> Recognise(const std::string& c, const std::vector<double>& x) override;
  Status Learn(const std::string& c,
               const std::vector<double>& x,
               const std::string& value) override;
  Status Unlearn(const std::string& c,
                 const std::vector<double>& x,
                 const std::string& value) override;
  std::vector<ModelStatus> Introspect() override;
  /// Saves the learners (in their feature spaces); Load expects the same spaces.
  Status Save(const std::string& dir) const override;
  Status Load(const std::string& dir) override;
  const std::map<std::string, kde::ConceptLearner>& learners() const { return learners_; }

 private:
  Result<kde::ConceptLearner*> Get(const std::string& c, std::size_t dim);
  Result<std::vector<double>> Space(const std::string& c, const std::vector<double>& x) const;
  kde::ConceptLearnerOptions options_;
  std::map<std::string, FeatureSpace> spaces_;
  std::map<std::string, kde::ConceptLearner> learners_;
};

}  // namespace curio::agent
