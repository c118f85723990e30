// SPDX-License-Identifier: MIT
#pragma once

// Optional ILP back-end: weighted abduction as an integer linear program (Inoue & Inui 2011, the
// formulation of Henry / Phillip), solved with GLPK, to cross-check the least cost the search
// finds. Built only when CMake finds GLPK (glpk.h, libglpk); IlpAvailable() says whether it was.

#include <cstdint>
#include <vector>

#include "curio/abduction/abduce.h"
#include "curio/abduction/logic.h"
#include "curio/core/result.h"

namespace curio::abduction {

/// True when this build has the GLPK back-end.
bool IlpAvailable();

struct IlpOptions {
  int max_depth = 3;           // backchaining steps from an observation, as AbductionOptions
  double time_limit_s = 60.0;  // GLPK time limit per solve (0 = none)
  int max_rounds = 200;        // cutting-plane rounds (lazy transitivity constraints)
  std::int64_t max_literals = 20'000;  // candidate literals before ResourceExhausted
  double assertion_cost = 1.0;  // open assertion without a fixed cost, as AbductionOptions
  Status Validate() const;
};

struct IlpResult {
  double cost = 0.0;          // objective of the optimal solution
  bool optimal = false;       // GLPK proved optimality (false: time limit)
  int literals = 0;           // candidate literals of the potential proof graph
  int backchains = 0;         // candidate backchaining steps
  int variables = 0;          // ILP columns
  int constraints = 0;        // ILP rows, cuts included
  int cuts = 0;               // transitivity cuts added lazily
  int rounds = 0;             // solves
  std::vector<Literal> assumed;  // the literals that pay (under the solution's equalities),
                                 // open assertions included
  double seconds = 0.0;
};

/// Builds the potential proof graph of `problem` (every observation, backchained on every rule
/// whose head fits, to `max_depth` steps; existential variables fresh per step) and solves
///   min  sum_p c_p r_p
///   s.t. h_obs = 1; an antecedent literal is in the hypothesis iff its backchain is (b <= h);
///        at most one explanation per literal (backchain or fact); prove-mode literals need a
///        fact; u_pq <= h_p, h_q, s_{x_i y_i} (unification needs equal arguments);
///        r_p >= h_p - e_p - sum_{q before p} u_pq - sum_{q after p} (u_pq and e_q)
///        (a factoring group pays its cheapest member, nothing when a member is explained);
///        an assert-mode literal (no backchaining; pays its hole cost unless proved) unifies
///        with an assume-mode one only when one of the two is explained, u <= e_p + e_q
///        (as in the search: assertions join explained or asserted groups, assumptions never
///        join assertions); equalities of heads, facts and `=` as s >= b, `!=` as s <= 1 - b;
///        xor exclusions
///        h_i + h_j + sum s <= 1 + K; and transitivity of s added lazily as path cuts
///        (cutting-plane inference, Inoue & Inui 2012).
/// The semantics are curio's (docs/abduction.md), so the optimum equals Abduce's least cost.
/// Errors: Unsupported (built without GLPK; negative facts, compound terms, head equalities),
/// ResourceExhausted (graph larger than max_literals), invalid input.
Result<IlpResult> SolveIlp(const IlpOptions& options, const KnowledgeBase& kb,
                           const Problem& problem);

}  // namespace curio::abduction
