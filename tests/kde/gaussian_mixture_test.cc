// SPDX-License-Identifier: MIT
#include "curio/kde/gaussian_mixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace curio::kde {
namespace {

Gaussian G1(double w, double mu, double var) {
  return {w, Eigen::VectorXd::Constant(1, mu), Eigen::MatrixXd::Constant(1, 1, var)};
}

TEST(kde_GaussianMixture, MomentMatchOfTwoPointsIsTheirMeanAndSpread) {
  const Gaussian g = MomentMatch({G1(0.5, -1.0, 0.0), G1(0.5, 1.0, 0.0)});
  EXPECT_DOUBLE_EQ(g.weight, 1.0);
  EXPECT_NEAR(g.mean(0), 0.0, 1e-15);
  EXPECT_NEAR(g.cov(0, 0), 1.0, 1e-15);
}

TEST(kde_GaussianMixture, SplitInTwoPreservesMeanAndCovariance) {
  Gaussian g;
  g.weight = 0.7;
  g.mean = Eigen::Vector2d(1.0, -2.0);
  g.cov = (Eigen::Matrix2d() << 3.0, 1.0, 1.0, 2.0).finished();
  const Gaussian back = MomentMatch(SplitInTwo(g));
  EXPECT_NEAR(back.weight, 0.7, 1e-15);
  EXPECT_TRUE(back.mean.isApprox(g.mean, 1e-12));
  EXPECT_TRUE(back.cov.isApprox(g.cov, 1e-12));
}

TEST(kde_GaussianMixture, EvaluatorMatchesClosedFormDensity) {
  const MixtureEvaluator e({G1(1.0, 0.5, 4.0)});
  const double x = 1.7;
  const double expected = std::exp(-0.5 * (x - 0.5) * (x - 0.5) / 4.0) / std::sqrt(2.0 * std::numbers::pi * 4.0);
  EXPECT_NEAR(e.Density(Eigen::VectorXd::Constant(1, x)), expected, 1e-14);
}

TEST(kde_GaussianMixture, HellingerOfIdenticalIsZeroAndOfDistantIsNearOne) {
  const Mixture a = {G1(1.0, 0.0, 1.0)};
  EXPECT_NEAR(UnscentedHellinger(a, a), 0.0, 1e-12);
  const Mixture b = {G1(1.0, 50.0, 1.0)};
  EXPECT_NEAR(UnscentedHellinger(a, b), 1.0, 1e-6);
}

TEST(kde_GaussianMixture, UnscentedHellingerIsCloseToClosedFormForTwoGaussians) {
  // Closed form for 1-D Gaussians: H^2 = 1 - sqrt(2 s1 s2 / (s1^2 + s2^2)) exp(-(m1-m2)^2 / (4 (s1^2+s2^2))).
  const double s1 = 1.0, s2 = 1.5, dm = 1.0;
  const double h2 = 1.0 - std::sqrt(2.0 * s1 * s2 / (s1 * s1 + s2 * s2)) *
                              std::exp(-dm * dm / (4.0 * (s1 * s1 + s2 * s2)));
  const double h = UnscentedHellinger({G1(1.0, 0.0, s1 * s1)}, {G1(1.0, dm, s2 * s2)});
  EXPECT_NEAR(h, std::sqrt(h2), 0.05);  // the unscented transform is an approximation
}

TEST(kde_GaussianMixture, MarginalPicksSubBlocks) {
  Gaussian g;
  g.weight = 1.0;
  g.mean = Eigen::Vector3d(1, 2, 3);
  g.cov = Eigen::Matrix3d::Identity();
  g.cov(0, 2) = g.cov(2, 0) = 0.5;
  const std::vector<int> dims = {2, 0};
  const Mixture m = Marginal({g}, dims);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].mean, Eigen::Vector2d(3, 1));
  EXPECT_DOUBLE_EQ(m[0].cov(0, 1), 0.5);
}

}  // namespace
}  // namespace curio::kde
