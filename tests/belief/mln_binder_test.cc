// SPDX-License-Identifier: MIT
// The MLN binder against three oracles: curio::mln's own exact enumeration of the same model
// text, the closed form of the George model, and MC-SAT; plus learning and bad input.
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "curio/belief/mln_binder.h"
#include "curio/core/rng.h"
#include "curio/mln/engine.h"

namespace curio::belief {
namespace {

Scene RandomScene(Rng& rng, int n) {
  Scene s;
  s.features = {{"colour", {"red", "green", "blue"}}, {"shape", {"compact", "elongated"}}};
  for (int i = 0; i < n; ++i) {
    SceneObject o;
    o.id = "obj" + std::to_string(i);
    double r = rng.Uniform(0.01, 1), g = rng.Uniform(0.01, 1), b = rng.Uniform(0.01, 1);
    const double z = r + g + b;
    o.posteriors["colour"] = {{"red", r / z}, {"green", g / z}, {"blue", b / z}};
    const double e = rng.Uniform(0.02, 0.98);
    o.posteriors["shape"] = {{"compact", 1 - e}, {"elongated", e}};
    s.objects.push_back(o);
  }
  return s;
}

const ReferringExpression kBlueElongated{"the blue elongated object",
                                         {{"colour", "blue"}, {"shape", "elongated"}}};

// With the referent fixed, each object's value per feature is one categorical variable with
// prior ∝ p(v)^alpha; when the value is v, the "=> resolution" clause (w) and the
// "=> !resolution" clause (u) give -u relative to "value not v" if o is the referent and -w if not
// (the satisfied clause's weight is missing), so
// P(referent = o) ∝ Π_constraints [Σ_v q_v e^{-u(v,a)}] / [Σ_v q_v e^{-w(v,a)}].
std::vector<double> ClosedForm(const Scene& s, const ReferringExpression& e,
                               const BindingWeights& w) {
  std::vector<double> score;
  for (const auto& o : s.objects) {
    double log_l = 0.0;
    for (const auto& c : e.constraints) {
      double ref = 0.0, other = 0.0, z = 0.0;
      for (const auto& v : s.features.at(c.feature)) {
        const double q = std::pow(o.posteriors.at(c.feature).at(v), w.PriorScale(c.feature));
        z += q;
        ref += q * std::exp(-w.GetNegative(c.feature, v, c.value));
        other += q * std::exp(-w.Get(c.feature, v, c.value));
      }
      log_l += std::log(ref / z) - std::log(other / z);
    }
    score.push_back(std::exp(log_l));
  }
  double z = 0;
  for (double x : score) z += x;
  for (double& x : score) x /= z;
  return score;
}

TEST(belief_mln_binder, ExactMatchesTheClosedFormOfTheGeorgeModel) {
  Rng rng(3);
  BindingWeights learned;  // free u, w and prior scales (as after learning).
  learned.prior_scale["colour"] = 1.7;
  learned.pairs[{"colour", "green", "blue"}] = 0.3;
  learned.negative_pairs[{"colour", "blue", "blue"}] = 0.4;
  learned.negative_pairs[{"shape", "compact", "elongated"}] = 2.5;
  for (int k = 0; k < 60; ++k) {
    const MlnBinder binder({}, k < 30 ? BindingWeights{} : learned);
    const int n = 1 + k % 6;
    Scene s = RandomScene(rng, n);
    auto r = binder.Bind(s, kBlueElongated, MlnInference::kExact);
    ASSERT_TRUE(r.ok()) << r.status();
    const auto expect = ClosedForm(s, kBlueElongated, binder.weights());
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(r->Probability(s.objects[static_cast<std::size_t>(i)].id),
                  expect[static_cast<std::size_t>(i)], 1e-9)
          << "seed 3 case " << k;
  }
}

double Odds(double p) { return p / (1.0 + p); }

TEST(belief_mln_binder, ExactMatchesMlnEnumerationOfTheSameModelText) {
  Rng rng(5);
  MlnBinder binder;
  for (int n = 1; n <= 3; ++n) {
    Scene s = RandomScene(rng, n);
    const ReferringExpression e{"the red one", {{"colour", "red"}}};
    auto r = binder.Bind(s, e, MlnInference::kExact);
    ASSERT_TRUE(r.ok()) << r.status();
    // The same model through the generic engine: text, priors, evidence, exact enumeration.
    // SetPrior(x) is a unit clause ln(x/(1-x)); x = p/(1+p) gives the binder's ln p.
    auto engine = mln::Engine::FromText(binder.ModelText(s, n), "");
    ASSERT_TRUE(engine.ok()) << engine.status();
    const char* colours[] = {"red", "green", "blue"};
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(engine->SetEvidence(fmt::format("percept(O{})", i + 1), true).ok());
      const auto& post = s.objects[static_cast<std::size_t>(i)].posteriors;
      for (int v = 0; v < 3; ++v)  // P0..P2 = colour values (features sorted: colour, shape).
        ASSERT_TRUE(engine->SetPrior(fmt::format("feature(O{},P{})", i + 1, v),
                                     Odds(post.at("colour").at(colours[v]))).ok());
      for (int v = 0; v < 2; ++v)
        ASSERT_TRUE(engine->SetPrior(fmt::format("feature(O{},P{})", i + 1, 3 + v),
                                     Odds(post.at("shape").at(v == 0 ? "compact" : "elongated"))).ok());
    }
    for (int a = 0; a < 5; ++a)
      ASSERT_TRUE(engine->SetEvidence(fmt::format("attribute(A{})", a), a == 0).ok());
    mln::InferenceOptions io;
    io.method = mln::Method::kExact;
    io.exact_max_atoms = 30;
    for (int i = 0; i < n; ++i) {
      auto p = engine->Probability(fmt::format("resolution(O{})", i + 1), io);
      ASSERT_TRUE(p.ok()) << p.status();
      EXPECT_NEAR(r->Probability(s.objects[static_cast<std::size_t>(i)].id), *p, 1e-9) << n;
    }
  }
}

TEST(belief_mln_binder, EmptySceneAndBadExpressions) {
  MlnBinder binder;
  Scene s;
  s.features = {{"colour", {"red"}}};
  auto r = binder.Bind(s, {"the red one", {{"colour", "red"}}});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, Outcome::kNoReferent);
  EXPECT_FALSE(binder.Bind(s, {"", {{"colour", "blue"}}}).ok());
  EXPECT_FALSE(binder.Bind(s, {"", {}}).ok());
}

TEST(belief_mln_binder, NoReferentOptionLeavesMassForNone) {
  Rng rng(4);
  MlnBinderOptions o;
  o.allow_no_referent = true;
  MlnBinder binder(o);
  Scene s = RandomScene(rng, 3);
  for (auto& obj : s.objects) obj.posteriors["colour"] = {{"red", 0.98}, {"green", 0.01}, {"blue", 0.01}};
  auto r = binder.Bind(s, {"the blue one", {{"colour", "blue"}}});
  ASSERT_TRUE(r.ok()) << r.status();
  double total = 0;
  for (const auto& c : r->ranked) total += c.probability;
  EXPECT_LT(total, 0.5);  // no blue object: "none of them" is the likeliest answer.
}

TEST(belief_mln_binder, LearningFromConfirmedReferencesRaisesTheLikelihood) {
  Rng rng(21);
  std::vector<ConfirmedReference> examples;
  for (int k = 0; k < 60; ++k) {
    Scene s = RandomScene(rng, 3);
    // The referent is the object most likely to be blue (the tutor sees the truth).
    std::size_t best = 0;
    for (std::size_t i = 1; i < s.objects.size(); ++i)
      if (s.objects[i].posteriors["colour"]["blue"] > s.objects[best].posteriors["colour"]["blue"])
        best = i;
    examples.push_back({s, {"the blue one", {{"colour", "blue"}}}, s.objects[best].id});
  }
  WeightLearningSummary summary;
  WeightLearningOptions lo;
  lo.iterations = 20;
  auto w = LearnBindingWeights({}, lo, examples, {}, &summary);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(summary.iterations, 20);
  EXPECT_GT(summary.final_log_likelihood, summary.initial_log_likelihood + 0.05);
  // Agreement became more telling: the referent/non-referent ratio e^{w-u} of blue seen as blue
  // grew from George's e^2.
  EXPECT_GT(w->Get("colour", "blue", "blue") - w->GetNegative("colour", "blue", "blue"), 2.0);
  examples[0].referent = "nobody";
  EXPECT_EQ(LearnBindingWeights({}, lo, examples).status().message(),
            "examples[0]: referent \"nobody\" is not in the scene");
}

TEST(belief_mln_binder, McSatAgreesWithExact) {
  // Untied weights (the kind learning produces) and a calibrated prior scale; the binder's
  // MC-SAT runs with block-Gibbs sweeps over the referent and value blocks.
  BindingWeights w;
  for (const char* v : {"red", "green", "blue"})
    for (const char* a : {"red", "green", "blue"}) {
      w.pairs[{"colour", v, a}] = 0.0;
      w.negative_pairs[{"colour", v, a}] = std::string(v) == a ? 0.0 : 2.5;
    }
  w.prior_scale["colour"] = 2.0;
  MlnBinderOptions o;
  o.samples = 5000;
  o.seed = 3;
  const MlnBinder binder(o, w);
  Rng rng(8);
  for (int n : {2, 4}) {
    const Scene s = RandomScene(rng, n);
    const ReferringExpression e{"the blue one", {{"colour", "blue"}}};
    auto exact = binder.Bind(s, e, MlnInference::kExact);
    auto mcsat = binder.Bind(s, e, MlnInference::kMcSat);
    ASSERT_TRUE(exact.ok() && mcsat.ok());
    EXPECT_EQ(mcsat->summary.inference, "mc-sat");
    for (const auto& obj : s.objects)
      EXPECT_NEAR(mcsat->Probability(obj.id), exact->Probability(obj.id), 0.02) << n << obj.id;
  }
}

TEST(belief_mln_binder, WeightsJsonRoundTripAndLocatedErrors) {
  BindingWeights w;
  w.pairs[{"colour", "red", "red"}] = 0.25;
  w.negative_pairs[{"colour", "blue", "red"}] = 3.5;
  w.prior_scale["colour"] = 2.2;
  const json::Json j = json::Json::parse(ToJson(w).dump());
  auto back = BindingWeightsFromJson(j, {"w.json", 0, 0, ""});
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, w);
  EXPECT_DOUBLE_EQ(back->GetNegative("colour", "red", "red"), -0.25);  // untied only where set.
  EXPECT_DOUBLE_EQ(back->PriorScale("shape"), 1.0);
  auto bad = BindingWeightsFromJson(json::Json::parse(R"({"prior_scale": {"colour": "x"}})"),
                                    {"w.json", 0, 0, ""});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("prior_scale.colour"), std::string::npos)
      << bad.status();
}

}  // namespace
}  // namespace curio::belief
