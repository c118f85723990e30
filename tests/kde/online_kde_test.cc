// SPDX-License-Identifier: MIT
#include "curio/kde/online_kde.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curio/core/rng.h"

namespace curio::kde {
namespace {

OnlineKde Make(int dim, OnlineKdeOptions o = {}) {
  Result<OnlineKde> k = OnlineKde::Create(o, dim);
  EXPECT_TRUE(k.ok()) << k.error();
  return std::move(k).value();
}

TEST(kde_OnlineKde, OptionsValidateNamesFieldAndRule) {
  OnlineKdeOptions o;
  o.compression_threshold = 0.0;
  EXPECT_EQ(o.Validate().message(), "OnlineKdeOptions::compression_threshold = 0; must be > 0");
  o = {};
  o.forgetting = 1.5;
  EXPECT_EQ(o.Validate().message(), "OnlineKdeOptions::forgetting = 1.5; must be in (0, 1]");
  EXPECT_FALSE(OnlineKde::Create({}, 0).ok());
}

TEST(kde_OnlineKde, RejectsDimensionMismatchAndNaNWithoutChangingTheModel) {
  OnlineKde k = Make(2);
  ASSERT_TRUE(k.Update(Eigen::Vector2d(0, 0)).ok());
  const Status s = k.Update(Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "dimension mismatch: the model has 2 features, the point has 3");
  const Status n = k.Update(Eigen::Vector2d(0, std::nan("")));
  EXPECT_EQ(n.message(), "feature 1 is nan; features must be finite");
  EXPECT_EQ(k.num_components(), 1);
  EXPECT_EQ(k.Update(Eigen::Vector2d(1, 1), 0.0).message(), "update weight = 0; must be > 0");
}

TEST(kde_OnlineKde, CompressionKeepsMassAndMomentsAndRespectsBudget) {
  OnlineKdeOptions o;
  o.em_shortcut = false;
  OnlineKde k = Make(2, o);
  Rng rng(7);
  for (int i = 0; i < 300; ++i) {
    const double c = rng.Bernoulli(0.5) ? -2.0 : 2.0;
    ASSERT_TRUE(k.Update(Eigen::Vector2d(c + rng.Normal(), 0.5 * rng.Normal())).ok());
  }
  // Moments before and after a forced compression.
  const Gaussian before = k.SampleMoments();
  double mass = 0.0;
  for (const Component& c : k.components()) mass += c.weight;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  k.Compress();
  const Gaussian after = k.SampleMoments();
  mass = 0.0;
  for (const Component& c : k.components()) mass += c.weight;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_TRUE(after.mean.isApprox(before.mean, 1e-9)) << after.mean << "\n" << before.mean;
  EXPECT_TRUE(after.cov.isApprox(before.cov, 1e-9)) << after.cov << "\n" << before.cov;
  EXPECT_LE(k.num_components(), 2 * 15);
  EXPECT_GE(k.compression_stats().compressions, 1);
}

}  // namespace
}  // namespace curio::kde
