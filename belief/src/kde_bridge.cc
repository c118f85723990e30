// SPDX-License-Identifier: MIT
#include "curio/belief/kde_bridge.h"

#include <fmt/format.h>

namespace curio::belief {

Result<Distribution> PerceivedDistribution(const kde::ConceptLearner& learner,
                                           const Eigen::VectorXd& x) {
  CURIO_ASSIGN_OR_RETURN(kde::ConceptPosterior post, learner.Posterior(x));
  Distribution d;
  const auto& values = learner.values();
  for (std::size_t v = 0; v < values.size() && v < post.probabilities.size(); ++v)
    d[values[v]] = post.probabilities[v];
  return d;
}

namespace {

Status CheckInput(const ConceptInput& c, std::size_t k) {
  if (c.learner == nullptr)
    return InvalidArgument(fmt::format("concepts[{}] (\"{}\"): no learner", k, c.concept_name));
  if (c.concept_name.empty())
    return InvalidArgument(fmt::format("concepts[{}]: empty concept name", k));
  return Status::Ok();
}

}  // namespace

Result<Belief> PrivateBeliefFromLearners(const std::string& id, const std::string& entity,
                                         const std::map<std::string, std::vector<double>>& features,
                                         const std::vector<ConceptInput>& concepts) {
  Belief b;
  b.id = id;
  b.entity = entity;
  b.category = Category::kPrivate;
  b.features = features;
  for (std::size_t k = 0; k < concepts.size(); ++k) {
    const ConceptInput& c = concepts[k];
    CURIO_RETURN_IF_ERROR(CheckInput(c, k));
    auto f = features.find(c.feature_vector);
    if (f == features.end())
      return InvalidArgument(fmt::format("concept \"{}\": entity \"{}\" has no feature vector \"{}\"",
                                         c.concept_name, entity, c.feature_vector));
    if (static_cast<int>(f->second.size()) != c.learner->dim())
      return InvalidArgument(fmt::format(
          "concept \"{}\": feature vector \"{}\" has {} numbers, the learner expects {}",
          c.concept_name, c.feature_vector, f->second.size(), c.learner->dim()));
    const Eigen::VectorXd x =
        Eigen::Map<const Eigen::VectorXd>(f->second.data(), static_cast<Eigen::Index>(f->second.size()));
    CURIO_ASSIGN_OR_RETURN(b.content[c.concept_name], PerceivedDistribution(*c.learner, x));
    CURIO_ASSIGN_OR_RETURN(kde::ObservationGain g, c.learner->InformationGain(x));
    b.gains[c.concept_name] = {{"expected_kl", g.expected_kl}, {"gini_gain", g.gini_gain}};
  }
  CURIO_RETURN_IF_ERROR(ValidateBelief(b));
  return b;
}

Result<Belief> ModelStatusBelief(const std::string& id, const std::vector<ConceptInput>& concepts) {
  Belief b;
  b.id = id;
  b.entity = "robot-models";
  b.type = std::string(kModelStatusType);
  b.category = Category::kPrivate;
  for (std::size_t k = 0; k < concepts.size(); ++k) {
    const ConceptInput& c = concepts[k];
    CURIO_RETURN_IF_ERROR(CheckInput(c, k));
    auto& gains = b.gains[c.concept_name];
    for (const kde::ModelGain& g : c.learner->Introspect())
      gains[c.learner->values()[static_cast<std::size_t>(g.value)]] = g.gain;
  }
  CURIO_RETURN_IF_ERROR(ValidateBelief(b));
  return b;
}

}  // namespace curio::belief
