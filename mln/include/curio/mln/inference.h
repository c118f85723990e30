// SPDX-License-Identifier: MIT
// Inference over a ground network: exact enumeration per connected component, MC-SAT (Poon &
// Domingos, AAAI 2006) with a SampleSAT inner sampler (Wei, Erenrich & Selman, AAAI 2004),
// block-aware Gibbs sampling, and MaxWalkSAT MAP (Kautz, Selman & Jiang 1997).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "curio/core/progress.h"
#include "curio/core/result.h"
#include "curio/mln/grounding.h"

namespace curio::mln {

enum class Method : std::uint8_t { kAuto, kExact, kMcSat, kGibbs };

struct InferenceOptions {
  Method method = Method::kAuto;   // auto: exact for components <= exact_max_atoms, else MC-SAT
  int exact_max_atoms = 20;
  int samples = 1000;              // per chain, after burn-in
  int burn_in = 100;
  int chains = 1;
  std::uint64_t seed = 0;
  /// SampleSAT: moves inside the solution set per MC-SAT step, as a multiple of the number of
  /// free atoms of the component (1.0 = one sweep), plus a fixed number.
  double walk_sweeps = 1.0;
  int walk_steps = 10;
  /// MC-SAT: block-Gibbs sweeps interleaved after each MC-SAT step (0 = pure MC-SAT). Both
  /// kernels leave the MLN distribution invariant; the sweep breaks MC-SAT's long stays in a state
  /// whose strong clauses keep being selected (with a unit weight w the chain leaves only when the
  /// clause is dropped, probability e^-w per step), and it yields the Rao-Blackwellised estimate.
  int gibbs_sweeps = 1;
  /// SampleSAT WalkSAT phase (initialisation / after evidence change).
  double walksat_noise = 0.5;
  int max_walksat_flips = 1'000'000;
  int walksat_tries = 10;
  /// MaxWalkSAT (MAP).
  int map_tries = 3;
  int map_flips = 200'000;
  double map_noise = 0.2;
  /// Estimate marginals by averaging P(x_a | Markov blanket) over the samples instead of the
  /// indicators (Rao-Blackwellisation): same limit, lower variance.
  bool rao_blackwell = true;
  bool keep_clause_probabilities = false;  // needed by discriminative learning
  ProgressFn progress;
  Status Validate() const;
};

struct InferenceSummary {
  int components = 0;
  int exact_components = 0;
  int sampled_components = 0;
  int largest_component_atoms = 0;
  int free_atoms = 0;
  int fixed_by_propagation = 0;
  int live_clauses = 0;
  double max_rhat = 1.0;        // over sampled query atoms (chains >= 2; split R-hat)
  double min_ess = 0.0;         // over sampled query atoms with non-zero variance
  double seconds = 0.0;
  double seconds_per_sample = 0.0;
  std::string method;
};

struct Marginals {
  std::vector<double> probability;       // per atom of the network
  std::vector<double> clause_probability;  // P(clause satisfied) if requested
  /// log Z of the free atoms given the evidence, including the weights of the soft clauses the
  /// evidence decides (NaN unless every component was solved exactly).
  double log_partition = 0.0;
  InferenceSummary summary;
};

struct MapResult {
  std::vector<std::int8_t> value;  // per atom
  double cost = 0.0;               // sum of weights of violated soft clauses (negated for w<0)
  bool hard_satisfied = true;
  InferenceSummary summary;
};

/// Persistent sampler state across calls (warm start after evidence changes).
struct WarmState {
  std::vector<std::vector<std::int8_t>> chain_state;  // per chain, per atom; empty = cold
};

Result<Marginals> Infer(const GroundNetwork& net, const InferenceOptions& options,
                        WarmState* warm = nullptr);
Result<MapResult> Map(const GroundNetwork& net, const InferenceOptions& options);

/// Joint samples of the unknown atoms by MC-SAT (Gibbs with method kGibbs; every component is
/// sampled, none solved exactly): calls `visit` with the whole assignment (evidence, propagated
/// and sampled values, per atom) after each recorded step, `samples * chains` times. Components
/// are sampled independently and joined by sample index. Used for expected counts in learning.
Status SampleWorlds(const GroundNetwork& net, const InferenceOptions& options,
                    const std::function<void(const std::vector<std::int8_t>&)>& visit);

/// Gelman-Rubin split R-hat and effective sample size (Geyer initial positive sequence) of
/// `chains` equally long chains of one scalar.
double SplitRhat(const std::vector<std::vector<double>>& chains);
double EffectiveSampleSize(const std::vector<std::vector<double>>& chains);

}  // namespace curio::mln
