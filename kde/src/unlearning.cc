// SPDX-License-Identifier: MIT
// Unlearning with negative examples (Kristan, Skočaj & Leonardis 2010, §3; kdeUnlearnKde.m):
// target p^(x) ∝ p(x) (1 - p_neg(x) / max p_neg), components that overlap the negatives crumbled
// into narrower pieces, then the weights refit on the simplex by minimising the L2 distance
// ||sum_i w_i phi_i - p^||^2 = w^T C w - 2 w^T P + const.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "curio/kde/online_kde.h"
#include "internal.h"

namespace curio::kde {
namespace {

// Replaces N(mu, S) by 1 + 2a pieces along its a <= 2 principal axes, offsets +-sqrt(0.375 p lambda)
// and covariance S - 0.75 sum lambda v v^T: same mean and covariance, each piece half as wide along
// those axes (selectiveCrumbleKDE_onlyneg.m, scaleStd 0.5).
std::vector<Component> Crumble(const Component& c) {
  const Eigen::Index d = c.mean.size();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(c.cov);
  const int axes = d >= 2 ? 2 : 1;
  const int pieces = 1 + 2 * axes;
  Eigen::MatrixXd cov = c.cov;
  std::vector<Eigen::VectorXd> offsets;
  for (int a = 0; a < axes; ++a) {
    const double lam = std::max(0.0, es.eigenvalues()(d - 1 - a));
    const Eigen::VectorXd v = es.eigenvectors().col(d - 1 - a);
    cov -= 0.75 * lam * v * v.transpose();
    offsets.push_back(std::sqrt(0.375 * pieces * lam) * v);
  }
  cov = 0.5 * (cov + cov.transpose());
  std::vector<Component> out;
  auto add = [&](const Eigen::VectorXd& mean) {
    Component p;
    p.weight = c.weight / pieces;
    p.mean = mean;
    p.cov = cov;
    p.detail = {{1.0, mean, cov}};
    out.push_back(std::move(p));
  };
  add(c.mean);
  for (const Eigen::VectorXd& o : offsets) {
    add(c.mean + o);
    add(c.mean - o);
  }
  return out;
}

}  // namespace

Status OnlineKde::Unlearn(std::span<const Eigen::VectorXd> negatives,
                          const UnlearnOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (negatives.empty()) return InvalidArgument("Unlearn needs at least one negative example");
  for (const Eigen::VectorXd& x : negatives) CURIO_RETURN_IF_ERROR(CheckPoint(x));
  if (components_.empty())
    return FailedPrecondition("cannot unlearn from an empty model (no positive examples yet)");
  const Eigen::MatrixXd& h = bandwidth_;
  const double s = options.negative_bandwidth_scale;
  const Eigen::MatrixXd hn = s * s * h;

  // 1. Crumble broad components that overlap a negative.
  std::vector<Component> comps;
  const double r2 = options.crumble_mahalanobis * options.crumble_mahalanobis;
  for (const Component& c : components_) {
    bool overlaps = false;
    if (c.cov.trace() > 0.1 * h.trace()) {
      Eigen::LLT<Eigen::MatrixXd> llt(c.cov + h);
      for (const Eigen::VectorXd& x : negatives)
        overlaps = overlaps || llt.matrixL().solve(x - c.mean).squaredNorm() < r2;
    }
    if (overlaps) {
      for (Component& p : Crumble(c)) comps.push_back(std::move(p));
    } else {
      comps.push_back(c);
    }
  }

  // 2. Negative density psi = (1/n) sum N(x_n, H_neg) and its maximum over the negatives.
  const auto nneg = static_cast<double>(negatives.size());
  double log_max_neg = -std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& xa : negatives) {
    std::vector<double> terms;
    for (const Eigen::VectorXd& xb : negatives)
      terms.push_back(internal::LogGaussianAtZero(xa - xb, hn) - std::log(nneg));
    log_max_neg = std::max(log_max_neg, LogSumExp(terms));
  }
  const double inv_max_neg = std::exp(-log_max_neg);

  // 3. Quadratic program in the weights of the KDE-level components phi_i = N(mu_i, S_i + H).
  const std::size_t m = comps.size();
  std::vector<Eigen::MatrixXd> sk(m);
  for (std::size_t i = 0; i < m; ++i) sk[i] = comps[i].cov + h;
  Eigen::VectorXd alpha(static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) alpha(static_cast<Eigen::Index>(i)) = comps[i].weight;
  alpha /= alpha.sum();
  Eigen::MatrixXd cmat(m, m);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i; j < m; ++j) {
      const double v =
          std::exp(internal::LogGaussianAtZero(comps[i].mean - comps[j].mean, sk[i] + sk[j]));
      cmat(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v;
      cmat(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = v;
    }
  // Products phi_k psi_n = z_kn N(m_kn, V_kn) with V = S (S + Hn)^-1 Hn, m = mu + S (S+Hn)^-1 (x-mu).
  struct Product {
    std::size_t k;
    double z;
    Eigen::VectorXd mean;
    Eigen::MatrixXd cov;
  };
  std::vector<Product> products;
  double removed_mass = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    for (const Eigen::VectorXd& x : negatives) {
      const Eigen::MatrixXd sum = sk[k] + hn;
      Eigen::LLT<Eigen::MatrixXd> llt(sum);
      const Eigen::MatrixXd gain = llt.solve(sk[k].transpose()).transpose();  // S (S+Hn)^-1
      Product p;
      p.k = k;
      p.z = std::exp(internal::LogGaussianAtZero(comps[k].mean - x, sum)) / nneg;
      p.mean = comps[k].mean + gain * (x - comps[k].mean);
      p.cov = gain * hn;
      p.cov = 0.5 * (p.cov + p.cov.transpose());
      removed_mass += alpha(static_cast<Eigen::Index>(k)) * p.z * inv_max_neg;
      products.push_back(std::move(p));
    }
  }
  const double mass = std::max(1e-12, 1.0 - removed_mass);
  Eigen::VectorXd pvec = cmat * alpha;
  for (std::size_t i = 0; i < m; ++i) {
    double sub = 0.0;
    for (const Product& p : products)
      sub += alpha(static_cast<Eigen::Index>(p.k)) * p.z * inv_max_neg *
             std::exp(internal::LogGaussianAtZero(comps[i].mean - p.mean, sk[i] + p.cov));
    pvec(static_cast<Eigen::Index>(i)) -= sub;
  }
  pvec /= mass;
  // Accelerated projected gradient (FISTA) on the simplex; the objective is convex.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cmat, Eigen::EigenvaluesOnly);
  const double lip = 2.0 * std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Eigen::VectorXd w = alpha, y = alpha;
  double t = 1.0;
  for (int it = 0; it < options.max_weight_iterations; ++it) {
    const Eigen::VectorXd grad = 2.0 * (cmat * y - pvec);
    const Eigen::VectorXd next = internal::ProjectToSimplex(y - grad / lip);
    const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    y = next + ((t - 1.0) / t_next) * (next - w);
    const double change = (next - w).lpNorm<Eigen::Infinity>();
    w = next;
    t = t_next;
    if (change < 1e-13) break;
  }
  std::vector<Component> kept;
  for (std::size_t i = 0; i < m; ++i) {
    const double wi = w(static_cast<Eigen::Index>(i));
    if (wi < 1e-8) continue;
    comps[i].weight = wi;
    kept.push_back(std::move(comps[i]));
  }
  double total = 0.0;
  for (const Component& c : kept) total += c.weight;
  for (Component& c : kept) c.weight /= total;
  components_ = std::move(kept);
  return Status::Ok();
}

}  // namespace curio::kde
