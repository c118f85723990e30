// SPDX-License-Identifier: MIT
#include "curio/agent/policy.h"

#include <fmt/format.h>

#include <algorithm>

namespace curio::agent {
namespace {
Status CheckUnit(double v, const char* name) {
  if (!(v > 0.0 && v <= 1.0))
    return InvalidArgument(fmt::format("Thresholds::{} = {:g}; must be in (0, 1]", name, v));
  return Status::Ok();
}
bool IsType(const std::string& c) { return c == "type"; }
}  // namespace

Status Thresholds::Validate() const {
  CURIO_RETURN_IF_ERROR(CheckUnit(polar, "polar"));
  CURIO_RETURN_IF_ERROR(CheckUnit(autonomous, "autonomous"));
  CURIO_RETURN_IF_ERROR(CheckUnit(certain, "certain"));
  CURIO_RETURN_IF_ERROR(CheckUnit(believe, "believe"));
  CURIO_RETURN_IF_ERROR(CheckUnit(polar_type, "polar_type"));
  CURIO_RETURN_IF_ERROR(CheckUnit(autonomous_type, "autonomous_type"));
  CURIO_RETURN_IF_ERROR(CheckUnit(certain_type, "certain_type"));
  CURIO_RETURN_IF_ERROR(CheckUnit(believe_type, "believe_type"));
  if (!(autonomous_uncertainty >= 0.0 && autonomous_uncertainty <= 1.0))
    return InvalidArgument(fmt::format(
        "Thresholds::autonomous_uncertainty = {:g}; must be in [0, 1]", autonomous_uncertainty));
  if (certain < believe)
    return InvalidArgument(fmt::format(
        "Thresholds::certain = {:g}; must be >= Thresholds::believe = {:g}", certain, believe));
  if (certain_type < believe_type)
    return InvalidArgument(
        fmt::format("Thresholds::certain_type = {:g}; must be >= Thresholds::believe_type = {:g}",
                    certain_type,
                    believe_type));
  return Status::Ok();
}

double Thresholds::Polar(const std::string& c) const { return IsType(c) ? polar_type : polar; }
double Thresholds::Autonomous(const std::string& c) const {
  return IsType(c) ? autonomous_type : autonomous;
}
double Thresholds::Certain(const std::string& c) const {
  return IsType(c) ? certain_type : certain;
}
double Thresholds::Believe(const std::string& c) const {
  return IsType(c) ? believe_type : believe;
}

std::string_view CertaintyName(Certainty c) {
  switch (c) {
    case Certainty::kCertain: return "certain";
    case Certainty::kBelief: return "belief";
    case Certainty::kUnknown: return "unknown";
  }
  return "unknown";
}

Certainty AnswerCertainty(const Thresholds& t, const std::string& concept_name, double p) {
  if (p >= t.Certain(concept_name)) return Certainty::kCertain;
  if (p >= t.Believe(concept_name)) return Certainty::kBelief;
  return Certainty::kUnknown;
}

std::vector<Description> UniqueDescriptions(const ObjectState& target,
                                            const std::vector<const ObjectState*>& candidates,
                                            const std::string& asked_concept,
                                            const std::set<std::string>& common_ground,
                                            const Thresholds& t) {
  std::vector<std::pair<double, Description>> found;
  for (const std::string& concept_name : Concepts()) {
    if (concept_name == asked_concept) continue;  // never describe by the property asked about
    auto told = target.told.find(concept_name);
    auto rec = target.recognition.find(concept_name);
    std::string value;
    double p = 0.0;
    if (told != target.told.end()) {
      value = told->second;  // the tutor's word: believed with certainty
      p = 1.0;
    } else if (rec != target.recognition.end()) {
      std::tie(value, p) = rec->second.Top();
    }
    if (value.empty() || p < t.Believe(concept_name)) continue;
    if (!common_ground.contains(concept_name + "=" + value)) continue;
    bool shared = false;
    for (const ObjectState* other : candidates) {
      if (other == nullptr || other->id == target.id) continue;
      auto ot = other->told.find(concept_name);
      if (ot != other->told.end()) {
        shared = shared || ot->second == value;
        continue;
      }
      auto orec = other->recognition.find(concept_name);
      if (orec == other->recognition.end()) continue;
      shared = shared || orec->second.Top().first == value ||
               orec->second.P(value) >= t.Believe(concept_name);
    }
    if (!shared) found.push_back({p, Description{concept_name, value}});
  }
  std::stable_sort(
      found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Description> out;
  for (auto& [p, d] : found) out.push_back(std::move(d));
  return out;
}

ObjectState* AgentBeliefs::FindObject(const std::string& id) {
  for (auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}
const ObjectState* AgentBeliefs::FindObject(const std::string& id) const {
  for (const auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}
std::vector<const ObjectState*> AgentBeliefs::Visible() const {
  std::vector<const ObjectState*> out;
  for (const auto& o : objects)
    if (o.visible) out.push_back(&o);
  std::sort(out.begin(), out.end(), [](const auto* a, const auto* b) { return a->id < b->id; });
  return out;
}

}  // namespace curio::agent
