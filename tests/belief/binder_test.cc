// SPDX-License-Identifier: MIT
// The Binder interface and the naive baseline: probabilities against hand computation,
// properties (sum to one, permutation invariance), ambiguity, no referent, bad expressions.
#include <gtest/gtest.h>

#include "curio/belief/binder.h"
#include "curio/core/rng.h"

namespace curio::belief {
namespace {

Scene ThreeObjects() {
  Scene s;
  s.features = {{"colour", {"red", "green", "blue"}}, {"shape", {"compact", "elongated"}}};
  auto add = [&](std::string id, double red, double green, double blue, double elongated) {
    SceneObject o;
    o.id = std::move(id);
    o.posteriors["colour"] = {{"red", red}, {"green", green}, {"blue", blue}};
    o.posteriors["shape"] = {{"compact", 1 - elongated}, {"elongated", elongated}};
    s.objects.push_back(o);
  };
  add("a", 0.8, 0.1, 0.1, 0.9);
  add("b", 0.1, 0.1, 0.8, 0.8);
  add("c", 0.2, 0.1, 0.7, 0.1);
  return s;
}

TEST(belief_binder, NaiveIsTheNormalisedProductOfLikelihoods) {
  NaiveBinder binder;
  auto r = binder.Bind(ThreeObjects(), {"the blue elongated one",
                                        {{"colour", "blue"}, {"shape", "elongated"}}});
  ASSERT_TRUE(r.ok()) << r.status();
  const double a = 0.1 * 0.9, b = 0.8 * 0.8, c = 0.7 * 0.1, z = a + b + c;
  EXPECT_NEAR(r->Probability("a"), a / z, 1e-12);
  EXPECT_NEAR(r->Probability("b"), b / z, 1e-12);
  EXPECT_NEAR(r->Probability("c"), c / z, 1e-12);
  EXPECT_EQ(r->outcome, Outcome::kResolved);
  EXPECT_EQ(r->referent, "b");
  EXPECT_EQ(r->summary.binder, "naive");
}

TEST(belief_binder, CloseCandidatesAreAmbiguousWithTheirList) {
  NaiveBinder binder;
  auto r = binder.Bind(ThreeObjects(), {"the blue one", {{"colour", "blue"}}});
  ASSERT_TRUE(r.ok()) << r.status();
  // b 0.8/1.6 = 0.5, c 0.7/1.6 = 0.4375: 0.0625 apart < margin 0.2.
  EXPECT_EQ(r->outcome, Outcome::kAmbiguous);
  EXPECT_EQ(r->ambiguous_candidates, (std::vector<std::string>{"b", "c"}));
  EXPECT_EQ(r->referent, "");
}

TEST(belief_binder, EmptySceneHasNoReferent) {
  Scene s = ThreeObjects();
  s.objects.clear();
  NaiveBinder naive;
  FuzzySignatureBinder fuzzy;
  for (const Binder* b : {static_cast<const Binder*>(&naive), static_cast<const Binder*>(&fuzzy)}) {
    auto r = b->Bind(s, {"the red one", {{"colour", "red"}}});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->outcome, Outcome::kNoReferent) << b->name();
    EXPECT_TRUE(r->ranked.empty());
  }
}

TEST(belief_binder, ImpossibleDescriptionHasNoReferent) {
  Scene s = ThreeObjects();
  for (auto& o : s.objects) o.posteriors["colour"]["green"] = 0.0;
  auto r = NaiveBinder().Bind(s, {"the green one", {{"colour", "green"}}});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, Outcome::kNoReferent);
  for (const auto& c : r->ranked) EXPECT_EQ(c.probability, 0.0);
}

TEST(belief_binder, UnknownFeatureValueAndEmptyExpressionAreErrors) {
  NaiveBinder binder;
  auto r1 = binder.Bind(ThreeObjects(), {"", {{"size", "big"}}});
  ASSERT_FALSE(r1.ok());
  EXPECT_EQ(r1.status().ToString(),
            "field \"constraints[0].feature\": unknown feature \"size\"; the scene declares: "
            "colour, shape");
  auto r2 = binder.Bind(ThreeObjects(), {"", {{"colour", "purple"}}});
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.status().ToString(),
            "field \"constraints[0].value\": unknown value \"purple\" of feature \"colour\"; "
            "known: red, green, blue");
  auto r3 = binder.Bind(ThreeObjects(), {"it", {}});
  ASSERT_FALSE(r3.ok());
  EXPECT_EQ(r3.status().message(), "a referring expression needs at least one constraint");
}

TEST(belief_binder, ProbabilitiesSumToOneAndIgnoreObjectOrder) {
  Rng rng(11);
  NaiveBinder naive;
  FuzzySignatureBinder fuzzy;
  for (int k = 0; k < 100; ++k) {
    Scene s = ThreeObjects();
    for (auto& o : s.objects) {
      double r = rng.Uniform(), g = rng.Uniform(), b = rng.Uniform(), z = r + g + b;
      o.posteriors["colour"] = {{"red", r / z}, {"green", g / z}, {"blue", b / z}};
    }
    const ReferringExpression e{"", {{"colour", "red"}, {"shape", "compact"}}};
    for (const Binder* binder : {static_cast<const Binder*>(&naive),
                                 static_cast<const Binder*>(&fuzzy)}) {
      auto r = binder->Bind(s, e);
      ASSERT_TRUE(r.ok());
      if (r->outcome == Outcome::kNoReferent) continue;
      double total = 0.0;
      for (const auto& c : r->ranked) total += c.probability;
      EXPECT_NEAR(total, 1.0, 1e-12) << binder->name() << " seed 11 case " << k;
      Scene p = s;
      std::swap(p.objects[0], p.objects[2]);
      auto q = binder->Bind(p, e);
      ASSERT_TRUE(q.ok());
      for (const auto& o : s.objects)
        EXPECT_NEAR(q->Probability(o.id), r->Probability(o.id), 1e-12);
    }
  }
}

TEST(belief_binder, AmbiguityOptionsValidate) {
  AmbiguityOptions o;
  o.margin = 1.5;
  EXPECT_EQ(o.Validate().message(), "AmbiguityOptions::margin = 1.5; must be in [0, 1]");
  o = {};
  o.candidate_ratio = 0;
  EXPECT_EQ(o.Validate().message(),
            "AmbiguityOptions::candidate_ratio = 0; must be in (0, 1]");
}

}  // namespace
}  // namespace curio::belief
