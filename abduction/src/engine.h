// SPDX-License-Identifier: MIT
#pragma once

// Private search engine of curio::abduction: a compiled KB, the mutable proof state with an undo
// trail, and the depth-first branch and bound (see abduce.cc for the semantics).

#include <cstdint>
#include <limits>
#include <memory>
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

/// Tables of the bounds that depend only on the rules and the depth limit, shared by every query
/// on one compiled KB. Indexed [pred*(D+1)+r] (r: remaining depth) or [(p*(D+1)+r)*P + q].
struct RuleTables {
  int words = 1;                                     // bitset words per predicate set
  std::vector<std::vector<std::uint64_t>> reach;     // preds reachable in 0..r steps
  std::vector<std::vector<std::uint64_t>> reach1;    // preds produced by 1..r steps
  // canon_pos[q]: the argument position that keys the classes of q (kNone: unkeyed).
  std::vector<int> canon_pos;
  // direct[p]: one-step productions from p (assume mode, weighted), sorted by q.
  std::vector<std::vector<Direct>> direct;
  // mm: least product of antecedent weights on a backchaining path of 1..r steps from p to q
  // (infinity when none); deep: the same over paths of 2..r steps.
  std::vector<double> mm;
  std::vector<double> deep;
  std::vector<double> fixed_min;  // least fixed antecedent cost of each predicate
  struct FixedAnte {
    int head, pred;
    double cost;
  };
  std::vector<FixedAnte> fixed;  // the antecedents with a fixed cost (assume mode)
  // rule_reach[(rule*(D+1)+s)]: rules reachable from `rule` by s or fewer backchaining steps along
  // antecedents that can unify with the next rule's head (constants compared); filled only when
  // `fixed` is not empty. fixed_rule[k]: the rule of fixed[k].
  int rule_words = 1;
  std::vector<std::vector<std::uint64_t>> rule_reach;
  std::vector<int> fixed_rule;
};

/// The KB and one problem, interned: predicates are "name/arity" ids, symbols are ids.
struct Compiled {
  std::vector<std::string> pred_names;  // "name" (arity in pred_arity)
  std::vector<int> pred_arity;
  std::vector<std::string> symbols;
  std::unordered_map<std::string, int> pred_ids;
  std::unordered_map<std::string, int> symbol_ids;
  std::unordered_map<std::string, int> name_arity;  // predicate name -> arity (clash checks)
  std::vector<CRule> rules;
  std::vector<std::vector<int>> rules_by_pred;
  std::vector<CLit> facts;
  std::vector<std::vector<int>> facts_by_pred;
  std::vector<CLit> negative;
  // Mutual exclusions (xor): pattern literals over their own variables 0..num_vars-1.
  struct CExcl {
    CLit a, b;
    int num_vars = 0;
  };
  std::vector<CExcl> exclusions;
  // Observations: literals over observation variables (indices into obs_var_names).
  std::vector<CLit> obs;
  std::vector<double> obs_cost;
  std::vector<std::string> obs_var_names;
  int max_depth = 0;
  int kb_preds = 0;  // predicates of the KB; the tables cover exactly these
  std::shared_ptr<const RuleTables> tables;
  const RuleTables& t() const { return *tables; }
  // Predicates with neither rules nor facts: their literals can only be assumed or factored.
  std::vector<char> leaf;
  int PredCount() const { return static_cast<int>(pred_names.size()); }
};

/// Compiles the rules and facts of `kb` (validated by the caller) for searches of depth
/// `max_depth`. Errors: unsupported head equalities.
Result<Compiled> CompileKb(const KnowledgeBase& kb, int max_depth);
/// Adds `problem` (observations, facts, negative facts) to a copy of a compiled KB; the rule
/// tables are shared unless the problem brings predicates the KB lacks. Errors: arity clashes
/// between the problem and the KB, non-ground facts, bad costs.
Result<Compiled> AddProblem(const Compiled& kb, const Problem& problem);
/// CompileKb + AddProblem.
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
  /// `cutoff`: when the first bound already reaches it (the caller would cut the state), the
  /// second (SavingsBound) is not computed.
  double LowerBound(double cutoff = std::numeric_limits<double>::infinity()) const;
  /// True when a ground literal of the proof equals a negative fact.
  bool ViolatesNegative() const;
  Proof Extract(const AbductionOptions& o) const;
  /// Canonical text of the decisions, to tell k-best proofs apart.
  std::string Signature() const;
  /// Writes to `out` a description of everything the completions of this state depend on, up to
  /// a renaming of the Skolem terms: two states with equal keys have the same completions (and
  /// the same pruned search below them). Valid only when CanonicalKeysValid().
  void CanonicalKey(std::string& out) const;
  /// Keys ignore the goals' parents and how many goals a group holds, so they are exact only
  /// when no explanation cycle can be formed within the depth limit (no predicate reaches itself)
  /// and there are no exclusions (which count goals).
  bool CanonicalKeysValid() const;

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
  /// No two goals match the two patterns of an exclusion under one binding.
  bool ExclusionsHold() const;
  bool Matches(const Goal& g, const CLit& pattern, std::vector<int>& bound) const;
  bool SameLiteral(const Goal& a, const Goal& b) const;
  bool UnifyGoalWith(const Goal& g, const CLit& lit, std::vector<int>& vars);
  bool UnifyGoals(const Goal& a, const Goal& b);
  bool Backchain(int gi, int rule);
  /// True when goal `gi` joining group `root` would make an explanation circular.
  bool CreatesCycle(int gi, int root) const;
  /// Lower bound on what the open goals `clients` pay through their own fates: an LP dual of
  /// the covering of their explanations by the classes of literals they would create.
  double ClientsBound(const std::vector<int>& clients) const;
  /// Admissible bound from the most the open goals can still save on the decided groups.
  double SavingsBound() const;
  static constexpr int kSavingsNodes = 4096;  // literals SavingsBound may visit (else no bound)
  /// Cheapest cost at which a member of class (q, key constant k) could still be created.
  double ClassCost(int q, int k) const;
  /// True when an open goal could still create a literal of q above the depth limit (so that it
  /// may be backchained on).
  bool Explainable(int q) const;
  bool Unifiable(int a, int b) const;
  /// No clash of constants or functors between the goal's arguments and a rule head.
  bool TermFits(int cell, const CTerm& t) const;
  bool HeadFits(const Goal& g, const CLit& head) const;  // no constant clash between the two terms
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
  mutable std::vector<char> scratch_collapse_, scratch_escape_;
  mutable std::vector<int> scratch_client_of_, scratch_comp_;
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
  mutable std::vector<double> scratch_slack0_;
  mutable std::vector<int> scratch_rule_classes_;
  mutable std::vector<DualRule> scratch_rules_;
  mutable std::vector<DualClient> scratch_dual_;
  mutable std::unordered_map<std::int64_t, int> scratch_class_ids_;
  mutable std::vector<double> scratch_future_;
  // Per predicate: least cost of an open assume-mode goal, and whether one has depth left.
  mutable std::vector<double> scratch_open_min_;
  mutable std::vector<char> scratch_open_bc_;
  mutable std::vector<double> scratch_save_max_;
  mutable std::vector<int> scratch_save_count_;
  mutable std::vector<char> scratch_save_seen_;  // (q, rest) subtrees walked by SavingsBound
  struct SaveMemo {
    double cost = 0.0, value = 0.0;
    Mode mode = Mode::kAssume;
    bool valid = false;
  };
  mutable std::vector<SaveMemo> scratch_save_memo_;
  // Least cost of a literal created by a fixed-cost antecedent, or below one, that the open goals
  // can still reach.
  mutable std::vector<double> scratch_fixed_;
  mutable std::vector<std::uint64_t> scratch_rule_set_;
  mutable std::vector<int> scratch_leaf_;
  mutable std::vector<std::pair<int, double>> scratch_buckets_;
  mutable std::vector<int> by_pred_start_, by_pred_items_;  // goals grouped by predicate (CSR)
  // Scratch of CanonicalKey: Skolem names by representative cell, rendered group items.
  mutable std::vector<int> key_names_;
  mutable int key_next_name_ = 0;
  mutable std::vector<std::pair<std::string, int>> key_items_;
  mutable std::vector<std::string> key_parts_;
  void KeyTerm(int cell, bool name_new, std::string& out) const;
  void KeyGoal(const Goal& g, bool name_new, std::string& out) const;
};

}  // namespace curio::abduction::internal
