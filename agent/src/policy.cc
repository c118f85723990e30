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
  if (!(typicality >= 0.0 && typicality <= 1.0))
    return InvalidArgument(fmt::format(
        "Thresholds::typicality = {:g}; must be in [0, 1]", typicality));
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

bool Novel(const Recognition& r, double typicality) {
  return !r.ranked.empty() && r.typicality < typicality;
}

bool AutonomousOk(const Recognition& r, const std::string& c, const Thresholds& t) {
  if (r.corroborated) return true;
  const double p = r.Top().second;
  return p >= t.Autonomous(c) && r.uncertainty <= t.autonomous_uncertainty &&
         r.ranked.size() >= 2 && r.top_samples >= 2.0 && !Novel(r, t.typicality);
}

namespace {
// The value o has for concept c: the tutor's word, else what its models learned from it.
const std::string* LabelOf(const ObjectState& o, const std::string& c) {
  auto told = o.told.find(c);
  if (told != o.told.end()) return &told->second;
  auto label = o.labels.find(c);
  return label == o.labels.end() ? nullptr : &label->second;
}

// The top value of o's recognition of c when it is at least `p_min`, above "unknown", not denied
// by the tutor and the percept not Novel; nullptr otherwise.
const std::string* RecognisedTop(const ObjectState& o,
                                 const std::string& c,
                                 double p_min,
                                 const Thresholds& t) {
  auto rec = o.recognition.find(c);
  if (rec == o.recognition.end() || rec->second.ranked.empty() ||
      Novel(rec->second, t.typicality))
    return nullptr;
  const auto& [v, p] = rec->second.ranked.front();
  if (p < p_min || rec->second.unknown > p) return nullptr;
  auto rej = o.rejected.find(c);
  if (rej != o.rejected.end() && rej->second.contains(v)) return nullptr;
  return &v;
}

// The single value the objects of one type had for a concept; nullptr when none was labelled or
// they disagree.
const std::string* SingleValue(const TypeProfiles& profiles,
                               const std::string& type,
                               const std::string& c) {
  auto tp = profiles.find(type);
  if (tp == profiles.end()) return nullptr;
  auto cp = tp->second.find(c);
  if (cp == tp->second.end() || cp->second.size() != 1) return nullptr;
  return &cp->second.begin()->first;
}
}  // namespace

TypeProfiles LearnedTypeProfiles(const std::vector<ObjectState>& objects,
                                 const Thresholds& t,
                                 const std::string& except) {
  TypeProfiles out;
  for (const ObjectState& o : objects) {
    if (o.id == except) continue;
    const std::string* type = LabelOf(o, "type");
    if (type == nullptr) continue;
    for (const std::string& c : Concepts()) {
      if (c == "type") continue;
      const std::string* v = LabelOf(o, c);
      // A value the robot did not learn from o (George learns nothing in the band between
      // "certain enough" and "worth a question") is what it believes with certainty.
      if (v == nullptr) v = RecognisedTop(o, c, t.Certain(c), t);
      if (v != nullptr) ++out[*type][c][*v];
    }
  }
  return out;
}

void Corroborate(ObjectState& o, const TypeProfiles& profiles, const Thresholds& t) {
  for (auto& [c, r] : o.recognition) r.corroborated = r.settles = false;
  if (!t.corroborate) return;
  // o's type established without its colour or shape: the tutor's word, or a recognition that
  // is certain enough on its own (computed before any corroboration is set below).
  const std::string* type = nullptr;
  auto trec = o.recognition.find("type");
  if (auto told = o.told.find("type"); told != o.told.end()) {
    type = &told->second;
  } else if (trec != o.recognition.end() && AutonomousOk(trec->second, "type", t)) {
    type = RecognisedTop(o, "type", t.Polar("type"), t);
  }
  for (auto& [c, r] : o.recognition) {
    const std::string* top = RecognisedTop(o, c, t.Polar(c), t);
    if (top == nullptr) continue;
    if (c != "type") {
      const std::string* implied = type == nullptr ? nullptr : SingleValue(profiles, *type, c);
      r.corroborated = implied != nullptr && *implied == *top;
      continue;
    }
    bool settles = true;
    for (const std::string& other : Concepts())
      if (other != "type" && o.features.contains(other))
        settles = settles && SingleValue(profiles, *top, other) != nullptr;
    r.settles = settles && !o.told.contains("type");
    // A one-sample type model: George's condition but for the sample count, the percept typical
    // of the type with the spread other types show (checked above; the posterior is not
    // calibrated: seed 1, 10 runs, an orange and a coke can not yet named were learned as the
    // only apple seen, both before any type had a second sample), and the object's colour and
    // shape must be those of every object of that type so far.
    const double p = r.Top().second;
    if (!(p >= t.Autonomous(c) && r.uncertainty <= t.autonomous_uncertainty &&
          r.ranked.size() >= 2 && r.top_samples < 2.0))
      continue;
    int checked = 0;
    bool agree = true;
    for (const std::string& other : Concepts()) {
      if (other == "type" || !o.features.contains(other)) continue;
      const std::string* expected = SingleValue(profiles, *top, other);  // null: none or several
      auto told = o.told.find(other);
      const std::string* seen = told != o.told.end() ? &told->second
                                                     : RecognisedTop(o, other, t.Certain(other), t);
      ++checked;
      agree = agree && expected != nullptr && seen != nullptr && *seen == *expected;
    }
    // And another known type must look the same (same colour and shape): only then has the type
    // model had to tell T from a type that colour and shape cannot, so its P >= 0.98 says more
    // than they do. Alone in its class, T would take in any not-yet-named type of that colour
    // and shape (seed 1, 5 runs without this rule: 16 wrong type labels, all of types the
    // tutor had not yet named, e.g. pepsi cans learned as mugs).
    bool rival = false;
    for (const auto& entry : profiles) {
      const std::string& u = entry.first;
      if (u == *top) continue;
      bool same = true;
      for (const std::string& other : Concepts()) {
        if (other == "type" || !o.features.contains(other)) continue;
        const std::string* a = SingleValue(profiles, u, other);
        const std::string* b = SingleValue(profiles, *top, other);
        same = same && a != nullptr && b != nullptr && *a == *b;
      }
      rival = rival || same;
    }
    r.corroborated = checked > 0 && agree && rival;
  }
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
