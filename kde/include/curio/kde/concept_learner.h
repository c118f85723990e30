// SPDX-License-Identifier: MIT
#pragma once
// A learner for one mutually exclusive concept set (colour: red, green, ...; shape: compact,
// elongated) over feature vectors, as in George (Skočaj et al. 2011, spec §2.3, §3.2.3-3.2.4):
// one odKDE per value, added online as the tutor names values, a Bayes classifier with priors from
// effective sample counts, an explicit "unknown" model, feature selection, posterior, normalised
// uncertainty, information gain and George's decisions.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/core/status.h"
#include "curio/kde/online_kde.h"

namespace curio::kde {

struct ConceptLearnerOptions {
  // Learner settings of George (SYSTEM.md "Known parameters"; ODKDEinit.m).
  OnlineKdeOptions kde = GeorgeKdeOptions();
  bool discriminative = true;  // odKDE compression against the other values and "unknown".
  // "unknown" model: N(mean_all, unknown_scale^2 * C_ref) with prior mass
  // unknown_pseudo_count / (N_all + unknown_pseudo_count); C_ref = pooled covariance of everything
  // learned so far shrunk towards prior_variance * I by one pseudo-sample.
  double unknown_scale = 3.0;         // > 0.
  double unknown_pseudo_count = 1.0;  // > 0.
  double prior_variance = 1.0;        // > 0; expected variance of one feature.
  // Decisions ('self_verified' mode of executeOperatorIKDEClsfr.m; thresholds from SYSTEM.md).
  double autonomous_uncertainty = 0.01;  // update autonomously below this uncertainty.
  double ask_uncertainty = 0.1;          // ask above this uncertainty (or when unknown wins).
  double open_question_below = 0.2;      // open question when the top posterior is below this.
  // Planning/answer thresholds on the top posterior (colour and shape values of SYSTEM.md).
  double polar_allowed = 0.5;
  double autonomous_allowed = 0.95;
  double answer_certain = 0.75;
  double answer_belief = 0.4;
  // Feature selection (greedy forward on the mean pairwise Hellinger separability of the value
  // models' marginals); runs once every value has at least min_samples_for_selection samples.
  bool feature_selection = false;
  int min_samples_for_selection = 6;  // George: min_samps_per_model_feat_sel = 6.
  double min_selection_gain = 0.02;   // stop adding features below this separability gain.
  int selection_interval = 10;        // re-select every this many learned samples; >= 1.
  std::uint64_t seed = 0;             // introspection sampling.
  int introspection_samples_per_feature = 100;  // ODKDEintrospect: 100 x |features| per value.
  Status Validate() const;

  /// odKDE settings used by George: D_th 0.01, discriminative 0.002, 5 components, the
  /// diagonal bandwidth approximation and the EM shortcut that George's Maggot v3.4 used by
  /// default, and the normal-reference pilot; plus curio's low-sample regulariser
  /// (null_regularizer 1, low_sample_prior 1).
  static OnlineKdeOptions GeorgeKdeOptions();
};

/// P(value | x) for every value plus the explicit "unknown", summing to 1.
struct ConceptPosterior {
  std::vector<double> probabilities;  // in the order of ConceptLearner::values()
  double unknown = 1.0;
  int best = -1;                  // index of the top value, -1 when "unknown" wins
  double best_probability = 1.0;  // of the winner (value or unknown)
  double uncertainty = 0.0;       // normalised Gini 2(1 - sum P^2) / (2(1 - 1/K)), K = n+1.
};

enum class Decision {
  kUpdateAutonomously,  // confident: learn x with the top value without asking
  kAskPolar,            // "Is it red?"
  kAskOpen,             // "What colour is it?"
  kNothing,
};
enum class AnswerKind { kCertain, kBelief, kDontKnow };

struct DecisionResult {
  Decision decision = Decision::kNothing;
  int value = -1;  // the value the decision is about (top value), -1 = unknown
  AnswerKind answer = AnswerKind::kDontKnow;
  bool polar_allowed = false;       // top posterior >= polar_allowed
  bool autonomous_allowed = false;  // top posterior >= autonomous_allowed
};

/// Information a tutor's label for x would bring (situated).
struct ObservationGain {
  double expected_kl = 0.0;  // sum_j P(j|x) KL(P(.|x, x learned as j) || P(.|x)) >= 0
  double gini_gain = 0.0;    // George's calculate_gains: H(x) - E_j[H(x | x learned as j)]
};

/// Non-situated introspection: how weak each value model is.
struct ModelGain {
  int value = 0;
  double gain = 0.0;  // 1 - P(samples of this value's KDE are classified as it)
};

const char* DecisionName(Decision d);
const char* AnswerKindName(AnswerKind a);

class ConceptLearner {
 public:
  /// An empty learner for features of dimension `dim`; InvalidArgument for bad options.
  static Result<ConceptLearner> Create(const ConceptLearnerOptions& options,
                                       int dim,
                                       std::string name = "concept");

  /// Adds a value; returns its index. InvalidArgument when the name is empty or already present.
  Result<int> AddValue(const std::string& value);
  /// Index of a value or NotFound naming the known values.
  Result<int> Find(const std::string& value) const;
  /// Learns x as `value` (added first when new: values appear as the tutor names them).
  Status Learn(const Eigen::VectorXd& x, const std::string& value, double weight = 1.0);
  /// Unlearns x from `value` (negative example); NotFound for an unknown value.
  Status Unlearn(const Eigen::VectorXd& x, const std::string& value);
  /// Tutor correction "No, it is <right>": unlearns x from `wrong` (must exist) and from every
  /// other value with posterior > 0.05 P(right|x), then learns it as `right`.
  Status Correct(const Eigen::VectorXd& x, const std::string& wrong, const std::string& right);

  Result<ConceptPosterior> Posterior(const Eigen::VectorXd& x) const;
  /// Posterior(x) for many points, preparing the value models once (same results).
  Result<std::vector<ConceptPosterior>> Posteriors(std::span<const Eigen::VectorXd> xs) const;
  Result<DecisionResult> Decide(const Eigen::VectorXd& x) const;
  Result<ObservationGain> InformationGain(const Eigen::VectorXd& x) const;
  /// Gains of all value models, largest (weakest model) first.
  std::vector<ModelGain> Introspect() const;
  /// Runs feature selection now (requires >= 2 values with samples); returns the selection.
  std::vector<int> SelectFeatures();

  int dim() const { return dim_; }
  const std::string& name() const { return name_; }
  const std::vector<std::string>& values() const { return values_; }
  const std::vector<OnlineKde>& models() const { return models_; }
  const std::vector<int>& selected_features() const { return selected_; }
  const ConceptLearnerOptions& options() const { return options_; }
  double total_samples() const;

  json::Json ToJson() const;
  static Result<ConceptLearner> FromJson(const json::Json& j, const Location& where);

 private:
  ConceptLearner(const ConceptLearnerOptions& options, int dim, std::string name);
  Status CheckPoint(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd ReferenceCovariance() const;
  void UpdateReference(const Eigen::VectorXd& x, double weight);
  NegativeModel NegativeFor(int value) const;
  // The value KDEs (marginals on the selected features) and "unknown" prepared for evaluation.
  struct Evaluators {
    std::vector<int> values;  // indices of the non-empty values
    std::vector<double> log_prior;
    std::vector<MixtureEvaluator> kde;
    MixtureEvaluator unknown;
    double log_prior_unknown = 0.0, n_all = 0.0;
  };
  Evaluators EvaluatorsOf(const std::vector<OnlineKde>& models) const;
  ConceptPosterior PosteriorWith(const Eigen::VectorXd& x, const Evaluators& e,
                                 std::size_t num_values) const;
  ConceptPosterior PosteriorOf(const Eigen::VectorXd& x,
                               const std::vector<OnlineKde>& models) const;
  Gaussian UnknownModel() const;

  ConceptLearnerOptions options_;
  int dim_ = 0;
  std::string name_;
  std::vector<std::string> values_;
  std::vector<OnlineKde> models_;
  std::vector<int> selected_;  // all features until selection runs
  // Pooled statistics of everything learned (Welford): the regulariser's reference and "unknown".
  double ref_n_ = 0.0;
  Eigen::VectorXd ref_mean_;
  Eigen::MatrixXd ref_m2_;
  int learned_since_selection_ = 0;
};

/// Optional per-feature input scaling stored with a model (x -> (x - mean) / sd), e.g. the
/// z-scoring of the data the model was fitted on. Empty vectors = none.
struct InputScaling {
  Eigen::VectorXd mean, sd;
  bool empty() const { return mean.size() == 0; }
};

/// Model files: a first line `curio-kde-model <version> fnv1a64:<hash of the rest>` then JSON.
/// Written atomically (temp + fsync + rename): a failed save leaves the previous file untouched.
Status SaveConceptLearner(const std::string& path,
                          const ConceptLearner& learner,
                          const InputScaling& scaling = {},
                          const AtomicWriteOptions& write = {});
/// Refuses a corrupt, truncated or foreign file with InvalidData naming the path and the cause.
Result<ConceptLearner> LoadConceptLearner(const std::string& path, InputScaling* scaling = nullptr);

}  // namespace curio::kde
