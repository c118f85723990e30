// SPDX-License-Identifier: MIT
#include "curio/kde/gaussian_mixture.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "curio/core/status.h"

namespace curio::kde {

double TotalWeight(const Mixture& m) {
  double s = 0.0;
  for (const Gaussian& g : m) s += g.weight;
  return s;
}

Gaussian MomentMatch(const Mixture& m) {
  CURIO_CHECK(!m.empty()) << "MomentMatch of an empty mixture";
  const double total = TotalWeight(m);
  CURIO_CHECK(total > 0.0) << "MomentMatch with total weight " << total;
  const Eigen::Index d = m.front().mean.size();
  Gaussian out;
  out.weight = total;
  out.mean = Eigen::VectorXd::Zero(d);
  for (const Gaussian& g : m) out.mean += (g.weight / total) * g.mean;
  out.cov = Eigen::MatrixXd::Zero(d, d);
  for (const Gaussian& g : m) {
    const Eigen::VectorXd dm = g.mean - out.mean;
    out.cov += (g.weight / total) * (g.cov + dm * dm.transpose());
  }
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  return out;
}

Mixture SplitInTwo(const Gaussian& g) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g.cov);
  const Eigen::Index d = g.mean.size();
  const double lambda = std::max(0.0, es.eigenvalues()(d - 1));
  const Eigen::VectorXd v = es.eigenvectors().col(d - 1);
  const Eigen::VectorXd offset = 0.5 * std::sqrt(lambda) * v;
  Eigen::MatrixXd cov = g.cov - 0.25 * lambda * v * v.transpose();
  cov = 0.5 * (cov + cov.transpose());
  return {Gaussian{0.5 * g.weight, g.mean + offset, cov},
          Gaussian{0.5 * g.weight, g.mean - offset, cov}};
}

Mixture Convolve(const Mixture& m, const Eigen::MatrixXd& extra) {
  Mixture out = m;
  for (Gaussian& g : out) g.cov += extra;
  return out;
}

Mixture Marginal(const Mixture& m, std::span<const int> dims) {
  Mixture out;
  out.reserve(m.size());
  const auto k = static_cast<Eigen::Index>(dims.size());
  for (const Gaussian& g : m) {
    Gaussian h;
    h.weight = g.weight;
    h.mean.resize(k);
    h.cov.resize(k, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      h.mean(a) = g.mean(dims[static_cast<std::size_t>(a)]);
      for (Eigen::Index b = 0; b < k; ++b)
        h.cov(a, b) = g.cov(dims[static_cast<std::size_t>(a)], dims[static_cast<std::size_t>(b)]);
    }
    out.push_back(std::move(h));
  }
  return out;
}

MixtureEvaluator::MixtureEvaluator(const Mixture& m) {
  if (m.empty()) return;
  dim_ = static_cast<int>(m.front().mean.size());
  const double log2pi = std::log(2.0 * std::numbers::pi);
  for (const Gaussian& g : m) {
    if (!(g.weight > 0.0)) continue;
    Eigen::LLT<Eigen::MatrixXd> llt(g.cov);
    if (llt.info() != Eigen::Success) {
      const double ridge = 1e-10 * std::max(g.cov.trace() / dim_, 1e-300);
      Eigen::MatrixXd c = g.cov;
      c.diagonal().array() += ridge;
      llt.compute(c);
      for (double scale = 10.0; llt.info() != Eigen::Success && scale < 1e30; scale *= 100.0) {
        c.diagonal().array() += ridge * scale;
        llt.compute(c);
      }
    }
    Eigen::MatrixXd l = llt.matrixL();
    double log_det = 0.0;
    for (int i = 0; i < dim_; ++i) log_det += 2.0 * std::log(l(i, i));
    means_.push_back(g.mean);
    chol_l_.push_back(std::move(l));
    log_norm_.push_back(std::log(g.weight) - 0.5 * dim_ * log2pi - 0.5 * log_det);
  }
}

void MixtureEvaluator::LogComponentDensities(const Eigen::VectorXd& x,
                                             std::vector<double>& out) const {
  out.resize(log_norm_.size());
  for (std::size_t j = 0; j < log_norm_.size(); ++j) {
    const Eigen::VectorXd z =
        chol_l_[j].triangularView<Eigen::Lower>().solve(x - means_[j]);
    out[j] = log_norm_[j] - 0.5 * z.squaredNorm();
  }
}

double MixtureEvaluator::LogDensity(const Eigen::VectorXd& x) const {
  thread_local std::vector<double> buf;
  LogComponentDensities(x, buf);
  return LogSumExp(buf);
}

double MixtureEvaluator::Density(const Eigen::VectorXd& x) const { return std::exp(LogDensity(x)); }

double LogSumExp(std::span<const double> values) {
  double mx = -std::numeric_limits<double>::infinity();
  for (double v : values) mx = std::max(mx, v);
  if (!std::isfinite(mx)) return mx;
  double s = 0.0;
  for (double v : values) s += std::exp(v - mx);
  return mx + std::log(s);
}

void SigmaPoints(const Mixture& m, std::vector<Eigen::VectorXd>& points,
                 std::vector<double>& weights) {
  points.clear();
  weights.clear();
  for (const Gaussian& g : m) {
    if (!(g.weight > 0.0)) continue;
    const Eigen::Index d = g.mean.size();
    const double kappa = std::max(0.0, 3.0 - static_cast<double>(d));
    const double dk = static_cast<double>(d) + kappa;
    if (kappa > 0.0) {
      points.push_back(g.mean);
      weights.push_back(g.weight * kappa / dk);
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g.cov);
    for (Eigen::Index k = 0; k < d; ++k) {
      const double lam = std::max(0.0, es.eigenvalues()(k));
      const Eigen::VectorXd off = std::sqrt(dk * lam) * es.eigenvectors().col(k);
      points.push_back(g.mean + off);
      weights.push_back(g.weight / (2.0 * dk));
      points.push_back(g.mean - off);
      weights.push_back(g.weight / (2.0 * dk));
    }
  }
}

double UnscentedHellinger(const Mixture& f1, const Mixture& f2) {
  Mixture f0;
  f0.reserve(f1.size() + f2.size());
  for (const Gaussian& g : f1) f0.push_back({0.5 * g.weight, g.mean, g.cov});
  for (const Gaussian& g : f2) f0.push_back({0.5 * g.weight, g.mean, g.cov});
  std::vector<Eigen::VectorXd> pts;
  std::vector<double> w;
  SigmaPoints(f0, pts, w);
  const MixtureEvaluator e0(f0), e1(f1), e2(f2);
  double sum = 0.0;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const double l0 = e0.LogDensity(pts[j]);
    if (!std::isfinite(l0)) continue;
    // (sqrt f1 - sqrt f2)^2 / f0 evaluated as (sqrt(f1/f0) - sqrt(f2/f0))^2 to avoid underflow.
    const double r1 = std::exp(0.5 * (e1.LogDensity(pts[j]) - l0));
    const double r2 = std::exp(0.5 * (e2.LogDensity(pts[j]) - l0));
    sum += w[j] * (r1 - r2) * (r1 - r2);
  }
  return std::sqrt(std::abs(0.5 * sum));
}

}  // namespace curio::kde
