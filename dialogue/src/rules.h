// SPDX-License-Identifier: MIT
#pragma once

// Private: the loaded intention rules (an abduction knowledge base) and the abduction options
// used for every dialogue act.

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
