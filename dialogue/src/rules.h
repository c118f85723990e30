// SPDX-License-Identifier: MIT
#pragma once

// Private: the loaded intention rules (an abduction knowledge base) and the abduction options
// used for every dialogue act.

#include <map>
#include <mutex>
#include <set>
#include <string>

#include "curio/abduction/abduce.h"
#include "curio/abduction/logic.h"
#include "curio/dialogue/dialogue.h"

namespace curio::dialogue {

class IntentionRules {
 public:
  abduction::KnowledgeBase kb;
  abduction::AbductionOptions options;
  std::string path;

  /// The rules and facts reachable by backchaining from the `roots` predicates (the others
  /// cannot take part in a proof), compiled once for options.max_depth: each act kind then
  /// searches only the few rules it can use, and no query pays for interning and the bound
  /// tables again (2x per George query, bench BM_Abduce_GeorgeIntention*). Cached per root
  /// set, thread-safe.
  Result<abduction::CompiledKb> Relevant(const std::set<std::string>& roots) const;

 private:
  mutable std::mutex mutex_;
  mutable std::map<std::set<std::string>, abduction::CompiledKb> relevant_;
};

namespace internal {

/// Least-cost proof of `problem` under the rules; InvalidData "not understood: ..." when there is
/// none (the `what` text names the act).
Result<abduction::Proof> BestProof(const IntentionRules& rules, const abduction::Problem& problem,
                                   const std::string& what);

/// A constant term for a concept value or set name (spaces kept: terms are built in memory).
abduction::Term Const(const std::string& name);
abduction::Literal Lit(std::string predicate, std::vector<abduction::Term> args);

}  // namespace internal
}  // namespace curio::dialogue
