// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"
#include "curio/abduction/synthetic.h"
#include "curio/core/rng.h"
#include "test_util.h"

namespace curio::abduction {
namespace {

using testing::Assumed;
using testing::Parse;
using testing::RandomKb;
using testing::Solve;

TEST(abduction_Search, AssumesObservationsWithoutRules) {
  Document d = Parse("obs p(a) : 10.\nobs q(b) : 7.\n");
  AbductionResult r = Solve(d);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_TRUE(r.summary.proven_optimal);
  EXPECT_EQ(r.summary.termination, Termination::kOptimal);
  EXPECT_DOUBLE_EQ(r.proofs[0].cost, 17.0);
  EXPECT_EQ(r.proofs[0].assumed.size(), 2u);
}

TEST(abduction_Search, UnsupportedBackchainCostsMoreThanAssuming) {
  // Sum of weights 1.2 > 1: explaining a(c) alone by r1 costs 12 > 10 (Hobbs 1993 §4.2).
  Document d = Parse("r1: p(X), q(X) -> a(X).\nobs a(c) : 10.\n");
  AbductionResult r = Solve(d);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_DOUBLE_EQ(r.proofs[0].cost, 10.0);
  EXPECT_EQ(r.proofs[0].nodes[0].fate, ProofNode::Fate::kAssumed);
}

TEST(abduction_Search, FactoringSharedAntecedentIsTheCheaperExplanation) {
  // Assuming both: 20. Backchaining both and factoring p(c): p 6 + q 6 + s 6 = 18.
  Document d = Parse(
      "r1: p(X)^0.6, q(X)^0.6 -> a(X).\n"
      "r2: p(Y)^0.6, s(Y)^0.6 -> b(Y).\n"
      "obs a(c) : 10.\nobs b(c) : 10.\n");
  AbductionResult r = Solve(d, 1);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_TRUE(r.summary.proven_optimal);
  EXPECT_NEAR(r.proofs[0].cost, 18.0, 1e-9);
  EXPECT_EQ(Assumed(r.proofs[0]), "p(c)=6.000000 q(c)=6.000000 s(c)=6.000000 ");
}

TEST(abduction_Search, FactoringKeepsTheCheaperCostAndEquatesVariables) {
  // Stickel 1991: p(x) $10 and p(y) $5 factor into one literal at $5 by assuming x = y.
  Document d = Parse("obs p(X) : 10.\nobs p(Y) : 5.\n");
  AbductionResult r = Solve(d);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_DOUBLE_EQ(r.proofs[0].cost, 5.0);
  ASSERT_EQ(r.proofs[0].equalities.size(), 1u);
  EXPECT_EQ(r.proofs[0].equalities[0].first.name, "Y");
  // Distinct constants never unify.
  Document e = Parse("obs p(a) : 10.\nobs p(b) : 5.\n");
  EXPECT_DOUBLE_EQ(Solve(e).proofs[0].cost, 15.0);
}

TEST(abduction_Search, InequalityBlocksFactoring) {
  Document d = Parse("obs p(X) : 10.\nobs p(Y) : 5.\nobs X != Y.\n");
  AbductionResult r = Solve(d);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_DOUBLE_EQ(r.proofs[0].cost, 15.0);
}

TEST(abduction_Search, ExistentialVariablesBecomeSkolemTermsThatFactor) {
  // Both observations explained by one shopping event E (existential in both rules).
  Document d = Parse(
      "r1: shopping(E)^0.6, go_step(E, G)^0.6 -> going(G).\n"
      "r2: shopping(E)^0.6, buy_step(E, B)^0.6 -> buying(B).\n"
      "obs going(g1) : 10.\nobs buying(b1) : 10.\n");
  AbductionResult r = Solve(d, 1);
  ASSERT_TRUE(r.summary.usable);
  EXPECT_NEAR(r.proofs[0].cost, 18.0, 1e-9);
  bool saw_skolem = false;
  for (const Assumption& a : r.proofs[0].assumed)
    if (a.literal.predicate == "shopping") saw_skolem = a.literal.args[0].name.starts_with("_sk");
  EXPECT_TRUE(saw_skolem) << Assumed(r.proofs[0]);
}

TEST(abduction_Search, ProveModeNeedsAFact) {
  Document d = Parse(
      "r1: visible(O)?, ref(O)^0.1 -> seen(O).\n"
      "fact visible(o1).\n"
      "problem a.\nobs seen(o1) : 10.\n"
      "problem b.\nobs seen(o2) : 10.\n");
  AbductionOptions o;
  Result<AbductionResult> a = Abduce(o, d.kb, d.problems[0]);
  Result<AbductionResult> b = Abduce(o, d.kb, d.problems[1]);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(a->proofs[0].cost, 1.0, 1e-9);   // visible proved, ref assumed at 0.1 * 10
  EXPECT_NEAR(b->proofs[0].cost, 10.0, 1e-9);  // no fact: the rule cannot be used
}

TEST(abduction_Search, UnsatisfiableConstraintsGiveCleanNoProof) {
  Document d = Parse("obs p(X) : 10.\nobs X = a.\nobs X != a.\n");
  AbductionResult r = Solve(d);
  EXPECT_FALSE(r.summary.usable);
  EXPECT_EQ(r.summary.termination, Termination::kNoProof);
  EXPECT_TRUE(r.proofs.empty());
  EXPECT_FALSE(r.summary.message.empty());
}

TEST(abduction_Search, CyclicRulesTerminateAtTheDepthLimit) {
  Document d = Parse("r1: p(X)^0.5 -> q(X).\nr2: q(X)^0.5 -> p(X).\nobs p(a) : 10.\n");
  for (int depth : {0, 1, 2, 5, 20}) {
    AbductionResult r = Solve(d, depth);
    ASSERT_TRUE(r.summary.proven_optimal) << depth;
    EXPECT_NEAR(r.proofs[0].cost, 10.0 * std::pow(0.5, depth), 1e-9) << depth;
  }
}

TEST(abduction_Search, TimeLimitReturnsBestSoFarNotOptimal) {
  // A wide problem: many observations that could all factor with each other.
  std::string kb;
  for (int i = 0; i < 12; ++i) kb += "r" + std::to_string(i) + ": h(E), s" + std::to_string(i % 3) +
                                     "(E, X) -> o" + std::to_string(i % 4) + "(X).\n";
  for (int i = 0; i < 40; ++i) kb += "obs o" + std::to_string(i % 4) + "(c" + std::to_string(i) + ").\n";
  Document d = Parse(kb);
  AbductionOptions o;
  o.max_depth = 3;
  o.time_limit_s = 0.05;
  Result<AbductionResult> r = Abduce(o, d.kb, d.problems[0]);
  ASSERT_TRUE(r.ok());
  // How promptly it stops is measured in bench_abduction (BM_Abduce_TimeLimitOvershoot), not here.
  if (!r->summary.proven_optimal) {
    EXPECT_EQ(r->summary.termination, Termination::kTimeLimit);
    EXPECT_LE(r->summary.lower_bound, r->proofs.empty() ? 1e300 : r->proofs[0].cost);
  }
}

// An open assertion is closed by a later equal literal that is explained (it joins the assertion
// and backchains), whatever the order of the observations; an assumption does not close it.
TEST(abduction_Search, AssertionIsClosedByALaterExplanation) {
  const std::string kb = "r1: !p(X) -> a(X).\nr2: q(X)^0.1 -> p(X).\n";
  for (const std::string obs : {"obs a(c1) : 10.\nobs p(c1) : 10.\n",
                                "obs p(c1) : 10.\nobs a(c1) : 10.\n"}) {
    const AbductionResult r = Solve(Parse(kb + obs));
    ASSERT_TRUE(r.summary.proven_optimal) << obs;
    EXPECT_NEAR(r.proofs.at(0).cost, 1.0, 1e-9) << obs;  // q(c1) at 0.1 x 10
    EXPECT_TRUE(r.proofs[0].open_assertions.empty()) << obs;
  }
  // Without r2 the assertion stays open at its hole cost next to the assumed p(c1).
  const AbductionResult open =
      Solve(Parse("r1: !p(X) -> a(X).\nobs a(c1) : 10.\nobs p(c1) : 10.\n"));
  ASSERT_EQ(open.proofs.at(0).open_assertions.size(), 1U);
  EXPECT_NEAR(open.proofs[0].cost, 11.0, 1e-9);
}

TEST(abduction_Search, XorExcludesTheFactoringThatNeedsBothLiterals) {
  // Phillip's toy KB with its (xor (sick x) (kill y x)). Without the exclusion: die(J) by
  // kill(y, J) factored with the observed kill (5) and cough(J) by sick(J) (0.5 * 20) = 15. With
  // it, sick(J) may not meet kill(K, J): cough(J) is assumed (20), 25 in all.
  const char* kb =
      "(B (name kill_die) (=> (kill x y) (die y)))\n"
      "(B (name sick_die) (=> (sick x) (die x)))\n"
      "(B (name cough_sick) (=> (sick x :0.5) (cough x)))\n"
      "(B (name sick_xor_kill) (xor (sick x) (kill y x)))\n"
      "(O (name o) (^ (die J :20) (cough J :20) (kill K J :5)))\n";
  Document d = Parse(kb, Syntax::kLisp);
  ASSERT_EQ(d.kb.exclusions.size(), 1u);
  AbductionResult r = Solve(d, 2);
  ASSERT_TRUE(r.summary.proven_optimal);
  EXPECT_NEAR(r.proofs[0].cost, 25.0, 1e-9);
  for (const ProofNode& n : r.proofs[0].nodes) EXPECT_NE(n.literal.predicate, "sick");
  d.kb.exclusions.clear();
  AbductionResult free = Solve(d, 2);
  EXPECT_NEAR(free.proofs[0].cost, 15.0, 1e-9);
  // Enumeration respects the exclusion too.
  d = Parse(kb, Syntax::kLisp);
  AbductionOptions o;
  o.max_depth = 2;
  Result<std::vector<Proof>> all = EnumerateAllProofs(o, d.kb, d.problems[0]);
  ASSERT_TRUE(all.ok());
  EXPECT_NEAR(all->front().cost, 25.0, 1e-9);
}

// #12: a pathological KB — every predicate explains every other (deep cycles), several rules per
// predicate (branching), observations over variables that can all unify, depth 64; with weights
// summing below 1 every backchain looks cheaper than assuming, so the search dives — stops
// cleanly: within the time limit, or at the goal cap that bounds the search's memory.
std::string PathologicalKb(const std::string& weight, int preds = 6, int observations = 30) {
  std::string kb;
  for (int p = 0; p < preds; ++p)
    for (int q = 0; q < preds; ++q)
      kb += "c" + std::to_string(p) + "_" + std::to_string(q) + ": p" + std::to_string(q) +
            "(X, Y)^" + weight + ", p" + std::to_string((q + 1) % preds) + "(Y, Z)^" + weight + " -> p" + std::to_string(p) +
            "(X, Y).\n";
  for (int i = 0; i < observations; ++i)
    kb += "obs p" + std::to_string(i % preds) + "(A" + std::to_string(i) + ", A" +
          std::to_string(i + 1) + ") : 10.\n";
  return kb;
}

TEST(abduction_Search, PathologicalKbStopsAtTheTimeLimitWithBestSoFar) {
  // Antecedent weights summing to 0.6 make every backchain cheaper, so the optimum lies at the
  // depth limit behind an astronomical number of partial proofs; 144 cyclic rules and 60
  // observations so that no machine proves it in 0.1 s (the 36-rule KB was proven in 80 ms on a
  // quiet machine).
  Document d = Parse(PathologicalKb("0.3", 12, 60));
  AbductionOptions o;
  o.max_depth = 64;
  o.time_limit_s = 0.1;
  Result<AbductionResult> r = Abduce(o, d.kb, d.problems[0]);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_FALSE(r->summary.proven_optimal);
  EXPECT_TRUE(r->summary.termination == Termination::kTimeLimit ||
              r->summary.termination == Termination::kMemoryLimit)
      << TerminationName(r->summary.termination);
  EXPECT_LE(r->summary.goal_literals_max, o.max_goals + 2);
  if (r->summary.usable) {
    EXPECT_LE(r->summary.lower_bound, r->proofs[0].cost + 1e-9);
  }
  EXPECT_NE(r->summary.message.find("stopped by"), std::string::npos) << r->summary.message;
}

TEST(abduction_Search, GoalCapBoundsTheSearchMemory) {
  Document d = Parse(PathologicalKb("0.3"));
  AbductionOptions o;
  o.max_depth = 64;
  o.time_limit_s = 0.0;  // only the caps stop it
  o.max_goals = 36;  // the 30 observations and three backchains
  Result<AbductionResult> r = Abduce(o, d.kb, d.problems[0]);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->summary.termination, Termination::kMemoryLimit);
  EXPECT_FALSE(r->summary.proven_optimal);
  // A partial proof never exceeds the cap by more than one backchain's antecedents.
  EXPECT_LE(r->summary.goal_literals_max, 38);
  o.max_goals = 0;
  EXPECT_EQ(o.Validate().message(), "AbductionOptions::max_goals = 0; must be >= 1");
}

TEST(abduction_Search, OptionsValidateNamesTheField) {
  AbductionOptions o;
  o.k_best = 0;
  EXPECT_EQ(o.Validate().message(), "AbductionOptions::k_best = 0; must be >= 1");
  o = {};
  o.max_depth = -1;
  EXPECT_EQ(o.Validate().message(), "AbductionOptions::max_depth = -1; must be in [0, 64]");
}

// ---- Oracle: random small KBs, search vs exhaustive enumeration. ----

// Whether `pred` can reach itself in 1..depth backchaining steps (then an explanation cycle could
// close through it).
bool SelfReaching(const KnowledgeBase& kb, const std::string& pred, int depth) {
  std::set<std::string> frontier{pred};
  for (int step = 0; step < depth && !frontier.empty(); ++step) {
    std::set<std::string> next;
    for (const Rule& r : kb.rules)
      for (const Literal& h : r.head)
        if (frontier.count(h.predicate) != 0)
          for (const Antecedent& a : r.body) next.insert(a.literal.predicate);
    if (next.count(pred) != 0) return true;
    frontier = std::move(next);
  }
  return false;
}

// Canonical proofs (the search's k best range over them): no assumed literal equal to another
// assumed literal or to an explained (backchained or proved) one, when its predicate is a leaf
// (no rules, no facts) or cannot reach itself within the depth: joining them is never dearer.
bool IsCanonical(const KnowledgeBase& kb, const Problem& problem, const Proof& p, int depth) {
  auto leaf = [&](const std::string& pred) {
    for (const Rule& r : kb.rules)
      for (const Literal& h : r.head)
        if (h.predicate == pred) return false;
    for (const Literal& f : kb.facts)
      if (f.predicate == pred) return false;
    for (const Literal& f : problem.facts)
      if (f.predicate == pred) return false;
    return true;
  };
  auto mergeable = [&](const std::string& pred) {
    return leaf(pred) || !SelfReaching(kb, pred, depth);
  };
  for (std::size_t i = 0; i < p.assumed.size(); ++i) {
    const Literal& a = p.assumed[i].literal;
    if (!mergeable(a.predicate)) continue;
    for (std::size_t j = i + 1; j < p.assumed.size(); ++j)
      if (a == p.assumed[j].literal) return false;
    for (const ProofNode& n : p.nodes)
      if ((n.fate == ProofNode::Fate::kBackchained || n.fate == ProofNode::Fate::kProved) &&
          n.literal == a)
        return false;
  }
  return true;
}

// The search against exhaustive enumeration on `trials` random KBs: same least cost, admissible
// root bound, and k best no dearer than the distinct canonical enumerated costs. Returns how
// many were compared; `transposed` sums the search's transposition-table hits.
int CompareWithOracle(Rng& rng, int trials, bool acyclic, double obs_const,
                      std::int64_t* transposed = nullptr) {
  int compared = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const std::string text = RandomKb(rng, static_cast<int>(rng.UniformInt(2, 5)),
                                      static_cast<int>(rng.UniformInt(1, acyclic ? 4 : 3)),
                                      /*asserts=*/true, acyclic, obs_const);
    Result<Document> d = ParseDocument(text, "random.abd", Syntax::kNative);
    if (!d.ok()) continue;  // random arity clashes are rejected by the parser; fine
    const int depth = static_cast<int>(rng.UniformInt(0, 3));
    AbductionOptions o;
    o.max_depth = depth;
    o.k_best = 3;
    Result<std::vector<Proof>> all = EnumerateAllProofs(o, d->kb, d->problems[0], 20'000);
    if (!all.ok()) continue;  // too many proofs to enumerate
    Result<AbductionResult> r = Abduce(o, d->kb, d->problems[0]);
    EXPECT_TRUE(r.ok()) << r.error();
    if (!r.ok()) return compared;
    EXPECT_EQ(all->empty(), r->proofs.empty()) << text;
    if (transposed != nullptr) *transposed += r->summary.nodes_transposed;
    if (all->empty() || r->proofs.empty()) continue;
    EXPECT_TRUE(r->summary.proven_optimal);
    // The bound is admissible: never above the true optimum.
    EXPECT_LE(r->summary.root_lower_bound, all->front().cost + 1e-9) << "trial " << trial << "\n"
                                                                     << text;
    EXPECT_NEAR(r->proofs[0].cost, all->front().cost, 1e-9)
        << "trial " << trial << " depth " << depth << "\n" << text;
    // k-best: sorted, each a real proof cost, and the i-th no dearer than the i-th distinct
    // enumerated cost among canonical proofs (distinct costs are distinct explanations).
    std::vector<double> distinct;
    for (const Proof& p : *all)
      if (IsCanonical(d->kb, d->problems[0], p, depth) &&
          (distinct.empty() || p.cost > distinct.back() + 1e-9))
        distinct.push_back(p.cost);
    for (std::size_t i = 0; i < r->proofs.size(); ++i) {
      if (i > 0) {
        EXPECT_LE(r->proofs[i - 1].cost, r->proofs[i].cost + 1e-12);
      }
      bool real = false;
      for (const Proof& p : *all) real = real || std::abs(p.cost - r->proofs[i].cost) < 1e-9;
      EXPECT_TRUE(real) << "trial " << trial << " proof " << i;
      if (i < distinct.size()) {
        EXPECT_LE(r->proofs[i].cost, distinct[i] + 1e-9) << "trial " << trial << "\n" << text;
      }
    }
    ++compared;
  }
  return compared;
}

TEST(abduction_Oracle, LeastCostEqualsExhaustiveEnumerationOnRandomKbs) {
  Rng rng(20261213);
  EXPECT_GT(CompareWithOracle(rng, 200, /*acyclic=*/false, 0.6), 100);
}

// Acyclic KBs without xor and with mostly variable observations: the search uses its
// partial-proof keys (transpositions) and the merging of equal assumed literals of every
// predicate, and factoring through variables is frequent.
TEST(abduction_Oracle, LeastCostEqualsExhaustiveEnumerationOnAcyclicVariableKbs) {
  Rng rng(20261214);
  std::int64_t transposed = 0;
  EXPECT_GT(CompareWithOracle(rng, 300, /*acyclic=*/true, 0.2, &transposed), 150);
  EXPECT_GT(transposed, 0);  // the keys were exercised
}

// Small plan-recognition KBs (the structure of the benchmark: shared plan literals, steps and
// roles keyed by the observed entities, sub-plans) at depths 1-3: the bound at the root never
// exceeds the optimum and the search finds the enumerated least cost.
TEST(abduction_Oracle, PlanRecognitionBoundIsAdmissibleAndSearchIsExact) {
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    Result<PlanRecognitionSet> set =
        GeneratePlanRecognition(testing::SmallPlanKb(seed, 2, 4, seed % 4 == 0), 2);
    ASSERT_TRUE(set.ok()) << set.error();
    for (const Problem& p : set->problems)
      for (int depth = 1; depth <= 3; ++depth) {
        AbductionOptions o;
        o.max_depth = depth;
        o.time_limit_s = 0.0;
        Result<std::vector<Proof>> all = EnumerateAllProofs(o, set->kb, p, 30'000);
        if (!all.ok() || all->empty()) continue;
        Result<AbductionResult> r = Abduce(o, set->kb, p);
        ASSERT_TRUE(r.ok()) << r.error();
        ASSERT_TRUE(r->summary.proven_optimal);
        EXPECT_LE(r->summary.root_lower_bound, all->front().cost + 1e-9)
            << "seed " << seed << " " << p.name << " depth " << depth;
        EXPECT_NEAR(r->proofs[0].cost, all->front().cost, 1e-9)
            << "seed " << seed << " " << p.name << " depth " << depth;
        ++compared;
      }
  }
  EXPECT_GT(compared, 60);
}

}  // namespace
}  // namespace curio::abduction
