// SPDX-License-Identifier: MIT
// The ILP back-end (Inoue & Inui's formulation, GLPK) against the search: equal least costs.
#include "curio/abduction/ilp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"
#include "curio/abduction/synthetic.h"
#include "curio/core/rng.h"
#include "test_util.h"

namespace curio::abduction {
namespace {

using testing::Parse;
using testing::RandomKb;

constexpr const char* kNoGlpk =
    "curio was built without GLPK (libglpk-dev not found at configure time): the ILP back-end "
    "is not available, nothing to cross-check";

// IlpAvailable() tells the truth either way: with GLPK a lone observation costs its assumption
// cost; without it SolveIlp says the back-end is not built.
TEST(abduction_Ilp, AvailabilityMatchesWhatSolveIlpDoes) {
  Document d = Parse("obs p(a) : 10.\n");
  Result<IlpResult> r = SolveIlp({}, d.kb, d.problems[0]);
  if (IlpAvailable()) {
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_TRUE(r->optimal);
    EXPECT_NEAR(r->cost, 10.0, 1e-9);
  } else {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code(), StatusCode::kUnsupported);
  }
}

TEST(abduction_Ilp, FactoringXorAndInequalities) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  struct Case {
    const char* text;
    double cost;
  } cases[] = {
      // Factoring the shared antecedent p(c): 6 + 6 + 6.
      {"r1: p(X)^0.6, q(X)^0.6 -> a(X).\nr2: p(Y)^0.6, s(Y)^0.6 -> b(Y).\n"
       "obs a(c) : 10.\nobs b(c) : 10.\n",
       18.0},
      // The same with p and s mutually exclusive: no factoring through r2 — 10 + min(10, 12).
      {"r1: p(X)^0.6, q(X)^0.6 -> a(X).\nr2: p(Y)^0.6, s(Y)^0.6 -> b(Y).\nxor p(X), s(X).\n"
       "obs a(c) : 10.\nobs b(c) : 10.\n",
       20.0},
      {"obs p(X) : 10.\nobs p(Y) : 5.\n", 5.0},
      {"obs p(X) : 10.\nobs p(Y) : 5.\nobs X != Y.\n", 15.0},
      {"r1: q(X, b)? -> p(X).\nfact q(a, b).\nobs p(a) : 10.\n", 0.0},
  };
  for (const Case& c : cases) {
    Document d = Parse(c.text);
    Result<IlpResult> r = SolveIlp({}, d.kb, d.problems[0]);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_TRUE(r->optimal);
    EXPECT_NEAR(r->cost, c.cost, 1e-6) << c.text;
    Result<AbductionResult> s = Abduce({}, d.kb, d.problems[0]);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s->proofs.at(0).cost, c.cost, 1e-9) << c.text;
  }
}

TEST(abduction_Ilp, AssertModeLeavesTheGapOpenAtItsHoleCost) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  const std::string kb = "r1: !colour(X, C) -> seen(X).\nobs seen(o1) : 10.\n";
  struct Case {
    std::string extra;
    double assertion_cost, cost;
  };
  for (const Case& c : {Case{"", 1.0, 1.0}, Case{"", 0.25, 0.25},
                        Case{"fact colour(o1, red).\n", 1.0, 0.0}}) {
    Document d = Parse(c.extra + kb);
    IlpOptions io;
    io.assertion_cost = c.assertion_cost;
    Result<IlpResult> r = SolveIlp(io, d.kb, d.problems[0]);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_TRUE(r->optimal);
    EXPECT_NEAR(r->cost, c.cost, 1e-6) << c.extra << c.assertion_cost;
    AbductionOptions o;
    o.assertion_cost = c.assertion_cost;
    Result<AbductionResult> s = Abduce(o, d.kb, d.problems[0]);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s->proofs.at(0).cost, c.cost, 1e-9);
  }
  IlpOptions bad;
  bad.assertion_cost = -1.0;
  EXPECT_EQ(bad.Validate().message(), "IlpOptions::assertion_cost = -1; must be >= 0");
}

TEST(abduction_Ilp, RefusesNegativeFactsWithAPreciseError) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  Document d = Parse("r1: colour(X, C) -> seen(X).\nproblem p.\nobs seen(o1) : 10.\n"
                     "not colour(o1, red).\n");
  Result<IlpResult> r = SolveIlp({}, d.kb, d.problems[0]);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), StatusCode::kUnsupported);
  EXPECT_NE(r.error().message().find("negative facts"), std::string::npos) << r.error();
}

// One random KB solved by both engines (search exhaustively, ILP with a 24-literal cap and 1 s per
// GLPK solve, which keeps GLPK's share of the tests to seconds).
struct Comparison {
  bool compared = false;  // false: graph too large or GLPK's time limit
  bool agree = false;
  bool no_proof = false;
  bool open_assertion = false;  // the search's optimum leaves an assertion open
  double ilp_s = 0.0, search_s = 0.0;
};

Comparison CompareEngines(const Document& d, int depth, double assertion_cost,
                          const std::string& what) {
  Comparison out;
  AbductionOptions o;
  o.max_depth = depth;
  o.time_limit_s = 0.0;
  o.assertion_cost = assertion_cost;
  Result<AbductionResult> s = Abduce(o, d.kb, d.problems[0]);
  EXPECT_TRUE(s.ok()) << s.error();
  if (!s.ok()) return out;
  EXPECT_TRUE(s->summary.termination == Termination::kOptimal ||
              s->summary.termination == Termination::kNoProof);
  IlpOptions io;
  io.max_depth = depth;
  io.max_literals = 24;
  io.time_limit_s = 1.0;
  io.assertion_cost = assertion_cost;
  Result<IlpResult> r = SolveIlp(io, d.kb, d.problems[0]);
  if (!r.ok() && (r.error().code() == StatusCode::kResourceExhausted ||
                  r.error().code() == StatusCode::kDeadlineExceeded))
    return out;
  EXPECT_TRUE(r.ok()) << r.error() << "\n" << what;
  if (!r.ok() || !r->optimal) return out;  // the time limit ended GLPK's search with a solution
  out.compared = true;
  out.ilp_s = r->seconds;
  out.search_s = s->summary.seconds;
  if (s->proofs.empty()) {
    EXPECT_TRUE(std::isinf(r->cost)) << "ILP " << r->cost << "\n" << what;
    out.no_proof = out.agree = std::isinf(r->cost);
    return out;
  }
  out.open_assertion = !s->proofs[0].open_assertions.empty();
  EXPECT_NEAR(r->cost, s->proofs[0].cost, 1e-6) << what;
  out.agree = std::abs(r->cost - s->proofs[0].cost) < 1e-6;
  return out;
}

// Random small KBs (assume, prove and fixed-cost antecedents, facts, xor, recursive rules, depth
// 0-2): the ILP optimum equals the search's least cost. (At depth 3 GLPK needs up to tens of
// seconds on some of them: too slow for a unit test; docs/abduction.md has those figures.)
TEST(abduction_Ilp, OptimumEqualsSearchLeastCostOnRandomKbs) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  Rng rng(20261213);
  int compared = 0;
  int agree = 0;
  int no_proof = 0;
  int skipped = 0;  // graph too large or GLPK's time limit
  double ilp_s = 0.0;
  double search_s = 0.0;
  for (int trial = 0; trial < 150; ++trial) {
    const std::string text = RandomKb(rng, static_cast<int>(rng.UniformInt(2, 5)),
                                      static_cast<int>(rng.UniformInt(1, 3)), /*asserts=*/false);
    Result<Document> d = ParseDocument(text, "random.abd", Syntax::kNative);
    if (!d.ok()) continue;  // random arity clashes
    const int depth = static_cast<int>(rng.UniformInt(0, 2));
    const Comparison c =
        CompareEngines(*d, depth, 1.0, "trial " + std::to_string(trial) + "\n" + text);
    if (!c.compared) {
      ++skipped;
      continue;
    }
    ++compared;
    agree += c.agree ? 1 : 0;
    no_proof += c.no_proof ? 1 : 0;
    ilp_s += c.ilp_s;
    search_s += c.search_s;
  }
  std::printf("ILP vs search on random KBs: %d/%d agree (%d without a proof), %d not compared "
              "(graph > 24 literals or GLPK > 1 s); ILP %.3f s, search %.3f s in total\n",
              agree, compared, no_proof, skipped, ilp_s, search_s);
  EXPECT_EQ(agree, compared);
  EXPECT_GT(compared, 90);
}

// Random small KBs with assert-mode antecedents too (left open at their hole cost, closed by a
// fact or by joining an explained or asserted literal): the ILP optimum equals the search's.
TEST(abduction_Ilp, OptimumEqualsSearchWithAssertions) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  Rng rng(20261215);
  int compared = 0;
  int agree = 0;
  int with_asserts = 0;  // compared KBs whose proof leaves an assertion open
  for (int trial = 0; trial < 150; ++trial) {
    const std::string text = RandomKb(rng, static_cast<int>(rng.UniformInt(2, 5)),
                                      static_cast<int>(rng.UniformInt(1, 3)), /*asserts=*/true);
    Result<Document> d = ParseDocument(text, "random.abd", Syntax::kNative);
    if (!d.ok() || text.find('!') == std::string::npos) continue;
    const int depth = static_cast<int>(rng.UniformInt(1, 2));
    const double hole = 0.5 * static_cast<double>(rng.UniformInt(1, 4));
    const Comparison c =
        CompareEngines(*d, depth, hole, "trial " + std::to_string(trial) + "\n" + text);
    if (!c.compared) continue;
    ++compared;
    agree += c.agree ? 1 : 0;
    with_asserts += c.open_assertion ? 1 : 0;
  }
  std::printf("ILP vs search with assertions: %d/%d agree (%d with an open assertion)\n", agree,
              compared, with_asserts);
  EXPECT_EQ(agree, compared);
  EXPECT_GT(compared, 30);
  EXPECT_GT(with_asserts, 5);
}

// Small plan-recognition KBs (the benchmark's structure, constant and variable entities).
TEST(abduction_Ilp, OptimumEqualsSearchOnSmallPlanRecognition) {
  if (!IlpAvailable()) GTEST_SKIP() << kNoGlpk;
  int compared = 0;
  int agree = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Result<PlanRecognitionSet> set =
        GeneratePlanRecognition(testing::SmallPlanKb(seed, 3, 4, seed % 2 == 0), 2);
    ASSERT_TRUE(set.ok()) << set.error();
    for (const Problem& p : set->problems)
      for (int depth = 1; depth <= 1; ++depth) {
        AbductionOptions o;
        o.max_depth = depth;
        o.time_limit_s = 0.0;
        Result<AbductionResult> s = Abduce(o, set->kb, p);
        ASSERT_TRUE(s.ok() && s->summary.proven_optimal);
        IlpOptions io;
        io.max_depth = depth;
        Result<IlpResult> r = SolveIlp(io, set->kb, p);
        ASSERT_TRUE(r.ok()) << r.error();
        ASSERT_TRUE(r->optimal);
        EXPECT_NEAR(r->cost, s->proofs.at(0).cost, 1e-6)
            << "seed " << seed << " " << p.name << " depth " << depth;
        agree += std::abs(r->cost - s->proofs[0].cost) < 1e-6 ? 1 : 0;
        ++compared;
      }
  }
  std::printf("ILP vs search on small plan-recognition problems: %d/%d agree\n", agree, compared);
  EXPECT_EQ(agree, compared);
}

}  // namespace
}  // namespace curio::abduction
