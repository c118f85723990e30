// SPDX-License-Identifier: MIT
#include "curio/kde/concept_learner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "curio/core/file.h"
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

namespace curio::kde {
namespace {

std::string Out(const std::string& name) { return std::string(CURIO_TEST_OUTPUT_DIR) + "/" + name; }

TEST(kde_ConceptLearnerPersistence, LoadOfSaveGivesIdenticalPredictions) {
  const ConceptLearner l = TwoColours(15, 5);
  const std::string path = Out("two_colours.model");
  ASSERT_TRUE(SaveConceptLearner(path, l).ok());
  const Result<ConceptLearner> back = LoadConceptLearner(path);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->values(), l.values());
  Rng rng(8);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d x(rng.Normal(0, 3), rng.Normal(0, 3));
    const ConceptPosterior a = *l.Posterior(x), b = *back->Posterior(x);
    EXPECT_EQ(a.probabilities, b.probabilities);
    EXPECT_EQ(a.unknown, b.unknown);
  }
  // Saving again gives byte-identical files.
  ASSERT_TRUE(SaveConceptLearner(Out("two_colours_again.model"), *back).ok());
  EXPECT_EQ(*ReadFile(path), *ReadFile(Out("two_colours_again.model")));
}

TEST(kde_ConceptLearnerPersistence, TruncatedOrCorruptFilesAreRefusedWithAClearMessage) {
  const ConceptLearner l = TwoColours(5, 6);
  const std::string path = Out("good.model");
  ASSERT_TRUE(SaveConceptLearner(path, l).ok());
  const std::string content = *ReadFile(path);
  const std::string truncated = Out("truncated.model");
  ASSERT_TRUE(WriteFileAtomically(truncated, content.substr(0, content.size() / 2)).ok());
  const Result<ConceptLearner> t = LoadConceptLearner(truncated);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(t.error().ToString().find(truncated + ":1: corrupt or truncated model file"),
            std::string::npos)
      << t.error();
  std::string flipped = content;
  flipped[content.size() - 10] = flipped[content.size() - 10] == '1' ? '2' : '1';
  ASSERT_TRUE(WriteFileAtomically(Out("flipped.model"), flipped).ok());
  EXPECT_FALSE(LoadConceptLearner(Out("flipped.model")).ok());
  ASSERT_TRUE(WriteFileAtomically(Out("foreign.model"), "{\"hello\": 1}\n").ok());
  EXPECT_EQ(LoadConceptLearner(Out("foreign.model")).error().ToString(),
            Out("foreign.model") +
                ":1: not a curio kde model file: first line \"{\"hello\": 1}\"; expected "
                "\"curio-kde-model <version> fnv1a64:<hash>\"");
  EXPECT_EQ(LoadConceptLearner(Out("missing.model")).error().code(), StatusCode::kNotFound);
}

TEST(kde_ConceptLearnerPersistence, FailedSaveLeavesThePreviousFileUntouched) {
  const std::string path = Out("kept.model");
  ASSERT_TRUE(SaveConceptLearner(path, TwoColours(5, 7)).ok());
  const std::string before = *ReadFile(path);
  AtomicWriteOptions failing;
  failing.chunk_bytes = 64;
  failing.before_chunk = [](std::size_t written) {
    return written > 100 ? IoError("disk full (test)") : Status::Ok();
  };
  EXPECT_FALSE(SaveConceptLearner(path, TwoColours(9, 8), {}, failing).ok());
  EXPECT_EQ(*ReadFile(path), before);
  EXPECT_TRUE(LoadConceptLearner(path).ok());
}

TEST(kde_ConceptLearner, FeatureSelectionFindsTheInformativeDimension) {
  ConceptLearnerOptions o;
  Result<ConceptLearner> l = ConceptLearner::Create(o, 3, "shape");
  ASSERT_TRUE(l.ok());
  Rng rng(12);
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(l->Learn(Eigen::Vector3d(rng.Normal(), rng.Normal(-2.5, 0.7), rng.Normal()), "compact").ok());
    ASSERT_TRUE(l->Learn(Eigen::Vector3d(rng.Normal(), rng.Normal(2.5, 0.7), rng.Normal()), "elongated").ok());
  }
  EXPECT_EQ(l->SelectFeatures(), (std::vector<int>{1}));
  // Classification now uses only that feature.
  EXPECT_EQ(l->Posterior(Eigen::Vector3d(9.0, 2.5, -9.0))->best, 1);
}

TEST(kde_ConceptLearner, CorrectionUnlearnsTheWrongValueAndLearnsTheRightOne) {
  ConceptLearner l = TwoColours(20, 9);
  const Eigen::Vector2d x(-1.2, 0.0);  // inside "red"
  const ConceptPosterior before = *l.Posterior(x);
  ASSERT_EQ(before.best, 0);
  ASSERT_TRUE(l.Correct(x, "red", "yellow").ok());
  ASSERT_EQ(l.values().size(), 3u);
  const ConceptPosterior after = *l.Posterior(x);
  EXPECT_LT(after.probabilities[0], before.probabilities[0]);
  EXPECT_GT(after.probabilities[2], 0.0);
  EXPECT_EQ(l.Correct(x, "red", "red").code(), StatusCode::kInvalidArgument);
}

TEST(kde_ConceptLearner, FirstSamplesAreUnknownUntilTaught) {
  Result<ConceptLearner> l = ConceptLearner::Create({}, 2, "colour");
  ASSERT_TRUE(l.ok());
  const ConceptPosterior p = *l->Posterior(Eigen::Vector2d(0, 0));
  EXPECT_EQ(p.best, -1);
  EXPECT_DOUBLE_EQ(p.unknown, 1.0);
  EXPECT_EQ(l->Decide(Eigen::Vector2d(0, 0))->decision, Decision::kAskOpen);
  EXPECT_EQ(l->Unlearn(Eigen::Vector2d(0, 0), "red").code(), StatusCode::kNotFound);
}

TEST(kde_ConceptLearner, DecisionThresholdsAreValidated) {
  ConceptLearnerOptions o;
  o.autonomous_uncertainty = 0.5;
  o.ask_uncertainty = 0.1;
  EXPECT_EQ(o.Validate().message(),
            "ConceptLearnerOptions::autonomous_uncertainty = 0.5; must be <= ask_uncertainty (0.1)");
  o = {};
  o.kde.compression_threshold = -1;
  EXPECT_EQ(o.Validate().message(),
            "ConceptLearnerOptions::kde: OnlineKdeOptions::compression_threshold = -1; must be > 0");
}

TEST(kde_ConceptLearner, IntrospectionRanksTheOverlappingValueFirst) {
  Result<ConceptLearner> l = ConceptLearner::Create({}, 2, "colour");
  ASSERT_TRUE(l.ok());
  Rng rng(13);
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(l->Learn(Eigen::Vector2d(rng.Normal(-6, 0.5), rng.Normal(0, 0.5)), "blue").ok());
    ASSERT_TRUE(l->Learn(Eigen::Vector2d(rng.Normal(0, 0.5), rng.Normal(0, 0.5)), "red").ok());
    ASSERT_TRUE(l->Learn(Eigen::Vector2d(rng.Normal(0.6, 0.5), rng.Normal(0, 0.5)), "orange").ok());
  }
  const std::vector<ModelGain> gains = l->Introspect();
  ASSERT_EQ(gains.size(), 3u);
  EXPECT_NE(l->values()[static_cast<std::size_t>(gains[0].value)], "blue");
  EXPECT_EQ(l->values()[static_cast<std::size_t>(gains[2].value)], "blue");
  for (const ModelGain& g : gains) EXPECT_GE(g.gain, 0.0);
}

}  // namespace
}  // namespace curio::kde
