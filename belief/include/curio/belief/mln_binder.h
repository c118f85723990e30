// SPDX-License-Identifier: MIT
#pragma once

// Reference resolution in Markov logic: the George model (seed 002 §2.7; SYSTEM.md "Known
// parameters"; george-code.md §2.3) on curio::mln. For each perceived object p, perceived value
// f and attributed value a of the same feature, the weighted rules
//     w(f,a)   percept(p) ^ feature(p,f) ^ attribute(a) => resolution(p)
//    -w(f,a)   percept(p) ^ feature(p,f) ^ attribute(a) => !resolution(p)
// (George ties the two weights, +1 when f and a agree, -2 when they differ; learning frees them),
// and the hard rules: each object has exactly one perceived value per feature, at most one
// resolution, a resolution is an existing percept, a resolution needs at least one constraint,
// and (unless allow_no_referent) some object is the referent. Perceived distributions enter as
// priors of the categorical value (unit clauses of weight alpha·ln p(v), so P(value = v) ∝
// p(v)^alpha), the referring expression as evidence (attribute(a) true for its values, false
// otherwise). The answer is P(resolution(p)) for every object.
//
// Objects are bound to placeholder constants O1..On (George's PH1..PH6), so one grounding per
// vocabulary serves every scene of up to n objects; evidence and priors change in place.
//
// Inference: exact by conditioning on the resolution atoms (each assignment of them leaves the
// feature atoms in independent components, each enumerated), or MC-SAT (curio::mln::Infer) on
// the same network with the exactly-one constraints also declared as blocks (the referent, and
// each object's value per feature), so that its block-Gibbs sweeps move the referent from one
// object to another in one step instead of through SampleSAT alone.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "curio/belief/binder.h"

namespace curio::belief {

/// The weights of the binding model. Per (feature, perceived value f, attributed value a):
/// w(f,a) on "... => resolution(p)" and u(f,a) on "... => !resolution(p)"; George ties them
/// (u = -w, +1 when the values agree, -2 otherwise), which is the default for unset pairs; learning
/// frees them (then e^-u(f,a) / e^-w(f,a) is the likelihood ratio of the attribute a for a
/// referent perceived as f). Per feature, the prior scale alpha: the perceived value of an object
/// is one categorical variable whose prior is p(v)^alpha (alpha = 1: the recogniser's posterior
/// as it is; learned: its calibration).
struct BindingWeights {
  double agree = 1.0;
  double disagree = -2.0;
  std::map<std::tuple<std::string, std::string, std::string>, double> pairs;
  std::map<std::tuple<std::string, std::string, std::string>, double> negative_pairs;
  std::map<std::string, double> prior_scale;
  /// w(f, a).
  double Get(const std::string& feature, const std::string& perceived,
             const std::string& attributed) const;
  /// u(f, a); -w(f, a) unless set.
  double GetNegative(const std::string& feature, const std::string& perceived,
                     const std::string& attributed) const;
  /// alpha of `feature`; 1 unless set.
  double PriorScale(const std::string& feature) const;
  friend bool operator==(const BindingWeights&, const BindingWeights&) = default;
};
json::OrderedJson ToJson(const BindingWeights& w);
/// {"agree": 1, "disagree": -2, "pairs": [{"feature": "colour", "perceived": "red",
/// "attributed": "red", "weight": 1.2}, ...], "negative_pairs": [... same ...],
/// "prior_scale": {"colour": 1.8}}; every member optional.
Result<BindingWeights> BindingWeightsFromJson(const json::Json& j, const Location& where);

enum class MlnInference { kAuto, kExact, kMcSat };
std::string_view MlnInferenceName(MlnInference m);

struct MlnBinderOptions {
  MlnInference inference = MlnInference::kAuto;
  int exact_max_objects = 12;  // kAuto: exact up to this many objects (2^n conditioning), >= 1.
  // MC-SAT (George: 1000 steps with 200 burn-in on a new request).
  int samples = 1000;  // per chain, >= 1.
  int burn_in = 200;   // >= 0.
  int chains = 1;      // >= 1.
  /// SampleSAT moves inside the solution set per MC-SAT step: walk_sweeps x free atoms +
  /// walk_steps (curio::mln::InferenceOptions). Longer walks sample the slice more uniformly
  /// and remove MC-SAT's bias (mln.md notes: 0.058 -> 0.015 on a 12-atom model). >= 0.
  double walk_sweeps = 1.0;
  int walk_steps = 10;
  /// Block-Gibbs sweeps after each MC-SAT step (curio::mln::InferenceOptions::gibbs_sweeps).
  int gibbs_sweeps = 4;
  /// Marginals as the mean of P(atom | Markov blanket) over the samples (Rao-Blackwellised,
  /// curio::mln::InferenceOptions::rao_blackwell) or of the sampled indicators.
  bool rao_blackwell = true;
  std::uint64_t seed = 0;
  /// Perceived probabilities are clamped to [prior_floor, 1 - prior_floor] before ln(p/(1-p)),
  /// in (0, 0.5).
  double prior_floor = 1e-6;
  /// Drops the "some object is the referent" rule: then 1 - sum P is P(no referent).
  bool allow_no_referent = false;
  int placeholders = 6;  // objects per grounding (George: PH1..PH6); larger scenes reground.
  AmbiguityOptions ambiguity;
  Status Validate() const;
};

/// Markov-logic binder. Bind() reuses a cached grounding and is therefore not thread-safe across
/// threads sharing one binder (it is guarded by a mutex); use one binder per thread for speed.
class MlnBinder final : public Binder {
 public:
  explicit MlnBinder(MlnBinderOptions options = {}, BindingWeights weights = {});
  ~MlnBinder() override;
  MlnBinder(MlnBinder&&) noexcept;
  MlnBinder& operator=(MlnBinder&&) noexcept;

  std::string_view name() const override { return "mln"; }
  Result<BindingResult> Bind(const Scene& scene, const ReferringExpression& e) const override;
  /// Bind with another inference method (for exact vs MC-SAT comparisons).
  Result<BindingResult> Bind(const Scene& scene, const ReferringExpression& e,
                             MlnInference method) const;

  /// The .mln text of the model for `scene`'s vocabulary and `objects` placeholders.
  std::string ModelText(const Scene& scene, int objects) const;
  const BindingWeights& weights() const { return weights_; }
  const MlnBinderOptions& options() const { return options_; }

  struct Model;  // a grounded network with its atom maps (private).

 private:
  friend Result<BindingWeights> LearnBindingWeights(const MlnBinderOptions&,
                                                    const struct WeightLearningOptions&,
                                                    const std::vector<struct ConfirmedReference>&,
                                                    const BindingWeights&,
                                                    struct WeightLearningSummary*);
  Result<Model*> ModelFor(const Scene& scene) const;
  MlnBinderOptions options_;
  BindingWeights weights_;
  mutable std::map<std::string, std::unique_ptr<Model>> cache_;
  mutable std::unique_ptr<std::mutex> mutex_;
};

/// A confirmed reference: the tutor's expression in a scene and the object it denoted.
struct ConfirmedReference {
  Scene scene;
  ReferringExpression expression;
  std::string referent;
};

struct WeightLearningOptions {
  int iterations = 60;          // full-batch gradient steps, >= 1.
  double learning_rate = 0.5;   // step on the mean conditional log-likelihood gradient, > 0.
  double l2 = 1e-3;             // Gaussian prior towards the George defaults, >= 0.
  Status Validate() const;
};

struct WeightLearningSummary {
  int iterations = 0;
  int examples = 0;
  double initial_log_likelihood = 0.0;  // mean log P(referent | scene, expression)
  double final_log_likelihood = 0.0;
};

/// Discriminative weight learning of the pair weights (w and u) and the prior scales from
/// confirmed references: gradient
/// ascent on the mean conditional log-likelihood of the confirmed referent, whose gradient for
/// each ground clause is P(satisfied | referent clamped) - P(satisfied), both exact (the
/// code-side meaning of George's "cross-modal learning": weights drift towards the
/// co-occurrences the tutor confirmed). Returns the learned weights (pairs for every
/// (feature, perceived, attributed) of the vocabularies seen).
Result<BindingWeights> LearnBindingWeights(const MlnBinderOptions& binder_options,
                                           const WeightLearningOptions& options,
                                           const std::vector<ConfirmedReference>& examples,
                                           const BindingWeights& initial = {},
                                           WeightLearningSummary* summary = nullptr);

}  // namespace curio::belief
