// SPDX-License-Identifier: MIT
#pragma once
// Private helpers shared by the kde sources.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/kde/gaussian_mixture.h"
#include "curio/kde/online_kde.h"

namespace curio::kde::internal {

/// Top-down best-first compression (Kristan et al. 2011 §4.2); with `negative` non-null and a
/// non-empty density, the local error is the odKDE posterior Hellinger (Kristan & Leonardis 2014).
std::vector<Component> CompressComponents(const std::vector<Component>& comps,
                                          const Eigen::MatrixXd& bandwidth,
                                          const OnlineKdeOptions& options,
                                          const NegativeModel* negative);

/// Revitalisation (Kristan et al. 2011 §4.3): components whose detailed model differs from them by
/// more than the threshold are replaced by its two parts. Returns how many were split.
int RevitaliseComponents(std::vector<Component>& comps, const Eigen::MatrixXd& bandwidth,
                         double threshold);

/// Moment-matched Gaussian of a sample model (Kristan et al. 2011 eq. 6), covariance unbiased by
/// N/(N-1) for n_eff > 1.
Gaussian SampleMomentsOf(const std::vector<Component>& comps, double n_eff);

/// Lower Cholesky factor of a covariance, regularised by a growing relative ridge (from
/// 1e-10 trace/d) when it is not positive definite; returns log |cov| of the factored matrix.
double RobustCholesky(const Eigen::MatrixXd& cov, Eigen::MatrixXd& chol_l);

/// log N(x; 0, S) for a positive definite S given by its lower Cholesky factor's log-determinant.
double LogGaussianAtZero(const Eigen::VectorXd& delta, const Eigen::MatrixXd& cov);

/// Row-major JSON arrays for Eigen objects and their checked inverses.
json::Json ToJsonArray(const Eigen::VectorXd& v);
json::Json ToJsonArray(const Eigen::MatrixXd& m);
Result<Eigen::VectorXd> VectorFromJson(const json::Json& object, std::string_view key, int size,
                                       const Location& where);
Result<Eigen::MatrixXd> MatrixFromJson(const json::Json& object, std::string_view key, int rows,
                                       const Location& where);

/// Projection of `w` onto the probability simplex (Duchi et al. 2008).
Eigen::VectorXd ProjectToSimplex(const Eigen::VectorXd& w);

}  // namespace curio::kde::internal

namespace curio::kde::internal {
json::Json OptionsToJson(const OnlineKdeOptions& o);
Result<OnlineKdeOptions> OptionsFromJson(const json::Json& j, const Location& where);
}  // namespace curio::kde::internal
