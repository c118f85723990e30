// SPDX-License-Identifier: MIT
// Weight learning (Richardson & Domingos 2006 §5; Lowd & Domingos 2007): generative
// pseudo-log-likelihood (Besag 1975; block-wise for exactly-one blocks) and discriminative
// conditional log-likelihood of the query predicates, both maximised with L-BFGS
// (ceres::GradientProblemSolver) under a Gaussian prior N(mean, stddev^2) on every weight.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/mln/grounding.h"
#include "curio/mln/inference.h"
#include "curio/mln/model.h"

namespace curio::mln {

enum class LearningMethod : std::uint8_t { kPseudoLikelihood, kDiscriminative };

struct LearningResult {
  std::vector<double> weights;             // per parameter (formula or template instance)
  std::vector<std::string> parameter_name; // formula text (template constants substituted)
  std::vector<int> parameter_formula;
  double initial_objective = 0.0;          // negative (pseudo-)log-likelihood + prior term
  double objective = 0.0;                  // (sampled components: of the last round's surrogate)
  int iterations = 0;                      // L-BFGS iterations (all rounds)
  int rounds = 0;                          // sampling rounds (discriminative, large components)
  bool converged = false;
  std::string message;  // the optimiser's termination message
  double seconds = 0.0;
};

/// The learner's progress at a checkpoint: everything a resumed run needs to continue exactly as
/// the uninterrupted run would have (docs/mln.md "Checkpoints and --resume").
struct LearningState {
  /// Completed steps: L-BFGS segments of checkpoint_every iterations (objectives solved in one
  /// optimisation) or sampling rounds (Monte Carlo maximum likelihood).
  int steps = 0;
  int lbfgs_steps = 0;         // L-BFGS iterations used by the completed segments
  std::uint64_t next_seed = 0; // RNG: the seed of the next sampling round's chains
  LearningResult result;       // weights, objectives, counters and message so far (not seconds)
};

/// The state as JSON; doubles are written as hexadecimal floats, so they read back bit-exactly.
json::OrderedJson LearningStateToJson(const LearningState& state);
/// Reads LearningStateToJson's output; InvalidData with `where` and the field on bad input.
Result<LearningState> LearningStateFromJson(const json::Json& j, const Location& where);

struct LearningOptions {
  LearningMethod method = LearningMethod::kPseudoLikelihood;
  double prior_mean = 0.0;
  double prior_stddev = 2.0;  // <= 0: no prior
  int max_iterations = 200;
  double gradient_tolerance = 1e-8;
  /// Start from the weights in the file (true) or from 0 (false).
  bool start_from_file = true;
  /// Discriminative: components of at most inference.exact_max_atoms free atoms (method kAuto)
  /// are solved exactly; larger ones (all, with method kMcSat / kGibbs) by Monte Carlo maximum
  /// likelihood: rounds of inference.samples MC-SAT samples at the current weights, each followed
  /// by an L-BFGS solve of the importance-sampled surrogate, until no weight moves by more than
  /// outer_tolerance or max_outer_iterations rounds ran.
  InferenceOptions inference;
  int max_outer_iterations = 20;
  double outer_tolerance = 0.01;
  GroundingOptions grounding;
  /// Checkpoints: with checkpoint_every = N > 0, `on_checkpoint` gets the state after every N
  /// sampling rounds, or — for objectives solved in one optimisation (PLL, exact discriminative)
  /// — L-BFGS runs in segments of N iterations, each restarted from the previous segment's
  /// weights, with a checkpoint after each. The segments are part of the algorithm (an
  /// uninterrupted run with the same N restarts at the same points), so a run resumed from any
  /// checkpoint ends with bit-identical weights. 0: no checkpoints, one L-BFGS run.
  int checkpoint_every = 0;
  /// Called at each checkpoint; a non-ok Status stops learning with that Status.
  std::function<Status(const LearningState&)> on_checkpoint;
  /// Continue from this state (read from a checkpoint of a run with the same inputs and options).
  std::optional<LearningState> resume;
  Status Validate() const;
};

/// Learns the weights of the soft formulas of `mln` from the training world `db` (closed world:
/// atoms not listed are false). `query_predicates` are the non-evidence predicates for the
/// discriminative objective (ignored by PLL, which scores every atom).
Result<LearningResult> LearnWeights(const Mln& mln, const Database& db,
                                    const std::vector<int>& query_predicates,
                                    const LearningOptions& options);

/// The model as .mln text with the learned weights (declarations, then one line per parameter;
/// hard formulas kept).
std::string WriteLearnedMln(const Mln& mln, const LearningResult& result);

}  // namespace curio::mln
