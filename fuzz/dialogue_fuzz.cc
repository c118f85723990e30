// SPDX-License-Identifier: MIT
// Dialogue readers: the tokenizer and parser on the default lexicon, the utterance reader with the
// dialogue state, and the intention-rule reader (through a temporary file). Interpretation by
// abduction is dialogue_interpret_fuzz.cc: it costs up to the abduction's time limit per act
// (0.5 s), which would hold the readers to a few executions per second.
#include <cstdint>

#include "curio/dialogue/dialogue.h"
#include "curio/dialogue/lexicon.h"
#include "curio/dialogue/parser.h"
#include "dialogue_state.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace dialogue = curio::dialogue;
  const std::string_view text = curio::fuzz::AsText(data, size);
  (void)dialogue::Tokenize(text);
  static const dialogue::Lexicon lexicon = dialogue::Lexicon::Default();
  (void)dialogue::Parse(text, lexicon);

  dialogue::DialogueState state = curio::fuzz::InitialDialogueState();
  (void)dialogue::ParseUtterance(text, state);

  curio::fuzz::TempInputFile file(text, "rules", ".kb");
  if (file.written()) (void)dialogue::LoadIntentionRules(file.path());
  return 0;
}
