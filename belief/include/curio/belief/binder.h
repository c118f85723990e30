// SPDX-License-Identifier: MIT
#pragma once

// Reference resolution (binding, seed 002 §2.7): given the perceived objects of a scene (each a
// posterior distribution over values per feature) and a referring expression (attribute
// constraints such as colour=blue), return P(referent = each object), whether the answer is
// ambiguous (the top candidates are close) with the candidate list, or "no referent".
// Implementations: MlnBinder (mln_binder.h, the George model), FuzzySignatureBinder (seed 000
// §2.5) and NaiveBinder (product of likelihoods), all behind `Binder`.

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "curio/belief/belief.h"
#include "curio/belief/fuzzy.h"
#include "curio/core/result.h"

namespace curio::belief {

/// One perceived object: its id (entity or belief id) and posteriors per feature. Optional
/// trapezoidal measurements (e.g. hue in degrees) are used by the fuzzy binder only.
struct SceneObject {
  std::string id;
  Content posteriors;
  std::map<std::string, Trapezoid> measurements;
};

/// The perceived scene: the feature vocabulary (feature -> its values), the objects, and for the
/// fuzzy binder the fuzzy sets of symbols over measurement domains (feature -> value -> set).
struct Scene {
  std::map<std::string, std::vector<std::string>> features;
  std::vector<SceneObject> objects;
  std::map<std::string, std::map<std::string, Trapezoid>> symbols;
};

struct Constraint {
  std::string feature;
  std::string value;
  friend bool operator==(const Constraint&, const Constraint&) = default;
};

/// The referring part of an utterance, e.g. "the blue object" -> [{colour, blue}].
struct ReferringExpression {
  std::string text;
  std::vector<Constraint> constraints;
};

/// Checks that every posterior / constraint uses declared features and values and that
/// posteriors are distributions (each probability in [0,1], mass <= 1); ids are unique.
Status ValidateScene(const Scene& scene, const Location& where = {});
Status ValidateExpression(const Scene& scene, const ReferringExpression& e,
                          const Location& where = {});

enum class Outcome { kResolved, kAmbiguous, kNoReferent };
std::string_view OutcomeName(Outcome o);  // "resolved", "ambiguous", "no-referent"

struct Candidate {
  std::string object;
  double probability = 0.0;  // P(referent = object); sums to 1 over objects unless no referent.
  double score = 0.0;        // the binder's own degree (fuzzy: matching degree; else = prob).
};

struct BindingSummary {
  std::string binder;             // "mln", "fuzzy", "naive".
  std::string inference;          // "exact", "mc-sat", "closed-form".
  int samples = 0;                // MC-SAT samples after burn-in (0 for exact).
  double seconds = 0.0;
};

struct BindingResult {
  Outcome outcome = Outcome::kNoReferent;
  std::vector<Candidate> ranked;  // by score, then probability, descending; ties by id.
  std::string referent;           // top candidate when resolved, else "".
  std::vector<std::string> ambiguous_candidates;  // when ambiguous: the close candidates.
  BindingSummary summary;
  /// P(referent = id), 0 for unknown ids.
  double Probability(const std::string& id) const;
};

/// When to call a reference ambiguous (George's `_ambiguous`; §2.5.4 "if the two top candidates
/// have similar degrees of matching, we may decide to engage in further exploratory actions").
struct AmbiguityOptions {
  double margin = 0.2;           // ambiguous when top score - second score < margin; in [0,1].
  double candidate_ratio = 0.5;  // ambiguous list: candidates with score >= ratio * top; (0,1].
  Status Validate() const;
};

/// Ranks candidates and decides the outcome from scores (and probabilities). An empty scene or
/// all scores 0 gives kNoReferent.
BindingResult Decide(const AmbiguityOptions& options, std::vector<Candidate> candidates);

class Binder {
 public:
  virtual ~Binder() = default;
  virtual std::string_view name() const = 0;
  /// Resolves `expression` in `scene`. InvalidArgument for unknown features/values or an
  /// expression without constraints; an empty scene gives Outcome::kNoReferent.
  virtual Result<BindingResult> Bind(const Scene& scene,
                                     const ReferringExpression& expression) const = 0;
};

/// Baseline: P(o) ∝ Π_constraints p_o(feature = value), uniform prior over objects.
class NaiveBinder final : public Binder {
 public:
  explicit NaiveBinder(AmbiguityOptions options = {}) : options_(options) {}
  std::string_view name() const override { return "naive"; }
  Result<BindingResult> Bind(const Scene& scene, const ReferringExpression& e) const override;

 private:
  AmbiguityOptions options_;
};

/// Baseline: fuzzy signature matching (seed 000 §2.5.4). Per constraint, the degree of matching
/// of the observation A to the symbol's fuzzy set B is eq. (2.2) match(A,B) = ∫min(A,B) / ∫A:
/// over a measurement domain with trapezoidal sets when the object has a measurement and the
/// scene a fuzzy set for the symbol; over the discrete values otherwise (A = the posterior as a
/// fuzzy set, B = the crisp symbol; eq. 2.2 then equals p(value) / mass). Degrees are combined
/// with the Łukasiewicz t-norm max(x + y - 1, 0); candidates are ranked by degree, near ties
/// flagged; P(referent) is the degree normalised over objects.
class FuzzySignatureBinder final : public Binder {
 public:
  explicit FuzzySignatureBinder(AmbiguityOptions options = {}) : options_(options) {}
  std::string_view name() const override { return "fuzzy"; }
  Result<BindingResult> Bind(const Scene& scene, const ReferringExpression& e) const override;
  /// The degree of matching of one object to one constraint (eq. 2.2).
  static double Degree(const Scene& scene, const SceneObject& object, const Constraint& c);

 private:
  AmbiguityOptions options_;
};

}  // namespace curio::belief
