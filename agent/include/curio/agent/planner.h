// SPDX-License-Identifier: MIT
#pragma once

// A small, general, cost-optimal planner for STRIPS tasks with action costs, written in a subset
// of PDDL (docs/agent.md "Planning domain"): typed objects and constants, predicates, numeric
// functions used only as action costs, actions whose precondition is a conjunction of literals
// (positive, negative, equality) and whose effect adds / deletes atoms and increases total-cost by
// a constant or a function value from the problem's :init.
//
// George planned with Fast Downward on a MAPL domain whose numeric thresholds were compiled away
// (paper §2.8); curio does the same: the problem generator (goals.h) turns the recognition
// posteriors into boolean facts (e.g. `polar-allowed`, `describable`), and the planner only ever
// sees STRIPS. Search is A* with the h_max heuristic (Bonet & Geffner 2001), which is admissible,
// so plans are cost-optimal; ties are broken by insertion order, so a plan is deterministic.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::agent {

/// A literal of a schema: predicate name with argument terms (variables start with '?').
struct Literal {
  std::string predicate;  // "=" for equality
  std::vector<std::string> args;
  bool positive = true;
};

struct TypedName {
  std::string name;
  std::string type = "object";
};

struct ActionSchema {
  std::string name;
  std::vector<TypedName> parameters;  // names include the leading '?'
  std::vector<Literal> precondition;
  std::vector<Literal> add;
  std::vector<Literal> del;
  double cost = 0.0;          // constant part of (increase (total-cost) ...)
  std::string cost_function;  // or a function whose value comes from the problem
  std::vector<std::string> cost_args;
};

struct Domain {
  std::string name;
  std::map<std::string, std::string> type_parent;  // type -> parent ("object" is the root)
  std::vector<TypedName> constants;
  std::map<std::string, std::size_t> predicates;  // name -> arity
  std::map<std::string, std::size_t> functions;   // name -> arity
  std::vector<ActionSchema> actions;
  /// True when `type` is `ancestor` or derives from it.
  bool IsA(const std::string& type, const std::string& ancestor) const;
};

/// A ground atom, e.g. {"attended", {"o1"}}.
struct GroundAtom {
  std::string predicate;
  std::vector<std::string> args;
  std::string ToString() const;  // "(attended o1)"
  friend bool operator==(const GroundAtom&, const GroundAtom&) = default;
  friend auto operator<=>(const GroundAtom&, const GroundAtom&) = default;
};

struct Problem {
  std::string name;
  std::vector<TypedName> objects;
  std::vector<GroundAtom> init;
  std::map<std::string, double> function_values;  // "(learn-cost colour)" -> 10
  std::vector<GroundAtom> goal_positive;
  std::vector<GroundAtom> goal_negative;
};

/// Parses a PDDL domain; errors name file, line, column and the offending construct.
Result<Domain> ParseDomain(std::string_view text, const std::string& file);
/// Parses a PDDL problem for `domain` (objects typed by the domain's types).
Result<Problem> ParseProblem(std::string_view text, const std::string& file, const Domain& domain);
/// Reads and parses a domain file.
Result<Domain> LoadDomain(const std::string& path);

/// The task after grounding: facts are numbered, states are sets of fact ids.
struct GroundAction {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::size_t> pre_pos, pre_neg, add, del;
  double cost = 0.0;
  std::string ToString() const;  // "(point o1)"
};

struct GroundTask {
  std::vector<GroundAtom> facts;
  std::vector<GroundAction> actions;
  std::vector<std::size_t> init;  // sorted fact ids true initially
  std::vector<std::size_t> goal_pos, goal_neg;
  /// Id of a fact, or facts.size() when the fact is not part of the task.
  std::size_t FactId(const GroundAtom& atom) const;
  std::map<std::string, std::size_t> index;  // ToString() -> id
};

struct GroundOptions {
  std::size_t max_actions = 200000;  // ResourceExhausted beyond
  Status Validate() const;
};

/// Grounds every schema over the typed objects; bindings whose static preconditions (predicates
/// no action changes) or equalities fail in the initial state are dropped.
Result<GroundTask> Ground(const Domain& domain,
                          const Problem& problem,
                          const GroundOptions& options = {});

enum class Heuristic : std::uint8_t { kHMax, kBlind };

struct PlannerOptions {
  Heuristic heuristic = Heuristic::kHMax;
  std::size_t max_expansions = 1000000;  // ResourceExhausted beyond
  Status Validate() const;
};

struct Plan {
  std::vector<GroundAction> steps;
  double cost = 0.0;
  std::size_t expanded = 0;   // states expanded by the search
  std::size_t generated = 0;  // states generated
  std::string Summary() const;
};

/// A* to a cost-optimal plan. FailedPrecondition "no plan reaches the goal" when the goal is
/// unreachable (after exhausting the reachable space).
Result<Plan> FindPlan(const GroundTask& task, const PlannerOptions& options = {});

/// Parses, grounds and plans in one call.
Result<Plan> Solve(const Domain& domain,
                   const Problem& problem,
                   const PlannerOptions& options = {});

/// Applies a plan to the initial state; InvalidArgument naming the first inapplicable step.
/// Returns the final state (sorted fact ids).
Result<std::vector<std::size_t>> Simulate(const GroundTask& task,
                                          const std::vector<GroundAction>& steps);

}  // namespace curio::agent
