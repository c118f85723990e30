// SPDX-License-Identifier: MIT
// Grounding: first-order formulas -> weighted ground clauses over the unknown atoms.
// CNF conversion (quantifiers expanded over the domains), evidence pruning and clause
// simplification at grounding time, merging of identical ground clauses (weights summed),
// join-based enumeration driven by the true evidence tuples (Niu et al., "Tuffy", VLDB 2011 §3),
// exactly-one blocks, and a configurable size limit.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "curio/core/result.h"
#include "curio/mln/model.h"

namespace curio::mln {

struct GroundingOptions {
  /// Predicates whose atoms are query atoms (open world). Evidence on them is kept as fixed
  /// values. Predicates neither queried nor in the evidence are open world too (Alchemy).
  std::vector<int> query_predicates;
  /// Extra open-world predicates whose evidence is NOT used for pruning, so that it can be
  /// changed later without regrounding (incremental use; see Engine).
  std::vector<int> dynamic_predicates;
  /// Force closed / open world for these predicates.
  std::vector<int> closed_world;
  std::vector<int> open_world;
  /// Ground soft formulas of weight 0 too (weight learning); inference drops them.
  bool keep_zero_weight_formulas = false;
  std::size_t max_ground_clauses = 20'000'000;
  std::size_t max_ground_atoms = 20'000'000;
  std::uint64_t max_bindings = 2'000'000'000;  // enumerated variable bindings, all formulas
  std::size_t max_cnf_clauses_per_formula = 100'000;
  Status Validate() const;
};

/// Literal encoding: 2*atom + (negated ? 1 : 0).
inline int MakeLit(int atom, bool negated) { return 2 * atom + (negated ? 1 : 0); }
inline int LitAtom(int lit) { return lit >> 1; }
inline bool LitNegated(int lit) { return (lit & 1) != 0; }

struct GroundNetwork {
  // Atoms: every ground atom of an open-world predicate that occurs in a clause, plus query
  // atoms; value -1 unknown, 0/1 fixed by evidence.
  std::vector<int> atom_predicate;
  std::vector<std::vector<int>> atom_args;
  std::vector<std::int8_t> atom_value;
  std::vector<char> atom_is_query;

  // Clauses (flat). Weights are the sum over merged groundings; hard clauses have weight 0 and
  // hard = 1.
  std::vector<int> clause_start;  // size num_clauses + 1
  std::vector<int> lits;
  std::vector<double> weight;
  std::vector<char> hard;
  // Weight provenance for learning: clause c's weight = sum_k coef[k] * parameter[param[k]] for k
  // in [term_start[c], term_start[c+1]).
  std::vector<int> term_start;
  std::vector<int> term_param;
  std::vector<double> term_coef;
  std::vector<double> parameters;          // current weight per parameter
  std::vector<std::string> parameter_name; // formula text (+ template constants)
  std::vector<int> parameter_formula;      // index into Mln::formulas()

  // Per predicate: unlisted atoms are false (closed world) when the predicate is dynamic.
  std::vector<char> predicate_closed_default;

  // Exactly-one blocks over atom ids.
  std::vector<std::vector<int>> blocks;

  struct Stats {
    std::size_t groundings_enumerated = 0;
    std::size_t clauses_before_merge = 0;
    std::size_t clauses_dropped_by_evidence = 0;
    std::size_t clauses_merged = 0;
    double seconds = 0.0;
  } stats;

  int num_atoms() const { return static_cast<int>(atom_predicate.size()); }
  int num_clauses() const { return static_cast<int>(weight.size()); }
  int FindAtom(int predicate, const std::vector<int>& args) const;
  /// Adds a unit clause (used for soft priors); returns the clause index.
  int AddUnitClause(int atom, bool negated, double w);
  /// Appends an atom (value -1 or given); returns its id, or the existing one.
  int AddAtom(int predicate, const std::vector<int>& args, int value);
  /// Recomputes `weight` from `parameters` (after learning).
  void ApplyParameters();

  // Atom lookup: per predicate, mixed-radix key of the constant ids (radix = #constants at
  // grounding time) -> atom id.
  std::vector<std::unordered_map<std::uint64_t, int>> atom_index;
  std::uint64_t radix = 1;
  std::uint64_t Key(const std::vector<int>& args) const;
};

/// Grounds `mln` with evidence `db`. Per-constant templates are expanded here.
Result<GroundNetwork> Ground(const Mln& mln, const Database& db, const GroundingOptions& options);

/// Estimated number of groundings per formula before grounding (product of domain sizes).
std::vector<double> EstimateGroundings(const Mln& mln);

}  // namespace curio::mln
