// SPDX-License-Identifier: MIT
// Internal: one connected component of the ground network after evidence and unit propagation,
// in flat arrays (local atom ids, sign-encoded literals, occurrence lists), plus the
// incremental clause state shared by the samplers (true-literal counts per clause).
#pragma once

#include <cstdint>
#include <vector>

#include "curio/core/rng.h"
#include "curio/mln/grounding.h"

namespace curio::mln::internal {

struct Problem {
  int n = 0;
  std::vector<int> global;        // local atom -> network atom
  std::vector<int> cstart{0};     // clause -> [cstart[c], cstart[c+1]) in lits
  std::vector<int> lits;          // local literals
  std::vector<double> weight;
  std::vector<char> hard;
  std::vector<int> clause_global; // local clause -> network clause
  std::vector<int> ostart;        // literal -> [ostart[l], ostart[l+1]) in occ
  std::vector<int> occ;           // clause ids
  std::vector<std::vector<int>> blocks;
  std::vector<int> atom_block;    // -1 if none
  int num_clauses() const { return static_cast<int>(weight.size()); }
  void BuildOccurrences();
};

/// Splits the network into components of free atoms (after unit propagation, which updates
/// `values`). Exactly-one sets written as hard clauses (at least one + pairwise exclusions)
/// become blocks; their clauses are listed in `absorbed_clauses` (always satisfied, not in any
/// component). Fails with FailedPrecondition when hard constraints / blocks are contradictory.
Result<std::vector<Problem>> Decompose(const GroundNetwork& net, std::vector<std::int8_t>& values,
                                       int* fixed_by_propagation, int* live_clauses,
                                       std::vector<int>* absorbed_clauses = nullptr);

/// Incremental state: assignment and true-literal count per clause.
struct State {
  std::vector<std::int8_t> x;
  std::vector<int> ntrue;
  std::vector<int> block_true;  // current true member (local atom) per block
  void Init(const Problem& p, const std::vector<std::int8_t>& assignment);
  // Flips atom a, updating ntrue. Calls on_change(clause, old_ntrue) for every clause touched.
  template <typename Fn>
  void Flip(const Problem& p, int a, Fn&& on_change) {
    const int lit_true_before = 2 * a + (x[static_cast<std::size_t>(a)] ? 0 : 1);  // currently true lit
    const int lit_false_before = lit_true_before ^ 1;
    for (int k = p.ostart[static_cast<std::size_t>(lit_true_before)]; k < p.ostart[static_cast<std::size_t>(lit_true_before) + 1]; ++k) {
      const int c = p.occ[static_cast<std::size_t>(k)];
      on_change(c, ntrue[static_cast<std::size_t>(c)]);
      --ntrue[static_cast<std::size_t>(c)];
    }
    for (int k = p.ostart[static_cast<std::size_t>(lit_false_before)]; k < p.ostart[static_cast<std::size_t>(lit_false_before) + 1]; ++k) {
      const int c = p.occ[static_cast<std::size_t>(k)];
      on_change(c, ntrue[static_cast<std::size_t>(c)]);
      ++ntrue[static_cast<std::size_t>(c)];
    }
    x[static_cast<std::size_t>(a)] ^= 1;
    const int b = p.atom_block[static_cast<std::size_t>(a)];
    if (b >= 0 && x[static_cast<std::size_t>(a)]) block_true[static_cast<std::size_t>(b)] = a;
  }
  void Flip(const Problem& p, int a) {
    Flip(p, a, [](int, int) {});
  }
};

/// Random assignment with exactly one true atom per block.
std::vector<std::int8_t> RandomAssignment(const Problem& p, Rng& rng);

/// WalkSAT over the hard clauses (block-aware moves): on success `s` satisfies every hard clause.
bool SatisfyHard(const Problem& p, State& s, Rng& rng, int max_flips, double noise);

}  // namespace curio::mln::internal
