// SPDX-License-Identifier: MIT
#include "curio/agent/kde_models.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>

#include "curio/core/file.h"

namespace curio::agent {
namespace {
Eigen::VectorXd ToEigen(const std::vector<double>& x) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) v(static_cast<Eigen::Index>(i)) = x[i];
  return v;
}
}  // namespace

Result<kde::ConceptLearner*> KdeModels::Get(const std::string& c, std::size_t dim) {
  auto it = learners_.find(c);
  if (it == learners_.end()) {
    CURIO_ASSIGN_OR_RETURN(auto learner,
                           kde::ConceptLearner::Create(options_, static_cast<int>(dim), c));
    it = learners_.emplace(c, std::move(learner)).first;
  }
  if (static_cast<std::size_t>(it->second.dim()) != dim)
    return InvalidArgument(fmt::format(
        "concept {}: feature dimension {} differs from the model's {}", c, dim, it->second.dim()));
  return &it->second;
}

Result<Recognition> KdeModels::Recognise(const std::string& c, const std::vector<double>& x) {
  Recognition r;
  auto it = learners_.find(c);
  if (it == learners_.end() || it->second.values().empty()) {
    r.unknown = 1.0;
    r.gain = 1.0;  // nothing known: a label brings the most
    return r;
  }
  if (static_cast<std::size_t>(it->second.dim()) != x.size())
    return InvalidArgument(
        fmt::format("concept {}: feature dimension {} differs from the model's {}",
                    c,
                    x.size(),
                    it->second.dim()));
  const Eigen::VectorXd v = ToEigen(x);
  CURIO_ASSIGN_OR_RETURN(kde::ConceptPosterior post, it->second.Posterior(v));
  for (std::size_t i = 0; i < post.probabilities.size(); ++i)
    r.ranked.push_back({it->second.values()[i], post.probabilities[i]});
  std::stable_sort(r.ranked.begin(), r.ranked.end(), [](const auto& a, const auto& b) {
    return a.second > b.second;
  });
  r.unknown = post.unknown;
  for (std::size_t i = 0; i < it->second.values().size(); ++i)
    if (!r.ranked.empty() && it->second.values()[i] == r.ranked.front().first)
      r.top_samples = it->second.models()[i].effective_sample_count();
  r.uncertainty = post.uncertainty;
  CURIO_ASSIGN_OR_RETURN(kde::ObservationGain g, it->second.InformationGain(v));
  r.gain = g.expected_kl;
  return r;
}

Status KdeModels::Learn(const std::string& c,
                        const std::vector<double>& x,
                        const std::string& value) {
  CURIO_ASSIGN_OR_RETURN(kde::ConceptLearner * l, Get(c, x.size()));
  return l->Learn(ToEigen(x), value);
}

Status KdeModels::Unlearn(const std::string& c,
                          const std::vector<double>& x,
                          const std::string& value) {
  auto it = learners_.find(c);
  if (it == learners_.end()) return NotFound("no model for concept " + c);
  return it->second.Unlearn(ToEigen(x), value);
}

std::vector<ModelStatus> KdeModels::Introspect() {
  std::vector<ModelStatus> out;
  for (const auto& [c, l] : learners_)
    for (const kde::ModelGain& g : l.Introspect())
      out.push_back({c, l.values()[static_cast<std::size_t>(g.value)], g.gain});
  std::stable_sort(out.begin(), out.end(), [](const ModelStatus& a, const ModelStatus& b) {
    return a.gain > b.gain;
  });
  return out;
}

Status KdeModels::Save(const std::string& dir) const {
  CURIO_RETURN_IF_ERROR(EnsureDirectory(dir));
  for (const auto& [c, l] : learners_)
    CURIO_RETURN_IF_ERROR(kde::SaveConceptLearner(dir + "/" + c + ".kde", l));
  return Status::Ok();
}

Status KdeModels::Load(const std::string& dir) {
  bool any = false;
  for (const std::string& c : Concepts()) {
    const std::string path = dir + "/" + c + ".kde";
    if (!std::filesystem::exists(path)) continue;
    CURIO_ASSIGN_OR_RETURN(kde::ConceptLearner l, kde::LoadConceptLearner(path));
    learners_.insert_or_assign(c, std::move(l));
    any = true;
  }
  if (!any) return NotFound("no concept models (colour.kde, shape.kde, type.kde) in " + dir);
  return Status::Ok();
}

}  // namespace curio::agent
