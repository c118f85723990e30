// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "curio/abduction/format.h"
#include "test_util.h"

namespace curio::abduction {
namespace {

TEST(abduction_NativeFormat, ParsesRulesModesWeightsAndCosts) {
  Result<Document> d = ParseDocument(
      "% comment\n"
      "r7: ref(U, O)^0.4, visible(O)?, attended(O):1, !colour(O, C) -> refexp(U, R, colour(C)) & "
      "R = O.\n"
      "fact visible(o3).\n"
      "problem u1.\nobs refexp(u1, r1, colour(red)) : 20.\nobs mood(u1, decl).\n",
      "k.abd");
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->kb.rules.size(), 1u);
  const Rule& r = d->kb.rules[0];
  EXPECT_EQ(r.name, "r7");
  ASSERT_EQ(r.body.size(), 4u);
  EXPECT_EQ(r.body[0].weight, 0.4);
  EXPECT_EQ(r.body[1].mode, Mode::kProve);
  EXPECT_EQ(r.body[2].fixed_cost, 1.0);
  EXPECT_EQ(r.body[3].mode, Mode::kAssert);
  EXPECT_NEAR(*r.body[1].weight, 0.3, 1e-12);  // 1.2 split over 4 antecedents
  ASSERT_EQ(r.head.size(), 2u);
  EXPECT_EQ(r.head[1].ToString(), "R = O");
  ASSERT_EQ(d->problems.size(), 1u);
  EXPECT_EQ(d->problems[0].observations[0].cost, 20.0);
  EXPECT_EQ(d->problems[0].observations[1].cost, 10.0);
  EXPECT_EQ(d->problems[0].observations[0].literal.ToString(), "refexp(u1, r1, colour(red))");
}

TEST(abduction_NativeFormat, RoundTrips) {
  Result<Document> d = ParseDocument(
      "a: p(X)^0.5, !q(X, 'Big Y')?  -> r(X).\n", "k.abd");
  EXPECT_FALSE(d.ok());  // '!' and '?' together
  d = ParseDocument("a: p(X)^0.5, !q(X, 'Big Y'):2 -> r(f(X)).\nfact p(k).\nproblem z.\nobs r(f(k)) : 3.\nnot p(m).\n",
                    "k.abd");
  ASSERT_TRUE(d.ok()) << d.error();
  const std::string text = WriteNative(*d);
  Result<Document> e = ParseDocument(text, "k2.abd");
  ASSERT_TRUE(e.ok()) << e.error() << "\n" << text;
  EXPECT_EQ(WriteNative(*e), text);
  EXPECT_EQ(e->kb.rules[0].body, d->kb.rules[0].body);
  EXPECT_EQ(e->problems[0].negative_facts, d->problems[0].negative_facts);
}

TEST(abduction_LispFormat, ReadsPhillipWithItsDefaults) {
  Result<Document> d = ParseDocument(
      "; Phillip toy KB\n"
      "(B (name gun_shot) (=> (^ (have x y) (gun y)) (shot x z)))\n"
      "(B (name kill_die) (=> (kill x y :0.9) (die y)))\n"
      "(O (name toy) (^ (john x) (tom y) (die y :20) (have x g) (gun G)))\n",
      "toy.lisp");
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->kb.rules.size(), 2u);
  EXPECT_NEAR(*d->kb.rules[0].body[0].weight, 0.6, 1e-12);
  EXPECT_NEAR(*d->kb.rules[0].body[1].weight, 0.6, 1e-12);
  EXPECT_NEAR(*d->kb.rules[1].body[0].weight, 0.9, 1e-12);
  const Problem& p = d->problems[0];
  EXPECT_EQ(p.name, "toy");
  EXPECT_EQ(p.observations[0].cost, 10.0);
  EXPECT_EQ(p.observations[2].cost, 20.0);
  EXPECT_TRUE(p.observations[0].literal.args[0].is_variable());
  EXPECT_FALSE(p.observations[4].literal.args[0].is_variable());  // upper case: constant
}

TEST(abduction_LispFormat, WritesWhatItReads) {
  const std::string src =
      "(B (name r1) (=> (^ (p x :0.7) (q x y :0.5)) (r y)))\n"
      "(O (name e1) (^ (r A :10) (p A :5)))\n";
  Result<Document> d = ParseDocument(src, "a.lisp");
  ASSERT_TRUE(d.ok()) << d.error();
  Result<std::string> out = WriteLisp(*d);
  ASSERT_TRUE(out.ok()) << out.error();
  EXPECT_EQ(*out, src);
}

}  // namespace
}  // namespace curio::abduction
