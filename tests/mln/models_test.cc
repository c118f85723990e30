// SPDX-License-Identifier: MIT
// Regression tests on the public example models (LoMRF distributions, RockIt "exact" models,
// Marcus/Caesar, Tuffy smoke) with analytic answers, and weight learning against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "curio/mln/engine.h"
#include "curio/mln/learning.h"

namespace curio::mln {
namespace {

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/mln";
#define SKIP_WITHOUT_FIXTURES()                          \
  if (!std::filesystem::exists(kFixtures + "/lomrf-data")) \
  GTEST_SKIP() << "fixtures absent: " << kFixtures

std::map<std::string, double> RunModel(const std::string& mln, const std::string& db,
                                  std::vector<std::string> query, Method method, int samples = 2000) {
  EngineOptions eo;
  eo.query_predicates = std::move(query);
  auto e = Engine::FromFiles(kFixtures + "/" + mln, db.empty() ? "" : kFixtures + "/" + db, eo);
  CURIO_CHECK(e.ok()) << e.status();
  InferenceOptions o;
  o.method = method;
  o.samples = samples;
  o.seed = 3;
  auto r = e->Query(o);
  CURIO_CHECK(r.ok()) << r.status();
  std::map<std::string, double> m;
  for (const auto& a : *r) m[a.atom] = a.probability;
  return m;
}

const double kE = std::exp(1.0);

TEST(MlnModels, LomrfDistributions) {
  SKIP_WITHOUT_FIXTURES();
  const std::string d = "lomrf-data/Examples/Inference/distributions/";
  for (Method m : {Method::kAuto, Method::kMcSat}) {
    auto u = RunModel(d + "uniform.mln", "", {"Heads"}, m);
    ASSERT_EQ(u.size(), 20u);
    for (const auto& [a, p] : u) EXPECT_NEAR(p, 0.5, 1e-12) << a;  // no clauses: isolated atoms
    auto b = RunModel(d + "binomial.mln", "", {"Heads"}, m);
    for (const auto& [a, p] : b) EXPECT_NEAR(p, kE / (1 + kE), m == Method::kAuto ? 1e-12 : 0.01) << a;
    auto mult = RunModel(d + "multinomial.mln", "", {"Outcome"}, m, 5000);
    ASSERT_EQ(mult.size(), 120u);
    double worst = 0;
    for (const auto& [a, p] : mult) worst = std::max(worst, std::fabs(p - 1.0 / 6.0));
    EXPECT_LT(worst, m == Method::kAuto ? 1e-12 : 0.03);
  }
}

// P(red), P(box) for one constant with unit weight r on red and weight w on !red v box
// (hard when w is infinite).
std::pair<double, double> RedBox(double r, double w) {
  double z = 0, pr = 0, pb = 0;
  for (int red = 0; red < 2; ++red)
    for (int box = 0; box < 2; ++box) {
      const bool clause = !red || box;
      if (std::isinf(w) && !clause) continue;
      const double lw = (red ? r : 0) + (!std::isinf(w) && clause ? w : 0);
      const double p = std::exp(lw);
      z += p;
      pr += red ? p : 0;
      pb += box ? p : 0;
    }
  return {pr / z, pb / z};
}

TEST(MlnModels, RockitExactModels) {
  SKIP_WITHOUT_FIXTURES();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string dir;
    std::vector<std::pair<std::string, std::pair<double, double>>> expect;  // constant -> (red, box)
  };
  const std::vector<Case> cases = {
      {"minimal", {{"A", RedBox(2.7, inf)}, {"B", RedBox(-0.3, inf)}}},
      {"box_soft", {{"C", RedBox(0.001, 4.4)}}},
      {"box_negative", {{"A", RedBox(0.001, -1.09876)}}},
      // red(x) v red(y). grounds red(C) and red(D) as hard units (x = y): both true.
      {"samplable_hard", {{"C", {1.0, 1.0 / (1.0 + std::exp(-1.09876))}}, {"D", {1.0, 1.0 / (1.0 + std::exp(-1.09876))}}}},
  };
  for (const Case& c : cases) {
    for (Method m : {Method::kExact, Method::kMcSat}) {
      auto p = RunModel("rockit/exact/" + c.dir + "/rockit_model.mln", "rockit/exact/" + c.dir + "/rockit_evidence.db",
                   {"red", "box"}, m, 20000);
      const double tol = m == Method::kExact ? 1e-9 : 0.015;
      for (const auto& [k, rb] : c.expect) {
        EXPECT_NEAR(p["red(" + k + ")"], rb.first, tol) << c.dir << " " << k;
        EXPECT_NEAR(p["box(" + k + ")"], rb.second, tol) << c.dir << " " << k;
      }
    }
  }
}

TEST(MlnModels, MarcusCaesarHardConstraintsPropagate) {
  SKIP_WITHOUT_FIXTURES();
  auto p = RunModel("lomrf-data/Examples/Inference/Marcus_Caesar/theory.mln", "lomrf-data/Examples/Inference/Marcus_Caesar/evidence.db",
               {"Hate", "Loyal", "Roman"}, Method::kAuto);
  EXPECT_DOUBLE_EQ(p["Roman(Marcus)"], 1.0);  // Pompeian(Marcus) => Roman(Marcus).
  // Roman(Marcus) => Loyal(Marcus,Caesar) v Hate(Marcus,Caesar); assassination pushes !Loyal.
  EXPECT_GT(p["Hate(Marcus,Caesar)"], 0.5);
  EXPECT_LT(p["Loyal(Marcus,Caesar)"], 0.5);
}

TEST(MlnModels, TuffySmokeRunsWithClosedWorldMarks) {
  SKIP_WITHOUT_FIXTURES();
  auto p = RunModel("tuffy/smoke/prog.mln", "tuffy/smoke/evidence.db", {"Cancer"}, Method::kAuto);
  EXPECT_FALSE(p.empty());
  for (const auto& [a, v] : p) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
}

TEST(MlnMap, ExactAndMaxWalkSatAgree) {
  SKIP_WITHOUT_FIXTURES();
  EngineOptions eo;
  eo.query_predicates = {"Smokes", "Cancer", "Friends"};
  auto e = Engine::FromFiles(kFixtures + "/alchemy2/examples/model.mln", kFixtures + "/alchemy2/examples/evidence.db", eo);
  ASSERT_TRUE(e.ok());
  InferenceOptions o;
  o.method = Method::kExact;
  auto exact = e->MapState(o);
  ASSERT_TRUE(exact.ok()) << exact.status();
  o.method = Method::kMcSat;  // sampled components use MaxWalkSAT
  auto mws = e->MapState(o);
  ASSERT_TRUE(mws.ok()) << mws.status();
  EXPECT_TRUE(mws->hard_satisfied);
  EXPECT_NEAR(mws->cost, exact->cost, 1e-9);
}

// Unit formula w P(x) with k of n atoms true: both objectives are maximised at w = ln(k/(n-k)).
TEST(MlnLearning, UnitFormulaClosedForm) {
  for (LearningMethod method : {LearningMethod::kPseudoLikelihood, LearningMethod::kDiscriminative}) {
    Mln m;
    ASSERT_TRUE(m.Parse("obj = {A, B, C, D, E}\nP(obj)\n0 P(x)\n", "u.mln").ok());
    Database db;
    ASSERT_TRUE(db.Parse(m, "P(A)\nP(B)\n", "u.db").ok());
    LearningOptions lo;
    lo.method = method;
    lo.prior_stddev = 0;  // no prior: the MLE
    auto r = LearnWeights(m, db, {m.FindPredicate("P")}, lo);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->weights.size(), 1u);
    EXPECT_NEAR(r->weights[0], std::log(2.0 / 3.0), 1e-5) << r->message << " f0=" << r->initial_objective << " f=" << r->objective;
    EXPECT_LT(r->objective, r->initial_objective + 1e-12);
    // With a Gaussian prior the weight shrinks towards 0.
    lo.prior_stddev = 0.1;
    auto shrunk = LearnWeights(m, db, {m.FindPredicate("P")}, lo);
    ASSERT_TRUE(shrunk.ok());
    EXPECT_GT(shrunk->weights[0], r->weights[0]);
    EXPECT_LT(shrunk->weights[0], 0.0);
  }
}

// Binding weights from confirmed references: the matching rule gets a positive weight.
TEST(MlnLearning, BindingWeightsFromConfirmedReferences) {
  Mln m;
  ASSERT_TRUE(m.Parse("obj = {O1, O2, O3}\nprop = {Red, Blue}\nHasProp(obj, prop)\nMentioned(prop)\n"
                      "RefersTo(obj!)\n0 Mentioned(p) ^ HasProp(o,p) => RefersTo(o)\n", "b.mln").ok());
  Database db;
  ASSERT_TRUE(db.Parse(m, "Mentioned(Red)\nHasProp(O1,Red)\nHasProp(O2,Blue)\nHasProp(O3,Blue)\nRefersTo(O1)\n", "b.db").ok());
  for (LearningMethod method : {LearningMethod::kPseudoLikelihood, LearningMethod::kDiscriminative}) {
    LearningOptions lo;
    lo.method = method;
    auto r = LearnWeights(m, db, {m.FindPredicate("RefersTo")}, lo);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_GT(r->weights[0], 0.5) << static_cast<int>(method);
    const std::string text = WriteLearnedMln(m, *r);
    Mln back;
    EXPECT_TRUE(back.Parse(text, "learned.mln").ok()) << text;
  }
}

}  // namespace
}  // namespace curio::mln
