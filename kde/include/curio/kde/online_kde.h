// SPDX-License-Identifier: MIT
#pragma once
// Online kernel density estimation (oKDE): Kristan, Leonardis & Skočaj 2011, "Multivariate online
// kernel density estimation with Gaussian kernels", Pattern Recognition 44(10). The estimator keeps
// a compressed *sample model* (a Gaussian mixture whose covariances do not include the kernel)
// apart from the bandwidth H, so that p_kde(x) = sum_i a_i N(x; mu_i, Sigma_i + H) (their eq. 3).
// New observations enter as zero-covariance components; every component carries a two-component
// "detailed model" used to undo over-compression (revitalisation, §4.3). The bandwidth is the
// plug-in AMISE optimum computed from the sample model alone (§3, eq. 11-14), and compression is a
// top-down best-first clustering with the unscented Hellinger distance as local error (§4.2).
// Discrimination-aware compression (odKDE, Kristan & Leonardis 2014, "Online discriminative kernel
// density estimator with Gaussian kernels", IEEE T-Cybernetics 44(3)) and unlearning (Kristan,
// Skočaj & Leonardis 2010, "Online kernel density estimation for interactive learning", Image and
// Vision Computing 28(7)) use the same state.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/core/status.h"
#include "curio/kde/gaussian_mixture.h"

namespace curio::kde {

/// How the plug-in bandwidth evaluates R(p, F, G) = int tr^2(F Hess p(x)) dx.
enum class BandwidthMethod {
  kExact,     // the published closed form with full covariances (Kristan et al. 2011 eq. 14).
  kDiagonal,  // Maggot v3.4 approximation: diagonal covariances in whitened space, O(M^2 d).
};

/// The pilot bandwidth with which R(p, F, G) is evaluated on the sample model.
enum class BandwidthPilot {
  kNormalReference,  // Silverman's rule on the sample covariance (Kristan et al. 2011 eq. 15).
  kTwoStage,  // AMSE-optimal pilot from a normal-reference estimate of int |grad Lap p|^2: the
              // two-stage direct plug-in (Wand & Jones 1995 §3.6.1; Sheather & Jones 1991).
};

/// The compression hierarchy cut by best-first compression (compression.cc).
enum class CompressionHierarchy {
  kPrincipalSplit,   // top-down two-way splits along the principal axis refined by two-means
                     // (Kristan et al. 2011 §4, the published oKDE).
  kCentroidLinkage,  // bottom-up centroid-linkage dendrogram of the component means (Kristan &
                     // Leonardis 2014 §IV, the published odKDE).
};

struct OnlineKdeOptions {
  // D_th: local (weighted) unscented Hellinger error of a merged cluster; > 0. Each compression
  // adds up to D_th per cluster and the error accumulates over the stream (docs/kde.md), so the
  // default is below Maggot's 0.02: at 0.005 the online KDE stays within 1.2x of a CV batch KDE.
  double compression_threshold = 0.005;
  double discrimination_threshold = 0.12;  // odKDE stop rule K sqrt(sum H_d^2) <= th; > 0.
  int component_budget = 0;  // compress above this many components; 0 = min(15, (d^2-d)/2+2d+1).
  int min_components = 2;    // compression never goes below min(this, #components); >= 1.
  double forgetting = 1.0;   // f in (0, 1]: old mass and N_eff are multiplied by f per update.
  BandwidthMethod bandwidth_method = BandwidthMethod::kExact;
  BandwidthPilot bandwidth_pilot = BandwidthPilot::kTwoStage;
  // Absorb a point close to a component instead of adding it (okde-java emUpdate, Maggot v3.4
  // apply_EM_updates). Not part of the published oKDE: it is fast but has no error control (a
  // growing component absorbs ever more, measured 1.3-3x worse Hellinger on 1-D mixtures).
  bool em_shortcut = false;
  double em_mahalanobis_sq = 2.34;  // squared Mahalanobis radius of that shortcut; > 0.
  bool revitalize = true;           // split components whose detailed model disagrees (§4.3).
  CompressionHierarchy compression_hierarchy = CompressionHierarchy::kPrincipalSplit;
  // Regulariser (see docs/kde.md): H += null_regularizer^2 * P0 H_ref P0 + ridge^2 * H_ref where
  // H_ref is the Silverman bandwidth of the reference covariance and P0 projects onto the
  // directions in which this model's sample covariance is singular.
  double null_regularizer = 0.2;       // >= 0.
  double ridge_regularizer = 0.01;     // >= 0.
  double singular_eigen_ratio = 1e-7;  // eigenvalues below ratio * largest are "singular"; > 0.
  double default_variance = 1.0;       // reference variance per feature before any is known; > 0.
  // Low-sample floor: h^2 >= min(1, low_sample_floor (k+2)/N_eff) h^2_Silverman in whitened space.
  double low_sample_floor = 2.0;  // >= 0; 0 = the plain plug-in bandwidth.
  // Low-sample prior nu: H += nu / (N_eff + nu) * C_ref (the reference covariance itself, all
  // directions). >= 0; 0 = off. The concept learner uses 1 (docs/kde.md, few-shot curve).
  double low_sample_prior = 0.0;
  // While the sample covariance is singular (fewer samples than dimensions), use the null-space
  // kernel null_regularizer^2 H_ref in all directions, not the plug-in on the seen ones.
  bool low_sample_shared_kernel = false;
  Status Validate() const;
  friend bool operator==(const OnlineKdeOptions&, const OnlineKdeOptions&) = default;
};

/// One component of the sample model with its detailed model (relative weights summing to 1).
struct Component {
  double weight = 0.0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;  // sample-model covariance, without the bandwidth.
  Mixture detail;       // <= 2 Gaussians (sample-model covariances).
};

/// The competing classes seen by discriminative (odKDE) compression: a KDE-level mixture (kernels
/// already included) and the priors of the positive class and of that negative mixture.
struct NegativeModel {
  Mixture density;  // normalised to total weight 1; empty = reconstructive compression.
  double prior_positive = 0.5;
  double prior_negative = 0.5;
};
using NegativeModelFn = std::function<NegativeModel()>;

struct UnlearnOptions {
  double negative_bandwidth_scale = 2.5;  // H_neg = scale^2 H (Kristan et al. 2010); > 0.
  double crumble_mahalanobis = 3.0;       // crumble components within this radius of a negative.
  int max_weight_iterations = 3000;       // projected-gradient steps of the simplex L2 refit; >= 1.
  Status Validate() const;
};

/// What the last compression did, for Summaries and benchmarks.
struct CompressionStats {
  int compressions = 0;  // how often compression ran
  int revitalised = 0;   // components split by revitalisation
  int last_before = 0;
  int last_after = 0;
};

class OnlineKde {
 public:
  /// An empty estimator of dimension `dim` (>= 1). InvalidArgument for bad options or dimension.
  static Result<OnlineKde> Create(const OnlineKdeOptions& options, int dim);

  /// Adds observation x with weight > 0 (Kristan et al. 2011 §4, Algorithm 1): a Dirac component
  /// (or the EM shortcut), new bandwidth, then revitalisation and compression if the component
  /// budget is exceeded. `negative` (optional) switches compression to odKDE.
  /// InvalidArgument on dimension mismatch, non-finite x or weight <= 0; the model is unchanged.
  Status Update(const Eigen::VectorXd& x,
                double weight = 1.0,
                const NegativeModelFn& negative = {});
  /// Update without compression (information-gain look-ahead).
  Status UpdateWithoutCompression(const Eigen::VectorXd& x, double weight = 1.0);
  /// Runs revitalisation and compression now, regardless of the budget.
  void Compress(const NegativeModelFn& negative = {});

  /// Removes density at the negative examples (Kristan, Skočaj & Leonardis 2010): target
  /// p(x)(1 - p_neg(x)/max p_neg), overlapping components crumbled, weights refit on the simplex
  /// by L2 minimisation. InvalidArgument for bad input; FailedPrecondition on an empty model.
  Status Unlearn(std::span<const Eigen::VectorXd> negatives, const UnlearnOptions& options = {});

  /// p_kde(x). 0 for an empty model. Precondition (checked, InvalidArgument): x.size() == dim().
  Result<double> Evaluate(const Eigen::VectorXd& x) const;
  Result<double> LogEvaluate(const Eigen::VectorXd& x) const;
  /// The KDE as a mixture: components convolved with the bandwidth (weights sum to 1).
  Mixture Kde() const;
  /// The KDE marginal on `dims`.
  Mixture KdeMarginal(std::span<const int> dims) const;
  /// Moment-matched Gaussian of the sample model (unbiased by N/(N-1)).
  Gaussian SampleMoments() const;

  /// Covariance whose Silverman bandwidth regularises singular directions (e.g. the pooled
  /// covariance of all classes of a concept set). Empty = use this model's own / default.
  /// Takes effect at the next bandwidth refresh (next Update or compression).
  void SetReferenceCovariance(const Eigen::MatrixXd& cov);

  int dim() const { return dim_; }
  bool empty() const { return components_.empty(); }
  const std::vector<Component>& components() const { return components_; }
  int num_components() const { return static_cast<int>(components_.size()); }
  const Eigen::MatrixXd& bandwidth() const { return bandwidth_; }
  double effective_sample_count() const { return n_eff_; }
  double component_budget() const { return budget_; }
  const OnlineKdeOptions& options() const { return options_; }
  const CompressionStats& compression_stats() const { return stats_; }

  /// Versioned JSON state; FromJson validates every field (located errors under `where`).
  json::Json ToJson() const;
  static Result<OnlineKde> FromJson(const json::Json& j, const Location& where);

 private:
  OnlineKde(const OnlineKdeOptions& options, int dim);
  Status CheckPoint(const Eigen::VectorXd& x) const;
  void AddPoint(const Eigen::VectorXd& x, double weight, bool allow_shortcut);
  void RefreshBandwidth();
  void Revitalise();
  void CompressNow(const NegativeModelFn& negative);
  void UpdateBudget(int after);

  OnlineKdeOptions options_;
  int dim_ = 0;
  std::vector<Component> components_;
  double n_eff_ = 0.0;
  double sum_weights_ = 0.0;
  double budget_ = 0.0;
  double initial_budget_ = 0.0;
  Eigen::MatrixXd bandwidth_;
  Eigen::MatrixXd reference_cov_;  // empty when not set
  CompressionStats stats_;
};

namespace internal {
/// Plug-in AMISE bandwidth of a sample model (exposed for tests and the benchmark).
Eigen::MatrixXd PluginBandwidth(const std::vector<Component>& comps,
                                double n_eff,
                                BandwidthMethod method,
                                BandwidthPilot pilot,
                                double singular_eigen_ratio,
                                double low_sample_floor,
                                Eigen::MatrixXd* null_projector);
}  // namespace internal

}  // namespace curio::kde
