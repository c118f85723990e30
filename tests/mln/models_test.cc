// SPDX-License-Identifier: MIT
// Regression tests on the public example models (LoMRF distributions, RockIt "exact" models,
// Marcus/Caesar, Tuffy smoke) with analytic answers, and weight learning against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <array>
#include <map>

#include "curio/core/rng.h"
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
    auto mult = RunModel(d + "multinomial.mln", "", {"Outcome"}, m, 20000);
    ASSERT_EQ(mult.size(), 120u);
    double worst = 0;
    for (const auto& [a, p] : mult) worst = std::max(worst, std::fabs(p - 1.0 / 6.0));
    EXPECT_LT(worst, m == Method::kAuto ? 1e-12 : 0.01);
    if (m == Method::kMcSat) RecordProperty("multinomial_mcsat_worst", std::to_string(worst));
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
      const double tol = m == Method::kExact ? 1e-9 : 0.01;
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

// ---- discriminative learning beyond exact-inference size ------------------------------------
// Training worlds drawn exactly from known weights; the learner must recover them.

// Independent people: P(Smokes, Cancer | Stress) per person has 4 states, sampled exactly. The
// sampled learner (exact_max_atoms = 0: every component by MC-SAT) must agree with the exact one.
TEST(MlnLearning, DiscriminativeBySamplingMatchesExactOnIndependentWorlds) {
  const double wa = 1.2, wb = 1.5, wc = -0.8;
  const int people = 400;
  Rng rng(11);
  std::string mln = "person = {";
  for (int i = 0; i < people; ++i) mln += (i ? "," : "") + std::string("P") + std::to_string(i);
  mln += "}\nStress(person)\nSmokes(person)\nCancer(person)\n0 Stress(x) => Smokes(x)\n0 Smokes(x) => Cancer(x)\n0 Cancer(x)\n";
  std::string db;
  for (int i = 0; i < people; ++i) {
    const bool stress = rng.Bernoulli(0.5);
    std::vector<double> w(4);
    for (int st = 0; st < 4; ++st) {
      const bool s = (st & 1) != 0, c = (st & 2) != 0;
      w[static_cast<std::size_t>(st)] = std::exp(wa * (!stress || s) + wb * (!s || c) + wc * c);
    }
    const auto st = rng.Categorical(w);
    const std::string p = "P" + std::to_string(i);
    if (stress) db += "Stress(" + p + ")\n";
    if (st & 1) db += "Smokes(" + p + ")\n";
    if (st & 2) db += "Cancer(" + p + ")\n";
  }
  Mln m;
  ASSERT_TRUE(m.Parse(mln, "people.mln").ok());
  Database d;
  ASSERT_TRUE(d.Parse(m, db, "people.db").ok());
  const std::vector<int> query = {m.FindPredicate("Smokes"), m.FindPredicate("Cancer")};
  LearningOptions lo;
  lo.method = LearningMethod::kDiscriminative;
  lo.prior_stddev = 0;
  auto exact = LearnWeights(m, d, query, lo);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_EQ(exact->rounds, 0);
  lo.inference.exact_max_atoms = 0;
  lo.inference.samples = 500;
  lo.inference.seed = 5;
  auto sampled = LearnWeights(m, d, query, lo);
  ASSERT_TRUE(sampled.ok()) << sampled.status();
  EXPECT_GT(sampled->rounds, 1);
  EXPECT_TRUE(sampled->converged) << sampled->rounds;
  const double truth[] = {wa, wb, wc};
  for (int i = 0; i < 3; ++i) {
    RecordProperty("w" + std::to_string(i) + "_exact_sampled",
                   std::to_string(exact->weights[static_cast<std::size_t>(i)]) + " " + std::to_string(sampled->weights[static_cast<std::size_t>(i)]));
    EXPECT_NEAR(sampled->weights[static_cast<std::size_t>(i)], exact->weights[static_cast<std::size_t>(i)], 0.05) << i;
    EXPECT_NEAR(exact->weights[static_cast<std::size_t>(i)], truth[i], 0.35) << i;  // about 2 standard errors
  }
}

// One chain of friends: Smokes(P_i) and Smokes(P_i+1) are linked by w_f Friends(x,y) ^
// Smokes(x) => Smokes(y), so the 300 Smokes atoms form one component (far beyond exact
// enumeration). The training world is drawn exactly by forward filtering, backward sampling.
TEST(MlnLearning, DiscriminativeRecoversWeightsOfALargeComponent) {
  const double ws = -0.5, wf = 1.5;
  const int people = 300;
  auto phi = [&](int a, int b) { return std::exp(wf * (!a || b) + ws * b); };  // factor of (S_i, S_i+1)
  // Forward messages alpha_i(s) of P(S_0..S_i), unit factor of S_0 included.
  std::vector<std::array<double, 2>> alpha(static_cast<std::size_t>(people));
  alpha[0] = {1.0, std::exp(ws)};
  for (int i = 1; i < people; ++i) {
    for (int b = 0; b < 2; ++b) alpha[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)] = alpha[static_cast<std::size_t>(i - 1)][0] * phi(0, b) + alpha[static_cast<std::size_t>(i - 1)][1] * phi(1, b);
    const double z = alpha[static_cast<std::size_t>(i)][0] + alpha[static_cast<std::size_t>(i)][1];
    for (double& v : alpha[static_cast<std::size_t>(i)]) v /= z;
  }
  Rng rng(3);
  std::vector<int> s(static_cast<std::size_t>(people));
  const auto& last = alpha.back();
  s.back() = rng.Bernoulli(last[1] / (last[0] + last[1])) ? 1 : 0;
  for (int i = people - 2; i >= 0; --i) {
    const auto& a = alpha[static_cast<std::size_t>(i)];
    const double p1 = a[1] * phi(1, s[static_cast<std::size_t>(i) + 1]), p0 = a[0] * phi(0, s[static_cast<std::size_t>(i) + 1]);
    s[static_cast<std::size_t>(i)] = rng.Bernoulli(p1 / (p0 + p1)) ? 1 : 0;
  }
  std::string mln = "person = {";
  for (int i = 0; i < people; ++i) mln += (i ? "," : "") + std::string("P") + std::to_string(i);
  mln += "}\nFriends(person, person)\nSmokes(person)\n0 Smokes(x)\n0 Friends(x,y) ^ Smokes(x) => Smokes(y)\n";
  std::string db;
  for (int i = 0; i < people; ++i) {
    if (i + 1 < people) db += "Friends(P" + std::to_string(i) + ",P" + std::to_string(i + 1) + ")\n";
    if (s[static_cast<std::size_t>(i)]) db += "Smokes(P" + std::to_string(i) + ")\n";
  }
  Mln m;
  ASSERT_TRUE(m.Parse(mln, "chain.mln").ok());
  Database d;
  ASSERT_TRUE(d.Parse(m, db, "chain.db").ok());
  LearningOptions lo;
  lo.method = LearningMethod::kDiscriminative;
  lo.prior_stddev = 0;
  lo.inference.samples = 500;
  lo.inference.seed = 9;
  auto r = LearnWeights(m, d, {m.FindPredicate("Smokes")}, lo);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->rounds, 1);
  EXPECT_TRUE(r->converged) << r->rounds;
  ASSERT_EQ(r->weights.size(), 2u);
  RecordProperty("learned", std::to_string(r->weights[0]) + " " + std::to_string(r->weights[1]) + " rounds " + std::to_string(r->rounds));
  EXPECT_NEAR(r->weights[0], ws, 0.3) << r->weights[1];
  EXPECT_NEAR(r->weights[1], wf, 0.4) << r->weights[0];
}

// ---- checkpoints -------------------------------------------------------------------------------
// A run resumed from any of its checkpoints (through their JSON form) ends with the uninterrupted
// run's weights, bit for bit: restarted-L-BFGS segments (PLL) and sampling rounds (discriminative).
void ExpectResumesAreIdentical(const Mln& m, const Database& d, const std::vector<int>& query, LearningOptions lo) {
  std::vector<LearningState> states;
  lo.on_checkpoint = [&](const LearningState& s) {
    auto back = LearningStateFromJson(json::Json::parse(LearningStateToJson(s).dump()), Location{"ckpt.json", 0, 0, ""});
    if (!back.ok()) return back.status();
    states.push_back(*back);
    return Status::Ok();
  };
  auto whole = LearnWeights(m, d, query, lo);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_GE(states.size(), 2u);
  lo.on_checkpoint = nullptr;
  for (std::size_t k = 0; k < states.size(); ++k) {
    lo.resume = states[k];
    auto resumed = LearnWeights(m, d, query, lo);
    ASSERT_TRUE(resumed.ok()) << resumed.status();
    EXPECT_EQ(resumed->weights, whole->weights) << "from checkpoint " << k;
    EXPECT_EQ(resumed->iterations, whole->iterations) << k;
    EXPECT_EQ(resumed->rounds, whole->rounds) << k;
    EXPECT_EQ(resumed->objective, whole->objective) << k;
    EXPECT_EQ(WriteLearnedMln(m, *resumed), WriteLearnedMln(m, *whole)) << k;
  }
  // A checkpoint of another model or seed is refused, not continued.
  LearningState bad = states[0];
  bad.result.weights.push_back(0.0);
  lo.resume = bad;
  EXPECT_EQ(LearnWeights(m, d, query, lo).status().code(), StatusCode::kFailedPrecondition);
  lo.resume = states[0];
  lo.inference.seed += 1;
  if (lo.method == LearningMethod::kDiscriminative) {
    EXPECT_EQ(LearnWeights(m, d, query, lo).status().code(), StatusCode::kFailedPrecondition);
  }
}

TEST(MlnLearning, ResumedFromAnyCheckpointEndsWithIdenticalWeights) {
  Rng rng(21);
  std::string db;
  for (int i = 0; i < 60; ++i) {
    const bool smokes = rng.Bernoulli(0.4);
    if (smokes) db += "Smokes(P" + std::to_string(i) + ")\n";
    if (rng.Bernoulli(smokes ? 0.7 : 0.2)) db += "Cancer(P" + std::to_string(i) + ")\n";
    db += "Friends(P" + std::to_string(i) + ",P" + std::to_string(rng.UniformInt(std::uint64_t{60})) + ")\n";
  }
  Mln m;
  ASSERT_TRUE(m.Parse("Friends(person, person)\nSmokes(person)\nCancer(person)\n0 Smokes(x) => Cancer(x)\n"
                      "0 Friends(x, y) ^ Smokes(x) => Smokes(y)\n0 Smokes(x)\n", "smokers.mln").ok());
  Database d;
  ASSERT_TRUE(d.Parse(m, db, "train.db").ok());
  LearningOptions pll;
  pll.checkpoint_every = 2;
  ExpectResumesAreIdentical(m, d, {}, pll);
  LearningOptions disc;
  disc.method = LearningMethod::kDiscriminative;
  disc.inference.exact_max_atoms = 0;
  disc.inference.samples = 100;
  disc.inference.seed = 4;
  disc.max_outer_iterations = 6;
  disc.outer_tolerance = 1e-6;
  disc.checkpoint_every = 1;
  ExpectResumesAreIdentical(m, d, {m.FindPredicate("Smokes"), m.FindPredicate("Cancer")}, disc);
}

TEST(MlnLearning, CheckpointStateRejectsBadJson) {
  const Location at{"ckpt.json", 0, 0, "state"};
  auto r = LearningStateFromJson(json::Json::parse(R"({"steps": 1, "lbfgs_steps": 0, "next_seed": "7",
      "weights": ["0x1p+0", "one"], "initial_objective": "0x0p+0", "objective": "0x0p+0",
      "iterations": 1, "rounds": 0, "converged": false, "message": ""})"), at);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(), "ckpt.json: field \"state.weights[1]\": \"one\" is not a finite hexadecimal float");
  r = LearningStateFromJson(json::Json::parse(R"({"steps": -1})"), at);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(), "ckpt.json: field \"state.steps\": -1 is out of range");
}

}  // namespace
}  // namespace curio::mln
