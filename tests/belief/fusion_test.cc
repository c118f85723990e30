// SPDX-License-Identifier: MIT
// Modal -> amodal translation and the two fusion policies of seed 002 §2.6.
#include <gtest/gtest.h>

#include "curio/belief/fusion.h"

namespace curio::belief {
namespace {

TEST(belief_fusion, TranslationMapsSymbolsDropsUnknownAndKeepsMass) {
  SymbolMapping m;
  m.features["vis-colour"] = "colour";
  m.values[{"colour", "vis:blue"}] = "blue";
  m.values[{"colour", "vis:cyan"}] = "blue";  // two modal symbols, one amodal.
  m.values[{"colour", "unknown"}] = "";
  m.private_only = {"hsl"};
  Content modal;
  modal["vis-colour"] = {{"vis:blue", 0.6}, {"vis:cyan", 0.2}, {"unknown", 0.2}};
  modal["hsl"] = {{"x", 1.0}};
  modal["shape"] = {{"elongated", 0.7}, {"compact", 0.3}};
  Content amodal = m.Translate(modal);
  ASSERT_EQ(amodal.size(), 2u);
  EXPECT_NEAR(amodal["colour"]["blue"], 1.0, 1e-12);  // 0.8 renormalised to the mass 1.
  EXPECT_EQ(amodal["shape"], (Distribution{{"compact", 0.3}, {"elongated", 0.7}}));
  EXPECT_FALSE(amodal.contains("hsl"));
}

TEST(belief_fusion, TrustTutorOverridesAndAssumedFillsGaps) {
  Belief a, v;
  a.id = "assumed-1";
  a.entity = "e";
  a.category = Category::kAssumed;
  a.content = {{"colour", {{"blue", 0.7}, {"green", 0.3}}}, {"shape", {{"elongated", 0.9}}}};
  v.id = "verified-1";
  v.entity = "e";
  v.category = Category::kVerified;
  v.status.common_ground = {"robot", "tutor"};
  v.content = {{"colour", {{"green", 1.0}}}};
  auto m = Merge({}, &a, {&v});
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->content.at("colour"), (Distribution{{"green", 1.0}}));
  EXPECT_EQ(m->content.at("shape"), (Distribution{{"elongated", 0.9}}));
  EXPECT_EQ(m->feature_sources.at("colour"),
            (std::vector<std::string>{"assumed-1", "verified-1"}));
  EXPECT_EQ(m->feature_sources.at("shape"), (std::vector<std::string>{"assumed-1"}));
  EXPECT_EQ(m->status.holder, Holder::kShared);
  EXPECT_EQ(m->status.common_ground, (std::vector<std::string>{"robot", "tutor"}));
  EXPECT_EQ(m->ancestors, (std::vector<std::string>{"assumed-1", "verified-1"}));
}

TEST(belief_fusion, ProbabilisticFusionIsTheNormalisedProductOfOpinions) {
  FusionOptions o;
  o.policy = FusionPolicy::kProbabilistic;
  o.tutor_reliability = 0.9;
  const Distribution robot{{"blue", 0.7}, {"green", 0.3}};
  const Distribution tutor{{"green", 1.0}};
  Distribution f = FuseFeature(o, robot, tutor);
  // p_tutor = 0.9 * verified + 0.1 / 2: blue 0.05, green 0.95.
  const double blue = 0.7 * 0.05, green = 0.3 * 0.95, z = blue + green;
  EXPECT_NEAR(f["blue"], blue / z, 1e-12);
  EXPECT_NEAR(f["green"], green / z, 1e-12);
  // Agreement sharpens: the fused belief in the shared value exceeds both inputs' minimum.
  Distribution agree = FuseFeature(o, robot, Distribution{{"blue", 1.0}});
  EXPECT_GT(agree["blue"], 0.7);
}

TEST(belief_fusion, OptionsValidate) {
  FusionOptions o;
  o.tutor_reliability = 0.0;
  EXPECT_EQ(o.Validate().message(), "FusionOptions::tutor_reliability = 0; must be in (0, 1]");
  EXPECT_FALSE(Merge(o, nullptr, {}).ok());
  EXPECT_EQ(Merge({}, nullptr, {}).status().message(),
            "Merge needs an assumed or a verified belief");
}

}  // namespace
}  // namespace curio::belief
