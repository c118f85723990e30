// SPDX-License-Identifier: MIT
// Compression of the sample model (Kristan, Leonardis & Skočaj 2011 §4; Kristan & Leonardis 2014
// §IV) and revitalisation (Kristan et al. 2011 §4.3).
//
// The compressed sample model replaces clusters of components by their moment-matched Gaussians
// (Kristan et al. 2011 eq. 6). Which clusters is read off a *compression hierarchy*, a binary tree
// over the components whose root holds all of them:
//   - principal split (oKDE, 2011 §4, hierarchicalCompression_BestFirst.m): built top-down, each
//     node split in two by the two-component approximation of its sub-mixture — initialised by
//     splitting its moment-matched Gaussian along the principal axis, then refined by two-means
//     on the components (getTwoGaussianApproximation.m); children are built when the cut reaches
//     the node;
//   - centroid linkage (odKDE, 2014 §IV, hierarchicalCompression_BestFirstCombLinkage*.m): built
//     bottom-up as the centroid-linkage dendrogram of the component means (std-normalised,
//     weighted centroids), O(M^2) with nearest-neighbour caching.
// The hierarchy is cut best-first: starting from the root, the frontier node with the largest
// local error is replaced by its two children until the stop rule holds. Local error of a node C
// with sub-mixture p_C = sum_{i in C} a_i N(mu_i, S_i + H) and moment-matched Gaussian g_C:
//   - reconstructive (oKDE): the weighted unscented Hellinger distance D_H(g_C, p_C) (2011 §4.1,
//     proposal f0 = (g_C + p_C)/2, weights not renormalised); stop when max_C D_H <= D_th;
//   - discriminative (odKDE, 2014 eq. for the "discrimination loss"): the Hellinger distance
//     between the two-class posteriors p(pos|x), p(neg|x) before and after replacing p_C by g_C,
//     over the same sigma points; stop when K sqrt(sum_C H_d,C^2) <= th_disc (K = 2 classes: the
//     value and the pooled negatives).
// Every merged component keeps a detailed model: the two-component approximation of the detailed
// models of its members (2011 §4.2; combineSubLayersOf in hierarchicalCompression_BestFirst.m).
//
// Evaluation cost: the sigma points of every KDE component and the densities of all components
// (and of the negative model) at them are computed once per compression; a node's error then
// needs only its own moment-matched Gaussian and subset sums over its members.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "internal.h"

namespace curio::kde::internal {
namespace {

// Weighted moment match of items[idx] (sample-level), without copying the Gaussians.
Gaussian MomentMatchOf(const Mixture& items, const std::vector<int>& idx) {
  const Eigen::Index d = items.front().mean.size();
  Gaussian g;
  g.weight = 0.0;
  g.mean = Eigen::VectorXd::Zero(d);
  for (int i : idx) {
    const Gaussian& it = items[static_cast<std::size_t>(i)];
    g.weight += it.weight;
    g.mean += it.weight * it.mean;
  }
  g.mean /= g.weight;
  g.cov = Eigen::MatrixXd::Zero(d, d);
  for (int i : idx) {
    const Gaussian& it = items[static_cast<std::size_t>(i)];
    const Eigen::VectorXd dm = it.mean - g.mean;
    g.cov += (it.weight / g.weight) * it.cov;
    g.cov.noalias() += (it.weight / g.weight) * dm * dm.transpose();
  }
  g.cov = 0.5 * (g.cov + g.cov.transpose());
  return g;
}

// Two-component approximation of a set of Gaussians (getTwoGaussianApproximation.m): split along
// the principal axis of their moment-matched Gaussian, then two-means with the Gaussian KL-like
// cost log|C_s| + tr(C_s^-1 C_i) + D^T C_s^-1 D (C = covariance + h), at most 20 iterations.
// tr(C_s^-1 C_i) is the Frobenius product with the side's inverse: O(d^2) per item. Returns the
// side (0/1) of each item; both sides are non-empty for n >= 2.
std::vector<int> TwoMeans(const Mixture& items, const Eigen::MatrixXd& h) {
  const std::size_t n = items.size();
  std::vector<int> side(n, 0);
  if (n < 2) return side;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  const Gaussian mm = MomentMatchOf(items, all);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(mm.cov);
  const Eigen::VectorXd v = es.eigenvectors().col(mm.cov.rows() - 1);
  std::vector<double> proj(n);
  for (std::size_t i = 0; i < n; ++i) proj[i] = v.dot(items[i].mean - mm.mean);
  int n1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    side[i] = proj[i] > 0.0 ? 1 : 0;
    n1 += side[i];
  }
  if (n1 == 0 || n1 == static_cast<int>(n)) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return proj[a] < proj[b];
    });
    for (std::size_t r = 0; r < n; ++r) side[order[r]] = r < n / 2 ? 0 : 1;
  }
  const auto d = static_cast<double>(mm.mean.size());
  std::vector<int> next(n);
  std::vector<int> members[2];
  for (int iter = 0; iter < 20; ++iter) {
    members[0].clear();
    members[1].clear();
    for (std::size_t i = 0; i < n; ++i) members[side[i]].push_back(static_cast<int>(i));
    Eigen::MatrixXd inv[2];
    Eigen::VectorXd mean[2];
    double log_det[2];
    for (int s = 0; s < 2; ++s) {
      const Gaussian g = MomentMatchOf(items, members[s]);
      mean[s] = g.mean;
      Eigen::MatrixXd l;
      log_det[s] = RobustCholesky(g.cov + h, l);
      inv[s] = Eigen::MatrixXd::Identity(l.rows(), l.rows());
      l.triangularView<Eigen::Lower>().solveInPlace(inv[s]);
      inv[s] = inv[s].transpose() * inv[s];  // (L L^T)^-1 = L^-T L^-1
    }
    int count1 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double cost[2];
      for (int s = 0; s < 2; ++s) {
        const Eigen::VectorXd dm = items[i].mean - mean[s];
        cost[s] = log_det[s] + inv[s].cwiseProduct(items[i].cov + h).sum() - d +
                  dm.dot(inv[s] * dm);
      }
      next[i] = cost[1] < cost[0] ? 1 : 0;
      count1 += next[i];
    }
    if (count1 == 0 || count1 == static_cast<int>(n) || next == side) break;
    side = next;
  }
  return side;
}

struct Node {
  std::vector<int> members;  // indices into the sample model
  int child[2] = {-1, -1};
  bool has_mm = false;
  Gaussian mm;  // sample-level moment match of the members
};

// The compression hierarchy over the components (see the file comment).
class Hierarchy {
 public:
  Hierarchy(const std::vector<Component>& comps, const Eigen::MatrixXd& h,
            CompressionHierarchy kind)
      : h_(h), kind_(kind) {
    items_.reserve(comps.size());
    for (const Component& c : comps) items_.push_back({c.weight, c.mean, c.cov});
    if (kind_ == CompressionHierarchy::kCentroidLinkage) {
      BuildLinkage();
    } else {
      Node root;
      root.members.resize(comps.size());
      std::iota(root.members.begin(), root.members.end(), 0);
      nodes_.push_back(std::move(root));
      root_ = 0;
    }
  }

  int root() const { return root_; }
  const std::vector<int>& members(int n) const { return nodes_[Index(n)].members; }

  const Gaussian& Moments(int n) {
    Node& node = nodes_[Index(n)];
    if (!node.has_mm) {
      node.mm = MomentMatchOf(items_, node.members);
      node.has_mm = true;
    }
    return node.mm;
  }

  // The two children of a node with >= 2 members (built on demand for the principal split).
  std::pair<int, int> Children(int n) {
    if (nodes_[Index(n)].child[0] < 0) {
      const std::vector<int> parent = nodes_[Index(n)].members;
      Mixture sub;
      sub.reserve(parent.size());
      for (int m : parent) sub.push_back(items_[Index(m)]);
      const std::vector<int> side = TwoMeans(sub, h_);
      Node parts[2];
      for (std::size_t i = 0; i < side.size(); ++i)
        parts[side[i]].members.push_back(parent[i]);
      for (int s = 0; s < 2; ++s) {
        nodes_[Index(n)].child[s] = static_cast<int>(nodes_.size());
        nodes_.push_back(std::move(parts[s]));
      }
    }
    return {nodes_[Index(n)].child[0], nodes_[Index(n)].child[1]};
  }

 private:
  static std::size_t Index(int i) { return static_cast<std::size_t>(i); }

  // Agglomerative centroid linkage on the means normalised by the per-feature standard deviation
  // of the KDE's moment-matched Gaussian; the distance between clusters is the squared distance of
  // their weighted centroids. Nearest-neighbour cache per active cluster.
  void BuildLinkage() {
    const std::size_t m = items_.size();
    std::vector<int> all(m);
    std::iota(all.begin(), all.end(), 0);
    const Gaussian g = MomentMatchOf(items_, all);
    const Eigen::VectorXd scale =
        (g.cov.diagonal() + h_.diagonal()).cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    std::vector<Eigen::VectorXd> centroid(m);
    std::vector<double> weight(m);
    std::vector<int> node_of(m);
    std::vector<bool> active(m, true);
    for (std::size_t i = 0; i < m; ++i) {
      centroid[i] = items_[i].mean.cwiseProduct(scale);
      weight[i] = items_[i].weight;
      Node leaf;
      leaf.members = {static_cast<int>(i)};
      nodes_.push_back(std::move(leaf));
      node_of[i] = static_cast<int>(i);
    }
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<std::size_t> nn(m, 0);
    std::vector<double> nd(m, inf);
    auto refresh = [&](std::size_t i) {
      nd[i] = inf;
      for (std::size_t j = 0; j < m; ++j) {
        if (j == i || !active[j]) continue;
        const double dist = (centroid[i] - centroid[j]).squaredNorm();
        if (dist < nd[i]) {
          nd[i] = dist;
          nn[i] = j;
        }
      }
    };
    for (std::size_t i = 0; i < m; ++i) refresh(i);
    for (std::size_t step = 1; step < m; ++step) {
      std::size_t a = m;
      for (std::size_t i = 0; i < m; ++i)
        if (active[i] && (a == m || nd[i] < nd[a])) a = i;
      const std::size_t b = nn[a];
      Node merged;
      merged.child[0] = node_of[a];
      merged.child[1] = node_of[b];
      merged.members = nodes_[Index(node_of[a])].members;
      const std::vector<int>& mb = nodes_[Index(node_of[b])].members;
      merged.members.insert(merged.members.end(), mb.begin(), mb.end());
      const double w = weight[a] + weight[b];
      centroid[a] = (weight[a] * centroid[a] + weight[b] * centroid[b]) / w;
      weight[a] = w;
      active[b] = false;
      node_of[a] = static_cast<int>(nodes_.size());
      nodes_.push_back(std::move(merged));
      refresh(a);
      for (std::size_t i = 0; i < m; ++i) {
        if (!active[i] || i == a) continue;
        if (nn[i] == a || nn[i] == b) {
          refresh(i);
        } else {
          const double dist = (centroid[i] - centroid[a]).squaredNorm();
          if (dist < nd[i]) {
            nd[i] = dist;
            nn[i] = a;
          }
        }
      }
    }
    root_ = static_cast<int>(nodes_.size()) - 1;
  }

  Mixture items_;
  const Eigen::MatrixXd& h_;
  CompressionHierarchy kind_;
  std::vector<Node> nodes_;
  int root_ = 0;
};

// Local errors of hierarchy nodes, with the per-component sigma points and the densities at them
// computed once.
class LocalCost {
 public:
  LocalCost(const std::vector<Component>& comps, const Eigen::MatrixXd& h,
            const NegativeModel* negative)
      : h_(h), negative_(negative) {
    Mixture kde;
    kde.reserve(comps.size());
    for (const Component& c : comps) kde.push_back({c.weight, c.mean, c.cov + h});
    weights_.resize(comps.size());
    for (std::size_t i = 0; i < comps.size(); ++i) weights_[i] = comps[i].weight;
    full_ = MixtureEvaluator(kde);
    if (negative_ != nullptr) {
      neg_ = MixtureEvaluator(negative_->density);
      log_prior_ratio_ = std::log(negative_->prior_negative) - std::log(negative_->prior_positive);
    }
    const std::size_t m = comps.size();
    points_.resize(m);
    comp_logs_.resize(m);
    full_logs_.resize(m);
    neg_logs_.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      const int j = static_cast<int>(i);
      UnscentedPoints(full_.mean(j), full_.cholesky(j), points_[i], unscented_);
      full_.LogComponentDensities(points_[i], comp_logs_[i]);
      full_logs_[i] = RowLogSumExp(comp_logs_[i]);
      if (negative_ != nullptr) neg_.LogDensities(points_[i], neg_logs_[i]);
    }
  }

  double Error(const std::vector<int>& members, const Gaussian& mm) const {
    if (members.size() < 2) return 0.0;
    const MixtureEvaluator node({{mm.weight, mm.mean, mm.cov + h_}});
    double sum = 0.0;
    Eigen::VectorXd lg, lq, lf;
    std::vector<double> buf(members.size());
    // Sigma points of the member components (f0 weight a_i / 2 each).
    for (int i : members) {
      const std::size_t ii = static_cast<std::size_t>(i);
      node.LogDensities(points_[ii], lg);
      const Eigen::MatrixXd& logs = comp_logs_[ii];
      for (Eigen::Index p = 0; p < logs.rows(); ++p) {
        for (std::size_t k = 0; k < members.size(); ++k) buf[k] = logs(p, members[k]);
        const double ls = LogSumExp(buf);
        const double lqp = negative_ != nullptr ? neg_logs_[ii](p) : 0.0;
        sum += 0.5 * weights_[ii] * unscented_(p) * Term(lg(p), ls, full_logs_[ii](p), lqp);
      }
    }
    // Sigma points of the moment-matched Gaussian (f0 weight w_C / 2).
    Eigen::MatrixXd pts, logs;
    Eigen::VectorXd u;
    UnscentedPoints(mm.mean, node.cholesky(0), pts, u);
    node.LogDensities(pts, lg);
    full_.LogComponentDensities(pts, logs);
    lf = RowLogSumExp(logs);
    if (negative_ != nullptr) neg_.LogDensities(pts, lq);
    for (Eigen::Index p = 0; p < pts.cols(); ++p) {
      for (std::size_t k = 0; k < members.size(); ++k) buf[k] = logs(p, members[k]);
      const double ls = LogSumExp(buf);
      sum += 0.5 * mm.weight * u(p) * Term(lg(p), ls, lf(p), negative_ != nullptr ? lq(p) : 0.0);
    }
    return std::sqrt(std::abs(0.5 * sum));
  }

 private:
  static Eigen::VectorXd RowLogSumExp(const Eigen::MatrixXd& logs) {
    Eigen::VectorXd out(logs.rows());
    for (Eigen::Index p = 0; p < logs.rows(); ++p) {
      const double mx = logs.row(p).maxCoeff();
      out(p) = std::isfinite(mx) ? mx + std::log((logs.row(p).array() - mx).exp().sum()) : mx;
    }
    return out;
  }

  // The summand at one sigma point, before its weight: lg = log g_C, ls = log p_C, lf = log of the
  // whole KDE, lq = log of the negative model.
  double Term(double lg, double ls, double lf, double lq) const {
    if (negative_ == nullptr) {
      // (sqrt g - sqrt p_C)^2 / f0 with f0 = (g + p_C)/2.
      const double mx = std::max(lg, ls);
      if (!std::isfinite(mx)) return 0.0;
      const double l0 = std::log(0.5) + mx + std::log(std::exp(lg - mx) + std::exp(ls - mx));
      const double r1 = std::exp(0.5 * (lg - l0)), r2 = std::exp(0.5 * (ls - l0));
      return (r1 - r2) * (r1 - r2);
    }
    // Posterior of the positive class before (p1) and after (p2) replacing p_C by g_C
    // (localDiscCostModel.m): the KDE after is f - p_C + g.
    if (!std::isfinite(lf)) return 0.0;
    const double rest = std::max(0.0, 1.0 - std::exp(ls - lf));
    const double l2 = lf + std::log(std::max(1e-300, rest + std::exp(lg - lf)));
    const double p1 = 1.0 / (1.0 + std::exp(log_prior_ratio_ + lq - lf));
    const double p2 = 1.0 / (1.0 + std::exp(log_prior_ratio_ + lq - l2));
    const double a = std::sqrt(p1) - std::sqrt(p2);
    const double b = std::sqrt(1.0 - p1) - std::sqrt(1.0 - p2);
    return a * a + b * b;
  }

  const Eigen::MatrixXd& h_;
  const NegativeModel* negative_;
  std::vector<double> weights_;
  MixtureEvaluator full_, neg_;
  double log_prior_ratio_ = 0.0;
  Eigen::VectorXd unscented_;
  std::vector<Eigen::MatrixXd> points_;     // sigma points of each KDE component (columns)
  std::vector<Eigen::MatrixXd> comp_logs_;  // [i](p, j) = log a_j K_j(point p of component i)
  std::vector<Eigen::VectorXd> full_logs_;  // [i](p) = log p_kde at those points
  std::vector<Eigen::VectorXd> neg_logs_;   // [i](p) = log p_neg at those points
};

// Detailed model of a merged component: the two-component approximation (TwoMeans) of its members'
// detailed models, each side moment-matched, weights relative to the component.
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
    std::vector<int> parts[2];
    for (std::size_t i = 0; i < items.size(); ++i) parts[side[i]].push_back(static_cast<int>(i));
    for (const std::vector<int>& p : parts)
      if (!p.empty()) out.push_back(MomentMatchOf(items, p));
  }
  for (Gaussian& g : out) g.weight /= total;
  return out;
}

struct Cut {
  int node = 0;
  double error = 0.0;
};

}  // namespace

std::vector<Component> CompressComponents(const std::vector<Component>& comps,
                                          const Eigen::MatrixXd& bandwidth,
                                          const OnlineKdeOptions& options,
                                          const NegativeModel* negative) {
  const std::size_t n = comps.size();
  const std::size_t min_clusters =
      std::min(n, static_cast<std::size_t>(std::max(1, options.min_components)));
  if (n <= min_clusters) return comps;
  Hierarchy tree(comps, bandwidth, options.compression_hierarchy);
  const LocalCost cost(comps, bandwidth, negative);
  auto make = [&](int node) {
    return Cut{node, cost.Error(tree.members(node), tree.Moments(node))};
  };
  std::vector<Cut> frontier = {make(tree.root())};
  for (;;) {
    std::size_t worst = 0;
    double total_sq = 0.0;
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      total_sq += frontier[k].error * frontier[k].error;
      if (frontier[k].error > frontier[worst].error) worst = k;
    }
    const bool enough = frontier.size() >= min_clusters;
    if (tree.members(frontier[worst].node).size() < 2) {
      if (enough) break;
      // Only singletons with error 0 are left but more clusters are required: split the largest.
      worst = 0;
      for (std::size_t k = 0; k < frontier.size(); ++k)
        if (tree.members(frontier[k].node).size() > tree.members(frontier[worst].node).size())
          worst = k;
      if (tree.members(frontier[worst].node).size() < 2) break;
    } else if (enough) {
      const bool done = negative != nullptr
                            ? 2.0 * std::sqrt(total_sq) <= options.discrimination_threshold
                            : frontier[worst].error <= options.compression_threshold;
      if (done) break;
    }
    const auto [a, b] = tree.Children(frontier[worst].node);
    frontier[worst] = make(a);
    frontier.push_back(make(b));
  }
  std::vector<Component> out;
  out.reserve(frontier.size());
  for (const Cut& c : frontier) {
    const std::vector<int>& members = tree.members(c.node);
    if (members.size() == 1) {
      out.push_back(comps[static_cast<std::size_t>(members[0])]);
      continue;
    }
    const Gaussian& mm = tree.Moments(c.node);
    Component merged;
    merged.weight = mm.weight;
    merged.mean = mm.mean;
    merged.cov = mm.cov;
    merged.detail = MergedDetail(comps, members, bandwidth);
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
