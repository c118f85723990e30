// SPDX-License-Identifier: MIT
// Compression of the sample model: top-down best-first clustering (Kristan et al. 2011 §4.2,
// hierarchicalCompression_BestFirst.m), the odKDE posterior cost (Kristan & Leonardis 2014 §4)
// and revitalisation (Kristan et al. 2011 §4.3).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "internal.h"

namespace curio::kde::internal {
namespace {

// Two-means on Gaussians (getTwoGaussianApproximation.m): initial split along the principal axis
// of their moment-matched Gaussian, then reassignment by the Gaussian KL-like cost
// log|C_s| + tr(C_s^-1 C_i) + D^T C_s^-1 D, at most 20 iterations. Returns the side of each.
std::vector<int> TwoMeans(const Mixture& items, const Eigen::MatrixXd& h) {
  const std::size_t n = items.size();
  std::vector<int> side(n, 0);
  if (n < 2) return side;
  const Gaussian mm = MomentMatch(items);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(mm.cov);
  const Eigen::VectorXd v = es.eigenvectors().col(mm.cov.rows() - 1);
  std::vector<double> proj(n);
  for (std::size_t i = 0; i < n; ++i) proj[i] = v.dot(items[i].mean - mm.mean);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return proj[a] < proj[b];
  });
  int n1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    side[i] = proj[i] > 0.0 ? 1 : 0;
    n1 += side[i];
  }
  if (n1 == 0 || n1 == static_cast<int>(n)) {
    for (std::size_t r = 0; r < n; ++r) side[order[r]] = r < n / 2 ? 0 : 1;
  }
  const auto d = static_cast<double>(mm.mean.size());
  for (int iter = 0; iter < 20; ++iter) {
    Mixture parts[2];
    for (std::size_t i = 0; i < n; ++i) parts[side[i]].push_back(items[i]);
    Eigen::LLT<Eigen::MatrixXd> llt[2];
    Eigen::VectorXd mean[2];
    double log_det[2];
    for (int s = 0; s < 2; ++s) {
      const Gaussian g = MomentMatch(parts[s]);
      mean[s] = g.mean;
      llt[s].compute(g.cov + h);
      const Eigen::MatrixXd l = llt[s].matrixL();
      log_det[s] = 0.0;
      for (Eigen::Index q = 0; q < l.rows(); ++q) log_det[s] += 2.0 * std::log(l(q, q));
    }
    std::vector<int> next(n);
    int count1 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double cost[2];
      for (int s = 0; s < 2; ++s) {
        const Eigen::MatrixXd ci = items[i].cov + h;
        cost[s] = log_det[s] + llt[s].solve(ci).trace() - d +
                  (items[i].mean - mean[s]).dot(llt[s].solve(items[i].mean - mean[s]));
      }
      next[i] = cost[1] < cost[0] ? 1 : 0;
      count1 += next[i];
    }
    if (count1 == 0 || count1 == static_cast<int>(n) || next == side) break;
    side = std::move(next);
  }
  return side;
}

struct Cluster {
  std::vector<int> members;
  Gaussian mm;       // sample-model moment match of the members
  double error = 0;  // local error (Hellinger or posterior Hellinger)
};

class Compressor {
 public:
  Compressor(const std::vector<Component>& comps, const Eigen::MatrixXd& h,
             const NegativeModel* negative)
      : comps_(comps), h_(h), negative_(negative) {
    for (const Component& c : comps) kde_.push_back({c.weight, c.mean, c.cov + h});
    if (negative_ != nullptr) {
      full_ = MixtureEvaluator(kde_);
      neg_ = MixtureEvaluator(negative_->density);
      log_prior_ratio_ = std::log(negative_->prior_negative) - std::log(negative_->prior_positive);
    }
  }

  Cluster Make(std::vector<int> members) const {
    Cluster c;
    c.members = std::move(members);
    Mixture sample;
    for (int m : c.members) {
      const Component& k = comps_[static_cast<std::size_t>(m)];
      sample.push_back({k.weight, k.mean, k.cov});
    }
    c.mm = MomentMatch(sample);
    if (c.members.size() > 1) c.error = negative_ ? PosteriorError(c) : ReconstructiveError(c);
    return c;
  }

  std::pair<Cluster, Cluster> Split(const Cluster& c) const {
    Mixture items;
    for (int m : c.members) {
      const Component& k = comps_[static_cast<std::size_t>(m)];
      items.push_back({k.weight, k.mean, k.cov});
    }
    const std::vector<int> side = TwoMeans(items, h_);
    std::vector<int> a, b;
    for (std::size_t i = 0; i < side.size(); ++i) (side[i] ? b : a).push_back(c.members[i]);
    return {Make(std::move(a)), Make(std::move(b))};
  }

  const Mixture& kde() const { return kde_; }

 private:
  Mixture SubKde(const Cluster& c) const {
    Mixture sub;
    for (int m : c.members) sub.push_back(kde_[static_cast<std::size_t>(m)]);
    return sub;
  }

  double ReconstructiveError(const Cluster& c) const {
    return UnscentedHellinger({{c.mm.weight, c.mm.mean, c.mm.cov + h_}}, SubKde(c));
  }

  // Hellinger distance between the class posteriors before and after replacing the cluster's
  // sub-mixture by its moment-matched Gaussian, over sigma points of their average
  // (localDiscCostModel.m).
  double PosteriorError(const Cluster& c) const {
    const Mixture sub = SubKde(c);
    const Mixture mmk = {{c.mm.weight, c.mm.mean, c.mm.cov + h_}};
    Mixture f0;
    for (const Gaussian& g : sub) f0.push_back({0.5 * g.weight, g.mean, g.cov});
    f0.push_back({0.5 * mmk[0].weight, mmk[0].mean, mmk[0].cov});
    std::vector<Eigen::VectorXd> pts;
    std::vector<double> w;
    SigmaPoints(f0, pts, w);
    const MixtureEvaluator es(sub), em(mmk);
    double sum = 0.0;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const double lf = full_.LogDensity(pts[j]);
      const double ls = es.LogDensity(pts[j]);
      const double lm = em.LogDensity(pts[j]);
      const double lq = neg_.LogDensity(pts[j]);
      if (!std::isfinite(lf)) continue;
      const double rest = std::max(0.0, 1.0 - std::exp(ls - lf));
      const double l2 = lf + std::log(std::max(1e-300, rest + std::exp(lm - lf)));
      const double p1 = 1.0 / (1.0 + std::exp(log_prior_ratio_ + lq - lf));
      const double p2 = 1.0 / (1.0 + std::exp(log_prior_ratio_ + lq - l2));
      const double a = std::sqrt(p1) - std::sqrt(p2);
      const double b = std::sqrt(1.0 - p1) - std::sqrt(1.0 - p2);
      sum += w[j] * (a * a + b * b);
    }
    return std::sqrt(0.5 * sum);
  }

  const std::vector<Component>& comps_;
  const Eigen::MatrixXd& h_;
  const NegativeModel* negative_;
  Mixture kde_;
  MixtureEvaluator full_, neg_;
  double log_prior_ratio_ = 0.0;
};

// Detailed model of a merged component: two-means of its members' sub-components, moment-matched.
Mixture MergedDetail(const std::vector<Component>& comps, const std::vector<int>& members,
                     const Eigen::MatrixXd& h) {
  Mixture items;
  for (int m : members) {
    const Component& c = comps[static_cast<std::size_t>(m)];
    for (const Gaussian& g : c.detail) items.push_back({g.weight * c.weight, g.mean, g.cov});
  }
  const double total = TotalWeight(items);
  Mixture out;
  if (items.size() <= 2) {
    out = items;
  } else {
    const std::vector<int> side = TwoMeans(items, h);
    Mixture parts[2];
    for (std::size_t i = 0; i < items.size(); ++i) parts[side[i]].push_back(items[i]);
    for (const Mixture& p : parts)
      if (!p.empty()) out.push_back(MomentMatch(p));
  }
  for (Gaussian& g : out) g.weight /= total;
  return out;
}

}  // namespace

std::vector<Component> CompressComponents(const std::vector<Component>& comps,
                                          const Eigen::MatrixXd& bandwidth,
                                          const OnlineKdeOptions& options,
                                          const NegativeModel* negative) {
  const std::size_t n = comps.size();
  const std::size_t min_clusters =
      std::min(n, static_cast<std::size_t>(std::max(1, options.min_components)));
  if (n <= min_clusters) return comps;
  const Compressor compressor(comps, bandwidth, negative);
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<Cluster> clusters = {compressor.Make(all)};
  for (;;) {
    std::size_t worst = 0;
    double total_sq = 0.0;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      total_sq += clusters[k].error * clusters[k].error;
      if (clusters[k].error > clusters[worst].error) worst = k;
    }
    const bool enough = clusters.size() >= min_clusters;
    if (clusters[worst].members.size() < 2) {
      if (enough) break;
      // Only singletons with error 0 are left but more clusters are required: split the largest.
      worst = 0;
      for (std::size_t k = 0; k < clusters.size(); ++k)
        if (clusters[k].members.size() > clusters[worst].members.size()) worst = k;
      if (clusters[worst].members.size() < 2) break;
    } else if (enough) {
      // Stop rules: every local Hellinger error <= D_th (oKDE); K sqrt(sum H_d^2) <= th (odKDE,
      // K = 2 classes: the positive one and the pooled negatives).
      const bool done = negative != nullptr
                            ? 2.0 * std::sqrt(total_sq) <= options.discrimination_threshold
                            : clusters[worst].error <= options.compression_threshold;
      if (done) break;
    }
    auto [a, b] = compressor.Split(clusters[worst]);
    clusters[worst] = std::move(a);
    clusters.push_back(std::move(b));
  }
  std::vector<Component> out;
  out.reserve(clusters.size());
  for (const Cluster& c : clusters) {
    if (c.members.size() == 1) {
      out.push_back(comps[static_cast<std::size_t>(c.members[0])]);
      continue;
    }
    Component merged;
    merged.weight = c.mm.weight;
    merged.mean = c.mm.mean;
    merged.cov = c.mm.cov;
    merged.detail = MergedDetail(comps, c.members, bandwidth);
    out.push_back(std::move(merged));
  }
  return out;
}

int RevitaliseComponents(std::vector<Component>& comps, const Eigen::MatrixXd& bandwidth,
                         double threshold) {
  std::vector<Component> out;
  int split = 0;
  for (Component& c : comps) {
    if (c.detail.size() == 2) {
      const Mixture self = {{1.0, c.mean, c.cov + bandwidth}};
      const double err = UnscentedHellinger(self, Convolve(c.detail, bandwidth));
      if (err > threshold) {
        ++split;
        for (const Gaussian& g : c.detail) {
          Component part;
          part.weight = c.weight * g.weight;
          part.mean = g.mean;
          part.cov = g.cov;
          if (g.cov.trace() > 0.0) {
            part.detail = SplitInTwo({1.0, g.mean, g.cov});
          } else {
            part.detail = {{1.0, g.mean, g.cov}};
          }
          out.push_back(std::move(part));
        }
        continue;
      }
    }
    out.push_back(std::move(c));
  }
  comps = std::move(out);
  return split;
}

}  // namespace curio::kde::internal
