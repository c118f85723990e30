// SPDX-License-Identifier: MIT
#pragma once

// The lexicon: concept words (possibly several tokens, "ice tea bottle") mapped to concept sets.
// It starts from the values of the paper's experiment (§4.2.1: colours, compact/elongated, the
// household object types) and grows as the tutor teaches new values (open vocabulary).

#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"
#include "curio/dialogue/types.h"

namespace curio::dialogue {

class Lexicon {
 public:
  /// An empty lexicon (no concept words; function words are fixed and always known).
  Lexicon() = default;
  /// The built-in vocabulary: 11 colours, 4 shapes, 22 object types (docs/dialogue.md).
  static Lexicon Default();

  /// Adds `words` (lower-case tokens separated by single spaces) as a value of `set`; returns
  /// true when it was new. Precondition: set != kOpen, words non-empty and no function word.
  bool Add(ConceptSet set, std::string_view words);
  /// Adds an alternative spelling (e.g. "gray" for "grey") of an existing value.
  void AddAlias(ConceptSet set, std::string_view alias, std::string_view value);

  /// A concept word found at a token position.
  struct Match {
    ConceptSet set;
    std::string value;   // canonical value ("ice tea bottle")
    std::size_t length;  // tokens consumed
  };
  /// Every entry that starts at tokens[pos], longest first.
  std::vector<Match> MatchesAt(std::span<const std::string> tokens, std::size_t pos) const;

  bool Contains(ConceptSet set, std::string_view value) const;
  /// How a value is written in the robot's sentences ("Pepsi can" for "pepsi can"); the value
  /// itself unless a display form was set.
  std::string Display(std::string_view value) const;
  void SetDisplay(std::string_view value, std::string_view display);
  /// The values of a set in insertion order.
  const std::vector<std::string>& Values(ConceptSet set) const;
  /// True for closed-class words (articles, pronouns, auxiliaries, question words, ...), which can
  /// never become concept values.
  static bool IsFunctionWord(std::string_view word);
  /// True when `word` starts some entry (so it is not an unknown word).
  bool IsKnownWord(std::string_view word) const;

  std::size_t size() const;
  json::OrderedJson ToJson() const;
  /// Reads {"colour":[...], "shape":[...], "type":[...]}; InvalidData naming the field.
  static Result<Lexicon> FromJson(const json::Json& j, const std::string& file = "<input>");

 private:
  struct Entry {
    ConceptSet set;
    std::string value;
  };
  // phrase (space-joined tokens) -> entries; first_words_ for the unknown-word test.
  std::map<std::string, std::vector<Entry>, std::less<>> phrases_;
  std::map<std::string, int, std::less<>> first_words_;
  std::map<std::string, std::string, std::less<>> display_;
  std::vector<std::string> values_[3];
  std::size_t max_tokens_ = 0;
};

}  // namespace curio::dialogue
