// SPDX-License-Identifier: MIT
#pragma once

// The agent's Interpreter backed by curio::dialogue; available when the dialogue library is built
// (CURIO_AGENT_HAVE_DIALOGUE).

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curio/agent/agent.h"

namespace curio::agent {

class DialogueInterpreter : public Interpreter {
 public:
  /// Loads the dialogue's intention rules (DefaultIntentionRulesPath()).
  static Result<std::unique_ptr<DialogueInterpreter>> Create();
  /// The same, with the scenario's vocabulary added to the lexicon: (concept, value) pairs such as
  /// ("type", "sprite can"), as George's lexicon knew the names of the experiment's objects.
  /// InvalidArgument naming the pair for an unknown concept or an empty / function-word value.
  static Result<std::unique_ptr<DialogueInterpreter>> Create(
      const std::vector<std::pair<std::string, std::string>>& vocabulary);
  ~DialogueInterpreter() override;
  Result<std::vector<TutorAct>> Interpret(const std::string& text,
                                          const std::optional<RobotAction>& pending) override;

 private:
  DialogueInterpreter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace curio::agent
