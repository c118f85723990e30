// SPDX-License-Identifier: MIT
// The programmatic entry point: build an MLN from text (or a parsed Mln), set evidence, get
// marginals / MAP. Evidence on `dynamic` predicates and soft priors can change between calls
// without regrounding; the MC-SAT chains are warm-started from the previous state.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/result.h"
#include "curio/mln/grounding.h"
#include "curio/mln/inference.h"
#include "curio/mln/model.h"

namespace curio::mln {

struct EngineOptions {
  std::vector<std::string> query_predicates;    // names; empty = every open-world predicate
  std::vector<std::string> dynamic_predicates;  // evidence may change without regrounding
  GroundingOptions grounding;                   // predicate-id fields are filled from the names
  Status Validate() const;
};

struct AtomProbability {
  std::string atom;
  double probability = 0.0;
};

class Engine {
 public:
  /// Parses `mln_text` and `db_text` ("" for none).
  static Result<Engine> FromText(std::string_view mln_text, std::string_view db_text,
                                 const EngineOptions& options = {});
  static Result<Engine> FromFiles(const std::string& mln_path, const std::string& db_path,
                                  const EngineOptions& options = {});
  static Result<Engine> FromModel(Mln mln, Database db, const EngineOptions& options = {});

  /// Adds a constant of a type (objects appearing). Forces a regrounding at the next query.
  Status AddConstant(std::string_view type, std::string_view constant);
  /// Sets `atom` ("HasProp(O1,Red)") true/false as evidence.
  Status SetEvidence(std::string_view atom, bool value);
  /// Removes the evidence of `atom` (it becomes unknown).
  Status ClearEvidence(std::string_view atom);
  /// Soft evidence: P(atom) = p as a unit clause of weight ln(p/(1-p)) (Vrecko; george-code §2).
  /// p must be in (0,1). Replaces the previous prior of that atom.
  Status SetPrior(std::string_view atom, double p);

  /// Marginals of all query atoms (ordered as grounded).
  Result<std::vector<AtomProbability>> Query(const InferenceOptions& options = {});
  /// P(atom) from the last Query (runs Query with default options if none ran).
  Result<double> Probability(std::string_view atom, const InferenceOptions& options = {});
  Result<MapResult> MapState(const InferenceOptions& options = {});

  const Mln& mln() const { return *mln_; }
  const Database& database() const { return db_; }
  const GroundNetwork* network() const { return net_.get(); }
  const InferenceSummary& last_summary() const { return last_summary_; }
  int groundings() const { return groundings_; }  // times the network was (re)grounded

 private:
  Engine() = default;
  Status EnsureGrounded();
  Result<int> NetworkAtom(std::string_view atom);
  Status SetValue(std::string_view atom, int value);

  std::unique_ptr<Mln> mln_;
  Database db_;
  EngineOptions options_;
  GroundingOptions resolved_;
  std::unique_ptr<GroundNetwork> net_;
  std::vector<std::pair<std::string, double>> priors_;  // atom text -> p
  std::vector<int> prior_clause_;                       // clause per prior (in net_)
  WarmState warm_;
  InferenceSummary last_summary_;
  std::vector<double> last_probability_;
  bool dirty_ = true;
  int groundings_ = 0;
};

}  // namespace curio::mln
