// SPDX-License-Identifier: MIT
// Assertions and partial proofs on the George intention rules (tests/data/abduction).
#include <gtest/gtest.h>

#include <map>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"

namespace curio::abduction {
namespace {

struct George {
  Document kb;
  Document utterances;
};

George Load() {
  const std::string dir = std::string(CURIO_TEST_DATA_DIR) + "/abduction/";
  Result<Document> kb = ReadDocument(dir + "george_intentions.abd");
  Result<Document> obs = ReadDocument(dir + "george_utterances.abd");
  EXPECT_TRUE(kb.ok()) << kb.error();
  EXPECT_TRUE(obs.ok()) << obs.error();
  return {kb.ok() ? *kb : Document{}, obs.ok() ? *obs : Document{}};
}

const Problem& Named(const George& g, const std::string& name) {
  for (const Problem& p : g.utterances.problems)
    if (p.name == name) return p;
  ADD_FAILURE() << "no problem " << name;
  return g.utterances.problems.at(0);
}

bool Has(const std::vector<OpenAssertion>& v, const std::string& lit) {
  for (const OpenAssertion& a : v)
    if (a.literal.ToString() == lit) return true;
  return false;
}

std::string Intention(const Proof& p) {
  for (const ProofNode& n : p.nodes)
    if (n.literal.predicate == "intention" && n.parent >= 0) return n.literal.ToString();
  return "";
}

TEST(abduction_George, RecognisesTheTutorsIntentions) {
  George g = Load();
  ASSERT_LT(g.kb.kb.rules.size(), 50u);
  AbductionOptions o;
  std::map<std::string, std::string> expected = {
      {"assert_red_coke_can", "intention(u1, human, belief(robot, type(o1, coke_can)))"},
      {"wh_colour_this", "intention(u3, human, know_ref(human, V, colour(o2, V)))"},
      {"answer_no_green", "intention(u4, human, belief(robot, colour(o1, green)))"},
  };
  for (const auto& [name, intention] : expected) {
    const Problem& p = Named(g, name);
    ASSERT_LT(p.observations.size(), 10u);
    Result<AbductionResult> r = Abduce(o, g.kb.kb, p);
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_TRUE(r->summary.proven_optimal) << name;
    EXPECT_EQ(Intention(r->proofs[0]), intention) << name;
  }
  // "What colour is this?": the colour stays an open assertion with an unbound variable.
  Result<AbductionResult> wh = Abduce(o, g.kb.kb, Named(g, "wh_colour_this"));
  ASSERT_TRUE(wh.ok());
  EXPECT_TRUE(Has(wh->proofs[0].open_assertions, "colour(o2, V)"));
}

TEST(abduction_Continual, VerifiedAssertionClosesTheHoleAndKeepsTheProof) {
  George g = Load();
  AbductionOptions o;
  o.k_best = 3;
  ContinualAbducer ca(o, g.kb.kb, Named(g, "assert_red_coke_can"));
  ASSERT_TRUE(ca.Start().ok());
  ASSERT_NE(ca.Best(), nullptr);
  const double before = ca.Best()->cost;
  const std::vector<OpenAssertion> gaps = ca.Gaps();
  ASSERT_TRUE(Has(gaps, "colour(o1, red)")) << gaps.size();
  ASSERT_TRUE(Has(gaps, "verified(type(o1, coke_can))"));
  // Vision confirms the red object is o1.
  Literal red{"colour", {Term::Const("o1"), Term::Const("red")}};
  ASSERT_TRUE(ca.Verify(red).ok());
  ASSERT_NE(ca.Best(), nullptr);
  EXPECT_NEAR(ca.Best()->cost, before - o.assertion_cost, 1e-9);
  EXPECT_FALSE(Has(ca.Gaps(), "colour(o1, red)"));
  EXPECT_TRUE(Has(ca.Gaps(), "verified(type(o1, coke_can))"));  // still a knowledge gap
  EXPECT_EQ(ca.Reabductions(), 1);  // continued incrementally, not re-abduced
  // Verifying something no proof asserts is an error.
  EXPECT_EQ(ca.Verify(Literal{"colour", {Term::Const("o9"), Term::Const("red")}}).code(),
            StatusCode::kInvalidArgument);
}

TEST(abduction_Continual, FalsifiedAssertionFallsBackToTheNextBestReferent) {
  George g = Load();
  AbductionOptions o;
  o.k_best = 3;
  ContinualAbducer ca(o, g.kb.kb, Named(g, "assert_red_coke_can"));
  ASSERT_TRUE(ca.Start().ok());
  ASSERT_GE(ca.Proofs().size(), 2u);
  const std::string first = Intention(*ca.Best());
  EXPECT_EQ(first, "intention(u1, human, belief(robot, type(o1, coke_can)))");
  // Vision says o1 is not red: every proof resting on colour(o1, red) goes.
  ASSERT_TRUE(ca.Falsify(Literal{"colour", {Term::Const("o1"), Term::Const("red")}}).ok());
  ASSERT_NE(ca.Best(), nullptr);
  EXPECT_NE(Intention(*ca.Best()), first);
  for (const Proof& p : ca.Proofs()) EXPECT_FALSE(Has(p.open_assertions, "colour(o1, red)"));
  // Falsify the other candidates too: the stored set empties and the problem is re-abduced
  // with the negative facts; the only object left is o3.
  ASSERT_TRUE(ca.Falsify(Literal{"colour", {Term::Const("o2"), Term::Const("red")}}).ok());
  ASSERT_NE(ca.Best(), nullptr);
  EXPECT_EQ(Intention(*ca.Best()), "intention(u1, human, belief(robot, type(o3, coke_can)))");
  ASSERT_TRUE(ca.Falsify(Literal{"colour", {Term::Const("o3"), Term::Const("red")}}).ok());
  ASSERT_GE(ca.Reabductions(), 2);
  // No red object is left: the best proof now assumes the whole utterance or leaves the
  // referent unresolved, and never uses a falsified colour.
  if (ca.Best() != nullptr) {
    for (const OpenAssertion& a : ca.Best()->open_assertions) {
      EXPECT_NE(a.literal.ToString(), "colour(o1, red)");
      EXPECT_NE(a.literal.ToString(), "colour(o2, red)");
      EXPECT_NE(a.literal.ToString(), "colour(o3, red)");
    }
  }
}

class FakeVision : public AssertionSolver {
 public:
  AssertionOutcome Check(const Literal& a) override {
    AssertionOutcome out;
    if (a.predicate != "colour" || a.args.size() != 2) return out;  // unknown
    if (a.args[0].name == "o2") {
      out.verdict = AssertionOutcome::Verdict::kVerified;
      out.instance = Literal{"colour", {Term::Const("o2"), Term::Const("red")}};
    } else if (!a.args[0].is_variable()) {
      out.verdict = AssertionOutcome::Verdict::kFalsified;
    }
    return out;
  }
};

TEST(abduction_Continual, ResolveDispatchesAssertionsToASolver) {
  George g = Load();
  AbductionOptions o;
  o.k_best = 3;
  ContinualAbducer ca(o, g.kb.kb, Named(g, "assert_red_coke_can"));
  ASSERT_TRUE(ca.Start().ok());
  FakeVision vision;
  ASSERT_TRUE(ca.Resolve(vision).ok());
  ASSERT_NE(ca.Best(), nullptr);
  EXPECT_EQ(Intention(*ca.Best()), "intention(u1, human, belief(robot, type(o2, coke_can)))");
  EXPECT_FALSE(Has(ca.Gaps(), "colour(o2, red)"));
  EXPECT_TRUE(Has(ca.Gaps(), "verified(type(o2, coke_can))"));
}

// ---- A KB compiled once and reused across queries. ----

std::string Describe(const AbductionResult& r) {
  std::string s = std::to_string(r.summary.proven_optimal) + " " + std::to_string(r.proofs.size());
  for (const Proof& p : r.proofs) {
    s += " | " + std::to_string(p.cost);
    for (const ProofNode& n : p.nodes) s += " " + n.literal.ToString() + ":" + std::string(FateName(n.fate));
  }
  return s;
}

TEST(abduction_CompiledKb, SameProofsAsCompilingPerQuery) {
  George g = Load();
  AbductionOptions o;
  o.k_best = 2;
  Result<CompiledKb> kb = CompiledKb::Compile(g.kb.kb, o.max_depth);
  ASSERT_TRUE(kb.ok()) << kb.error();
  EXPECT_EQ(kb->max_depth(), o.max_depth);
  EXPECT_EQ(kb->kb().rules.size(), g.kb.kb.rules.size());
  for (int pass = 0; pass < 2; ++pass)  // reuse does not change anything
    for (const Problem& p : g.utterances.problems) {
      Result<AbductionResult> once = Abduce(o, *kb, p);
      Result<AbductionResult> fresh = Abduce(o, g.kb.kb, p);
      ASSERT_TRUE(once.ok() && fresh.ok()) << p.name;
      EXPECT_EQ(Describe(*once), Describe(*fresh)) << p.name;
    }
}

TEST(abduction_CompiledKb, ProblemsWithNewPredicatesFactsAndAnotherDepth) {
  Result<Document> d = ParseDocument(
      "r1: p(X)^0.6, q(X)? -> a(X).\n"
      "r2: p(Y)^0.6, s(Y)^0.6 -> b(Y).\n"
      "problem none.\nobs a(c) : 10.\nobs b(c) : 10.\n"
      "problem fact.\nfact q(c).\nobs a(c) : 10.\nobs b(c) : 10.\n"
      "problem new.\nobs a(c) : 10.\nobs z(c, d) : 4.\n",
      "t.abd", Syntax::kNative);
  ASSERT_TRUE(d.ok()) << d.error();
  Result<CompiledKb> kb = CompiledKb::Compile(d->kb, 2);
  ASSERT_TRUE(kb.ok()) << kb.error();
  for (int depth : {2, 1, 3}) {
    AbductionOptions o;
    o.max_depth = depth;
    for (std::size_t i = 0; i < 3; ++i) {
      Result<AbductionResult> once = Abduce(o, *kb, d->problems[i]);
      Result<AbductionResult> fresh = Abduce(o, d->kb, d->problems[i]);
      ASSERT_TRUE(once.ok() && fresh.ok()) << d->problems[i].name;
      EXPECT_EQ(Describe(*once), Describe(*fresh)) << d->problems[i].name << " depth " << depth;
    }
  }
  // q(c) proved from the problem's fact makes r1 usable: p(c) is shared, 6 + 6 = 12 < 20.
  AbductionOptions o;
  o.max_depth = 2;
  EXPECT_NEAR(Abduce(o, *kb, d->problems[0])->proofs[0].cost, 20.0, 1e-9);
  EXPECT_NEAR(Abduce(o, *kb, d->problems[1])->proofs[0].cost, 12.0, 1e-9);
  EXPECT_NEAR(Abduce(o, *kb, d->problems[2])->proofs[0].cost, 14.0, 1e-9);
  // Arity clashes with the compiled KB are still located errors.
  Problem bad;
  bad.name = "clash";
  bad.observations.push_back({{"a", {Term::Const("c"), Term::Const("d")}}, 10.0});
  Result<AbductionResult> clash = Abduce(o, *kb, bad);
  ASSERT_FALSE(clash.ok());
  EXPECT_NE(clash.error().message().find("arity clash"), std::string::npos) << clash.error();
}

}  // namespace
}  // namespace curio::abduction
