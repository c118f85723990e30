// SPDX-License-Identifier: MIT
// Dialogue readers: the tokenizer and parser on the default lexicon, the utterance reader with the
// dialogue state, and the intention-rule reader (through a temporary file). Interpretation by
// abduction is dialogue_interpret_fuzz.cc: it costs up to the abduction's time limit per act
// (0.5 s), which would hold the readers to a few executions per second.
#include <cstdint>
#include <memory>
#include <optional>

#include "curio/dialogue/dialogue.h"
#include "curio/dialogue/lexicon.h"
#include "curio/dialogue/parser.h"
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
  namespace dialogue = curio::dialogue;
  const std::string_view text = curio::fuzz::AsText(data, size);
  (void)dialogue::Tokenize(text);
  static const dialogue::Lexicon lexicon = dialogue::Lexicon::Default();
  (void)dialogue::Parse(text, lexicon);

  dialogue::DialogueState state = InitialState();
  (void)dialogue::ParseUtterance(text, state);

  curio::fuzz::TempInputFile file(text, "rules", ".kb");
  if (file.written()) (void)dialogue::LoadIntentionRules(file.path());
  return 0;
}
