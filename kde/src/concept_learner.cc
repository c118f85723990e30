// SPDX-License-Identifier: MIT
#include "curio/kde/concept_learner.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "curio/core/file.h"
#include "curio/core/rng.h"
#include "curio/core/text.h"
#include "curio/core/json_text.h"
#include "internal.h"

namespace curio::kde {
namespace {

constexpr int kLearnerVersion = 1;
constexpr const char* kMagic = "curio-kde-model";

Status Positive(double v, std::string_view field) {
  if (v > 0.0 && std::isfinite(v)) return Status::Ok();
  return InvalidArgument(fmt::format("ConceptLearnerOptions::{} = {}; must be > 0", field, v));
}
Status Probability(double v, std::string_view field) {
  if (v >= 0.0 && v <= 1.0) return Status::Ok();
  return InvalidArgument(
      fmt::format("ConceptLearnerOptions::{} = {}; must be in [0, 1]", field, v));
}

Eigen::VectorXd Select(const Eigen::VectorXd& x, const std::vector<int>& dims) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(dims.size()));
  for (std::size_t i = 0; i < dims.size(); ++i) out(static_cast<Eigen::Index>(i)) = x(dims[i]);
  return out;
}

double Gini(const ConceptPosterior& p) {
  const double k = static_cast<double>(p.probabilities.size() + 1);
  if (k < 2.0) return 0.0;
  double sq = p.unknown * p.unknown;
  for (double v : p.probabilities) sq += v * v;
  return std::clamp((1.0 - sq) / (1.0 - 1.0 / k), 0.0, 1.0);
}

// KL(a || b) over the values and "unknown".
double Kl(const ConceptPosterior& a, const ConceptPosterior& b) {
  auto term = [](double p, double q) {
    return p > 0.0 ? p * (std::log(p) - std::log(std::max(q, 1e-300))) : 0.0;
  };
  double kl = term(a.unknown, b.unknown);
  for (std::size_t i = 0; i < a.probabilities.size(); ++i)
    kl += term(a.probabilities[i], i < b.probabilities.size() ? b.probabilities[i] : 0.0);
  return std::max(0.0, kl);
}

}  // namespace

const char* DecisionName(Decision d) {
  switch (d) {
    case Decision::kUpdateAutonomously: return "update_autonomously";
    case Decision::kAskPolar: return "ask_polar";
    case Decision::kAskOpen: return "ask_open";
    case Decision::kNothing: return "nothing";
  }
  return "nothing";
}

const char* AnswerKindName(AnswerKind a) {
  switch (a) {
    case AnswerKind::kCertain: return "certain";
    case AnswerKind::kBelief: return "belief";
    case AnswerKind::kDontKnow: return "dont_know";
  }
  return "dont_know";
}

OnlineKdeOptions ConceptLearnerOptions::GeorgeKdeOptions() {
  OnlineKdeOptions o;
  o.compression_threshold = 0.01;
  o.discrimination_threshold = 0.002;
  o.component_budget = 5;
  o.bandwidth_method = BandwidthMethod::kDiagonal;  // Maggot v3.4 default (applyapproximation)
  o.em_shortcut = true;                             // Maggot v3.4 apply_EM_updates = 1
  // Normal-reference pilot: on the UCI sets the two-stage pilot is no more accurate for
  // classification (wine 0.967 vs 0.971) and costs a second O(M^2 d) pass (docs/kde.md).
  o.bandwidth_pilot = BandwidthPilot::kNormalReference;
  // curio's regulariser for few samples in many dimensions (not George's 0.2^2 x Silverman in the
  // null space only): the kernel in unseen directions is Silverman's bandwidth of the pooled
  // covariance of the concept set, and a fading prior 1 / (N + 1) of that covariance covers the
  // directions seen only by chance. On wine (d = 13) with 10 samples per class it lifts accuracy
  // from 0.77 to 0.85 and cuts "unknown" from 88 % to 12 % (docs/kde.md).
  o.null_regularizer = 1.0;
  o.low_sample_prior = 1.0;
  return o;
}

Status ConceptLearnerOptions::Validate() const {
  if (Status s = kde.Validate(); !s.ok()) return s.WithContext("ConceptLearnerOptions::kde");
  CURIO_RETURN_IF_ERROR(Positive(unknown_scale, "unknown_scale"));
  CURIO_RETURN_IF_ERROR(Positive(unknown_pseudo_count, "unknown_pseudo_count"));
  CURIO_RETURN_IF_ERROR(Positive(prior_variance, "prior_variance"));
  CURIO_RETURN_IF_ERROR(Probability(autonomous_uncertainty, "autonomous_uncertainty"));
  CURIO_RETURN_IF_ERROR(Probability(ask_uncertainty, "ask_uncertainty"));
  if (autonomous_uncertainty > ask_uncertainty)
    return InvalidArgument(fmt::format(
        "ConceptLearnerOptions::autonomous_uncertainty = {}; must be <= ask_uncertainty ({})",
        autonomous_uncertainty,
        ask_uncertainty));
  CURIO_RETURN_IF_ERROR(Probability(open_question_below, "open_question_below"));
  CURIO_RETURN_IF_ERROR(Probability(polar_allowed, "polar_allowed"));
  CURIO_RETURN_IF_ERROR(Probability(autonomous_allowed, "autonomous_allowed"));
  CURIO_RETURN_IF_ERROR(Probability(answer_certain, "answer_certain"));
  CURIO_RETURN_IF_ERROR(Probability(answer_belief, "answer_belief"));
  if (min_samples_for_selection < 1)
    return InvalidArgument(
        fmt::format("ConceptLearnerOptions::min_samples_for_selection = {}; must be >= 1",
                    min_samples_for_selection));
  if (!(min_selection_gain >= 0.0))
    return InvalidArgument(fmt::format(
        "ConceptLearnerOptions::min_selection_gain = {}; must be >= 0", min_selection_gain));
  if (selection_interval < 1)
    return InvalidArgument(fmt::format(
        "ConceptLearnerOptions::selection_interval = {}; must be >= 1", selection_interval));
  if (introspection_samples_per_feature < 1)
    return InvalidArgument(
        fmt::format("ConceptLearnerOptions::introspection_samples_per_feature = {}; must be >= 1",
                    introspection_samples_per_feature));
  return Status::Ok();
}

ConceptLearner::ConceptLearner(const ConceptLearnerOptions& options, int dim, std::string name)
    : options_(options), dim_(dim), name_(std::move(name)) {
  selected_.resize(static_cast<std::size_t>(dim));
  std::iota(selected_.begin(), selected_.end(), 0);
  ref_mean_ = Eigen::VectorXd::Zero(dim);
  ref_m2_ = Eigen::MatrixXd::Zero(dim, dim);
}

Result<ConceptLearner> ConceptLearner::Create(const ConceptLearnerOptions& options,
                                              int dim,
                                              std::string name) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (dim < 1)
    return InvalidArgument(fmt::format("ConceptLearner dimension = {}; must be >= 1", dim));
  return ConceptLearner(options, dim, std::move(name));
}

Status ConceptLearner::CheckPoint(const Eigen::VectorXd& x) const {
  if (x.size() != dim_)
    return InvalidArgument(fmt::format(
        "dimension mismatch: concept set \"{}\" has {} features, the observation has {}",
        name_,
        dim_,
        x.size()));
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x(i)))
      return InvalidArgument(
          fmt::format("feature {} is {}; features must be finite numbers", i, x(i)));
  return Status::Ok();
}

Result<int> ConceptLearner::AddValue(const std::string& value) {
  if (text::Trim(value).empty())
    return InvalidArgument(
        fmt::format("concept set \"{}\": a value name must not be empty", name_));
  if (std::find(values_.begin(), values_.end(), value) != values_.end())
    return InvalidArgument(fmt::format(
        "concept set \"{}\" already has the value \"{}\"", name_, text::Printable(value)));
  CURIO_ASSIGN_OR_RETURN(OnlineKde kde, OnlineKde::Create(options_.kde, dim_));
  values_.push_back(value);
  models_.push_back(std::move(kde));
  return static_cast<int>(values_.size()) - 1;
}

Result<int> ConceptLearner::Find(const std::string& value) const {
  const auto it = std::find(values_.begin(), values_.end(), value);
  if (it != values_.end()) return static_cast<int>(it - values_.begin());
  std::string known;
  for (const std::string& v : values_) known += (known.empty() ? "" : ", ") + v;
  return NotFound(fmt::format("unknown value \"{}\" in concept set \"{}\" (known: {})",
                              text::Printable(value),
                              name_,
                              known.empty() ? "none" : known));
}

double ConceptLearner::total_samples() const {
  double n = 0.0;
  for (const OnlineKde& m : models_) n += m.effective_sample_count();
  return n;
}

void ConceptLearner::UpdateReference(const Eigen::VectorXd& x, double weight) {
  // Weighted Welford update of the pooled mean and scatter.
  ref_n_ += weight;
  const Eigen::VectorXd delta = x - ref_mean_;
  ref_mean_ += (weight / ref_n_) * delta;
  ref_m2_ += weight * delta * (x - ref_mean_).transpose();
}

Eigen::MatrixXd ConceptLearner::ReferenceCovariance() const {
  // Pooled covariance shrunk towards prior_variance * I by one pseudo-sample.
  const Eigen::MatrixXd prior = options_.prior_variance * Eigen::MatrixXd::Identity(dim_, dim_);
  Eigen::MatrixXd c = (ref_m2_ + prior) / (ref_n_ + 1.0);
  return 0.5 * (c + c.transpose());
}

Gaussian ConceptLearner::UnknownModel() const {
  const double s = options_.unknown_scale;
  return {1.0, ref_mean_, s * s * ReferenceCovariance()};
}

NegativeModel ConceptLearner::NegativeFor(int value) const {
  NegativeModel neg;
  const OnlineKde& pos = models_[static_cast<std::size_t>(value)];
  const double n_all = total_samples() + options_.unknown_pseudo_count;
  Gaussian gp = pos.SampleMoments();
  gp.cov += pos.bandwidth();
  double included = options_.unknown_pseudo_count;
  Mixture density;
  for (std::size_t c = 0; c < models_.size(); ++c) {
    if (static_cast<int>(c) == value || models_[c].empty()) continue;
    Gaussian go = models_[c].SampleMoments();
    go.cov += models_[c].bandwidth();
    Eigen::LLT<Eigen::MatrixXd> llt(gp.cov + go.cov);
    const double m2 = llt.matrixL().solve(gp.mean - go.mean).squaredNorm();
    if (m2 > 16.0) continue;  // pair_dist_struct.dist_th = 4^2
    const double nc = models_[c].effective_sample_count();
    for (const Gaussian& g : models_[c].Kde()) density.push_back({g.weight * nc, g.mean, g.cov});
    included += nc;
  }
  const Gaussian unk = UnknownModel();
  density.push_back({options_.unknown_pseudo_count, unk.mean, unk.cov});
  for (Gaussian& g : density) g.weight /= included;
  neg.density = std::move(density);
  neg.prior_positive = pos.effective_sample_count() / n_all;
  neg.prior_negative = included / n_all;
  return neg;
}

Status ConceptLearner::Learn(const Eigen::VectorXd& x, const std::string& value, double weight) {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  if (!(weight > 0.0) || !std::isfinite(weight))
    return InvalidArgument(fmt::format("learning weight = {}; must be > 0", weight));
  int idx = -1;
  if (Result<int> found = Find(value); found.ok()) {
    idx = *found;
  } else {
    CURIO_ASSIGN_OR_RETURN(idx, AddValue(value));
  }
  UpdateReference(x, weight);
  OnlineKde& model = models_[static_cast<std::size_t>(idx)];
  model.SetReferenceCovariance(ReferenceCovariance());
  NegativeModelFn negative;
  if (options_.discriminative) negative = [this, idx]() { return NegativeFor(idx); };
  CURIO_RETURN_IF_ERROR(model.Update(x, weight, negative));
  if (options_.feature_selection && ++learned_since_selection_ >= options_.selection_interval) {
    bool ready = models_.size() >= 2;
    for (const OnlineKde& m : models_)
      ready = ready && m.effective_sample_count() >= options_.min_samples_for_selection;
    if (ready) {
      SelectFeatures();
      learned_since_selection_ = 0;
    }
  }
  return Status::Ok();
}

Status ConceptLearner::Unlearn(const Eigen::VectorXd& x, const std::string& value) {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  CURIO_ASSIGN_OR_RETURN(int idx, Find(value));
  OnlineKde& model = models_[static_cast<std::size_t>(idx)];
  if (model.empty())
    return FailedPrecondition(fmt::format(
        "value \"{}\" of concept set \"{}\" has no examples to unlearn from", value, name_));
  const std::vector<Eigen::VectorXd> neg = {x};
  return model.Unlearn(neg);
}

Status ConceptLearner::Correct(const Eigen::VectorXd& x,
                               const std::string& wrong,
                               const std::string& right) {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  Result<int> wrong_found = Find(wrong);
  if (!wrong_found.ok()) return wrong_found.error().WithContext("correction");
  const int wrong_idx = *wrong_found;
  if (wrong == right)
    return InvalidArgument(fmt::format("correction names \"{}\" as both wrong and right", wrong));
  const ConceptPosterior post = PosteriorOf(x, models_);
  const Result<int> right_idx = Find(right);
  const std::vector<Eigen::VectorXd> neg = {x};
  for (std::size_t c = 0; c < models_.size(); ++c) {
    if (models_[c].empty() || (right_idx.ok() && static_cast<int>(c) == *right_idx)) continue;
    const bool also =
        right_idx.ok() &&
        post.probabilities[c] > 0.05 * post.probabilities[static_cast<std::size_t>(*right_idx)];
    if (static_cast<int>(c) == wrong_idx || also) CURIO_RETURN_IF_ERROR(models_[c].Unlearn(neg));
  }
  return Learn(x, right);
}

ConceptLearner::Evaluators ConceptLearner::EvaluatorsOf(const std::vector<OnlineKde>& models) const {
  Evaluators e;
  e.n_all = options_.unknown_pseudo_count;
  for (const OnlineKde& m : models) e.n_all += m.effective_sample_count();
  for (std::size_t c = 0; c < models.size(); ++c) {
    if (models[c].empty()) continue;
    e.values.push_back(static_cast<int>(c));
    e.log_prior.push_back(std::log(models[c].effective_sample_count() / e.n_all));
    e.kde.emplace_back(models[c].KdeMarginal(selected_));
  }
  e.unknown = MixtureEvaluator(Marginal({UnknownModel()}, selected_));
  e.log_prior_unknown = std::log(options_.unknown_pseudo_count / e.n_all);
  return e;
}

ConceptPosterior ConceptLearner::PosteriorOf(const Eigen::VectorXd& x,
                                             const std::vector<OnlineKde>& models) const {
  return PosteriorWith(x, EvaluatorsOf(models), models.size());
}

ConceptPosterior ConceptLearner::PosteriorWith(const Eigen::VectorXd& x, const Evaluators& e,
                                               std::size_t num_values) const {
  ConceptPosterior post;
  post.probabilities.assign(num_values, 0.0);
  const Eigen::VectorXd xs = Select(x, selected_);
  std::vector<double> logs;
  std::vector<int> who;
  for (std::size_t i = 0; i < e.values.size(); ++i) {
    logs.push_back(e.log_prior[i] + e.kde[i].LogDensity(xs));
    who.push_back(e.values[i]);
  }
  logs.push_back(e.log_prior_unknown + e.unknown.LogDensity(xs));
  who.push_back(-1);
  const double lse = LogSumExp(logs);
  post.unknown = 0.0;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const double p = std::exp(logs[i] - lse);
    if (who[i] < 0) {
      post.unknown = p;
    } else {
      post.probabilities[static_cast<std::size_t>(who[i])] = p;
    }
  }
  post.best = -1;
  post.best_probability = post.unknown;
  for (std::size_t c = 0; c < post.probabilities.size(); ++c) {
    if (post.probabilities[c] > post.best_probability) {
      post.best = static_cast<int>(c);
      post.best_probability = post.probabilities[c];
    }
  }
  post.uncertainty = Gini(post);
  return post;
}

Result<ConceptPosterior> ConceptLearner::Posterior(const Eigen::VectorXd& x) const {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  return PosteriorOf(x, models_);
}

Result<std::vector<ConceptPosterior>> ConceptLearner::Posteriors(
    std::span<const Eigen::VectorXd> xs) const {
  for (const Eigen::VectorXd& x : xs) CURIO_RETURN_IF_ERROR(CheckPoint(x));
  const Evaluators e = EvaluatorsOf(models_);
  std::vector<ConceptPosterior> out;
  out.reserve(xs.size());
  for (const Eigen::VectorXd& x : xs) out.push_back(PosteriorWith(x, e, models_.size()));
  return out;
}

Result<DecisionResult> ConceptLearner::Decide(const Eigen::VectorXd& x) const {
  CURIO_ASSIGN_OR_RETURN(ConceptPosterior post, Posterior(x));
  DecisionResult r;
  double top = 0.0;
  for (std::size_t c = 0; c < post.probabilities.size(); ++c) {
    if (post.probabilities[c] > top) {
      top = post.probabilities[c];
      r.value = static_cast<int>(c);
    }
  }
  r.polar_allowed = top >= options_.polar_allowed;
  r.autonomous_allowed = top >= options_.autonomous_allowed;
  r.answer = post.best < 0                    ? AnswerKind::kDontKnow
             : top >= options_.answer_certain ? AnswerKind::kCertain
             : top >= options_.answer_belief  ? AnswerKind::kBelief
                                              : AnswerKind::kDontKnow;
  const bool unknown_wins = post.best < 0;
  if (unknown_wins || post.uncertainty > options_.ask_uncertainty) {
    r.decision = (unknown_wins || top < options_.open_question_below) ? Decision::kAskOpen
                                                                      : Decision::kAskPolar;
  } else if (post.uncertainty < options_.autonomous_uncertainty) {
    r.decision = Decision::kUpdateAutonomously;
  } else {
    r.decision = Decision::kNothing;
  }
  return r;
}

Result<ObservationGain> ConceptLearner::InformationGain(const Eigen::VectorXd& x) const {
  CURIO_ASSIGN_OR_RETURN(ConceptPosterior base, Posterior(x));
  ObservationGain gain;
  double mass = 0.0, expected_h = 0.0;
  for (std::size_t j = 0; j < models_.size(); ++j) {
    const double pj = base.probabilities[j];
    if (!(pj > 0.0)) continue;
    std::vector<OnlineKde> look = models_;
    look[j].SetReferenceCovariance(ReferenceCovariance());
    CURIO_RETURN_IF_ERROR(look[j].UpdateWithoutCompression(x, 1.0));
    const ConceptPosterior after = PosteriorOf(x, look);
    gain.expected_kl += pj * Kl(after, base);
    expected_h += pj * after.uncertainty;
    mass += pj;
  }
  if (mass > 0.0) {
    gain.expected_kl /= mass;
    gain.gini_gain = base.uncertainty - expected_h / mass;
  }
  return gain;
}

std::vector<ModelGain> ConceptLearner::Introspect() const {
  std::vector<ModelGain> out;
  const Rng root(options_.seed);
  const int n = options_.introspection_samples_per_feature * static_cast<int>(selected_.size());
  for (std::size_t c = 0; c < models_.size(); ++c) {
    if (models_[c].empty()) continue;
    Rng rng = root.Stream(c);
    const Mixture kde = models_[c].Kde();
    std::vector<double> w;
    std::vector<Eigen::MatrixXd> chol;
    for (const Gaussian& g : kde) {
      w.push_back(g.weight);
      Eigen::LLT<Eigen::MatrixXd> llt(g.cov);
      chol.push_back(llt.matrixL());
    }
    int correct = 0;
    const Evaluators evaluators = EvaluatorsOf(models_);
    for (int s = 0; s < n; ++s) {
      const std::size_t k = rng.Categorical(w);
      Eigen::VectorXd z(dim_);
      for (int i = 0; i < dim_; ++i) z(i) = rng.Normal();
      const Eigen::VectorXd x = kde[k].mean + chol[k] * z;
      if (PosteriorWith(x, evaluators, models_.size()).best == static_cast<int>(c)) ++correct;
    }
    out.push_back({static_cast<int>(c), 1.0 - static_cast<double>(correct) / n});
  }
  std::stable_sort(out.begin(), out.end(), [](const ModelGain& a, const ModelGain& b) {
    return a.gain > b.gain;
  });
  return out;
}

std::vector<int> ConceptLearner::SelectFeatures() {
  std::vector<int> trained;
  for (std::size_t c = 0; c < models_.size(); ++c)
    if (!models_[c].empty()) trained.push_back(static_cast<int>(c));
  if (trained.size() < 2) return selected_;
  double n_all = 0.0;
  for (int c : trained) n_all += models_[static_cast<std::size_t>(c)].effective_sample_count();
  // Separability of a subset: prior-weighted mean pairwise Hellinger distance of the marginals.
  auto score = [&](const std::vector<int>& dims) {
    double num = 0.0, den = 0.0;
    for (std::size_t a = 0; a < trained.size(); ++a)
      for (std::size_t b = a + 1; b < trained.size(); ++b) {
        const OnlineKde& ma = models_[static_cast<std::size_t>(trained[a])];
        const OnlineKde& mb = models_[static_cast<std::size_t>(trained[b])];
        const double w =
            ma.effective_sample_count() * mb.effective_sample_count() / (n_all * n_all);
        num += w * UnscentedHellinger(ma.KdeMarginal(dims), mb.KdeMarginal(dims));
        den += w;
      }
    return den > 0.0 ? num / den : 0.0;
  };
  std::vector<int> chosen;
  double current = 0.0;
  for (;;) {
    int best_f = -1;
    double best_s = -1.0;
    for (int f = 0; f < dim_; ++f) {
      if (std::find(chosen.begin(), chosen.end(), f) != chosen.end()) continue;
      std::vector<int> trial = chosen;
      trial.push_back(f);
      std::sort(trial.begin(), trial.end());
      const double s = score(trial);
      if (s > best_s) {
        best_s = s;
        best_f = f;
      }
    }
    if (best_f < 0) break;
    if (!chosen.empty() && best_s - current < options_.min_selection_gain) break;
    chosen.push_back(best_f);
    current = best_s;
  }
  std::sort(chosen.begin(), chosen.end());
  selected_ = chosen;
  return selected_;
}

json::Json ConceptLearner::ToJson() const {
  const ConceptLearnerOptions& o = options_;
  json::Json j;
  j["format"] = "curio.kde.concept_learner";
  j["version"] = kLearnerVersion;
  j["name"] = name_;
  j["dim"] = dim_;
  j["options"] = {{"kde", internal::OptionsToJson(o.kde)},
                  {"discriminative", o.discriminative},
                  {"unknown_scale", o.unknown_scale},
                  {"unknown_pseudo_count", o.unknown_pseudo_count},
                  {"prior_variance", o.prior_variance},
                  {"autonomous_uncertainty", o.autonomous_uncertainty},
                  {"ask_uncertainty", o.ask_uncertainty},
                  {"open_question_below", o.open_question_below},
                  {"polar_allowed", o.polar_allowed},
                  {"autonomous_allowed", o.autonomous_allowed},
                  {"answer_certain", o.answer_certain},
                  {"answer_belief", o.answer_belief},
                  {"feature_selection", o.feature_selection},
                  {"min_samples_for_selection", o.min_samples_for_selection},
                  {"min_selection_gain", o.min_selection_gain},
                  {"selection_interval", o.selection_interval},
                  {"seed", o.seed},
                  {"introspection_samples_per_feature", o.introspection_samples_per_feature}};
  j["values"] = values_;
  json::Json models = json::Json::array();
  for (const OnlineKde& m : models_) models.push_back(m.ToJson());
  j["models"] = std::move(models);
  j["selected_features"] = selected_;
  j["reference"] = {{"n", ref_n_},
                    {"mean", internal::ToJsonArray(ref_mean_)},
                    {"m2", internal::ToJsonArray(ref_m2_)}};
  j["learned_since_selection"] = learned_since_selection_;
  return j;
}

Result<ConceptLearner> ConceptLearner::FromJson(const json::Json& j, const Location& where) {
  auto at = [&](std::string_view key) {
    Location l = where;
    l.field = json::Field(where.field, key);
    return l;
  };
  if (!j.is_object()) return InvalidData("expected a concept learner object", where);
  CURIO_ASSIGN_OR_RETURN(std::string format, json::GetString(j, "format", where));
  if (format != "curio.kde.concept_learner")
    return InvalidData(fmt::format("format \"{}\"; expected \"curio.kde.concept_learner\"",
                                   text::Printable(format)),
                       at("format"));
  CURIO_ASSIGN_OR_RETURN(std::int64_t version, json::GetInteger(j, "version", where));
  if (version != kLearnerVersion)
    return Unsupported(fmt::format("concept learner format version {}; this build reads version {}",
                                   version,
                                   kLearnerVersion),
                       at("version"));
  CURIO_ASSIGN_OR_RETURN(std::string name, json::GetString(j, "name", where));
  CURIO_ASSIGN_OR_RETURN(std::int64_t dim64, json::GetInteger(j, "dim", where));
  if (dim64 < 1 || dim64 > 100000)
    return InvalidData(fmt::format("dim = {}; must be in [1, 100000]", dim64), at("dim"));
  const int dim = static_cast<int>(dim64);
  CURIO_ASSIGN_OR_RETURN(const json::Json* jo, json::Member(j, "options", where));
  const Location ow = at("options");
  if (!jo->is_object()) return InvalidData("expected an object", ow);
  ConceptLearnerOptions o;
  CURIO_ASSIGN_OR_RETURN(const json::Json* jk, json::Member(*jo, "kde", ow));
  CURIO_ASSIGN_OR_RETURN(
      o.kde,
      internal::OptionsFromJson(*jk, {ow.file, ow.line, ow.column, json::Field(ow.field, "kde")}));
  CURIO_ASSIGN_OR_RETURN(o.discriminative, json::GetBool(*jo, "discriminative", ow));
  CURIO_ASSIGN_OR_RETURN(o.unknown_scale, json::GetNumber(*jo, "unknown_scale", ow));
  CURIO_ASSIGN_OR_RETURN(o.unknown_pseudo_count, json::GetNumber(*jo, "unknown_pseudo_count", ow));
  CURIO_ASSIGN_OR_RETURN(o.prior_variance, json::GetNumber(*jo, "prior_variance", ow));
  CURIO_ASSIGN_OR_RETURN(o.autonomous_uncertainty,
                         json::GetNumber(*jo, "autonomous_uncertainty", ow));
  CURIO_ASSIGN_OR_RETURN(o.ask_uncertainty, json::GetNumber(*jo, "ask_uncertainty", ow));
  CURIO_ASSIGN_OR_RETURN(o.open_question_below, json::GetNumber(*jo, "open_question_below", ow));
  CURIO_ASSIGN_OR_RETURN(o.polar_allowed, json::GetNumber(*jo, "polar_allowed", ow));
  CURIO_ASSIGN_OR_RETURN(o.autonomous_allowed, json::GetNumber(*jo, "autonomous_allowed", ow));
  CURIO_ASSIGN_OR_RETURN(o.answer_certain, json::GetNumber(*jo, "answer_certain", ow));
  CURIO_ASSIGN_OR_RETURN(o.answer_belief, json::GetNumber(*jo, "answer_belief", ow));
  CURIO_ASSIGN_OR_RETURN(o.feature_selection, json::GetBool(*jo, "feature_selection", ow));
  CURIO_ASSIGN_OR_RETURN(std::int64_t mins, json::GetInteger(*jo, "min_samples_for_selection", ow));
  o.min_samples_for_selection = static_cast<int>(std::clamp<std::int64_t>(mins, -1, 1 << 30));
  CURIO_ASSIGN_OR_RETURN(o.min_selection_gain, json::GetNumber(*jo, "min_selection_gain", ow));
  CURIO_ASSIGN_OR_RETURN(std::int64_t interval, json::GetInteger(*jo, "selection_interval", ow));
  o.selection_interval = static_cast<int>(std::clamp<std::int64_t>(interval, -1, 1 << 30));
  CURIO_ASSIGN_OR_RETURN(const json::Json* js, json::Member(*jo, "seed", ow));
  if (!js->is_number_unsigned() && !(js->is_number_integer() && js->get<std::int64_t>() >= 0))
    return InvalidData("expected a non-negative integer",
                       {ow.file, ow.line, ow.column, json::Field(ow.field, "seed")});
  o.seed = js->get<std::uint64_t>();
  CURIO_ASSIGN_OR_RETURN(std::int64_t ips,
                         json::GetInteger(*jo, "introspection_samples_per_feature", ow));
  o.introspection_samples_per_feature =
      static_cast<int>(std::clamp<std::int64_t>(ips, -1, 1 << 20));
  if (Status s = o.Validate(); !s.ok()) return InvalidData(s.message(), ow);
  ConceptLearner learner(o, dim, name);
  CURIO_ASSIGN_OR_RETURN(const json::Json* jv, json::Member(j, "values", where));
  CURIO_ASSIGN_OR_RETURN(const json::Json* jm, json::Member(j, "models", where));
  if (!jv->is_array() || !jm->is_array() || jv->size() != jm->size())
    return InvalidData("\"values\" and \"models\" must be arrays of equal length", at("values"));
  for (std::size_t i = 0; i < jv->size(); ++i) {
    if (!(*jv)[i].is_string())
      return InvalidData("expected string", at(fmt::format("values[{}]", i)));
    Result<OnlineKde> m = OnlineKde::FromJson((*jm)[i], at(fmt::format("models[{}]", i)));
    if (!m.ok()) return m.error();
    if (m->dim() != dim)
      return InvalidData(
          fmt::format("model dimension {} differs from the learner's {}", m->dim(), dim),
          at(fmt::format("models[{}]", i)));
    learner.values_.push_back((*jv)[i].get<std::string>());
    learner.models_.push_back(std::move(m).value());
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* jsel, json::Member(j, "selected_features", where));
  if (!jsel->is_array() || jsel->empty())
    return InvalidData("expected a non-empty array", at("selected_features"));
  learner.selected_.clear();
  for (const json::Json& f : *jsel) {
    if (!f.is_number_integer() || f.get<std::int64_t>() < 0 || f.get<std::int64_t>() >= dim)
      return InvalidData(fmt::format("feature indices must be integers in [0, {})", dim),
                         at("selected_features"));
    learner.selected_.push_back(f.get<int>());
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* jr, json::Member(j, "reference", where));
  const Location rw = at("reference");
  CURIO_ASSIGN_OR_RETURN(learner.ref_n_, json::GetNumber(*jr, "n", rw));
  CURIO_ASSIGN_OR_RETURN(learner.ref_mean_, internal::VectorFromJson(*jr, "mean", dim, rw));
  CURIO_ASSIGN_OR_RETURN(learner.ref_m2_, internal::MatrixFromJson(*jr, "m2", dim, rw));
  CURIO_ASSIGN_OR_RETURN(std::int64_t since, json::GetInteger(j, "learned_since_selection", where));
  learner.learned_since_selection_ = static_cast<int>(std::clamp<std::int64_t>(since, 0, 1 << 30));
  return learner;
}

Status SaveConceptLearner(const std::string& path,
                          const ConceptLearner& learner,
                          const InputScaling& scaling,
                          const AtomicWriteOptions& write) {
  json::Json j = learner.ToJson();
  if (!scaling.empty())
    j["input_scaling"] = {{"mean", internal::ToJsonArray(scaling.mean)},
                          {"sd", internal::ToJsonArray(scaling.sd)}};
  const std::string payload = json::Dump(j, 1) + "\n";
  const std::string header =
      fmt::format("{} {} fnv1a64:{}\n", kMagic, kLearnerVersion, Fnv1a64Hex(payload));
  return WriteFileAtomically(path, header + payload, write);
}

Result<ConceptLearner> LoadConceptLearner(const std::string& path, InputScaling* scaling) {
  CURIO_ASSIGN_OR_RETURN(std::string content, ReadFile(path));
  const std::size_t nl = content.find('\n');
  const std::string_view first = std::string_view(content).substr(0, nl);
  const std::vector<std::string_view> parts = text::Split(first, ' ');
  if (parts.size() != 3 || parts[0] != kMagic || !text::StartsWith(parts[2], "fnv1a64:"))
    return InvalidData(fmt::format("not a curio kde model file: first line \"{}\"; expected \"{} "
                                   "<version> fnv1a64:<hash>\"",
                                   text::Printable(first),
                                   kMagic),
                       Location{path, 1, 0, ""});
  const std::optional<long long> version = text::ParseInt(parts[1]);
  if (!version || *version != kLearnerVersion)
    return Unsupported(fmt::format("model file version \"{}\"; this build reads version {}",
                                   text::Printable(parts[1]),
                                   kLearnerVersion),
                       Location{path, 1, 0, ""});
  if (nl == std::string::npos)
    return InvalidData("truncated model file: nothing after the header line",
                       Location{path, 1, 0, ""});
  const std::string_view payload = std::string_view(content).substr(nl + 1);
  const std::string actual = Fnv1a64Hex(payload);
  if (parts[2].substr(8) != actual)
    return InvalidData(fmt::format("corrupt or truncated model file: content hash fnv1a64:{} does "
                                   "not match the header's {} ({} bytes of content)",
                                   actual,
                                   parts[2],
                                   payload.size()),
                       Location{path, 1, 0, ""});
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::Parse(payload, path, 2));
  const Location where{path, 0, 0, ""};
  CURIO_ASSIGN_OR_RETURN(ConceptLearner learner, ConceptLearner::FromJson(j, where));
  if (const auto it = j.find("input_scaling"); it != j.end()) {
    const Location sw{path, 0, 0, "input_scaling"};
    InputScaling s;
    CURIO_ASSIGN_OR_RETURN(s.mean, internal::VectorFromJson(*it, "mean", learner.dim(), sw));
    CURIO_ASSIGN_OR_RETURN(s.sd, internal::VectorFromJson(*it, "sd", learner.dim(), sw));
    if ((s.sd.array() <= 0.0).any()) return InvalidData("scale factors must be > 0", sw);
    if (scaling != nullptr) *scaling = std::move(s);
  }
  return learner;
}

}  // namespace curio::kde
