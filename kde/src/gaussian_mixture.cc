// SPDX-License-Identifier: MIT
#include "curio/kde/gaussian_mixture.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "curio/core/status.h"
#include "internal.h"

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

namespace internal {

double RobustCholesky(const Eigen::MatrixXd& cov, Eigen::MatrixXd& chol_l) {
  const Eigen::Index d = cov.rows();
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) {
    const double ridge = 1e-10 * std::max(cov.trace() / static_cast<double>(d), 1e-300);
    Eigen::MatrixXd c = cov;
    c.diagonal().array() += ridge;
    llt.compute(c);
    for (double scale = 10.0; llt.info() != Eigen::Success && scale < 1e30; scale *= 100.0) {
      c.diagonal().array() += ridge * scale;
      llt.compute(c);
    }
  }
  chol_l = llt.matrixL();
  double log_det = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) log_det += 2.0 * std::log(chol_l(i, i));
  return log_det;
}

}  // namespace internal

MixtureEvaluator::MixtureEvaluator(const Mixture& m) {
  if (m.empty()) return;
  dim_ = static_cast<int>(m.front().mean.size());
  const double log2pi = std::log(2.0 * std::numbers::pi);
  means_.reserve(m.size());
  chol_l_.reserve(m.size());
  log_norm_.reserve(m.size());
  for (const Gaussian& g : m) {
    Eigen::MatrixXd l;
    const double log_det = internal::RobustCholesky(g.cov, l);
    means_.push_back(g.mean);
    chol_l_.push_back(std::move(l));
    log_norm_.push_back(g.weight > 0.0
                            ? std::log(g.weight) - 0.5 * dim_ * log2pi - 0.5 * log_det
                            : -std::numeric_limits<double>::infinity());
  }
}

void MixtureEvaluator::LogComponentDensities(const Eigen::VectorXd& x,
                                             std::vector<double>& out) const {
  out.resize(log_norm_.size());
  thread_local Eigen::VectorXd z;
  for (std::size_t j = 0; j < log_norm_.size(); ++j) {
    z = x - means_[j];
    chol_l_[j].triangularView<Eigen::Lower>().solveInPlace(z);
    out[j] = log_norm_[j] - 0.5 * z.squaredNorm();
  }
}

void MixtureEvaluator::LogComponentDensities(const Eigen::MatrixXd& points,
                                             Eigen::MatrixXd& out) const {
  out.resize(points.cols(), static_cast<Eigen::Index>(log_norm_.size()));
  thread_local Eigen::MatrixXd z;
  for (std::size_t j = 0; j < log_norm_.size(); ++j) {
    z = points.colwise() - means_[j];
    chol_l_[j].triangularView<Eigen::Lower>().solveInPlace(z);
    out.col(static_cast<Eigen::Index>(j)) =
        (log_norm_[j] - 0.5 * z.colwise().squaredNorm().array()).transpose();
  }
}

void MixtureEvaluator::LogDensities(const Eigen::MatrixXd& points, Eigen::VectorXd& out) const {
  thread_local Eigen::MatrixXd comps;
  LogComponentDensities(points, comps);
  out.resize(points.cols());
  for (Eigen::Index p = 0; p < points.cols(); ++p) {
    const double mx = comps.row(p).maxCoeff();
    out(p) = std::isfinite(mx) ? mx + std::log((comps.row(p).array() - mx).exp().sum()) : mx;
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

void UnscentedPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& chol_l,
                     Eigen::MatrixXd& points, Eigen::VectorXd& weights) {
  const Eigen::Index d = mean.size();
  const double kappa = std::max(0.0, 3.0 - static_cast<double>(d));
  const double dk = static_cast<double>(d) + kappa;
  const Eigen::Index centre = kappa > 0.0 ? 1 : 0;
  points.resize(d, 2 * d + centre);
  weights.resize(2 * d + centre);
  if (centre) {
    points.col(0) = mean;
    weights(0) = kappa / dk;
  }
  const double s = std::sqrt(dk);
  for (Eigen::Index k = 0; k < d; ++k) {
    points.col(centre + 2 * k) = mean + s * chol_l.col(k);
    points.col(centre + 2 * k + 1) = mean - s * chol_l.col(k);
    weights(centre + 2 * k) = weights(centre + 2 * k + 1) = 1.0 / (2.0 * dk);
  }
}

void SigmaPoints(const Mixture& m, std::vector<Eigen::VectorXd>& points,
                 std::vector<double>& weights) {
  points.clear();
  weights.clear();
  Eigen::MatrixXd l, pts;
  Eigen::VectorXd w;
  for (const Gaussian& g : m) {
    if (!(g.weight > 0.0)) continue;
    internal::RobustCholesky(g.cov, l);
    UnscentedPoints(g.mean, l, pts, w);
    for (Eigen::Index p = 0; p < pts.cols(); ++p) {
      points.push_back(pts.col(p));
      weights.push_back(g.weight * w(p));
    }
  }
}

double UnscentedHellinger(const Mixture& f1, const Mixture& f2) {
  // f0 = (f1 + f2)/2: its components are those of f1 and f2 at half weight, so their Cholesky
  // factors give the sigma points and f0(x) = (f1(x) + f2(x))/2.
  const MixtureEvaluator e1(f1), e2(f2);
  const Mixture* parts[2] = {&f1, &f2};
  const MixtureEvaluator* evals[2] = {&e1, &e2};
  Eigen::MatrixXd pts;
  Eigen::VectorXd u, l1, l2;
  double sum = 0.0;
  for (int s = 0; s < 2; ++s) {
    for (int j = 0; j < evals[s]->size(); ++j) {
      const double wj = (*parts[s])[static_cast<std::size_t>(j)].weight;
      if (!(wj > 0.0)) continue;
      UnscentedPoints(evals[s]->mean(j), evals[s]->cholesky(j), pts, u);
      e1.LogDensities(pts, l1);
      e2.LogDensities(pts, l2);
      for (Eigen::Index p = 0; p < pts.cols(); ++p) {
        const double mx = std::max(l1(p), l2(p));
        if (!std::isfinite(mx)) continue;
        const double l0 = std::log(0.5) + mx + std::log(std::exp(l1(p) - mx) + std::exp(l2(p) - mx));
        // (sqrt f1 - sqrt f2)^2 / f0 as (sqrt(f1/f0) - sqrt(f2/f0))^2 to avoid underflow.
        const double r1 = std::exp(0.5 * (l1(p) - l0));
        const double r2 = std::exp(0.5 * (l2(p) - l0));
        sum += 0.5 * wj * u(p) * (r1 - r2) * (r1 - r2);
      }
    }
  }
  return std::sqrt(std::abs(0.5 * sum));
}

}  // namespace curio::kde
