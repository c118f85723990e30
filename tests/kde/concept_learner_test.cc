// SPDX-License-Identifier: MIT
#include "curio/kde/concept_learner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "curio/core/rng.h"

namespace curio::kde {
namespace {

ConceptLearner TwoColours(int n_per_class, std::uint64_t seed) {
  Result<ConceptLearner> l = ConceptLearner::Create({}, 2, "colour");
  EXPECT_TRUE(l.ok()) << l.error();
  Rng rng(seed);
  for (int i = 0; i < n_per_class; ++i) {
    EXPECT_TRUE(l->Learn(Eigen::Vector2d(rng.Normal(-2, 0.5), rng.Normal(0, 0.5)), "red").ok());
    EXPECT_TRUE(l->Learn(Eigen::Vector2d(rng.Normal(2, 0.5), rng.Normal(0, 0.5)), "green").ok());
  }
  return std::move(l).value();
}

TEST(kde_ConceptLearner, PosteriorWithUnknownSumsToOne) {
  const ConceptLearner l = TwoColours(20, 1);
  for (double x : {-10.0, -2.0, 0.0, 0.3, 2.0, 40.0}) {
    const Result<ConceptPosterior> p = l.Posterior(Eigen::Vector2d(x, 0.1));
    ASSERT_TRUE(p.ok());
    const double sum = std::accumulate(p->probabilities.begin(), p->probabilities.end(), p->unknown);
    EXPECT_NEAR(sum, 1.0, 1e-12) << "x=" << x;
    EXPECT_GE(p->uncertainty, 0.0);
    EXPECT_LE(p->uncertainty, 1.0);
  }
}

TEST(kde_ConceptLearner, RecognisesLearnedValuesAndCallsFarPointsUnknown) {
  const ConceptLearner l = TwoColours(20, 2);
  EXPECT_EQ(l.Posterior(Eigen::Vector2d(-2, 0))->best, 0);
  EXPECT_EQ(l.Posterior(Eigen::Vector2d(2, 0))->best, 1);
  EXPECT_EQ(l.Posterior(Eigen::Vector2d(0, 30))->best, -1);
  EXPECT_EQ(l.Decide(Eigen::Vector2d(0, 30))->decision, Decision::kAskOpen);
  EXPECT_EQ(l.Decide(Eigen::Vector2d(-2, 0))->decision, Decision::kUpdateAutonomously);
}

TEST(kde_ConceptLearner, InformationGainIsNonNegative) {
  const ConceptLearner l = TwoColours(10, 3);
  for (double x : {-3.0, -1.0, 0.0, 0.5, 2.0, 6.0}) {
    const Result<ObservationGain> g = l.InformationGain(Eigen::Vector2d(x, 0.0));
    ASSERT_TRUE(g.ok());
    EXPECT_GE(g->expected_kl, 0.0) << "x=" << x;
  }
}

TEST(kde_ConceptLearner, CorrectionWithUnknownLabelIsAClearError) {
  ConceptLearner l = TwoColours(5, 4);
  const Status s = l.Correct(Eigen::Vector2d(0, 0), "purple", "red");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(),
            "correction: unknown value \"purple\" in concept set \"colour\" (known: red, green)");
  const Status d = l.Learn(Eigen::Vector3d(0, 0, 0), "red");
  EXPECT_EQ(d.message(),
            "dimension mismatch: concept set \"colour\" has 2 features, the observation has 3");
}

}  // namespace
}  // namespace curio::kde
