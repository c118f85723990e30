// SPDX-License-Identifier: MIT
#pragma once
// Gaussian mixtures and the operations oKDE is built from (Kristan, Leonardis & Skočaj 2011,
// "Multivariate online kernel density estimation with Gaussian kernels", Pattern Recognition 44):
// evaluation, moment matching (their eq. 6), splitting a Gaussian in two along its principal axis,
// marginalisation onto a feature subset, and the unscented Hellinger distance (their §4.1).
#include <Eigen/Core>
#include <span>
#include <vector>

namespace curio::kde {

/// One weighted Gaussian N(mean, cov). cov may be singular (a Dirac delta has cov = 0).
struct Gaussian {
  double weight = 1.0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

using Mixture = std::vector<Gaussian>;

/// Total weight of a mixture.
double TotalWeight(const Mixture& m);

/// Moment-matched single Gaussian of the (weight-normalised) mixture; the result carries the total
/// weight: mu = sum w_j mu_j, Sigma = sum w_j (Sigma_j + mu_j mu_j^T) - mu mu^T.
/// Precondition: non-empty, positive total weight.
Gaussian MomentMatch(const Mixture& m);

/// Splits N(mu, Sigma) into two Gaussians of half the weight at mu +- 1/2 sqrt(lambda) v (principal
/// eigenpair) with common covariance Sigma - 1/4 lambda v v^T, preserving the first two moments.
Mixture SplitInTwo(const Gaussian& g);

/// Returns `m` with `extra` added to every covariance (e.g. the kernel bandwidth H).
Mixture Convolve(const Mixture& m, const Eigen::MatrixXd& extra);

/// Marginal of the mixture on the feature indices `dims` (exact for Gaussians).
Mixture Marginal(const Mixture& m, std::span<const int> dims);

/// A mixture prepared for fast repeated evaluation (Cholesky factors of every covariance).
/// Covariances must be positive definite; a non-PD one is regularised by a relative ridge of
/// 1e-10 * trace / d (documented fallback; never produces NaN). Component j of the evaluator is
/// component j of the mixture (a weight <= 0 gives log density -inf).
class MixtureEvaluator {
 public:
  MixtureEvaluator() = default;
  explicit MixtureEvaluator(const Mixture& m);
  /// log p(x) = log sum_j w_j N(x; mu_j, Sigma_j); -inf for an empty mixture.
  double LogDensity(const Eigen::VectorXd& x) const;
  double Density(const Eigen::VectorXd& x) const;
  /// log of each component's weighted density, for log-sum-exp by the caller.
  void LogComponentDensities(const Eigen::VectorXd& x, std::vector<double>& out) const;
  /// Batch forms for the points in the columns of `points` (one triangular solve per component
  /// for all points): out(p, j) = log w_j N(x_p; mu_j, Sigma_j), and log p(x_p).
  void LogComponentDensities(const Eigen::MatrixXd& points, Eigen::MatrixXd& out) const;
  void LogDensities(const Eigen::MatrixXd& points, Eigen::VectorXd& out) const;
  /// Lower Cholesky factor of component j's covariance (a matrix square root: its columns give
  /// the component's sigma points).
  const Eigen::MatrixXd& cholesky(int j) const { return chol_l_[static_cast<std::size_t>(j)]; }
  const Eigen::VectorXd& mean(int j) const { return means_[static_cast<std::size_t>(j)]; }
  int size() const { return static_cast<int>(log_norm_.size()); }
  int dim() const { return dim_; }

 private:
  int dim_ = 0;
  std::vector<Eigen::VectorXd> means_;
  std::vector<Eigen::MatrixXd> chol_l_;  // lower Cholesky factor of each covariance
  std::vector<double> log_norm_;         // log w_j - d/2 log 2pi - 1/2 log|Sigma_j|
};

/// log-sum-exp of values (-inf for empty).
double LogSumExp(std::span<const double> values);

/// Sigma points of every component of `m` with their weights (component weight times the
/// unscented weights kappa/(d+kappa) for the centre and 1/(2(d+kappa)) for mu +- sqrt(d+kappa) l_k,
/// kappa = max(0, 3-d), l_k the columns of a square root L L^T = Sigma: the lower Cholesky factor,
/// which matches the first two moments like the eigen-decomposition sqrt(lambda_k) u_k of Kristan
/// et al. 2011 §4.1 at a third of the cost; Julier & Uhlmann 2004 admit any square root); points of
/// zero weight are left out.
void SigmaPoints(const Mixture& m, std::vector<Eigen::VectorXd>& points,
                 std::vector<double>& weights);

/// The unscented sigma points of N(mean, L L^T) as columns (centre first when kappa > 0) and their
/// weights (summing to 1).
void UnscentedPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& chol_l,
                     Eigen::MatrixXd& points, Eigen::VectorXd& weights);

/// Unscented Hellinger distance sqrt(1/2 int (sqrt f1 - sqrt f2)^2) with the proposal
/// f0 = (f1 + f2)/2 (Kristan et al. 2011 §4.1). Weights are used as given (not renormalised), which
/// is the "weighted" variant used by compression for sub-mixtures. Covariances must be PD.
double UnscentedHellinger(const Mixture& f1, const Mixture& f2);

}  // namespace curio::kde
