// SPDX-License-Identifier: MIT
#include "curio/dialogue/lexicon.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>

#include "curio/core/text.h"

namespace curio::dialogue {
namespace {

// Closed-class words of the tutoring language (the grammar's fixed words). "can" is absent on
// purpose: it is also an object type, and the parser recognises "can you" by position.
constexpr std::array<std::string_view, 72> kFunctionWords{
    "a",      "an",     "the",    "this",    "that",   "these",  "those",  "it",
    "its",    "is",     "are",    "was",     "be",     "not",    "no",     "yes",
    "yeah",   "yep",    "nope",   "what",    "which",  "who",    "how",    "do",
    "does",   "did",    "you",    "know",    "me",     "i",      "my",     "of",
    "in",     "on",     "at",     "to",      "and",    "or",     "but",    "please",
    "show",   "point",  "look",   "around",  "could",  "would",  "will",   "something",
    "object", "thing",  "one",    "colour",  "color",  "shape",  "type",   "kind",
    "sort",   "here",   "there",  "ok",      "okay",   "mean",   "has",    "have",
    "with",   "for",    "some",   "any",     "find",   "give",   "tell",   "very"};

std::string Join(std::span<const std::string> tokens, std::size_t pos, std::size_t n) {
  std::string s;
  for (std::size_t i = pos; i < pos + n; ++i) {
    if (i > pos) s += ' ';
    s += tokens[i];
  }
  return s;
}

std::size_t SetIndex(ConceptSet set) {
  CURIO_CHECK(set != ConceptSet::kOpen) << "the lexicon holds colour, shape and type values only";
  return static_cast<std::size_t>(set);
}

}  // namespace

Lexicon Lexicon::Default() {
  Lexicon lex;
  for (auto w : {"red", "green", "blue", "yellow", "orange", "white", "black", "brown", "pink",
                 "purple", "grey"})
    lex.Add(ConceptSet::kColour, w);
  lex.AddAlias(ConceptSet::kColour, "gray", "grey");
  for (auto w : {"compact", "elongated", "round", "flat"}) lex.Add(ConceptSet::kShape, w);
  for (auto w : {"milk box", "banana", "corn flakes", "pepsi can", "coke can", "tea box",
                 "ice tea bottle", "coffee box", "mug", "bottle", "cup", "box", "can", "apple",
                 "ball", "book", "sponge", "jar", "toy car", "cereal box", "juice box",
                 "teddy bear"})
    lex.Add(ConceptSet::kType, w);
  lex.AddAlias(ConceptSet::kType, "cornflakes", "corn flakes");
  lex.AddAlias(ConceptSet::kType, "coca cola can", "coke can");
  lex.AddAlias(ConceptSet::kType, "iced tea bottle", "ice tea bottle");
  lex.SetDisplay("pepsi can", "Pepsi can");
  return lex;
}

bool Lexicon::Add(ConceptSet set, std::string_view words) {
  const std::size_t index = SetIndex(set);
  CURIO_CHECK(!words.empty()) << "empty concept word";
  std::string value(words);
  if (Contains(set, value)) return false;
  values_[index].push_back(value);
  AddAlias(set, value, value);
  return true;
}

void Lexicon::AddAlias(ConceptSet set, std::string_view alias, std::string_view value) {
  SetIndex(set);
  auto& entries = phrases_[std::string(alias)];
  for (const auto& e : entries)
    if (e.set == set && e.value == value) return;
  entries.push_back({set, std::string(value)});
  const auto words = text::Split(alias, ' ');
  max_tokens_ = std::max(max_tokens_, words.size());
  ++first_words_[std::string(words.front())];
}

std::vector<Lexicon::Match> Lexicon::MatchesAt(std::span<const std::string> tokens,
                                               std::size_t pos) const {
  std::vector<Match> out;
  if (pos >= tokens.size() || first_words_.find(tokens[pos]) == first_words_.end()) return out;
  const std::size_t longest = std::min(max_tokens_, tokens.size() - pos);
  for (std::size_t n = longest; n >= 1; --n) {
    auto it = phrases_.find(Join(tokens, pos, n));
    if (it == phrases_.end()) continue;
    for (const auto& e : it->second) out.push_back({e.set, e.value, n});
  }
  return out;
}

bool Lexicon::Contains(ConceptSet set, std::string_view value) const {
  const auto& vs = values_[SetIndex(set)];
  return std::find(vs.begin(), vs.end(), value) != vs.end();
}

std::string Lexicon::Display(std::string_view value) const {
  auto it = display_.find(value);
  return it == display_.end() ? std::string(value) : it->second;
}

void Lexicon::SetDisplay(std::string_view value, std::string_view display) {
  display_[std::string(value)] = std::string(display);
}

const std::vector<std::string>& Lexicon::Values(ConceptSet set) const {
  return values_[SetIndex(set)];
}

bool Lexicon::IsFunctionWord(std::string_view word) {
  return std::find(kFunctionWords.begin(), kFunctionWords.end(), word) != kFunctionWords.end();
}

bool Lexicon::IsKnownWord(std::string_view word) const {
  return IsFunctionWord(word) || first_words_.find(word) != first_words_.end();
}

std::size_t Lexicon::size() const {
  return values_[0].size() + values_[1].size() + values_[2].size();
}

json::OrderedJson Lexicon::ToJson() const {
  json::OrderedJson j;
  for (ConceptSet s : {ConceptSet::kColour, ConceptSet::kShape, ConceptSet::kType})
    j[std::string(ConceptSetName(s))] = Values(s);
  json::OrderedJson aliases = json::OrderedJson::array();
  for (const auto& [phrase, entries] : phrases_)
    for (const auto& e : entries)
      if (e.value != phrase)
        aliases.push_back({{"set", ConceptSetName(e.set)}, {"alias", phrase}, {"value", e.value}});
  j["aliases"] = aliases;
  return j;
}

Result<Lexicon> Lexicon::FromJson(const json::Json& j, const std::string& file) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected a JSON object, got {}", json::TypeName(j)),
                       {file, 0, 0, ""});
  Lexicon lex;
  auto bad_word = [&](const std::string& field, const std::string& w) -> Status {
    return InvalidData(fmt::format("\"{}\" is not a concept word (lower-case words separated "
                                   "by single spaces, no function word)",
                                   text::Printable(w)),
                       {file, 0, 0, field});
  };
  auto valid = [](const std::string& w) {
    if (w.empty() || w.front() == ' ' || w.back() == ' ' || w.find("  ") != std::string::npos)
      return false;
    for (char c : w)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == ' ' || c == '-' ||
            static_cast<unsigned char>(c) >= 0x80))
        return false;
    for (auto t : text::Split(w, ' '))
      if (IsFunctionWord(t) && w == t) return false;
    return true;
  };
  for (ConceptSet s : {ConceptSet::kColour, ConceptSet::kShape, ConceptSet::kType}) {
    const std::string key(ConceptSetName(s));
    if (!j.contains(key)) continue;
    const auto& a = j.at(key);
    if (!a.is_array())
      return InvalidData(fmt::format("expected array of strings, got {}", json::TypeName(a)),
                         {file, 0, 0, key});
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string field = fmt::format("{}[{}]", key, i);
      if (!a[i].is_string())
        return InvalidData(fmt::format("expected string, got {}", json::TypeName(a[i])),
                           {file, 0, 0, field});
      const std::string w = a[i].get<std::string>();
      if (!valid(w)) return bad_word(field, w);
      lex.Add(s, w);
    }
  }
  if (j.contains("aliases")) {
    const auto& a = j.at("aliases");
    if (!a.is_array())
      return InvalidData("expected array", {file, 0, 0, "aliases"});
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string field = fmt::format("aliases[{}]", i);
      if (!a[i].is_object()) return InvalidData("expected object", {file, 0, 0, field});
      CURIO_ASSIGN_OR_RETURN(std::string set_name, json::GetString(a[i], "set", {file, 0, 0, field}));
      CURIO_ASSIGN_OR_RETURN(std::string alias, json::GetString(a[i], "alias", {file, 0, 0, field}));
      CURIO_ASSIGN_OR_RETURN(std::string value, json::GetString(a[i], "value", {file, 0, 0, field}));
      auto set = ParseConceptSet(set_name);
      if (!set.has_value() || *set == ConceptSet::kOpen)
        return InvalidData(fmt::format("unknown concept set \"{}\"", set_name),
                           {file, 0, 0, field + ".set"});
      if (!valid(alias)) return bad_word(field + ".alias", alias);
      if (!lex.Contains(*set, value))
        return InvalidData(fmt::format("alias of \"{}\", which is not a {} value", value, set_name),
                           {file, 0, 0, field + ".value"});
      lex.AddAlias(*set, alias, value);
    }
  }
  return lex;
}

}  // namespace curio::dialogue
