// SPDX-License-Identifier: MIT
#pragma once

// Tokenizer and recursive-descent parser of the tutoring language into logical forms (grammar in
// docs/dialogue.md). Parsing is context free: anaphora, the pending question and the set of a new
// adjective are resolved later, by intention recognition (dialogue.h).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/result.h"
#include "curio/dialogue/lexicon.h"
#include "curio/dialogue/types.h"

namespace curio::dialogue {

/// One token: a lower-case word, or one of the punctuation marks . ? ! ,
struct Token {
  std::string text;
  std::size_t column = 0;  // 1-based byte column in the utterance
  friend bool operator==(const Token&, const Token&) = default;
};

struct ParseOptions {
  std::size_t max_chars = 2000;  // longer utterances are refused (ResourceExhausted); >= 1.
  std::size_t max_sentences = 8;  // >= 1.
  Status Validate() const;
};

/// Splits an utterance into tokens: lower-cases ASCII letters, expands contractions ("it's" ->
/// "it is", "what's" -> "what is", "don't" -> "do not"), keeps . ? ! , as tokens and drops ; : and
/// quotes. InvalidData "not understood: unexpected character '#' at column 7" for other symbols
/// (digits are allowed inside words).
Result<std::vector<Token>> Tokenize(std::string_view utterance, const ParseOptions& options = {});

/// Parses an utterance into its logical form. Unknown content words in the asserted part of a
/// declarative sentence become new values (`Clause::new_values`; the lexicon is not changed here).
/// On failure: InvalidData whose message starts with "not understood: " and gives the reason and
/// the column (e.g. `not understood: unknown word "zorg" in the referring expression at column 13`).
Result<LogicalForm> Parse(std::string_view utterance, const Lexicon& lexicon,
                          const ParseOptions& options = {});

}  // namespace curio::dialogue
