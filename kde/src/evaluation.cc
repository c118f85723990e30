// SPDX-License-Identifier: MIT
#include "curio/kde/evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include <Eigen/Eigenvalues>

#include <ctime>

#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "curio/kde/gaussian_mixture.h"

namespace curio::kde {

BatchKde BatchKde::WithBandwidth(const std::vector<Eigen::VectorXd>& points, double h) {
  BatchKde k;
  k.points_ = points;
  k.h_ = h;
  return k;
}

double BatchKde::LogDensity(const Eigen::VectorXd& x) const {
  const auto d = static_cast<double>(x.size());
  std::vector<double> terms;
  terms.reserve(points_.size());
  const double norm = -0.5 * d * std::log(2.0 * std::numbers::pi * h_ * h_) -
                      std::log(static_cast<double>(points_.size()));
  for (const Eigen::VectorXd& p : points_)
    terms.push_back(norm - 0.5 * (x - p).squaredNorm() / (h_ * h_));
  return LogSumExp(terms);
}

BatchKde BatchKde::Fit(const std::vector<Eigen::VectorXd>& points, std::vector<double> grid,
                       int folds, std::uint64_t seed) {
  if (grid.empty()) {
    for (int i = 0; i < 30; ++i)
      grid.push_back(std::exp(std::log(0.03) + (std::log(5.0) - std::log(0.03)) * i / 29.0));
  }
  const std::size_t n = points.size();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  rng.Shuffle(order);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(std::max(folds, 2)), n);
  std::vector<int> fold(n);
  for (std::size_t i = 0; i < n; ++i) fold[static_cast<std::size_t>(order[i])] = static_cast<int>(i % k);
  double best_h = grid.front(), best = -std::numeric_limits<double>::infinity();
  for (double h : grid) {
    double score = 0.0;
    for (std::size_t f = 0; f < k && n >= 2; ++f) {
      std::vector<Eigen::VectorXd> tr, te;
      for (std::size_t i = 0; i < n; ++i) (static_cast<std::size_t>(fold[i]) == f ? te : tr).push_back(points[i]);
      if (tr.empty()) continue;
      const BatchKde m = WithBandwidth(tr, h);
      for (const Eigen::VectorXd& x : te) score += m.LogDensity(x);
    }
    if (score > best) {
      best = score;
      best_h = h;
    }
  }
  return WithBandwidth(points, best_h);
}

double BatchKdeAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                        const Split& split, int num_classes, std::uint64_t seed) {
  std::vector<BatchKde> models;
  std::vector<double> log_prior;
  for (int c = 0; c < num_classes; ++c) {
    std::vector<Eigen::VectorXd> pts;
    for (int r : split.train)
      if (y[static_cast<std::size_t>(r)] == c) pts.push_back(x[static_cast<std::size_t>(r)]);
    log_prior.push_back(pts.empty() ? -std::numeric_limits<double>::infinity()
                                    : std::log(static_cast<double>(pts.size()) / static_cast<double>(split.train.size())));
    models.push_back(pts.empty() ? BatchKde() : BatchKde::Fit(pts, {}, 5, seed));
  }
  int correct = 0;
  for (int r : split.test) {
    int best = -1;
    double bl = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < num_classes; ++c) {
      if (!std::isfinite(log_prior[static_cast<std::size_t>(c)])) continue;
      const double l = log_prior[static_cast<std::size_t>(c)] +
                       models[static_cast<std::size_t>(c)].LogDensity(x[static_cast<std::size_t>(r)]);
      if (l > bl) {
        bl = l;
        best = c;
      }
    }
    correct += best == y[static_cast<std::size_t>(r)];
  }
  return split.test.empty() ? 0.0 : static_cast<double>(correct) / static_cast<double>(split.test.size());
}

double GaussianNbAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                          const Split& split, int num_classes) {
  const Eigen::Index d = x.front().size();
  std::vector<Eigen::VectorXd> mean(static_cast<std::size_t>(num_classes), Eigen::VectorXd::Zero(d));
  std::vector<Eigen::VectorXd> var(static_cast<std::size_t>(num_classes), Eigen::VectorXd::Zero(d));
  std::vector<double> count(static_cast<std::size_t>(num_classes), 0.0);
  for (int r : split.train) {
    const auto c = static_cast<std::size_t>(y[static_cast<std::size_t>(r)]);
    mean[c] += x[static_cast<std::size_t>(r)];
    count[c] += 1.0;
  }
  for (int c = 0; c < num_classes; ++c)
    if (count[static_cast<std::size_t>(c)] > 0) mean[static_cast<std::size_t>(c)] /= count[static_cast<std::size_t>(c)];
  double max_var = 0.0;
  for (int r : split.train) {
    const auto c = static_cast<std::size_t>(y[static_cast<std::size_t>(r)]);
    var[c] += (x[static_cast<std::size_t>(r)] - mean[c]).array().square().matrix();
  }
  for (int c = 0; c < num_classes; ++c) {
    const auto cc = static_cast<std::size_t>(c);
    if (count[cc] > 0) var[cc] /= count[cc];
    max_var = std::max(max_var, var[cc].maxCoeff());
  }
  const double eps = 1e-9 * std::max(max_var, 1e-300);  // sklearn var_smoothing
  int correct = 0;
  for (int r : split.test) {
    int best = -1;
    double bl = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < num_classes; ++c) {
      const auto cc = static_cast<std::size_t>(c);
      if (count[cc] == 0) continue;
      const Eigen::ArrayXd v = var[cc].array() + eps;
      const Eigen::ArrayXd z = x[static_cast<std::size_t>(r)].array() - mean[cc].array();
      const double l = std::log(count[cc] / static_cast<double>(split.train.size())) -
                       0.5 * ((2.0 * std::numbers::pi * v).log() + z.square() / v).sum();
      if (l > bl) {
        bl = l;
        best = c;
      }
    }
    correct += best == y[static_cast<std::size_t>(r)];
  }
  return split.test.empty() ? 0.0 : static_cast<double>(correct) / static_cast<double>(split.test.size());
}

double NearestNeighbourAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                                const Split& split, int num_classes, int k) {
  int correct = 0;
  std::vector<std::pair<double, int>> dist;
  for (int r : split.test) {
    dist.clear();
    for (int t : split.train)
      dist.emplace_back((x[static_cast<std::size_t>(r)] - x[static_cast<std::size_t>(t)]).squaredNorm(),
                        y[static_cast<std::size_t>(t)]);
    const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 1)), dist.size());
    if (kk == 0) continue;
    std::partial_sort(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(kk), dist.end());
    std::vector<int> votes(static_cast<std::size_t>(num_classes), 0);
    int best = dist[0].second;
    for (std::size_t i = 0; i < kk; ++i) {
      const int c = dist[i].second;
      if (++votes[static_cast<std::size_t>(c)] > votes[static_cast<std::size_t>(best)]) best = c;
    }
    correct += best == y[static_cast<std::size_t>(r)];
  }
  return split.test.empty() ? 0.0 : static_cast<double>(correct) / static_cast<double>(split.test.size());
}

NearestColourResult NearestColour(const Eigen::Vector3d& pixel,
                                  const std::vector<ColourPrototype>& prototypes) {
  NearestColourResult r;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < prototypes.size(); ++i) {
    const double s = (pixel - prototypes[i].rgb).squaredNorm();
    r.squared_sums.push_back(s);
    if (s < best) {
      best = s;
      r.index = static_cast<int>(i);
    }
  }
  return r;
}

namespace {
// CPU time of the calling thread: per-update costs on a shared machine, unaffected by other load.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
    m = 0.5 * (m + lo);
  }
  return m;
}

std::vector<Eigen::VectorXd> PrepareFeatures(const Dataset& data, const Split& split,
                                             const StreamOptions& options, InputScaling* scaling) {
  Standardizer z;
  if (options.standardize) {
    z = Standardizer::Fit(data, split.train);
    if (scaling != nullptr) *scaling = {z.mean, z.sd};
  } else {
    z.mean = Eigen::VectorXd::Zero(data.dim());
    z.sd = Eigen::VectorXd::Ones(data.dim());
  }
  std::vector<Eigen::VectorXd> xs;
  xs.reserve(data.x.size());
  for (const Eigen::VectorXd& x : data.x) xs.push_back(z.Apply(x));
  if (options.pca_dims > 0 && options.pca_dims < data.dim() && !split.train.empty()) {
    // Principal axes of the training rows (covariance eigenvectors, largest first).
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(data.dim());
    for (int r : split.train) mean += xs[static_cast<std::size_t>(r)];
    mean /= static_cast<double>(split.train.size());
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(data.dim(), data.dim());
    for (int r : split.train) {
      const Eigen::VectorXd dx = xs[static_cast<std::size_t>(r)] - mean;
      cov.noalias() += dx * dx.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov / static_cast<double>(split.train.size()));
    const Eigen::MatrixXd basis =
        es.eigenvectors().rightCols(options.pca_dims).rowwise().reverse().transpose();
    for (Eigen::VectorXd& x : xs) x = basis * (x - mean);
  }
  return xs;
}

Result<StreamResult> RunStream(const ConceptLearnerOptions& learner_options, const Dataset& data,
                               const StreamOptions& options, ConceptLearner* trained,
                               const StreamCheckpoint* checkpoint) {
  if (!(options.test_fraction > 0.0 && options.test_fraction < 1.0))
    return InvalidArgument(fmt::format("StreamOptions::test_fraction = {}; must be in (0, 1)",
                                       options.test_fraction));
  if (options.max_per_class < 0)
    return InvalidArgument(fmt::format("StreamOptions::max_per_class = {}; must be >= 0",
                                       options.max_per_class));
  if (options.pca_dims < 0)
    return InvalidArgument(
        fmt::format("StreamOptions::pca_dims = {}; must be >= 0", options.pca_dims));
  if (data.size() == 0) return InvalidArgument("empty data set");
  const Split split = StratifiedSplit(data.y, options.test_fraction, options.seed);
  StreamResult res;
  const std::vector<Eigen::VectorXd> xs = PrepareFeatures(data, split, options, &res.scaling);
  const int dim = static_cast<int>(xs.front().size());
  std::vector<int> order = split.train;
  Rng rng(options.seed, 1);
  rng.Shuffle(order);
  if (options.max_per_class > 0) {
    std::vector<int> taken(data.class_names.size(), 0), kept;
    for (int r : order)
      if (taken[static_cast<std::size_t>(data.y[static_cast<std::size_t>(r)])]++ < options.max_per_class)
        kept.push_back(r);
    order = std::move(kept);
  }
  CURIO_ASSIGN_OR_RETURN(ConceptLearner learner, ConceptLearner::Create(learner_options, dim, "class"));
  for (const std::string& name : data.class_names) CURIO_RETURN_IF_ERROR(learner.AddValue(name).error());
  std::size_t start = 0;
  if (checkpoint != nullptr && checkpoint->resume != nullptr) {
    if (checkpoint->position < 0 || checkpoint->position > static_cast<int>(order.size()) ||
        checkpoint->resume->dim() != dim)
      return InvalidArgument(fmt::format(
          "checkpoint at sample {} of {} with {} features does not fit this stream ({} features)",
          checkpoint->position, order.size(), checkpoint->resume->dim(), dim));
    learner = *checkpoint->resume;
    start = static_cast<std::size_t>(checkpoint->position);
  }
  res.train_size = static_cast<int>(order.size());
  res.test_size = static_cast<int>(split.test.size());
  for (std::size_t i = start; i < order.size(); ++i) {
    const int r = order[i];
    const Eigen::VectorXd& x = xs[static_cast<std::size_t>(r)];
    const std::string& name = data.class_names[static_cast<std::size_t>(data.y[static_cast<std::size_t>(r)])];
    Timer t;
    const double cpu0 = ThreadCpuSeconds();
    CURIO_RETURN_IF_ERROR(learner.Learn(x, name));
    res.update_us.push_back((ThreadCpuSeconds() - cpu0) * 1e6);
    res.update_wall_us.push_back(t.ElapsedSeconds() * 1e6);
    const int done = static_cast<int>(i + 1);
    if (checkpoint != nullptr && checkpoint->every > 0 && checkpoint->save &&
        done % checkpoint->every == 0 && done < static_cast<int>(order.size()))
      CURIO_RETURN_IF_ERROR(checkpoint->save(done, learner));
  }
  int correct = 0, correct_u = 0, unknown = 0;
  std::vector<Eigen::VectorXd> test_x;
  test_x.reserve(split.test.size());
  for (int r : split.test) test_x.push_back(xs[static_cast<std::size_t>(r)]);
  CURIO_ASSIGN_OR_RETURN(const std::vector<ConceptPosterior> posts, learner.Posteriors(test_x));
  for (std::size_t t = 0; t < split.test.size(); ++t) {
    const int r = split.test[t];
    const ConceptPosterior& p = posts[t];
    int arg = -1;
    double best = -1.0;
    for (std::size_t c = 0; c < p.probabilities.size(); ++c)
      if (p.probabilities[c] > best) {
        best = p.probabilities[c];
        arg = static_cast<int>(c);
      }
    const int truth = data.y[static_cast<std::size_t>(r)];
    correct += arg == truth;
    correct_u += p.best == truth;
    unknown += p.best < 0;
    res.predictions.push_back(p.best);
  }
  const double nt = std::max<double>(1.0, static_cast<double>(split.test.size()));
  res.accuracy = correct / nt;
  res.accuracy_with_unknown = correct_u / nt;
  res.unknown_rate = unknown / nt;
  for (const OnlineKde& m : learner.models()) res.components.push_back(m.num_components());
  res.median_update_us = Median(res.update_us);
  res.median_update_wall_us = Median(res.update_wall_us);
  if (!res.update_us.empty()) {
    res.mean_update_us = std::accumulate(res.update_us.begin(), res.update_us.end(), 0.0) /
                         static_cast<double>(res.update_us.size());
    res.max_update_us = *std::max_element(res.update_us.begin(), res.update_us.end());
  }
  if (trained != nullptr) *trained = std::move(learner);
  return res;
}

}  // namespace curio::kde
