// SPDX-License-Identifier: MIT
#include "curio/agent/kde_models.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <boost/math/distributions/chi_squared.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "curio/core/file.h"

namespace curio::agent {
namespace {
Eigen::VectorXd ToEigen(const std::vector<double>& x) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) v(static_cast<Eigen::Index>(i)) = x[i];
  return v;
}

// How typical x is of value `top` (index into the learner's values): the probability that a new
// member of `top` lies farther from its sample mean than x does, with the spread values show
// within themselves. W = pooled unbiased within-value covariance of the values learned from >= 2
// samples; a new member of a value with n samples deviates from their mean with covariance
// (1 + 1/n) W (Gaussian predictive), so d^2 = (x - mean)^T ((1 + 1/n) W)^-1 (x - mean) ~ chi^2_dim.
// A one-sample value's KDE posterior cannot tell this: its kernel width comes from the pooled
// covariance of *all* values, so an unnamed coke can still gets P(apple) = 0.999. 0 while no value
// has two samples (nothing yet shows how far members of one value lie apart).
double Typicality(const kde::ConceptLearner& l, int top, const Eigen::VectorXd& x) {
  const auto& models = l.models();
  const Eigen::Index d = x.size();
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(d, d);
  double dof = 0.0;
  for (const kde::OnlineKde& m : models) {
    const double n = m.effective_sample_count();
    if (n < 2.0) continue;
    w += (n - 1.0) * m.SampleMoments().cov;
    dof += n - 1.0;
  }
  if (dof <= 0.0) return 0.0;
  w /= dof;
  // Floor of a tenth of a feature unit per axis: a feature no value varies in must not make any
  // difference infinitely improbable.
  w += 0.01 * Eigen::MatrixXd::Identity(d, d);
  const kde::OnlineKde& m = models[static_cast<std::size_t>(top)];
  const double n = std::max(1.0, m.effective_sample_count());
  const Eigen::VectorXd diff = x - m.SampleMoments().mean;
  const Eigen::LLT<Eigen::MatrixXd> llt((1.0 + 1.0 / n) * w);
  if (llt.info() != Eigen::Success) return 0.0;  // spread not finite: nothing shows x typical
  const double d2 = llt.matrixL().solve(diff).squaredNorm();
  // Finite features far enough apart overflow d^2; boost's chi-square throws on infinity.
  if (!std::isfinite(d2)) return 0.0;
  return boost::math::cdf(
      boost::math::complement(boost::math::chi_squared(static_cast<double>(d)), d2));
}
}  // namespace

Status FeatureSpace::Validate() const {
  if (hue < -1) return InvalidArgument(fmt::format("FeatureSpace::hue = {}; must be >= -1", hue));
  for (std::size_t i = 0; i < unit.size(); ++i)
    if (!(unit[i] > 0.0) || !std::isfinite(unit[i]))
      return InvalidArgument(fmt::format("FeatureSpace::unit[{}] = {:g}; must be > 0", i, unit[i]));
  return Status::Ok();
}

Result<std::vector<double>> FeatureSpace::Map(const std::vector<double>& x) const {
  CURIO_RETURN_IF_ERROR(Validate());
  const std::size_t need =
      std::max(unit.size(), hue >= 0 ? static_cast<std::size_t>(hue) + 2 : std::size_t{0});
  if (x.size() < need)
    return InvalidArgument(
        fmt::format("feature vector of dimension {}; the feature space needs >= {}", x.size(), need));
  std::vector<double> y = x;
  if (hue >= 0) {
    const auto h = static_cast<std::size_t>(hue);
    const double angle = 2.0 * std::numbers::pi * x[h], sat = x[h + 1];
    y[h] = sat * std::cos(angle);
    y[h + 1] = sat * std::sin(angle);
  }
  for (std::size_t i = 0; i < unit.size(); ++i) y[i] /= unit[i];
  return y;
}

std::map<std::string, FeatureSpace> PerceptFeatureSpaces() {
  const std::vector<double> colour = {0.1, 0.1, 0.1};
  const std::vector<double> shape = {0.05, 0.05, 0.05, 0.5};
  // Neighbouring types differ in size by 1-3 cm (pepsi can and mug, ice tea and water bottle),
  // compact and elongated objects by 5 cm and more: a type's extents in units of 0.01 m (above
  // the simulated Kinect's few-mm error of an extent), its colour in the colour's units.
  std::vector<double> type = colour;
  type.insert(type.end(), {0.01, 0.01, 0.01, 0.5});
  return {{"colour", FeatureSpace{0, colour}},
          {"shape", FeatureSpace{-1, shape}},
          {"type", FeatureSpace{0, type}}};
}

kde::ConceptLearnerOptions PerceptLearnerOptions() {
  kde::ConceptLearnerOptions o;
  o.kde.null_regularizer = 0.2;
  return o;
}

Result<std::vector<double>> KdeModels::Space(const std::string& c,
                                             const std::vector<double>& x) const {
  auto it = spaces_.find(c);
  if (it == spaces_.end()) return x;
  auto y = it->second.Map(x);
  if (!y.ok()) return y.error().WithContext("concept " + c);
  return y;
}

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

Result<Recognition> KdeModels::Recognise(const std::string& c, const std::vector<double>& raw) {
  CURIO_ASSIGN_OR_RETURN(const std::vector<double> x, Space(c, raw));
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
    if (!r.ranked.empty() && it->second.values()[i] == r.ranked.front().first) {
      r.top_samples = it->second.models()[i].effective_sample_count();
      r.typicality = Typicality(it->second, static_cast<int>(i), v);
    }
  r.uncertainty = post.uncertainty;
  CURIO_ASSIGN_OR_RETURN(kde::ObservationGain g, it->second.InformationGain(v));
  r.gain = g.expected_kl;
  return r;
}

Status KdeModels::Learn(const std::string& c,
                        const std::vector<double>& raw,
                        const std::string& value) {
  CURIO_ASSIGN_OR_RETURN(const std::vector<double> x, Space(c, raw));
  CURIO_ASSIGN_OR_RETURN(kde::ConceptLearner * l, Get(c, x.size()));
  return l->Learn(ToEigen(x), value);
}

Status KdeModels::Unlearn(const std::string& c,
                          const std::vector<double>& raw,
                          const std::string& value) {
  CURIO_ASSIGN_OR_RETURN(const std::vector<double> x, Space(c, raw));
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
