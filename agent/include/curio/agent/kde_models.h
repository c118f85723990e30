// SPDX-License-Identifier: MIT
#pragma once

// The agent's concept models backed by curio::kde: one ConceptLearner (odKDE per value with an
// explicit "unknown" model) per concept set, created on first use with the dimension of the first
// feature vector seen (paper §2.3; SYSTEM.md learner settings).

#include <map>
#include <string>

#include "curio/agent/agent.h"
#include "curio/kde/concept_learner.h"

namespace curio::agent {

class KdeModels : public ConceptModels {
 public:
  explicit KdeModels(kde::ConceptLearnerOptions options = {}) : options_(std::move(options)) {}
  Result<Recognition> Recognise(const std::string& c, const std::vector<double>& x) override;
  Status Learn(const std::string& c,
               const std::vector<double>& x,
               const std::string& value) override;
  Status Unlearn(const std::string& c,
                 const std::vector<double>& x,
                 const std::string& value) override;
  std::vector<ModelStatus> Introspect() override;
  Status Save(const std::string& dir) const override;
  Status Load(const std::string& dir) override;
  const std::map<std::string, kde::ConceptLearner>& learners() const { return learners_; }

 private:
  Result<kde::ConceptLearner*> Get(const std::string& c, std::size_t dim);
  kde::ConceptLearnerOptions options_;
  std::map<std::string, kde::ConceptLearner> learners_;
};

}  // namespace curio::agent
