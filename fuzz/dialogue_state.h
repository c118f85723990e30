// SPDX-License-Identifier: MIT
#pragma once

// The dialogue state both dialogue harnesses start every input from: the installed rules, loaded once.

#include <optional>
#include <utility>

#include "curio/dialogue/dialogue.h"

namespace curio::fuzz {

inline const dialogue::DialogueState& InitialDialogueState() {
  static const std::optional<dialogue::DialogueState> state = [] {
    auto created = dialogue::DialogueState::Create();
    if (!created.ok()) __builtin_trap();  // the installed rules must load
    return std::optional<dialogue::DialogueState>(std::move(*created));
  }();
  return *state;
}

}  // namespace curio::fuzz
