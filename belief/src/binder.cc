// SPDX-License-Identifier: MIT
#include "curio/belief/binder.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "curio/belief/json_util.h"
#include "curio/core/timer.h"

namespace curio::belief {

std::string_view OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kResolved: return "resolved";
    case Outcome::kAmbiguous: return "ambiguous";
    case Outcome::kNoReferent: return "no-referent";
  }
  return "?";
}

double BindingResult::Probability(const std::string& id) const {
  for (const Candidate& c : ranked)
    if (c.object == id) return c.probability;
  return 0.0;
}

Status AmbiguityOptions::Validate() const {
  if (!(margin >= 0.0 && margin <= 1.0))
    return InvalidArgument(fmt::format("AmbiguityOptions::margin = {}; must be in [0, 1]", margin));
  if (!(candidate_ratio > 0.0 && candidate_ratio <= 1.0))
    return InvalidArgument(fmt::format(
        "AmbiguityOptions::candidate_ratio = {}; must be in (0, 1]", candidate_ratio));
  return Status::Ok();
}

namespace {

std::string Known(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> Keys(const std::map<std::string, std::vector<std::string>>& m) {
  std::vector<std::string> out;
  for (const auto& [k, v] : m) out.push_back(k);
  return out;
}

}  // namespace

Status ValidateScene(const Scene& scene, const Location& where) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    Location at = At(where, fmt::format("objects[{}]", i));
    if (o.id.empty()) return InvalidData("object id is empty", At(at, "id"));
    if (!ids.insert(o.id).second)
      return InvalidData(fmt::format("duplicate object id \"{}\"", o.id), At(at, "id"));
    for (const auto& [f, d] : o.posteriors) {
      Location fa = At(At(at, "posteriors"), f);
      auto fit = scene.features.find(f);
      if (fit == scene.features.end())
        return InvalidData(fmt::format("unknown feature \"{}\"; the scene declares: {}", f,
                                       Known(Keys(scene.features))),
                           fa);
      for (const auto& [v, p] : d)
        if (std::find(fit->second.begin(), fit->second.end(), v) == fit->second.end())
          return InvalidData(fmt::format("unknown value \"{}\" of feature \"{}\"; known: {}", v,
                                         f, Known(fit->second)),
                             At(fa, v));
      CURIO_RETURN_IF_ERROR(ValidateDistribution(d, fa));
    }
  }
  for (const auto& [f, sets] : scene.symbols) {
    auto fit = scene.features.find(f);
    if (fit == scene.features.end())
      return InvalidData(fmt::format("fuzzy sets for unknown feature \"{}\"", f),
                         At(At(where, "symbols"), f));
    for (const auto& [v, t] : sets)
      if (std::find(fit->second.begin(), fit->second.end(), v) == fit->second.end())
        return InvalidData(fmt::format("fuzzy set for unknown value \"{}\" of feature \"{}\"", v, f),
                           At(At(At(where, "symbols"), f), v));
  }
  return Status::Ok();
}

Status ValidateExpression(const Scene& scene, const ReferringExpression& e,
                          const Location& where) {
  if (e.constraints.empty())
    return InvalidData("a referring expression needs at least one constraint",
                       At(where, "constraints"));
  for (std::size_t i = 0; i < e.constraints.size(); ++i) {
    const Constraint& c = e.constraints[i];
    Location at = At(where, fmt::format("constraints[{}]", i));
    auto fit = scene.features.find(c.feature);
    if (fit == scene.features.end())
      return InvalidData(fmt::format("unknown feature \"{}\"; the scene declares: {}", c.feature,
                                     Known(Keys(scene.features))),
                         At(at, "feature"));
    if (std::find(fit->second.begin(), fit->second.end(), c.value) == fit->second.end())
      return InvalidData(fmt::format("unknown value \"{}\" of feature \"{}\"; known: {}", c.value,
                                     c.feature, Known(fit->second)),
                         At(at, "value"));
  }
  return Status::Ok();
}

BindingResult Decide(const AmbiguityOptions& options, std::vector<Candidate> candidates) {
  BindingResult r;
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    if (x.score != y.score) return x.score > y.score;
    if (x.probability != y.probability) return x.probability > y.probability;
    return x.object < y.object;
  });
  r.ranked = std::move(candidates);
  if (r.ranked.empty() || !(r.ranked.front().score > 0.0)) {
    r.outcome = Outcome::kNoReferent;
    return r;
  }
  const double top = r.ranked.front().score;
  const double second = r.ranked.size() > 1 ? r.ranked[1].score : 0.0;
  if (top - second < options.margin) {
    r.outcome = Outcome::kAmbiguous;
    for (const Candidate& c : r.ranked)
      if (c.score > 0.0 && c.score >= options.candidate_ratio * top)
        r.ambiguous_candidates.push_back(c.object);
  } else {
    r.outcome = Outcome::kResolved;
    r.referent = r.ranked.front().object;
  }
  return r;
}

namespace {

double PosteriorOf(const SceneObject& o, const Constraint& c) {
  auto f = o.posteriors.find(c.feature);
  if (f == o.posteriors.end()) return 0.0;
  auto v = f->second.find(c.value);
  return v == f->second.end() ? 0.0 : v->second;
}

// Normalises scores into probabilities (all zero: no referent, probabilities stay 0).
void Normalise(std::vector<Candidate>& cands) {
  double z = 0.0;
  for (const Candidate& c : cands) z += c.score;
  for (Candidate& c : cands) c.probability = z > 0.0 ? c.score / z : 0.0;
}

Status CheckInputs(const AmbiguityOptions& options, const Scene& scene,
                   const ReferringExpression& e) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  CURIO_RETURN_IF_ERROR(ValidateScene(scene));
  return ValidateExpression(scene, e);
}

}  // namespace

Result<BindingResult> NaiveBinder::Bind(const Scene& scene, const ReferringExpression& e) const {
  Timer timer;
  CURIO_RETURN_IF_ERROR(CheckInputs(options_, scene, e));
  std::vector<Candidate> cands;
  for (const SceneObject& o : scene.objects) {
    double like = 1.0;
    for (const Constraint& c : e.constraints) like *= PosteriorOf(o, c);
    cands.push_back({o.id, 0.0, like});
  }
  Normalise(cands);
  for (Candidate& c : cands) c.score = c.probability;
  BindingResult r = Decide(options_, std::move(cands));
  r.summary = {"naive", "closed-form", 0, timer.ElapsedSeconds()};
  return r;
}

double FuzzySignatureBinder::Degree(const Scene& scene, const SceneObject& o,
                                    const Constraint& c) {
  auto m = o.measurements.find(c.feature);
  auto fs = scene.symbols.find(c.feature);
  if (m != o.measurements.end() && fs != scene.symbols.end()) {
    auto set = fs->second.find(c.value);
    if (set != fs->second.end()) return Match(m->second, set->second);
  }
  // Discrete domain: ∫min(A, B)/∫A with B the crisp symbol = A(value) / Σ A.
  auto f = o.posteriors.find(c.feature);
  if (f == o.posteriors.end()) return 0.0;
  const double mass = Mass(f->second);
  return mass > 0.0 ? PosteriorOf(o, c) / mass : 0.0;
}

Result<BindingResult> FuzzySignatureBinder::Bind(const Scene& scene,
                                                 const ReferringExpression& e) const {
  Timer timer;
  CURIO_RETURN_IF_ERROR(CheckInputs(options_, scene, e));
  std::vector<Candidate> cands;
  for (const SceneObject& o : scene.objects) {
    std::vector<double> degrees;
    for (const Constraint& c : e.constraints) degrees.push_back(Degree(scene, o, c));
    cands.push_back({o.id, 0.0, Lukasiewicz(degrees)});
  }
  Normalise(cands);
  BindingResult r = Decide(options_, std::move(cands));
  r.summary = {"fuzzy", "closed-form", 0, timer.ElapsedSeconds()};
  return r;
}

}  // namespace curio::belief
