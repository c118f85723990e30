// SPDX-License-Identifier: MIT
#pragma once

// Private search engine of curio::abduction: a compiled KB, the mutable proof state with an undo
// trail, and the depth-first branch and bound (see abduce.cc for the semantics).

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "curio/abduction/abduce.h"
#include "curio/core/timer.h"

namespace curio::abduction::internal {

inline constexpr int kNone = -1;

struct CTerm {
  Term::Kind kind = Term::Kind::kConstant;
  int sym = kNone;  // constant / functor symbol
  int var = kNone;  // rule-variable index (kVariable)
  std::vector<CTerm> args;
};

struct CLit {
  int pred = kNone;  // predicate/arity id; kNone for built-ins
  bool eq = false;
  bool neq = false;
  std::vector<CTerm> args;
};

/// How an antecedent fills the bound's key position of its predicate (Compiled::canon_pos).
struct AnteKey {
  enum Kind : std::uint8_t {
    kUnkeyed,  // the predicate has no key position: one class holds all its literals
    kTied,     // the key argument is the head variable at head position `hp`
    kConst,    // the key argument is the constant `sym`
    kFree,     // the key argument is an existential variable: any class
    kNever,    // a compound term: never in a constant-keyed class
  };
  Kind kind = kUnkeyed;
  int hp = kNone;
  int sym = kNone;
};

struct CAnte {
  CLit lit;
  AnteKey key;
  Mode mode = Mode::kAssume;
  double weight = 0.0;
  std::optional<double> fixed_cost;
};

struct CRule {
  std::string name;
  CLit head;
  std::vector<CAnte> body;
  int num_vars = 0;
  bool usable = true;  // every prove-mode antecedent has facts of its predicate
};

/// A one-step production q <- p: backchaining a goal p on some rule gives an antecedent q of cost
/// w * (goal cost), whose key argument is described by `key`.
struct Direct {
  int q = kNone;
  double w = 0.0;
  AnteKey key;
};

/// The KB and one problem, interned: predicates are "name/arity" ids, symbols are ids.
struct Compiled {
  std::vector<std::string> pred_names;  // "name" (arity in pred_arity)
  std::vector<int> pred_arity;
  std::vector<std::string> symbols;
  std::unordered_map<std::string, int> pred_ids;
  std::unordered_map<std::string, int> symbol_ids;
  std::vector<CRule> rules;
  std::vector<std::vector<int>> rules_by_pred;
  std::vector<CLit> facts;
  std::vector<std::vector<int>> facts_by_pred;
  std::vector<CLit> negative;
  // Observations: literals over observation variables (indices into obs_var_names).
  std::vector<CLit> obs;
  std::vector<double> obs_cost;
  std::vector<std::string> obs_var_names;
  // Bound tables, indexed [pred][remaining depth].
  int max_depth = 0;
  int words = 1;                                     // bitset words per predicate set
  std::vector<std::vector<std::uint64_t>> reach;     // [pred*(D+1)+r] -> bitset of preds
  // reach1[pred*(D+1)+r]: predicates of the literals produced by 1..r backchaining steps.
  std::vector<std::vector<std::uint64_t>> reach1;
  // canon_pos[q]: the argument position that keys the classes of q (kNone: unkeyed).
  std::vector<int> canon_pos;
  // direct[p]: one-step productions from p (assume mode, weighted), sorted by q.
  std::vector<std::vector<Direct>> direct;
  // deep[(p*(D+1)+r)*P + q]: least multiplier over paths of 2..r steps from p to q.
  std::vector<double> deep;
  // Predicates with neither rules nor facts: their literals can only be assumed or factored.
  std::vector<char> leaf;
  // mm[(q*(D+1)+r)*P + p]: least product of antecedent weights on a backchaining path of 1..r
  // steps from q to p (infinity when none); fixed_min[p]: least fixed antecedent cost of p.
  std::vector<double> mm;
  std::vector<double> fixed_min;
  int PredCount() const { return static_cast<int>(pred_names.size()); }
};

/// Compiles `kb` + `problem` (KB facts and problem facts together). Errors: arity clashes between
/// the problem and the KB, unsupported head equalities.
Result<Compiled> Compile(const KnowledgeBase& kb, const Problem& problem, int max_depth);

enum class Fate : std::uint8_t { kOpen, kAssumed, kProved, kBackchained, kFactored, kAsserted };

struct Cell {
  Term::Kind kind = Term::Kind::kVariable;
  int sym = kNone;    // constant/functor symbol; for variables: observation variable index or kNone
  int first = 0;      // compound: first argument in cell_args
  int n = 0;
};

struct Goal {
  int pred = kNone;
  int first = 0;  // arguments in lit_args
  int n = 0;
  double cost = 0.0;
  int depth = 0;
  Mode mode = Mode::kAssume;
  Fate fate = Fate::kOpen;
  int parent = kNone;
  int group = kNone;  // root goal of the factoring group (itself when a root)
  int rule = kNone;   // backchained: compiled rule index
  int fact = kNone;   // proved: fact index
  // Root-only fields.
  double gmin = 0.0;      // minimum cost of the group's assumed members (or the hole cost)
  bool explained = false; // a member is proved or backchained: the group pays 0
  int explainer = kNone;  // the member that explains it
};

enum class ChoiceKind : std::uint8_t { kFact, kJoin, kJoinBackchain, kBackchain, kAssume, kAssert };

struct Choice {
  ChoiceKind kind = ChoiceKind::kAssume;
  int target = kNone;  // fact index or group root
  int rule = kNone;
  double f = 0.0;
};

/// Mutable partial proof with an undo trail: union-find without path compression, so undoing a
/// binding is resetting one parent pointer.
class State {
 public:
  State(const Compiled& c, double assertion_cost) : c_(c), assertion_cost_(assertion_cost) {}

  struct Mark {
    std::size_t cells, cell_args, lit_args, goals, neq, uf_trail, mods, agenda;
    int top;
    double g;
  };
  Mark Save() const {
    return {cells_.size(), cell_args_.size(), lit_args_.size(), goals_.size(), neq_.size(),
            uf_trail_.size(), mods_.size(), agenda_.size(), agenda_.empty() ? kNone : agenda_.back(),
            g_};
  }
  void Undo(const Mark& m);

  /// Adds the observations; false when their built-ins are inconsistent.
  bool Init();
  bool Complete() const { return agenda_.empty(); }
  /// The goal decided next: the newest open goal, so a goal's antecedents are resolved right
  /// after it (depth first) and their cost shows in the bound early.
  int next() const { return agenda_.back(); }
  double g() const { return g_; }
  const std::vector<Goal>& goals() const { return goals_; }

  /// The decisions available for goal next().
  void Choices(const AbductionOptions& o, std::vector<Choice>& out) const;
  /// Applies `ch` to goal next() and advances; false when inconsistent (then Undo the mark).
  bool Apply(const AbductionOptions& o, const Choice& ch);
  /// Admissible lower bound on the cost of every completion of this state.
  double LowerBound() const;
  /// True when a ground literal of the proof equals a negative fact.
  bool ViolatesNegative() const;
  Proof Extract(const AbductionOptions& o) const;
  /// Canonical text of the decisions, to tell k-best proofs apart.
  std::string Signature() const;

 private:
  int NewCell(Term::Kind kind, int sym, int first, int n);
  int Materialise(const CTerm& t, std::vector<int>& vars);
  int Find(int c) const {
    while (uf_[static_cast<std::size_t>(c)] != c) c = uf_[static_cast<std::size_t>(c)];
    return c;
  }
  bool Occurs(int var, int t) const;
  bool Unify(int a, int b);
  bool Equal(int a, int b) const;
  bool NeqHolds() const;
  bool SameLiteral(const Goal& a, const Goal& b) const;
  bool UnifyGoalWith(const Goal& g, const CLit& lit, std::vector<int>& vars);
  bool UnifyGoals(const Goal& a, const Goal& b);
  bool Backchain(int gi, int rule);
  /// True when goal `gi` joining group `root` would make an explanation circular.
  bool CreatesCycle(int gi, int root) const;
  /// Lower bound on what the open goals `clients` pay through their own fates: an LP dual of
  /// the covering of their explanations by the classes of literals they would create.
  double ClientsBound(const std::vector<int>& clients) const;
  /// Cheapest cost at which a member of class (q, key constant k) could still be created.
  double ClassCost(int q, int k) const;
  /// True when an open goal could still create a literal of q above the depth limit (so that it
  /// may be backchained on).
  bool Explainable(int q) const;
  bool Unifiable(int a, int b) const;  // no constant clash between the two terms
  void Modify(int gi);  // records goals_[gi] before a change
  void SetPay(int root, double gmin, bool explained, int explainer);
  Term Resolve(int c) const;
  Literal ResolveGoal(const Goal& g) const;
  bool GroundEquals(int cell, const CTerm& t) const;

  const Compiled& c_;
  double assertion_cost_;
  std::vector<Cell> cells_;
  std::vector<int> cell_args_;
  std::vector<int> uf_;
  std::vector<int> uf_trail_;
  std::vector<int> lit_args_;
  std::vector<Goal> goals_;
  std::vector<std::pair<int, int>> neq_;
  std::vector<std::pair<int, Goal>> mods_;
  std::vector<int> agenda_;  // open goals, the next one last
  double g_ = 0.0;
  bool Decided(int i) const { return goals_[static_cast<std::size_t>(i)].fate != Fate::kOpen; }
  // Scratch buffers of LowerBound (no allocation per call).
  mutable std::vector<std::uint64_t> scratch_once_, scratch_group_;
  mutable std::vector<int> scratch_count_, scratch_fcount_, scratch_clients_, scratch_users_,
      scratch_tmp_, scratch_roots_, scratch_pending_;
  mutable std::vector<char> scratch_collapse_;
  struct DualClass {
    int q, k;
    double slack;
  };
  struct DualRule {
    int first, n;  // class indices in scratch_rule_classes_
    double cov;
  };
  struct DualClient {
    int goal;  // open goal, or ~class for a class that is a client of its own rules
    double cap, v;
    int first_rule, n_rules;
  };
  mutable std::vector<DualClass> scratch_classes_;
  mutable std::vector<int> scratch_rule_classes_;
  mutable std::vector<DualRule> scratch_rules_;
  mutable std::vector<DualClient> scratch_dual_;
  mutable std::unordered_map<std::int64_t, int> scratch_class_ids_;
  mutable std::vector<double> scratch_future_;
  mutable std::vector<int> scratch_leaf_;
  mutable std::vector<std::pair<int, double>> scratch_buckets_;
  mutable std::vector<int> by_pred_start_, by_pred_items_;  // goals grouped by predicate (CSR)
};

}  // namespace curio::abduction::internal
