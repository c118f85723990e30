// SPDX-License-Identifier: MIT
// Dialogue interpretation: every act of a tutor utterance recognised by weighted abduction over the
// installed intention rules (InterpretAll), from the initial dialogue state. Slow by nature: an act
// with many unknown words searches until the abduction's node or time limit (docs/reliability.md).
#include <cstdint>
#include <optional>
#include <utility>

#include "curio/dialogue/dialogue.h"
#include "fuzz_input.h"

namespace {

const curio::dialogue::DialogueState& InitialState() {
  static const std::optional<curio::dialogue::DialogueState> state = [] {
    auto created = curio::dialogue::DialogueState::Create();
    if (!created.ok()) __builtin_trap();  // the installed rules must load
    return std::optional<curio::dialogue::DialogueState>(std::move(*created));
  }();
  return *state;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  curio::dialogue::DialogueState state = InitialState();
  (void)curio::dialogue::InterpretAll(curio::fuzz::AsText(data, size), state);
  return 0;
}
