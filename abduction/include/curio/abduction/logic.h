// SPDX-License-Identifier: MIT
#pragma once

// The first-order language of weighted abduction (Hobbs, Stickel, Appelt & Martin 1993, §4;
// Stickel 1991): terms, literals, weighted Horn rules with per-antecedent modes, observations with
// assumption costs, and the knowledge base / problem containers.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "curio/core/status.h"

namespace curio::abduction {

/// A first-order term: a variable, a constant, or a compound f(t1, ..., tn).
/// Constants never unify with each other (unique names); variables of an observation or of a
/// hypothesis are discourse referents that factoring may equate ("assume x = y").
struct Term {
  enum class Kind : std::uint8_t { kVariable, kConstant, kCompound };
  Kind kind = Kind::kConstant;
  std::string name;        // variable name, constant name or functor
  std::vector<Term> args;  // only for kCompound (non-empty)

  static Term Var(std::string name) { return {Kind::kVariable, std::move(name), {}}; }
  static Term Const(std::string name) { return {Kind::kConstant, std::move(name), {}}; }
  static Term Fn(std::string functor, std::vector<Term> args) {
    return {Kind::kCompound, std::move(functor), std::move(args)};
  }
  bool is_variable() const { return kind == Kind::kVariable; }
  bool IsGround() const;
  /// Native syntax: `X`, `coke_can`, `belief(robot, type(O, coke_can))`.
  std::string ToString() const;
  friend bool operator==(const Term&, const Term&) = default;
  /// Total order (kind, name, args), for sorting.
  friend bool operator<(const Term& a, const Term& b);
  friend std::ostream& operator<<(std::ostream& os, const Term& t) { return os << t.ToString(); }
};

/// An atom p(t1, ..., tn). The predicates "=" and "!=" are the built-in equality and inequality
/// (arity 2): in a rule body or an observation they constrain the substitution instead of being
/// explained.
struct Literal {
  std::string predicate;
  std::vector<Term> args;

  static constexpr const char* kEq = "=";
  static constexpr const char* kNeq = "!=";
  bool IsEquality() const { return predicate == kEq; }
  bool IsInequality() const { return predicate == kNeq; }
  bool IsBuiltin() const { return IsEquality() || IsInequality(); }
  bool IsGround() const;
  int arity() const { return static_cast<int>(args.size()); }
  /// Native syntax: `p(X, a)`, `X != Y`.
  std::string ToString() const;
  friend bool operator==(const Literal&, const Literal&) = default;
  friend bool operator<(const Literal& a, const Literal& b);
  friend std::ostream& operator<<(std::ostream& os, const Literal& l) {
    return os << l.ToString();
  }
};

/// How an antecedent of a rule may be satisfied (Janíček 2012 continual abduction; notes §5.3).
enum class Mode : std::uint8_t {
  kAssume,  // explained, factored, proved from a fact, or assumed at its cost (Hobbs default)
  kProve,   // must be proved from a fact (or factored with a proved literal); never assumed
  kAssert,  // proved from a fact if one matches, otherwise left open as an assertion (a gap)
};
std::string_view ModeName(Mode mode);

/// One antecedent P_i^{w_i} of a rule. When the rule backchains on a goal of cost c, the
/// antecedent's cost is w_i * c (Hobbs et al. 1993, eq. in §4.1), or `fixed_cost` when given
/// (notes §5.5 `attended(O) :1`). For kAssert, the cost is that of the open hole.
struct Antecedent {
  Literal literal;
  Mode mode = Mode::kAssume;
  std::optional<double> weight;      // absent: the rule's default split (KbDefaults)
  std::optional<double> fixed_cost;  // absent: weight * goal cost
  friend bool operator==(const Antecedent&, const Antecedent&) = default;
};

/// A weighted Horn rule P1^w1 ∧ … ∧ Pn^wn → Q1 ∧ … ∧ Qm. A conjunctive head is read as m rules
/// sharing the body (Hobbs 1993 §4.1; the shared antecedents then factor). Variables that occur
/// only in the body are existential: each backchain gives them fresh Skolem terms.
struct Rule {
  std::string name;
  std::vector<Antecedent> body;
  std::vector<Literal> head;
  Location where;  // file and line of the definition, for messages
  friend bool operator==(const Rule&, const Rule&) = default;
};

/// An observed literal and its assumption cost (Hobbs: $10 default, $20 for new information).
struct Observation {
  Literal literal;
  double cost = 10.0;
  friend bool operator==(const Observation&, const Observation&) = default;
};

/// A mutual exclusion between two literal patterns (Phillip / open-David `(xor (p x) (q x y))`):
/// no proof may contain a literal matching `a` and another matching `b` under one binding of the
/// patterns' variables (shared variables must meet equal terms, constants equal constants).
struct Exclusion {
  Literal a;
  Literal b;
  Location where;
  friend bool operator==(const Exclusion& x, const Exclusion& y) { return x.a == y.a && x.b == y.b; }
};

/// Rules and background facts (the belief model). Facts are ground.
struct KnowledgeBase {
  std::vector<Rule> rules;
  std::vector<Literal> facts;
  std::vector<Exclusion> exclusions;
  /// Checks arity clashes (a predicate used with two arities), non-ground facts, negative or
  /// non-finite weights and costs, empty heads, builtins in heads other than equality.
  /// Messages name the rule and its file:line.
  Status Validate() const;
};

/// One abduction query: the observations (the logical form of an utterance) plus
/// query-specific facts.
struct Problem {
  std::string name;
  std::vector<Observation> observations;
  std::vector<Literal> facts;
  /// Ground literals known to be false (falsified assertions): no proof may contain a literal
  /// equal to one of them under its final substitution.
  std::vector<Literal> negative_facts;
  Location where;
};

}  // namespace curio::abduction
