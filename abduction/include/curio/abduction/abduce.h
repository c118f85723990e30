// SPDX-License-Identifier: MIT
#pragma once

// Least-cost weighted abduction (Hobbs et al. 1993; Stickel 1991): a pass limited to the root
// bound (IDA*, Korf 1985) and then depth-first branch and bound over partial proofs with an
// admissible bound and a transposition table (docs/abduction.md "Search"), k-best output, a
// depth limit, a time limit that returns the best proof so far, and assertions (Janíček 2012;
// Brenner & Nebel 2009) left open as knowledge gaps.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "curio/abduction/logic.h"
#include "curio/core/progress.h"
#include "curio/core/result.h"

namespace curio::abduction {

struct AbductionOptions {
  int max_depth = 3;               // max backchaining steps from an observation (Phillip depth); >= 0
  int k_best = 1;                  // number of distinct least-cost proofs returned; >= 1
  double time_limit_s = 10.0;      // wall clock, checked every 16 nodes; 0 = none. On expiry: best
                                   // so far, not optimal
  std::int64_t max_nodes = 5'000'000;  // expanded search nodes before stopping; >= 1
  // Goal literals of one partial proof before stopping (bounds the search's memory, which is a
  // depth-first path: the state plus the choices of each level); >= 1.
  std::int64_t max_goals = 100'000;
  double assertion_cost = 1.0;     // cost of an open assertion without a fixed cost; >= 0
  double epsilon = 1e-9;           // costs closer than this are equal; >= 0
  ProgressFn progress;             // optional
  Status Validate() const;         // "AbductionOptions::k_best = 0; must be >= 1"
};

/// A literal the proof assumes, with what it pays (after factoring: the group minimum).
struct Assumption {
  Literal literal;
  double cost = 0.0;
};

/// An antecedent in kAssert mode that no fact proved: a hole in a partial proof, i.e. a
/// knowledge gap. `literal` may contain unbound variables (e.g. colour(o3, V)).
struct OpenAssertion {
  Literal literal;
  double cost = 0.0;
  int node = -1;  // index into Proof::nodes
};

/// One literal of the proof graph and how it was resolved.
struct ProofNode {
  enum class Fate : std::uint8_t { kAssumed, kProved, kBackchained, kFactored, kAsserted };
  Literal literal;        // under the proof's final substitution
  double cost = 0.0;      // the goal cost it arrived with
  int depth = 0;          // backchaining steps from its observation
  Fate fate = Fate::kAssumed;
  int parent = -1;        // node it was backchained from; -1 for observations
  int merged_into = -1;   // kFactored: the node it was unified with
  std::string rule;       // kBackchained: the rule used (name)
  Mode mode = Mode::kAssume;
};
std::string_view FateName(ProofNode::Fate fate);

struct Proof {
  double cost = 0.0;                       // sum of assumption and assertion costs
  std::vector<Assumption> assumed;         // sorted by literal text
  std::vector<OpenAssertion> open_assertions;
  std::vector<Literal> proved;             // literals proved from facts
  std::vector<std::pair<Term, Term>> equalities;  // observation variable = its value
  std::vector<std::pair<Term, Term>> inequalities; // constraints the proof must keep
  std::vector<ProofNode> nodes;            // observations first, in input order
  bool partial() const { return !open_assertions.empty(); }
};

enum class Termination : std::uint8_t {
  kOptimal,      // search space exhausted under the bound: proofs are proven least-cost
  kTimeLimit,    // AbductionOptions::time_limit_s expired: best so far
  kNodeLimit,    // AbductionOptions::max_nodes reached: best so far
  kCancelled,    // the progress hook asked to stop
  kMemoryLimit,  // a partial proof grew beyond AbductionOptions::max_goals: best so far
  kNoProof,      // the space is exhausted and no proof exists (e.g. unsatisfiable constraints)
};
std::string_view TerminationName(Termination t);

struct Summary {
  Termination termination = Termination::kNoProof;
  bool proven_optimal = false;     // the first proof is least-cost (and the k are the k best)
  bool usable = false;             // at least one proof returned
  double lower_bound = 0.0;        // admissible bound on the optimum when the search stopped
  double root_lower_bound = 0.0;   // the admissible bound of the empty partial proof
  std::int64_t nodes_expanded = 0;
  std::int64_t nodes_generated = 0;
  std::int64_t nodes_pruned = 0;   // dropped by the bound or as duplicates
  std::int64_t nodes_transposed = 0;  // skipped: a renaming of a state searched to the end
  int goal_literals_max = 0;       // largest partial proof seen
  double seconds = 0.0;
  std::string message;             // human-readable reason, e.g. "no proof: x != x"
};

struct AbductionResult {
  std::vector<Proof> proofs;  // cheapest first
  Summary summary;
};

namespace internal {
struct Compiled;
}

/// A knowledge base validated and compiled once — symbols and predicates interned, rules indexed
/// by head, the rule tables of the bounds built for one depth limit — for many queries. Copies
/// share the compiled form; it is immutable, so threads may query one CompiledKb at once.
class CompiledKb {
 public:
  /// Validates `kb` (KnowledgeBase::Validate) and compiles it for searches with
  /// AbductionOptions::max_depth == max_depth (in [0, 64]).
  static Result<CompiledKb> Compile(KnowledgeBase kb, int max_depth = 3);
  const KnowledgeBase& kb() const { return *kb_; }
  int max_depth() const { return max_depth_; }

 private:
  friend Result<AbductionResult> Abduce(const AbductionOptions&, const CompiledKb&,
                                        const Problem&);
  std::shared_ptr<const KnowledgeBase> kb_;
  std::shared_ptr<const internal::Compiled> compiled_;
  int max_depth_ = 0;
};

/// Abduce on a compiled KB: only the problem is interned per call (the rule tables are shared
/// unless the problem brings predicates the KB lacks). When options.max_depth differs from the
/// depth the KB was compiled for, the KB is compiled again for this call (same result, slower).
Result<AbductionResult> Abduce(const AbductionOptions& options, const CompiledKb& kb,
                               const Problem& problem);

/// Finds the k least-cost proofs of `problem` from `kb` (Hobbs et al. 1993 §4: a goal of cost c
/// is proved from a fact at cost 0, assumed at cost c, factored with an earlier literal of the
/// same predicate — the merged literal costs the minimum of the two (Stickel 1991 §3) — or
/// backchained on a rule, giving antecedents of cost w_i * c). Unification uses union-find over
/// terms with an occurs check and respects the inequalities. Errors: invalid options or KB.
/// "No proof" is not an error: Summary::termination == kNoProof and proofs is empty.
/// Proofs are canonical: two assumed groups of a leaf predicate (no rules, no facts) never hold
/// equal literals, since the proof that joins them is no dearer; k-best ranges over those.
Result<AbductionResult> Abduce(const AbductionOptions& options, const KnowledgeBase& kb,
                               const Problem& problem);

/// Exhaustive enumeration of every proof under the same semantics, without bounds or pruning:
/// the oracle for tests. Exponential; returns ResourceExhausted beyond `max_proofs` proofs.
Result<std::vector<Proof>> EnumerateAllProofs(const AbductionOptions& options,
                                              const KnowledgeBase& kb, const Problem& problem,
                                              std::int64_t max_proofs = 2'000'000);

// ---------------------------------------------------------------------------------------------
// Assertions and continual abduction.

/// What an assertion solver (vision, the dialogue history, a clarification request) says about an
/// open assertion.
struct AssertionOutcome {
  enum class Verdict : std::uint8_t { kUnknown, kVerified, kFalsified };
  Verdict verdict = Verdict::kUnknown;
  /// kVerified: the literal that holds, an instance of the assertion (its variables bound), e.g.
  /// colour(o3, red) for the assertion colour(o3, V). Empty: the assertion as it stands.
  std::optional<Literal> instance;
  /// Extra facts learnt (added to the problem's facts for later re-abduction).
  std::vector<Literal> facts;
};

/// Interface for the modules that can check assertions.
class AssertionSolver {
 public:
  virtual ~AssertionSolver() = default;
  virtual AssertionOutcome Check(const Literal& assertion) = 0;
};

/// Keeps the k-best proof set of one problem and revises it as assertions are verified or
/// falsified (Janíček 2012 continual abduction; notes §5.4).
///  - Verify: the assertion becomes a fact; every stored proof holding an assertion that unifies
///    with it is continued (the hole closes, its cost is refunded, the bindings are applied);
///    proofs whose constraints contradict the bindings are dropped.
///  - Falsify: a ground literal becomes a negative fact; every stored proof that asserts, assumes
///    or proves exactly that literal is dropped and the next best is the answer; a non-ground
///    pattern drops the proofs whose open assertion is an instance of it. When no proof is left
///    the problem is re-abduced with the negative facts as constraints.
class ContinualAbducer {
 public:
  ContinualAbducer(AbductionOptions options, KnowledgeBase kb, Problem problem);
  /// Runs the initial abduction (k = options.k_best).
  Status Start();
  /// The current best proof, or nullptr when none is left.
  const Proof* Best() const;
  const std::vector<Proof>& Proofs() const { return proofs_; }
  /// The knowledge gaps: the open assertions of the best proof.
  std::vector<OpenAssertion> Gaps() const;
  /// `instance` must unify with an open assertion of some stored proof, else InvalidArgument.
  Status Verify(const Literal& instance);
  Status Falsify(const Literal& literal);
  /// Dispatches every open assertion of the best proof to `solver` until none is verified or
  /// falsified any more (bounded by the number of assertions seen).
  Status Resolve(AssertionSolver& solver);
  const Summary& LastSummary() const { return summary_; }
  int Reabductions() const { return reabductions_; }
  const std::vector<Literal>& NegativeFacts() const { return negative_; }

 private:
  Status Reabduce();
  AbductionOptions options_;
  KnowledgeBase kb_;
  Problem problem_;
  std::vector<Proof> proofs_;
  std::vector<Literal> negative_;
  Summary summary_;
  int reabductions_ = 0;
};

/// Graphviz dot text of a proof graph: observations as boxes, backchain edges labelled with the
/// rule, factoring as dashed edges, assumptions with their cost, assertions as red ellipses.
std::string ProofToDot(const Proof& proof, const std::string& graph_name = "proof");

}  // namespace curio::abduction
