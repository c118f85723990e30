// SPDX-License-Identifier: MIT
#include "curio/kde/online_kde.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "curio/core/text.h"
#include "internal.h"

namespace curio::kde {
namespace {

constexpr int kFormatVersion = 1;

Status Check(bool ok, std::string_view field, double value, std::string_view rule) {
  if (ok) return Status::Ok();
  return InvalidArgument(fmt::format("OnlineKdeOptions::{} = {}; must be {}", field, value, rule));
}

double DefaultBudget(int d) {
  return std::min(15.0, (static_cast<double>(d) * d - d) / 2.0 + 2.0 * d + 1.0);
}

// Silverman's normal-reference bandwidth of a covariance for N samples in d dimensions.
double SilvermanFactor(int d, double n) {
  return std::pow(4.0 / ((d + 2.0) * std::max(n, 1.0)), 2.0 / (d + 4.0));
}

}  // namespace

Status OnlineKdeOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(Check(compression_threshold > 0.0 && std::isfinite(compression_threshold),
                              "compression_threshold",
                              compression_threshold,
                              "> 0"));
  CURIO_RETURN_IF_ERROR(
      Check(discrimination_threshold > 0.0 && std::isfinite(discrimination_threshold),
            "discrimination_threshold",
            discrimination_threshold,
            "> 0"));
  CURIO_RETURN_IF_ERROR(
      Check(component_budget >= 0, "component_budget", component_budget, ">= 0 (0 = automatic)"));
  CURIO_RETURN_IF_ERROR(Check(min_components >= 1, "min_components", min_components, ">= 1"));
  CURIO_RETURN_IF_ERROR(
      Check(forgetting > 0.0 && forgetting <= 1.0, "forgetting", forgetting, "in (0, 1]"));
  CURIO_RETURN_IF_ERROR(Check(em_mahalanobis_sq > 0.0 && std::isfinite(em_mahalanobis_sq),
                              "em_mahalanobis_sq",
                              em_mahalanobis_sq,
                              "> 0"));
  CURIO_RETURN_IF_ERROR(Check(null_regularizer >= 0.0 && std::isfinite(null_regularizer),
                              "null_regularizer",
                              null_regularizer,
                              ">= 0"));
  CURIO_RETURN_IF_ERROR(Check(ridge_regularizer >= 0.0 && std::isfinite(ridge_regularizer),
                              "ridge_regularizer",
                              ridge_regularizer,
                              ">= 0"));
  CURIO_RETURN_IF_ERROR(Check(singular_eigen_ratio > 0.0 && singular_eigen_ratio < 1.0,
                              "singular_eigen_ratio",
                              singular_eigen_ratio,
                              "in (0, 1)"));
  CURIO_RETURN_IF_ERROR(Check(low_sample_floor >= 0.0 && std::isfinite(low_sample_floor),
                              "low_sample_floor",
                              low_sample_floor,
                              ">= 0"));
  CURIO_RETURN_IF_ERROR(Check(low_sample_prior >= 0.0 && std::isfinite(low_sample_prior),
                              "low_sample_prior",
                              low_sample_prior,
                              ">= 0"));
  CURIO_RETURN_IF_ERROR(Check(default_variance > 0.0 && std::isfinite(default_variance),
                              "default_variance",
                              default_variance,
                              "> 0"));
  return Status::Ok();
}

Status UnlearnOptions::Validate() const {
  if (!(negative_bandwidth_scale > 0.0) || !std::isfinite(negative_bandwidth_scale))
    return InvalidArgument(fmt::format("UnlearnOptions::negative_bandwidth_scale = {}; must be > 0",
                                       negative_bandwidth_scale));
  if (!(crumble_mahalanobis >= 0.0) || !std::isfinite(crumble_mahalanobis))
    return InvalidArgument(
        fmt::format("UnlearnOptions::crumble_mahalanobis = {}; must be >= 0", crumble_mahalanobis));
  if (max_weight_iterations < 1)
    return InvalidArgument(fmt::format("UnlearnOptions::max_weight_iterations = {}; must be >= 1",
                                       max_weight_iterations));
  return Status::Ok();
}

OnlineKde::OnlineKde(const OnlineKdeOptions& options, int dim) : options_(options), dim_(dim) {
  initial_budget_ = options.component_budget > 0 ? static_cast<double>(options.component_budget)
                                                 : DefaultBudget(dim);
  budget_ = initial_budget_;
  bandwidth_ = Eigen::MatrixXd::Identity(dim, dim) * options.default_variance;
}

Result<OnlineKde> OnlineKde::Create(const OnlineKdeOptions& options, int dim) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (dim < 1) return InvalidArgument(fmt::format("OnlineKde dimension = {}; must be >= 1", dim));
  return OnlineKde(options, dim);
}

Status OnlineKde::CheckPoint(const Eigen::VectorXd& x) const {
  if (x.size() != dim_)
    return InvalidArgument(fmt::format(
        "dimension mismatch: the model has {} features, the point has {}", dim_, x.size()));
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x(i)))
      return InvalidArgument(fmt::format("feature {} is {}; features must be finite", i, x(i)));
  return Status::Ok();
}

void OnlineKde::SetReferenceCovariance(const Eigen::MatrixXd& cov) {
  if (cov.rows() == dim_ && cov.cols() == dim_) {
    reference_cov_ = cov;
  } else {
    reference_cov_.resize(0, 0);
  }
}

Gaussian OnlineKde::SampleMoments() const {
  return internal::SampleMomentsOf(components_, n_eff_);
}

void OnlineKde::AddPoint(const Eigen::VectorXd& x, double weight, bool allow_shortcut) {
  // Weight bookkeeping of recalculateIkdeTmpPars: S_t = f S_{t-1} + w, old mass scaled by f S/S_t.
  const double s_old = options_.forgetting * sum_weights_;
  const double s_new = s_old + weight;
  for (Component& c : components_) c.weight *= s_old / s_new;
  const double a_new = weight / s_new;
  n_eff_ = options_.forgetting * n_eff_ + weight;
  sum_weights_ = s_new;

  if (allow_shortcut && options_.em_shortcut && !components_.empty()) {
    // EM shortcut: absorb x into the closest component if it lies inside its smoothed ellipsoid.
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_i = 0;
    // Point components share Sigma_i + H = H: one factorisation for all of them.
    const Eigen::LLT<Eigen::MatrixXd> llt_h(bandwidth_);
    for (std::size_t i = 0; i < components_.size(); ++i) {
      const bool point = components_[i].cov.isZero(0.0);
      Eigen::LLT<Eigen::MatrixXd> llt;
      if (!point) llt.compute(components_[i].cov + bandwidth_);
      const Eigen::LLT<Eigen::MatrixXd>& f = point ? llt_h : llt;
      if (f.info() != Eigen::Success) continue;
      const double m2 = f.matrixL().solve(x - components_[i].mean).squaredNorm();
      if (m2 < best) {
        best = m2;
        best_i = i;
      }
    }
    if (best < options_.em_mahalanobis_sq) {
      Component& c = components_[best_i];
      const double w_old = c.weight;
      // Nearer sub-component of the detailed model absorbs the point too.
      std::size_t near = 0;
      double near_d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < c.detail.size(); ++k) {
        Eigen::LLT<Eigen::MatrixXd> llt(c.detail[k].cov + bandwidth_);
        const double m2 = llt.info() == Eigen::Success
                              ? llt.matrixL().solve(x - c.detail[k].mean).squaredNorm()
                              : (x - c.detail[k].mean).squaredNorm();
        if (m2 < near_d) {
          near_d = m2;
          near = k;
        }
      }
      const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(dim_, dim_);
      Gaussian merged = MomentMatch({{w_old, c.mean, c.cov}, {a_new, x, zero}});
      Mixture detail;
      for (std::size_t k = 0; k < c.detail.size(); ++k) {
        Gaussian sub = c.detail[k];
        sub.weight *= w_old;
        if (k == near) sub = MomentMatch({sub, {a_new, x, zero}});
        detail.push_back(sub);
      }
      for (Gaussian& g : detail) g.weight /= (w_old + a_new);
      c.weight = merged.weight;
      c.mean = merged.mean;
      c.cov = merged.cov;
      c.detail = std::move(detail);
      // A component that keeps absorbing points would never be compressed and so never
      // revitalised: check its detailed model right away (Kristan et al. 2011 §4.3).
      if (options_.revitalize) {
        std::vector<Component> one = {std::move(c)};
        stats_.revitalised +=
            internal::RevitaliseComponents(one, bandwidth_, options_.compression_threshold);
        components_[best_i] = std::move(one[0]);
        for (std::size_t k = 1; k < one.size(); ++k) components_.push_back(std::move(one[k]));
      }
      return;
    }
  }
  Component c;
  c.weight = a_new;
  c.mean = x;
  c.cov = Eigen::MatrixXd::Zero(dim_, dim_);
  c.detail = {Gaussian{1.0, x, c.cov}};
  components_.push_back(std::move(c));
}

namespace internal {

// Moment-matched Gaussian of the sample model without copying the components (eq. 6), unbiased by
// N/(N-1).
Gaussian SampleMomentsOf(const std::vector<Component>& comps, double n_eff) {
  const Eigen::Index d = comps.front().mean.size();
  Gaussian g;
  g.weight = 0.0;
  g.mean = Eigen::VectorXd::Zero(d);
  for (const Component& c : comps) {
    g.weight += c.weight;
    g.mean += c.weight * c.mean;
  }
  g.mean /= g.weight;
  g.cov = Eigen::MatrixXd::Zero(d, d);
  for (const Component& c : comps) {
    const Eigen::VectorXd dm = c.mean - g.mean;
    g.cov += (c.weight / g.weight) * c.cov;
    g.cov.noalias() += (c.weight / g.weight) * dm * dm.transpose();
  }
  g.cov = 0.5 * (g.cov + g.cov.transpose());
  if (n_eff > 1.0) g.cov *= n_eff / (n_eff - 1.0);
  return g;
}

namespace {

// The sample model whitened by its own moment-matched covariance, restricted to the non-singular
// subspace (getKernelFromSubspace.m): F = I there.
struct Whitened {
  Eigen::MatrixXd u;  // d x k eigenvectors kept
  Eigen::VectorXd lambda;
  std::vector<Eigen::VectorXd> mu;
  std::vector<Eigen::MatrixXd> cov;
  std::vector<Eigen::VectorXd> cov_diag;
  std::vector<bool> zero;
  std::vector<double> alpha;
  Eigen::Index k = 0;
};

// `full` = also the whitened covariances (exact method); otherwise only their diagonals. Point
// components (zero covariance) are not transformed.
Whitened Whiten(const std::vector<Component>& comps, double n_eff, double singular_eigen_ratio,
                bool full) {
  Whitened w;
  const Eigen::Index d = comps.front().mean.size();
  const Gaussian g = SampleMomentsOf(comps, n_eff);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g.cov);
  const double lmax = es.eigenvalues()(d - 1);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < d; ++i)
    if (lmax > 1e-300 && es.eigenvalues()(i) > singular_eigen_ratio * lmax) keep.push_back(i);
  w.k = static_cast<Eigen::Index>(keep.size());
  w.u.resize(d, w.k);
  w.lambda.resize(w.k);
  for (Eigen::Index a = 0; a < w.k; ++a) {
    w.u.col(a) = es.eigenvectors().col(keep[static_cast<std::size_t>(a)]);
    w.lambda(a) = es.eigenvalues()(keep[static_cast<std::size_t>(a)]);
  }
  if (w.k == 0) return w;
  const Eigen::MatrixXd t = w.lambda.cwiseSqrt().cwiseInverse().asDiagonal() * w.u.transpose();
  const std::size_t n = comps.size();
  w.mu.resize(n);
  if (full) w.cov.resize(n);
  w.cov_diag.resize(n);
  w.zero.resize(n);
  w.alpha.resize(n);
  Eigen::MatrixXd tc;
  for (std::size_t i = 0; i < n; ++i) {
    w.mu[i] = t * (comps[i].mean - g.mean);
    w.alpha[i] = comps[i].weight / g.weight;
    if (comps[i].cov.isZero(0.0)) {
      w.cov_diag[i] = Eigen::VectorXd::Zero(w.k);
      if (full) w.cov[i] = Eigen::MatrixXd::Zero(w.k, w.k);
    } else {
      tc.noalias() = t * comps[i].cov;
      if (full) {
        w.cov[i].noalias() = tc * t.transpose();
        w.cov_diag[i] = w.cov[i].diagonal();
      } else {
        w.cov_diag[i] = tc.cwiseProduct(t).rowwise().sum();
      }
    }
    w.zero[i] = w.cov_diag[i].sum() <= 1e-14;
  }
  return w;
}

// sum_ij a_i a_j term(i, j) over the symmetric pairs of the whitened mixture (i < j twice).
template <typename Term>
double SumOverPairs(const Whitened& w, Term&& term) {
  const std::size_t n = w.mu.size();
  double r = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i; j < n; ++j)
      r += (i == j ? 1.0 : 2.0) * w.alpha[i] * w.alpha[j] * term(i, j);
  return r;
}

// psi_4 = int (tr Hess p)^2 dx = R(p, I, G) of Kristan et al. 2011 eq. 14 on the whitened sample
// model with a pairwise pilot variance `pilot` (each pair term is the bi-Laplacian of
// N(0, S_i + S_j + pilot I) at mu_i - mu_j): sum_ij a_i a_j N(D; 0, A^-1) [2 tr(AB) + tr^2(C)],
// A = (S_i + S_j + pilot I)^-1, B = A - 2 A D D^T A, C = A - A D D^T A; tr(AB) = tr(A^2) - 2 a^T A
// a and tr C = tr A - a^T a for a = A D. kDiagonal uses the diagonals of S_i (O(M^2 k)).
double Psi4(const Whitened& w, double pilot, BandwidthMethod method) {
  const Eigen::Index k = w.k;
  const double kd = static_cast<double>(k);
  const double log2pi = std::log(2.0 * std::numbers::pi);
  return SumOverPairs(w, [&](std::size_t i, std::size_t j) {
    const Eigen::VectorXd delta = w.mu[i] - w.mu[j];
    double log_det_a, m2, tr_a2, ata_a, tr_a, ata;
    if (method == BandwidthMethod::kDiagonal || (w.zero[i] && w.zero[j])) {
      Eigen::VectorXd a_diag = Eigen::VectorXd::Constant(k, pilot);
      if (!w.zero[i]) a_diag += w.cov_diag[i];
      if (!w.zero[j]) a_diag += w.cov_diag[j];
      a_diag = a_diag.cwiseInverse();
      const Eigen::VectorXd av = a_diag.cwiseProduct(delta);
      // One logarithm of the product (entries are O(1) in whitened space); per-entry logarithms
      // only if the product leaves the floating-point range.
      const double prod = a_diag.prod();
      log_det_a = prod > 1e-280 && prod < 1e280 ? std::log(prod) : a_diag.array().log().sum();
      m2 = delta.dot(av);
      tr_a2 = a_diag.squaredNorm();
      ata_a = av.dot(a_diag.cwiseProduct(av));
      tr_a = a_diag.sum();
      ata = av.squaredNorm();
    } else {
      Eigen::MatrixXd s = w.cov[i] + w.cov[j];
      s.diagonal().array() += pilot;
      Eigen::LLT<Eigen::MatrixXd> llt(s);
      const Eigen::MatrixXd a = llt.solve(Eigen::MatrixXd::Identity(k, k));
      double log_det_s = 0.0;
      const Eigen::MatrixXd l = llt.matrixL();
      for (Eigen::Index q = 0; q < k; ++q) log_det_s += 2.0 * std::log(l(q, q));
      log_det_a = -log_det_s;
      const Eigen::VectorXd av = a * delta;
      m2 = delta.dot(av);
      tr_a2 = a.squaredNorm();
      ata_a = av.dot(a * av);
      tr_a = a.trace();
      ata = av.squaredNorm();
    }
    const double phi = std::exp(-0.5 * kd * log2pi + 0.5 * log_det_a - 0.5 * m2);
    const double bracket = 2.0 * (tr_a2 - 2.0 * ata_a) + (tr_a - ata) * (tr_a - ata);
    return phi * bracket;
  });
}

// psi_6 = int |grad Lap p|^2 dx = -sum_ij a_i a_j Lap^3 N(D; 0, S_ij), S_ij = S_i + S_j + pilot I,
// in the diagonal approximation of S_ij (it only sets the pilot of psi_4). With u_l = D_l^2 / s_l,
// e2 = (u-1)/s, e4 = (u^2-6u+3)/s^2, e6 = (u^3-15u^2+45u-15)/s^3 per dimension (even Hermite
// polynomials), Lap^3 = phi [sum e6 + 3 (sum e4 sum e2 - sum e4 e2) + (sum e2)^3
// - 3 sum e2 sum e2^2 + 2 sum e2^3] (the multinomial expansion of (sum_l d^2/dx_l^2)^3).
double Psi6Diagonal(const Whitened& w, double pilot) {
  const Eigen::Index k = w.k;
  const double kd = static_cast<double>(k);
  const double log2pi = std::log(2.0 * std::numbers::pi);
  return -SumOverPairs(w, [&](std::size_t i, std::size_t j) {
    double log_phi = -0.5 * kd * log2pi;
    double p1 = 0, q2 = 0, q3 = 0, r4 = 0, c = 0, r6 = 0;
    for (Eigen::Index l = 0; l < k; ++l) {
      double s = pilot;
      if (!w.zero[i]) s += w.cov_diag[i](l);
      if (!w.zero[j]) s += w.cov_diag[j](l);
      const double dl = w.mu[i](l) - w.mu[j](l);
      const double u = dl * dl / s;
      log_phi += -0.5 * std::log(s) - 0.5 * u;
      const double e2 = (u - 1.0) / s;
      const double e4 = (u * u - 6.0 * u + 3.0) / (s * s);
      const double e6 = (u * u * u - 15.0 * u * u + 45.0 * u - 15.0) / (s * s * s);
      p1 += e2;
      q2 += e2 * e2;
      q3 += e2 * e2 * e2;
      r4 += e4;
      c += e4 * e2;
      r6 += e6;
    }
    const double lap3 = r6 + 3.0 * (r4 * p1 - c) + p1 * p1 * p1 - 3.0 * p1 * q2 + 2.0 * q3;
    return std::exp(log_phi) * lap3;
  });
}

}  // namespace

Eigen::MatrixXd PluginBandwidth(const std::vector<Component>& comps,
                                double n_eff,
                                BandwidthMethod method,
                                BandwidthPilot pilot_rule,
                                double singular_eigen_ratio,
                                double low_sample_floor,
                                Eigen::MatrixXd* null_projector) {
  const Eigen::Index d = comps.front().mean.size();
  const Whitened w =
      Whiten(comps, n_eff, singular_eigen_ratio, method == BandwidthMethod::kExact);
  if (null_projector != nullptr)
    *null_projector = Eigen::MatrixXd::Identity(d, d) - w.u * w.u.transpose();
  if (w.k == 0) return Eigen::MatrixXd::Zero(d, d);
  const double kd = static_cast<double>(w.k);
  const double nn = std::max(n_eff, 1.0);
  const double pi = std::numbers::pi;
  const double silverman = std::pow(4.0 / ((kd + 2.0) * nn), 2.0 / (kd + 4.0));
  double pilot = 0.0;
  if (pilot_rule == BandwidthPilot::kNormalReference) {
    // Kristan et al. 2011 eq. 15: p approximated by the sample model convolved with Silverman's
    // bandwidth G = g I (whitened), so each factor of a pair carries G: 2G in A of eq. 14.
    pilot = 2.0 * silverman;
  } else {
    // Two-stage direct plug-in (Wand & Jones 1995 §3.6.1, Sheather & Jones 1991; spherical
    // multivariate form of Wand & Jones 1994), evaluated on the sample model. The pilot variance
    // g^2 of psi_4 is the one whose self-term bias N^-1 Lap^2 phi_g(0) cancels the smoothing bias
    // -(g^2/2) psi_6: g^{d+6} = 2 d (d+2) (2 pi)^{-d/2} / (N psi_6). psi_6 is estimated with the
    // analogous pilot from the normal reference psi_8 = (4 pi)^{-d/2} d(d+2)(d+4)(d+6)/16 of
    // N(0, I): g_6^{d+8} = 2 d(d+2)(d+4)(2 pi)^{-d/2} / (N psi_8) = 32 2^{d/2} / (N (d+6)).
    const double g6_sq =
        std::pow(32.0 * std::pow(2.0, kd / 2.0) / (nn * (kd + 6.0)), 2.0 / (kd + 8.0));
    double psi6 = Psi6Diagonal(w, g6_sq);
    const double psi6_normal = std::pow(4.0 * pi, -kd / 2.0) * kd * (kd + 2.0) * (kd + 4.0) / 8.0;
    if (!(psi6 > 0.0) || !std::isfinite(psi6)) psi6 = psi6_normal;
    pilot = std::pow(2.0 * kd * (kd + 2.0) * std::pow(2.0 * pi, -kd / 2.0) / (nn * psi6),
                     2.0 / (kd + 6.0));
  }
  const double r = Psi4(w, pilot, method);
  // AMISE optimum for H = h^2 F (Wand & Jones 1995 §4.3, eq. 4.17 with R(K) = (4 pi)^{-d/2}):
  // h^{d+4} = d / ((4 pi)^{d/2} N R).
  double h2 = 0.0;
  if (r > 0.0 && std::isfinite(r)) {
    const double log_h =
        (std::log(kd) - 0.5 * kd * std::log(4.0 * pi) - std::log(nn) - std::log(r)) / (kd + 4.0);
    h2 = std::exp(2.0 * log_h);
  } else {
    h2 = silverman;
  }
  // Low-sample regulariser: with few samples per dimension R is dominated by the self-terms of
  // the point components and h collapses (the okde-java failure on wine and breast cancer); h^2 is
  // kept above min(1, low_sample_floor (k+2)/N) times Silverman's h^2, which fades out as N grows.
  h2 = std::max(h2, std::min(1.0, low_sample_floor * (kd + 2.0) / nn) * silverman);
  return h2 * w.u * w.lambda.asDiagonal() * w.u.transpose();
}

}  // namespace internal

void OnlineKde::RefreshBandwidth() {
  if (components_.empty()) return;
  Eigen::MatrixXd p0;
  Eigen::MatrixXd h = internal::PluginBandwidth(components_,
                                                n_eff_,
                                                options_.bandwidth_method,
                                                options_.bandwidth_pilot,
                                                options_.singular_eigen_ratio,
                                                options_.low_sample_floor,
                                                &p0);
  Eigen::MatrixXd ref;
  if (reference_cov_.size() > 0) {
    ref = reference_cov_;
  } else {
    const Gaussian g = SampleMoments();
    ref = g.cov + options_.default_variance * p0;
  }
  const Eigen::MatrixXd h_ref = SilvermanFactor(dim_, n_eff_) * ref;
  const double nr = options_.null_regularizer, rr = options_.ridge_regularizer;
  // With fewer samples than dimensions (a singular sample covariance) the shared-kernel option
  // uses the null-space kernel in every direction instead of a plug-in on the few seen ones, so
  // that all such models have one kernel shape (the 1-sample case; docs/kde.md, few-shot dip).
  const bool shared = options_.low_sample_shared_kernel && p0.trace() > 0.5;
  bandwidth_ = shared ? Eigen::MatrixXd(nr * nr * h_ref + rr * rr * h_ref)
                      : Eigen::MatrixXd(h + nr * nr * (p0 * h_ref * p0) + rr * rr * h_ref);
  // Low-sample prior: nu / (N + nu) of the reference covariance itself, in every direction. With
  // a handful of samples the plug-in sees only a few directions and their spread by chance; the
  // kernel then falls back to the spread of the whole concept set, and the term fades as N grows.
  if (options_.low_sample_prior > 0.0)
    bandwidth_ += (options_.low_sample_prior / (n_eff_ + options_.low_sample_prior)) * ref;
  bandwidth_ = 0.5 * (bandwidth_ + bandwidth_.transpose());
  // Guarantee positive definiteness whatever the regulariser settings.
  Eigen::LLT<Eigen::MatrixXd> llt(bandwidth_);
  if (llt.info() != Eigen::Success || (bandwidth_.diagonal().array() <= 0.0).any()) {
    const double tr = std::max(bandwidth_.trace() / dim_, 1e-12 * options_.default_variance);
    bandwidth_.diagonal().array() += 1e-6 * tr;
  }
}

void OnlineKde::Revitalise() {
  stats_.revitalised +=
      internal::RevitaliseComponents(components_, bandwidth_, options_.compression_threshold);
}

void OnlineKde::CompressNow(const NegativeModelFn& negative) {
  NegativeModel neg;
  if (negative) neg = negative();
  const int before = num_components();
  components_ = internal::CompressComponents(
      components_, bandwidth_, options_, neg.density.empty() ? nullptr : &neg);
  ++stats_.compressions;
  stats_.last_before = before;
  stats_.last_after = num_components();
  RefreshBandwidth();
}

void OnlineKde::UpdateBudget(int after) {
  // Component-budget hysteresis (manageAutomaticCompression.m).
  if (after > budget_) {
    budget_ *= 1.5;
  } else if (after <= 0.5 * budget_) {
    budget_ = std::max(initial_budget_, 0.6 * budget_);
  }
}

Status OnlineKde::Update(const Eigen::VectorXd& x, double weight, const NegativeModelFn& negative) {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  if (!(weight > 0.0) || !std::isfinite(weight))
    return InvalidArgument(fmt::format("update weight = {}; must be > 0", weight));
  AddPoint(x, weight, true);
  RefreshBandwidth();
  if (num_components() > budget_) {
    if (options_.revitalize) Revitalise();
    CompressNow(negative);
    UpdateBudget(num_components());
  }
  return Status::Ok();
}

Status OnlineKde::UpdateWithoutCompression(const Eigen::VectorXd& x, double weight) {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  if (!(weight > 0.0) || !std::isfinite(weight))
    return InvalidArgument(fmt::format("update weight = {}; must be > 0", weight));
  AddPoint(x, weight, false);
  RefreshBandwidth();
  return Status::Ok();
}

void OnlineKde::Compress(const NegativeModelFn& negative) {
  if (components_.empty()) return;
  if (options_.revitalize) Revitalise();
  CompressNow(negative);
  UpdateBudget(num_components());
}

Mixture OnlineKde::Kde() const {
  Mixture m;
  m.reserve(components_.size());
  for (const Component& c : components_) m.push_back({c.weight, c.mean, c.cov + bandwidth_});
  return m;
}

Mixture OnlineKde::KdeMarginal(std::span<const int> dims) const { return Marginal(Kde(), dims); }

Result<double> OnlineKde::LogEvaluate(const Eigen::VectorXd& x) const {
  CURIO_RETURN_IF_ERROR(CheckPoint(x));
  if (components_.empty()) return -std::numeric_limits<double>::infinity();
  return MixtureEvaluator(Kde()).LogDensity(x);
}

Result<double> OnlineKde::Evaluate(const Eigen::VectorXd& x) const {
  CURIO_ASSIGN_OR_RETURN(double l, LogEvaluate(x));
  return std::exp(l);
}

namespace internal {

json::Json OptionsToJson(const OnlineKdeOptions& o) {
  return {
      {"compression_threshold", o.compression_threshold},
      {"discrimination_threshold", o.discrimination_threshold},
      {"component_budget", o.component_budget},
      {"min_components", o.min_components},
      {"forgetting", o.forgetting},
      {"bandwidth_method", o.bandwidth_method == BandwidthMethod::kExact ? "exact" : "diagonal"},
      {"bandwidth_pilot",
       o.bandwidth_pilot == BandwidthPilot::kTwoStage ? "two_stage" : "normal_reference"},
      {"em_shortcut", o.em_shortcut},
      {"em_mahalanobis_sq", o.em_mahalanobis_sq},
      {"revitalize", o.revitalize},
      {"compression_hierarchy",
       o.compression_hierarchy == CompressionHierarchy::kCentroidLinkage ? "centroid_linkage"
                                                                         : "principal_split"},
      {"null_regularizer", o.null_regularizer},
      {"ridge_regularizer", o.ridge_regularizer},
      {"singular_eigen_ratio", o.singular_eigen_ratio},
      {"low_sample_floor", o.low_sample_floor},
      {"low_sample_prior", o.low_sample_prior},
      {"low_sample_shared_kernel", o.low_sample_shared_kernel},
      {"default_variance", o.default_variance}};
}

Result<OnlineKdeOptions> OptionsFromJson(const json::Json& jo, const Location& ow) {
  if (!jo.is_object()) return InvalidData("expected an options object", ow);
  OnlineKdeOptions o;
  CURIO_ASSIGN_OR_RETURN(o.compression_threshold, json::GetNumber(jo, "compression_threshold", ow));
  CURIO_ASSIGN_OR_RETURN(o.discrimination_threshold,
                         json::GetNumber(jo, "discrimination_threshold", ow));
  CURIO_ASSIGN_OR_RETURN(std::int64_t budget, json::GetInteger(jo, "component_budget", ow));
  CURIO_ASSIGN_OR_RETURN(std::int64_t minc, json::GetInteger(jo, "min_components", ow));
  o.component_budget = static_cast<int>(std::clamp<std::int64_t>(budget, -1, 1 << 30));
  o.min_components = static_cast<int>(std::clamp<std::int64_t>(minc, -1, 1 << 30));
  CURIO_ASSIGN_OR_RETURN(o.forgetting, json::GetNumber(jo, "forgetting", ow));
  CURIO_ASSIGN_OR_RETURN(std::string method, json::GetString(jo, "bandwidth_method", ow));
  if (method == "exact") {
    o.bandwidth_method = BandwidthMethod::kExact;
  } else if (method == "diagonal") {
    o.bandwidth_method = BandwidthMethod::kDiagonal;
  } else {
    return InvalidData(fmt::format("bandwidth_method \"{}\"; expected \"exact\" or \"diagonal\"",
                                   text::Printable(method)),
                       {ow.file, ow.line, ow.column, json::Field(ow.field, "bandwidth_method")});
  }
  // Files written before the pilot was an option used the normal-reference pilot.
  o.bandwidth_pilot = BandwidthPilot::kNormalReference;
  if (jo.contains("bandwidth_pilot")) {
    CURIO_ASSIGN_OR_RETURN(std::string pilot, json::GetString(jo, "bandwidth_pilot", ow));
    if (pilot == "two_stage") {
      o.bandwidth_pilot = BandwidthPilot::kTwoStage;
    } else if (pilot != "normal_reference") {
      return InvalidData(
          fmt::format("bandwidth_pilot \"{}\"; expected \"two_stage\" or \"normal_reference\"",
                      text::Printable(pilot)),
          {ow.file, ow.line, ow.column, json::Field(ow.field, "bandwidth_pilot")});
    }
  }
  CURIO_ASSIGN_OR_RETURN(o.em_shortcut, json::GetBool(jo, "em_shortcut", ow));
  CURIO_ASSIGN_OR_RETURN(o.em_mahalanobis_sq, json::GetNumber(jo, "em_mahalanobis_sq", ow));
  CURIO_ASSIGN_OR_RETURN(o.revitalize, json::GetBool(jo, "revitalize", ow));
  // Files written before the hierarchy was an option used the principal split.
  o.compression_hierarchy = CompressionHierarchy::kPrincipalSplit;
  if (jo.contains("compression_hierarchy")) {
    CURIO_ASSIGN_OR_RETURN(std::string kind, json::GetString(jo, "compression_hierarchy", ow));
    if (kind == "centroid_linkage") {
      o.compression_hierarchy = CompressionHierarchy::kCentroidLinkage;
    } else if (kind != "principal_split") {
      return InvalidData(
          fmt::format(
              "compression_hierarchy \"{}\"; expected \"principal_split\" or \"centroid_linkage\"",
              text::Printable(kind)),
          {ow.file, ow.line, ow.column, json::Field(ow.field, "compression_hierarchy")});
    }
  }
  CURIO_ASSIGN_OR_RETURN(o.null_regularizer, json::GetNumber(jo, "null_regularizer", ow));
  CURIO_ASSIGN_OR_RETURN(o.ridge_regularizer, json::GetNumber(jo, "ridge_regularizer", ow));
  CURIO_ASSIGN_OR_RETURN(o.singular_eigen_ratio, json::GetNumber(jo, "singular_eigen_ratio", ow));
  CURIO_ASSIGN_OR_RETURN(o.default_variance, json::GetNumber(jo, "default_variance", ow));
  CURIO_ASSIGN_OR_RETURN(o.low_sample_floor, json::GetNumber(jo, "low_sample_floor", ow));
  o.low_sample_shared_kernel = false;  // absent in files written before it was an option
  if (jo.contains("low_sample_shared_kernel")) {
    CURIO_ASSIGN_OR_RETURN(o.low_sample_shared_kernel,
                           json::GetBool(jo, "low_sample_shared_kernel", ow));
  }
  o.low_sample_prior = 0.0;  // absent in files written before it was an option
  if (jo.contains("low_sample_prior")) {
    CURIO_ASSIGN_OR_RETURN(o.low_sample_prior, json::GetNumber(jo, "low_sample_prior", ow));
  }
  if (Status st = o.Validate(); !st.ok()) return InvalidData(st.message(), ow);
  return o;
}

}  // namespace internal

json::Json OnlineKde::ToJson() const {
  using internal::ToJsonArray;
  json::Json j;
  j["format"] = "curio.kde.online_kde";
  j["version"] = kFormatVersion;
  j["dim"] = dim_;
  j["options"] = internal::OptionsToJson(options_);
  j["n_eff"] = n_eff_;
  j["sum_weights"] = sum_weights_;
  j["budget"] = budget_;
  j["initial_budget"] = initial_budget_;
  j["bandwidth"] = ToJsonArray(bandwidth_);
  j["reference_cov"] =
      reference_cov_.size() > 0 ? ToJsonArray(reference_cov_) : json::Json::array();
  json::Json comps = json::Json::array();
  for (const Component& c : components_) {
    json::Json jc = {
        {"weight", c.weight}, {"mean", ToJsonArray(c.mean)}, {"cov", ToJsonArray(c.cov)}};
    json::Json det = json::Json::array();
    for (const Gaussian& g : c.detail)
      det.push_back(
          {{"weight", g.weight}, {"mean", ToJsonArray(g.mean)}, {"cov", ToJsonArray(g.cov)}});
    jc["detail"] = std::move(det);
    comps.push_back(std::move(jc));
  }
  j["components"] = std::move(comps);
  j["stats"] = {{"compressions", stats_.compressions},
                {"revitalised", stats_.revitalised},
                {"last_before", stats_.last_before},
                {"last_after", stats_.last_after}};
  return j;
}

Result<OnlineKde> OnlineKde::FromJson(const json::Json& j, const Location& where) {
  using internal::MatrixFromJson;
  using internal::VectorFromJson;
  if (!j.is_object()) return InvalidData("expected an object for an online KDE", where);
  CURIO_ASSIGN_OR_RETURN(std::string format, json::GetString(j, "format", where));
  if (format != "curio.kde.online_kde")
    return InvalidData(fmt::format("format \"{}\"; expected \"curio.kde.online_kde\"", format),
                       {where.file, where.line, where.column, json::Field(where.field, "format")});
  CURIO_ASSIGN_OR_RETURN(std::int64_t version, json::GetInteger(j, "version", where));
  if (version != kFormatVersion)
    return Unsupported(
        fmt::format(
            "online KDE format version {}; this build reads version {}", version, kFormatVersion),
        {where.file, where.line, where.column, json::Field(where.field, "version")});
  CURIO_ASSIGN_OR_RETURN(std::int64_t dim64, json::GetInteger(j, "dim", where));
  if (dim64 < 1 || dim64 > 100000)
    return InvalidData(fmt::format("dim = {}; must be in [1, 100000]", dim64),
                       {where.file, where.line, where.column, json::Field(where.field, "dim")});
  const int dim = static_cast<int>(dim64);
  CURIO_ASSIGN_OR_RETURN(const json::Json* jo, json::Member(j, "options", where));
  Location ow = where;
  ow.field = json::Field(where.field, "options");
  CURIO_ASSIGN_OR_RETURN(OnlineKdeOptions o, internal::OptionsFromJson(*jo, ow));
  OnlineKde kde(o, dim);
  CURIO_ASSIGN_OR_RETURN(kde.n_eff_, json::GetNumber(j, "n_eff", where));
  CURIO_ASSIGN_OR_RETURN(kde.sum_weights_, json::GetNumber(j, "sum_weights", where));
  CURIO_ASSIGN_OR_RETURN(kde.budget_, json::GetNumber(j, "budget", where));
  CURIO_ASSIGN_OR_RETURN(kde.initial_budget_, json::GetNumber(j, "initial_budget", where));
  if (kde.n_eff_ < 0.0 || kde.sum_weights_ < 0.0 || kde.budget_ < 1.0 || kde.initial_budget_ < 1.0)
    return InvalidData("n_eff, sum_weights must be >= 0 and budgets >= 1", where);
  CURIO_ASSIGN_OR_RETURN(kde.bandwidth_, MatrixFromJson(j, "bandwidth", dim, where));
  CURIO_ASSIGN_OR_RETURN(const json::Json* jr, json::Member(j, "reference_cov", where));
  if (jr->is_array() && !jr->empty()) {
    CURIO_ASSIGN_OR_RETURN(kde.reference_cov_, MatrixFromJson(j, "reference_cov", dim, where));
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* jc, json::Member(j, "components", where));
  if (!jc->is_array())
    return InvalidData(
        fmt::format("expected array, got {}", json::TypeName(*jc)),
        {where.file, where.line, where.column, json::Field(where.field, "components")});
  for (std::size_t i = 0; i < jc->size(); ++i) {
    Location cw = where;
    cw.field = json::Field(where.field, fmt::format("components[{}]", i));
    const json::Json& c = (*jc)[i];
    if (!c.is_object()) return InvalidData("expected an object", cw);
    Component comp;
    CURIO_ASSIGN_OR_RETURN(comp.weight, json::GetNumber(c, "weight", cw));
    if (comp.weight < 0.0) return InvalidData("component weight must be >= 0", cw);
    CURIO_ASSIGN_OR_RETURN(comp.mean, VectorFromJson(c, "mean", dim, cw));
    CURIO_ASSIGN_OR_RETURN(comp.cov, MatrixFromJson(c, "cov", dim, cw));
    CURIO_ASSIGN_OR_RETURN(const json::Json* jd, json::Member(c, "detail", cw));
    if (!jd->is_array() || jd->empty() || jd->size() > 2)
      return InvalidData("detail must be an array of 1 or 2 Gaussians",
                         {cw.file, cw.line, cw.column, json::Field(cw.field, "detail")});
    for (std::size_t k = 0; k < jd->size(); ++k) {
      Location dw = cw;
      dw.field = json::Field(cw.field, fmt::format("detail[{}]", k));
      Gaussian g;
      CURIO_ASSIGN_OR_RETURN(g.weight, json::GetNumber((*jd)[k], "weight", dw));
      CURIO_ASSIGN_OR_RETURN(g.mean, VectorFromJson((*jd)[k], "mean", dim, dw));
      CURIO_ASSIGN_OR_RETURN(g.cov, MatrixFromJson((*jd)[k], "cov", dim, dw));
      comp.detail.push_back(std::move(g));
    }
    kde.components_.push_back(std::move(comp));
  }
  if (const auto it = j.find("stats"); it != j.end() && it->is_object()) {
    kde.stats_.compressions = it->value("compressions", 0);
    kde.stats_.revitalised = it->value("revitalised", 0);
    kde.stats_.last_before = it->value("last_before", 0);
    kde.stats_.last_after = it->value("last_after", 0);
  }
  return kde;
}

}  // namespace curio::kde
