// SPDX-License-Identifier: MIT
#pragma once

// The bridge from the concept learners (curio::kde, seed 002 §3.2.3-3.2.4) to the belief layer:
// a private belief's content is, per concept (colour, shape, ...), the learner's posterior
// P(value | x) over its known values, with the learner's "unknown" mass left unassigned (the
// Distribution convention: the rest is "none of these"); its gains are the situated information
// gain of a tutor's label for x. A model-status belief carries the learners' non-situated
// introspection: per concept and value, 1 - P(samples of the value's model are classified as it).
// These perceived distributions are what the binders use as priors (SceneFromBeliefs).

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

#include "curio/belief/belief.h"
#include "curio/kde/concept_learner.h"

namespace curio::belief {

/// One concept learner and the modal feature vector that feeds it.
struct ConceptInput {
  std::string concept_name;  // the content feature, e.g. "vis-colour".
  const kde::ConceptLearner* learner = nullptr;
  std::string feature_vector;  // key of Belief::features, e.g. "hsl".
};

/// P(value | x) for the learner's values; the unknown mass is left out (sum = 1 - P(unknown)).
/// InvalidArgument when x has the wrong dimension (from the learner).
Result<Distribution> PerceivedDistribution(const kde::ConceptLearner& learner,
                                           const Eigen::VectorXd& x);

/// A private belief about `entity` from its modal feature vectors: content[concept] =
/// PerceivedDistribution, gains[concept] = {"expected_kl": ..., "gini_gain": ...}
/// (kde::ObservationGain), features = `features`. Errors name the concept and the vector
/// (missing vector, wrong dimension, null learner).
Result<Belief> PrivateBeliefFromLearners(const std::string& id, const std::string& entity,
                                         const std::map<std::string, std::vector<double>>& features,
                                         const std::vector<ConceptInput>& concepts);

/// The model-status belief (type kModelStatusType, private, entity "robot-models"):
/// gains[concept][value] = kde::ModelGain::gain for every value of every learner.
Result<Belief> ModelStatusBelief(const std::string& id, const std::vector<ConceptInput>& concepts);

}  // namespace curio::belief
