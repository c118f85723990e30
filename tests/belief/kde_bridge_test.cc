// SPDX-License-Identifier: MIT
// The kde bridge: concept-learner posteriors become a private belief's content (unknown mass
// unassigned), its gains the situated information gain; introspection becomes a model-status
// belief; through the store the perceived distributions reach the binder as priors.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "curio/belief/kde_bridge.h"
#include "curio/belief/mln_binder.h"
#include "curio/belief/reference.h"
#include "curio/belief/store.h"
#include "curio/core/rng.h"

namespace curio::belief {
namespace {

// A colour learner on 2-D "hue" features: red near (-2, 0), blue near (2, 0).
kde::ConceptLearner ColourLearner() {
  auto l = kde::ConceptLearner::Create({}, 2, "colour");
  CURIO_CHECK(l.ok()) << l.status();
  Rng rng(5);
  for (int i = 0; i < 20; ++i) {
    CURIO_CHECK(l->Learn(Eigen::Vector2d(rng.Normal(-2, 0.5), rng.Normal(0, 0.5)), "vis:red").ok());
    CURIO_CHECK(l->Learn(Eigen::Vector2d(rng.Normal(2, 0.5), rng.Normal(0, 0.5)), "vis:blue").ok());
  }
  return std::move(*l);
}

TEST(belief_kde_bridge, PrivateBeliefCarriesThePosteriorAndTheGains) {
  const kde::ConceptLearner colour = ColourLearner();
  const std::vector<ConceptInput> concepts = {{"vis-colour", &colour, "hue"}};
  auto b = PrivateBeliefFromLearners("private-1", "obj-1", {{"hue", {2.1, 0.1}}}, concepts);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->category, Category::kPrivate);
  EXPECT_EQ(b->features.at("hue"), (std::vector<double>{2.1, 0.1}));
  const Distribution& d = b->content.at("vis-colour");
  auto post = colour.Posterior(Eigen::Vector2d(2.1, 0.1));
  ASSERT_TRUE(post.ok());
  EXPECT_DOUBLE_EQ(d.at("vis:red"), post->probabilities[0]);
  EXPECT_DOUBLE_EQ(d.at("vis:blue"), post->probabilities[1]);
  EXPECT_NEAR(Mass(d) + post->unknown, 1.0, 1e-12);  // unknown left unassigned.
  EXPECT_EQ(TopValue(d)->first, "vis:blue");
  auto gain = colour.InformationGain(Eigen::Vector2d(2.1, 0.1));
  ASSERT_TRUE(gain.ok());
  EXPECT_DOUBLE_EQ(b->gains.at("vis-colour").at("expected_kl"), gain->expected_kl);
  EXPECT_DOUBLE_EQ(b->gains.at("vis-colour").at("gini_gain"), gain->gini_gain);
}

TEST(belief_kde_bridge, ModelStatusBeliefCarriesTheIntrospection) {
  const kde::ConceptLearner colour = ColourLearner();
  auto b = ModelStatusBelief("model-1", {{"vis-colour", &colour, "hue"}});
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->type, kModelStatusType);
  const auto intro = colour.Introspect();
  ASSERT_EQ(b->gains.at("vis-colour").size(), intro.size());
  for (const kde::ModelGain& g : intro)
    EXPECT_DOUBLE_EQ(b->gains.at("vis-colour").at(colour.values()[static_cast<std::size_t>(g.value)]),
                     g.gain);
}

TEST(belief_kde_bridge, BadInputIsNamed) {
  const kde::ConceptLearner colour = ColourLearner();
  const std::vector<ConceptInput> concepts = {{"vis-colour", &colour, "hue"}};
  EXPECT_EQ(PrivateBeliefFromLearners("p", "obj-1", {{"rgb", {1, 2}}}, concepts).status().message(),
            "concept \"vis-colour\": entity \"obj-1\" has no feature vector \"hue\"");
  EXPECT_EQ(PrivateBeliefFromLearners("p", "obj-1", {{"hue", {1, 2, 3}}}, concepts).status().message(),
            "concept \"vis-colour\": feature vector \"hue\" has 3 numbers, the learner expects 2");
  EXPECT_EQ(ModelStatusBelief("m", {{"vis-colour", nullptr, "hue"}}).status().message(),
            "concepts[0] (\"vis-colour\"): no learner");
}

TEST(belief_kde_bridge, PerceivedDistributionsAreTheBindersPriors) {
  const kde::ConceptLearner colour = ColourLearner();
  const std::vector<ConceptInput> concepts = {{"vis-colour", &colour, "hue"}};
  StoreOptions options;
  options.mapping.features = {{"vis-colour", "colour"}};
  options.mapping.values = {{{"colour", "vis:red"}, "red"}, {{"colour", "vis:blue"}, "blue"}};
  BeliefStore store(options);
  const std::vector<std::pair<std::string, std::vector<double>>> objects = {
      {"obj-1", {-1.9, 0.2}}, {"obj-2", {2.2, -0.1}}, {"obj-3", {-2.3, 0.0}}};
  for (std::size_t i = 0; i < objects.size(); ++i) {
    auto b = PrivateBeliefFromLearners(fmt::format("private-{}", i + 1), objects[i].first,
                                       {{"hue", objects[i].second}}, concepts);
    ASSERT_TRUE(b.ok()) << b.status();
    ASSERT_TRUE(store.Add(*b).ok());
  }
  const Scene scene = SceneFromBeliefs(store, {{"colour", {"red", "blue"}}});
  ASSERT_EQ(scene.objects.size(), 3u);
  auto r = MlnBinder().Bind(scene, {"the blue one", {{"colour", "blue"}}});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, Outcome::kResolved);
  EXPECT_EQ(r->referent, "obj-2");
}

}  // namespace
}  // namespace curio::belief
