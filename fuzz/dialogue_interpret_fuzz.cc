// SPDX-License-Identifier: MIT
// Dialogue interpretation: every act of a tutor utterance recognised by weighted abduction over the
// installed intention rules (InterpretAll), from the initial dialogue state. Slow by nature: an act
// with many unknown words searches until the abduction's node or time limit (docs/reliability.md).
#include <cstdint>

#include "curio/dialogue/dialogue.h"
#include "dialogue_state.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  curio::dialogue::DialogueState state = curio::fuzz::InitialDialogueState();
  (void)curio::dialogue::InterpretAll(curio::fuzz::AsText(data, size), state);
  return 0;
}
