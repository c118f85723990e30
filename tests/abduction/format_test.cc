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

namespace curio::abduction {
namespace {

struct BadCase {
  const char* file;
  int line;
  int column;
  const char* message;
};

class abduction_BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(abduction_BadInput, GivesTheExactLocatedMessage) {
  const BadCase& c = GetParam();
  const std::string path = std::string(CURIO_TEST_DATA_DIR) + "/abduction/bad/" + c.file;
  Result<Document> d = ReadDocument(path);
  ASSERT_FALSE(d.ok()) << c.file;
  EXPECT_EQ(d.error().location().file, path);
  EXPECT_EQ(d.error().location().line, c.line) << d.error();
  EXPECT_EQ(d.error().location().column, c.column) << d.error();
  EXPECT_EQ(d.error().message(), c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, abduction_BadInput,
    ::testing::Values(
        BadCase{"arity_clash.abd", 2, 1,
                "rule \"r2\": arity clash: predicate \"p\" used with 2 argument(s) here and 1 in "
                "rule \"r1\" at " CURIO_TEST_DATA_DIR "/abduction/bad/arity_clash.abd:1:1"},
        BadCase{"arity_clash.lisp", 2, 1,
                "rule \"s\": arity clash: predicate \"p\" used with 2 argument(s) here and 1 in "
                "rule \"r\" at " CURIO_TEST_DATA_DIR "/abduction/bad/arity_clash.lisp:1:1"},
        BadCase{"assert_and_prove.abd", 1, 12,
                "antecedent p(X) cannot be both asserted '!' and proved '?'"},
        BadCase{"bad_char.abd", 1, 18, "unexpected character '$'"},
        BadCase{"bad_weight.abd", 1, 10, "expected a number for the weight, got \"abc\""},
        BadCase{"missing_arrow.abd", 1, 15, "rule \"r1\": expected \"->\" before \".\""},
        BadCase{"negative_cost.lisp", 1, 21,
                "literal \"p\": expected a number >= 0 after ':', got \":-3\""},
        BadCase{"neq_head.abd", 1, 1,
                "rule \"r1\": \"!=\" is not allowed in a head (use it in the body)"},
        BadCase{"nonground_fact.abd", 1, 1,
                "fact p(X) must be ground (variables start with an upper-case letter or '_')"},
        BadCase{"stray_paren.lisp", 1, 30, "unbalanced ')'"},
        BadCase{"unclosed_args.abd", 2, 1,
                "expected ',' or ')' in the arguments of \"q\", got end of input"},
        BadCase{"unclosed_paren.lisp", 2, 1,
                "expected ')' to close the list opened at 1:1, got end of input"},
        BadCase{"unknown_statement.lisp", 1, 1,
                "unknown statement \"(Q\"; expected (B ...) or (O ...)"},
        BadCase{"unterminated_quote.abd", 1, 7, "unterminated quoted name (missing ')"},
        BadCase{"variable_literal.abd", 2, 5,
                "expected a literal, got the variable X (predicates start with a lower-case "
                "letter)"}));

// Phillip's (xor a b) is a mutual exclusion; (unipp ...) is refused with its location.
TEST(abduction_Format, XorIsReadAndWrittenUnippIsRefused) {
  const std::string path = std::string(CURIO_TEST_DATA_DIR) + "/abduction/bad/xor.lisp";
  Result<Document> d = ReadDocument(path);  // (B (name n) (xor (p x) (q x)))
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->kb.exclusions.size(), 1u);
  EXPECT_EQ(d->kb.exclusions[0].a.ToString(), "p(x)");
  EXPECT_EQ(d->kb.exclusions[0].b.ToString(), "q(x)");
  EXPECT_EQ(d->kb.exclusions[0].where.line, 1);
  // Round trips through both formats.
  Result<std::string> lisp = WriteLisp(*d);
  ASSERT_TRUE(lisp.ok()) << lisp.error();
  EXPECT_NE(lisp->find("(B (xor (p x) (q x)))"), std::string::npos) << *lisp;
  Result<Document> back = ParseDocument(*lisp, "x.lisp");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->kb.exclusions, d->kb.exclusions);
  Result<Document> native = ParseDocument(WriteNative(*d), "x.abd", Syntax::kNative);
  ASSERT_TRUE(native.ok()) << native.error();
  ASSERT_EQ(native->kb.exclusions.size(), 1u);
  EXPECT_EQ(native->kb.exclusions[0].a.predicate, "p");

  Result<Document> three = ParseDocument("(B (xor (p x) (q x) (r x)))\n", "k.lisp");
  ASSERT_FALSE(three.ok());
  EXPECT_EQ(three.error().message(), "(xor ...) takes exactly two literals, got 3");
  EXPECT_EQ(three.error().location().column, 4);
  Result<Document> arity = ParseDocument("(B (xor (p x) (p x y)))\n", "k.lisp");
  ASSERT_FALSE(arity.ok());
  EXPECT_NE(arity.error().message().find("arity"), std::string::npos) << arity.error();
  Result<Document> unipp = ParseDocument("\n(B (unipp (nsubj * .)))\n", "k.lisp");
  ASSERT_FALSE(unipp.ok());
  EXPECT_EQ(unipp.error().code(), StatusCode::kUnsupported);
  EXPECT_EQ(unipp.error().location().line, 2);
  EXPECT_EQ(unipp.error().location().column, 4);
  EXPECT_NE(unipp.error().message().find("unification postponement"), std::string::npos);
  Result<Document> bad_native = ParseDocument("xor p(X) q(X).\n", "k.abd", Syntax::kNative);
  ASSERT_FALSE(bad_native.ok());
  EXPECT_EQ(bad_native.error().location().line, 1);
}

TEST(abduction_BadInput, ObservationArityClashIsReportedByAbduce) {
  Result<Document> d = ParseDocument("r1: p(X) -> q(X).\nproblem z.\nobs q(a, b).\n", "k.abd");
  ASSERT_TRUE(d.ok()) << d.error();
  Result<AbductionResult> r = Abduce({}, d->kb, d->problems[0]);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(),
            "problem \"z\": observation q(a, b): arity clash: predicate \"q\" has 2 argument(s) "
            "here and 1 in the knowledge base");
}

TEST(abduction_BadInput, NestingTooDeepIsAnErrorNotACrash) {
  std::string deep(5000, '(');
  Result<Document> d = ParseDocument(deep, "deep.lisp");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message(), "nesting deeper than 200 lists");
  std::string native = "obs p(" + std::string(3000, 'f') + ").\n";
  EXPECT_TRUE(ParseDocument(native, "long.abd").ok());
}

}  // namespace
}  // namespace curio::abduction

namespace curio::abduction {
namespace {
TEST(abduction_BadInput, DeepNativeTermsAreAnError) {
  std::string t = "obs p(";
  for (int i = 0; i < 300; ++i) t += "f(";
  t += "a" + std::string(300, ')') + ").\n";
  Result<Document> d = ParseDocument(t, "deep.abd");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message(), "term nesting deeper than 200");
}
}  // namespace
}  // namespace curio::abduction
