// SPDX-License-Identifier: MIT
// Tokenizer and recursive-descent parser of the tutoring language (grammar: docs/dialogue.md).
#include "curio/dialogue/parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <utility>

#include "curio/core/text.h"

namespace curio::dialogue {
namespace {

bool IsWordChar(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '\'' || c >= 0x80;
}

// Contractions of the tutoring language, expanded into their words.
constexpr std::array<std::pair<std::string_view, std::string_view>, 12> kContractions{{
    {"it's", "it is"},
    {"what's", "what is"},
    {"that's", "that is"},
    {"this's", "this is"},
    {"isn't", "is not"},
    {"don't", "do not"},
    {"doesn't", "does not"},
    {"i'm", "i am"},
    {"can't", "can not"},
    {"cannot", "can not"},
    {"let's", "let us"},
    {"colour's", "colour is"},
}};

bool IsHead(std::string_view w) { return w == "object" || w == "thing" || w == "one"; }
bool IsPolarityWord(std::string_view w) {
  return w == "yes" || w == "yeah" || w == "yep" || w == "no" || w == "nope";
}
std::optional<ConceptSet> SetWord(std::string_view w) {
  if (w == "colour" || w == "color") return ConceptSet::kColour;
  if (w == "shape") return ConceptSet::kShape;
  if (w == "type" || w == "kind") return ConceptSet::kType;
  return std::nullopt;
}

struct NpCandidate {
  ReferringExpression ref;
  std::size_t end = 0;
};

// Parses one sentence (tokens without punctuation). Every Parse* method works on a token range
// and never reads past `end_`; candidates are returned so the callers can backtrack.
class SentenceParser {
 public:
  SentenceParser(const Lexicon& lexicon, std::vector<std::string> words,
                 std::vector<std::size_t> columns)
      : lex_(lexicon), w_(std::move(words)), col_(std::move(columns)), end_(w_.size()) {}

  Result<std::vector<Clause>> Run() {
    std::size_t p = 0;
    std::vector<Clause> out;
    if (p < end_ && IsPolarityWord(w_[p])) {
      Clause c;
      c.kind = ClauseKind::kPolarity;
      c.mood = Mood::kDeclarative;
      c.polarity = w_[p] == "yes" || w_[p] == "yeah" || w_[p] == "yep";
      ++p;
      if (Ellipsis(p, c)) {
        c.text = Text(0, end_);
        out.push_back(std::move(c));
        return out;
      }
      c.text = Text(0, p);
      out.push_back(std::move(c));
      if (p == end_) return out;
    }
    CURIO_ASSIGN_OR_RETURN(Clause body, Body(p));
    out.push_back(std::move(body));
    return out;
  }

 private:
  std::string_view At(std::size_t i) const { return i < end_ ? std::string_view(w_[i]) : ""; }
  // A keyword test; a match counts as progress for the error position.
  bool Is(std::size_t i, std::string_view word) const {
    if (i < end_ && w_[i] == word) {
      furthest_ = std::max(furthest_, i + 1);
      return true;
    }
    return false;
  }

  std::string Text(std::size_t from, std::size_t to) const {
    std::string s;
    for (std::size_t i = from; i < to && i < end_; ++i) s += (s.empty() ? "" : " ") + w_[i];
    return s;
  }

  void Reach(std::size_t i) { furthest_ = std::max(furthest_, i); }

  // "yes, it is" / "no, it is not" / "no, this is not": the answer particle with an ellipsis.
  bool Ellipsis(std::size_t p, Clause& c) {
    if (p == end_) return false;
    if (!(Is(p, "it") || Is(p, "this") || Is(p, "that"))) return false;
    if (!Is(p + 1, "is")) return false;
    std::size_t q = p + 2;
    bool negated = false;
    if (Is(q, "not")) {
      negated = true;
      ++q;
    }
    if (q != end_) return false;
    c.subject.deixis = Is(p, "it") ? Deixis::kIt : Is(p, "this") ? Deixis::kThis : Deixis::kThat;
    c.subject.text = std::string(At(p));
    c.negated = negated;
    return true;
  }

  Result<Clause> Body(std::size_t p) {
    // "please" and "could/can/would you" only introduce requests and questions.
    std::size_t end = end_;
    if (Is(p, "please")) ++p;
    if (end > p && w_[end - 1] == "please") --end;
    end_ = end;
    if (auto c = Request(p)) return *c;
    if (auto c = Question(p)) return *c;
    if (auto c = Declarative(p)) return *c;
    return Failure(p);
  }

  Status Failure(std::size_t p) {
    for (std::size_t i = p; i < end_; ++i) {
      if (!lex_.IsKnownWord(w_[i]))
        return InvalidData(fmt::format(
            "not understood: unknown word \"{}\" at column {}; new words are learned only from "
            "the asserted part of a teaching sentence (e.g. \"This is a {}.\")",
            text::Printable(w_[i]), col_[i], text::Printable(w_[i])));
    }
    if (p >= end_) return InvalidData("not understood: nothing after the answer particle");
    const std::size_t at = std::min(furthest_, end_);
    if (at >= end_)
      return InvalidData(fmt::format("not understood: the sentence \"{}\" ends too early",
                                     text::Printable(Text(p, end_), 60)));
    return InvalidData(fmt::format(
        "not understood: no sentence form of the tutoring language matches \"{}\"; unexpected "
        "word \"{}\" at column {}",
        text::Printable(Text(p, end_), 60), text::Printable(w_[at]), col_[at]));
  }

  // ---- noun phrases (the referring part; no new words) --------------------------------------

  std::optional<Constraint> Adjective(std::size_t q, std::size_t& len) const {
    for (const auto& m : lex_.MatchesAt(w_, q)) {
      if (q + m.length > end_) continue;
      if (m.set == ConceptSet::kColour || m.set == ConceptSet::kShape) {
        len = m.length;
        return Constraint{m.set, m.value};
      }
    }
    return std::nullopt;
  }

  // Walks adjectives from q and adds a candidate after each head noun or type noun.
  void Nominal(std::size_t q, ReferringExpression base, std::size_t from,
               std::vector<NpCandidate>& out, bool bare_ok) {
    if (bare_ok) out.push_back({Finish(base, from, q), q});
    while (q < end_) {
      Reach(q);
      if (IsHead(w_[q])) out.push_back({Finish(base, from, q + 1), q + 1});
      for (const auto& m : lex_.MatchesAt(w_, q)) {
        if (m.set != ConceptSet::kType || q + m.length > end_) continue;
        ReferringExpression r = base;
        r.constraints.push_back({ConceptSet::kType, m.value});
        out.push_back({Finish(r, from, q + m.length), q + m.length});
      }
      std::size_t len = 0;
      auto adj = Adjective(q, len);
      if (!adj) {
        if (Is(q, "and") && !base.constraints.empty()) {
          std::size_t l2 = 0;
          if (Adjective(q + 1, l2)) {
            ++q;
            continue;
          }
        }
        break;
      }
      base.constraints.push_back(*adj);
      q += len;
      if (bare_ok) out.push_back({Finish(base, from, q), q});
    }
  }

  ReferringExpression Finish(ReferringExpression r, std::size_t from, std::size_t to) const {
    r.text = Text(from, to);
    return r;
  }

  std::vector<NpCandidate> Np(std::size_t p, bool indefinite_ok) {
    std::vector<NpCandidate> out;
    Reach(p);
    if (p >= end_) return out;
    const std::string_view t = w_[p];
    ReferringExpression base;
    if (t == "it") {
      base.deixis = Deixis::kIt;
      out.push_back({Finish(base, p, p + 1), p + 1});
    } else if (t == "this" || t == "that") {
      base.deixis = t == "this" ? Deixis::kThis : Deixis::kThat;
      out.push_back({Finish(base, p, p + 1), p + 1});
      Nominal(p + 1, base, p, out, false);
    } else if (t == "the") {
      base.deixis = Deixis::kDefinite;
      Nominal(p + 1, base, p, out, false);
    } else if (indefinite_ok && t == "something") {
      base.deixis = Deixis::kIndefinite;
      Nominal(p + 1, base, p, out, true);
    } else if (indefinite_ok && (t == "a" || t == "an")) {
      base.deixis = Deixis::kIndefinite;
      Nominal(p + 1, base, p, out, false);
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const NpCandidate& a, const NpCandidate& b) { return a.end > b.end; });
    return out;
  }

  // ---- predicates (the asserted part; new words allowed when `open`) -------------------------

  // One modifier word of a predicate: a known adjective, a type noun, or (open) a new adjective.
  bool Modifiers(std::size_t q, std::size_t end, bool open, std::vector<Constraint>& out,
                 std::vector<Constraint>& fresh) const {
    while (q < end) {
      if ((w_[q] == "and") && !out.empty() && q + 1 < end) {
        ++q;
        continue;
      }
      std::size_t len = 0;
      if (auto adj = Adjective(q, len); adj && q + len <= end) {
        out.push_back(*adj);
        q += len;
        continue;
      }
      bool typed = false;
      for (const auto& m : lex_.MatchesAt(w_, q)) {
        if (m.set == ConceptSet::kType && q + m.length <= end) {
          out.push_back({ConceptSet::kType, m.value});
          q += m.length;
          typed = true;
          break;
        }
      }
      if (typed) continue;
      if (open && !lex_.IsKnownWord(w_[q])) {
        out.push_back({ConceptSet::kOpen, w_[q]});
        fresh.push_back(out.back());
        ++q;
        continue;
      }
      return false;
    }
    return true;
  }

  bool ExactType(std::size_t k, std::size_t end, std::string& value) const {
    for (const auto& m : lex_.MatchesAt(w_, k))
      if (m.set == ConceptSet::kType && k + m.length == end) {
        value = m.value;
        return true;
      }
    return false;
  }

  bool Pred(std::size_t p, std::size_t end, bool open, std::vector<Constraint>& out,
            std::vector<Constraint>& fresh) {
    out.clear();
    fresh.clear();
    if (p >= end) return false;
    Reach(p);
    const bool article = Is(p, "a") || Is(p, "an");
    std::size_t q = article ? p + 1 : p;
    if (q >= end) return false;
    if (!article) {
      std::size_t stop = end;
      if (IsHead(w_[end - 1])) --stop;  // "This is red object." (sloppy but clear)
      return Modifiers(q, stop, open, out, fresh) && !out.empty();
    }
    if (IsHead(w_[end - 1])) return Modifiers(q, end - 1, open, out, fresh) && !out.empty();
    for (std::size_t k = q; k < end; ++k) {
      std::string value;
      if (!ExactType(k, end, value)) continue;
      if (!Modifiers(q, k, open, out, fresh)) return false;
      out.push_back({ConceptSet::kType, value});
      return true;
    }
    // No known type noun at the end: known adjectives, then (open) a new type noun.
    std::size_t len = 0;
    while (q < end) {
      auto adj = Adjective(q, len);
      if (!adj) break;
      out.push_back(*adj);
      q += len;
    }
    if (q == end) return !out.empty();
    if (!open) return false;
    for (std::size_t i = q; i < end; ++i)
      if (lex_.IsKnownWord(w_[i])) return false;
    const std::string noun = Text(q, end);
    out.push_back({ConceptSet::kType, noun});
    fresh.push_back(out.back());
    return true;
  }

  // A value of a given set spanning [p, end): known, or (open) new.
  bool Value(std::size_t p, std::size_t end, ConceptSet set, bool open,
             std::vector<Constraint>& out, std::vector<Constraint>& fresh) {
    out.clear();
    fresh.clear();
    if (p >= end) return false;
    if (set == ConceptSet::kType && (Is(p, "a") || Is(p, "an"))) ++p;
    if (p >= end) return false;
    for (const auto& m : lex_.MatchesAt(w_, p))
      if (m.set == set && p + m.length == end) {
        out.push_back({set, m.value});
        return true;
      }
    if (!open) return false;
    for (std::size_t i = p; i < end; ++i)
      if (lex_.IsKnownWord(w_[i])) return false;
    if (set != ConceptSet::kType && end - p != 1) return false;
    out.push_back({set, Text(p, end)});
    fresh.push_back(out.back());
    return true;
  }

  // ---- sentence forms -----------------------------------------------------------------------

  std::optional<Clause> Declarative(std::size_t p) {
    Clause c;
    c.mood = Mood::kDeclarative;
    c.kind = ClauseKind::kAscription;
    c.text = Text(p, end_);
    // "the colour of NP is V", "its colour is V"
    if (Is(p, "the") && SetWord(At(p + 1)) && Is(p + 2, "of")) {
      const ConceptSet set = *SetWord(At(p + 1));
      for (const auto& np : Np(p + 3, false)) {
        std::size_t q = np.end;
        if (!Is(q, "is")) continue;
        ++q;
        c.negated = Is(q, "not");
        if (c.negated) ++q;
        if (Value(q, end_, set, true, c.predicate, c.new_values)) {
          c.subject = np.ref;
          return c;
        }
      }
    }
    if (Is(p, "its") && SetWord(At(p + 1)) && Is(p + 2, "is")) {
      const ConceptSet set = *SetWord(At(p + 1));
      std::size_t q = p + 3;
      c.negated = Is(q, "not");
      if (c.negated) ++q;
      if (Value(q, end_, set, true, c.predicate, c.new_values)) {
        c.subject = {Deixis::kIt, {}, "it"};
        return c;
      }
    }
    for (const auto& np : Np(p, false)) {
      std::size_t q = np.end;
      if (!Is(q, "is")) continue;
      ++q;
      c.negated = Is(q, "not");
      if (c.negated) ++q;
      // "It is red in colour." / "It is elongated in shape."
      std::size_t end = end_;
      std::optional<ConceptSet> in_set;
      if (end >= q + 3 && w_[end - 2] == "in" && SetWord(w_[end - 1])) {
        in_set = SetWord(w_[end - 1]);
        end -= 2;
      }
      if (in_set) {
        if (Value(q, end, *in_set, true, c.predicate, c.new_values)) {
          c.subject = np.ref;
          return c;
        }
        continue;
      }
      if (Pred(q, end_, true, c.predicate, c.new_values)) {
        c.subject = np.ref;
        return c;
      }
    }
    return std::nullopt;
  }

  std::optional<Clause> Open(std::size_t np_at, std::optional<ConceptSet> set, bool know,
                             std::size_t from, bool trailing_is) {
    for (const auto& np : Np(np_at, false)) {
      std::size_t q = np.end;
      if (trailing_is) {
        if (!Is(q, "is")) continue;
        ++q;
      }
      if (q != end_) continue;
      Clause c;
      c.kind = ClauseKind::kOpenQuestion;
      c.mood = Mood::kInterrogative;
      c.subject = np.ref;
      c.asked = set;
      c.know_question = know;
      c.text = Text(from, end_);
      return c;
    }
    return std::nullopt;
  }

  std::optional<Clause> Question(std::size_t p) {
    if (Is(p, "what") || Is(p, "which")) {
      Reach(p + 1);
      if (auto set = SetWord(At(p + 1))) {
        if (Is(p + 2, "is"))
          if (auto c = Open(p + 3, set, false, p, false)) return c;  // what colour is NP
        if (auto c = Open(p + 2, set, false, p, true)) return c;     // what shape it is
        if (*set == ConceptSet::kType && Is(p + 2, "of") &&
            (Is(p + 3, "object") || Is(p + 3, "thing")) && Is(p + 4, "is"))
          if (auto c = Open(p + 5, set, false, p, false)) return c;  // what kind of object is NP
      }
      if ((Is(p + 1, "sort")) && Is(p + 2, "of") && (Is(p + 3, "object") || Is(p + 3, "thing")) &&
          Is(p + 4, "is"))
        if (auto c = Open(p + 5, ConceptSet::kType, false, p, false)) return c;
      if (Is(p + 1, "is")) {
        if (Is(p + 2, "the") && SetWord(At(p + 3)) && Is(p + 4, "of"))
          if (auto c = Open(p + 5, SetWord(At(p + 3)), false, p, false)) return c;
        if (auto c = Open(p + 2, ConceptSet::kType, false, p, false)) return c;  // what is NP
      }
    }
    if (Is(p, "do") && Is(p + 1, "you") && Is(p + 2, "know")) {
      const std::size_t q = p + 3;
      if (Is(q, "what")) {
        if (auto set = SetWord(At(q + 1))) {
          if (Is(q + 2, "is"))
            if (auto c = Open(q + 3, set, true, p, false)) return c;
          if (auto c = Open(q + 2, set, true, p, true)) return c;
        }
        if (auto c = Open(q + 1, std::nullopt, true, p, true)) return c;  // what this is
      }
      if (Is(q, "the") && SetWord(At(q + 1)) && Is(q + 2, "of"))
        if (auto c = Open(q + 3, SetWord(At(q + 1)), true, p, false)) return c;
    }
    if (Is(p, "is")) {
      Clause c;
      c.kind = ClauseKind::kPolarQuestion;
      c.mood = Mood::kInterrogative;
      c.text = Text(p, end_);
      if (Is(p + 1, "the") && SetWord(At(p + 2)) && Is(p + 3, "of")) {
        const ConceptSet set = *SetWord(At(p + 2));
        for (const auto& np : Np(p + 4, false))
          if (Value(np.end, end_, set, false, c.predicate, c.new_values)) {
            c.subject = np.ref;
            return c;
          }
      }
      for (const auto& np : Np(p + 1, false)) {
        std::size_t q = np.end;
        c.negated = Is(q, "not");
        if (c.negated) ++q;
        if (Pred(q, end_, false, c.predicate, c.new_values)) {
          c.subject = np.ref;
          return c;
        }
      }
    }
    return std::nullopt;
  }

  std::optional<Clause> Request(std::size_t p) {
    std::size_t q = p;
    if ((Is(q, "could") || Is(q, "can") || Is(q, "would") || Is(q, "will")) && Is(q + 1, "you")) {
      q += 2;
      if (Is(q, "please")) ++q;
    }
    Clause c;
    c.kind = ClauseKind::kRequest;
    c.mood = Mood::kImperative;
    c.text = Text(p, end_);
    auto with_np = [&](std::size_t at, std::string verb, bool indefinite) -> std::optional<Clause> {
      for (const auto& np : Np(at, indefinite)) {
        if (np.end != end_) continue;
        c.subject = np.ref;
        c.verb = std::move(verb);
        return c;
      }
      return std::nullopt;
    };
    if (Is(q, "show") && Is(q + 1, "me")) return with_np(q + 2, "show", true);
    if (Is(q, "point") && (Is(q + 1, "at") || Is(q + 1, "to"))) return with_np(q + 2, "point", false);
    if (Is(q, "look") && Is(q + 1, "at")) return with_np(q + 2, "look", false);
    if (Is(q, "look") && Is(q + 1, "around") && q + 2 == end_) {
      c.verb = "look around";
      return c;
    }
    return std::nullopt;
  }

  const Lexicon& lex_;
  std::vector<std::string> w_;
  std::vector<std::size_t> col_;
  std::size_t end_;
  mutable std::size_t furthest_ = 0;
};

}  // namespace

Status ParseOptions::Validate() const {
  if (max_chars < 1) return InvalidArgument("ParseOptions::max_chars = 0; must be >= 1");
  if (max_sentences < 1) return InvalidArgument("ParseOptions::max_sentences = 0; must be >= 1");
  return Status::Ok();
}

Result<std::vector<Token>> Tokenize(std::string_view s, const ParseOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (s.size() > options.max_chars)
    return ResourceExhausted(fmt::format("not understood: the utterance has {} characters; at most "
                                         "{} are accepted (ParseOptions::max_chars)",
                                         s.size(), options.max_chars));
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '"' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    if (c == '.' || c == '?' || c == '!' || c == ',' || c == ';' || c == ':') {
      out.push_back({std::string(1, (c == ';' || c == ':') ? ',' : static_cast<char>(c)), i + 1});
      ++i;
      continue;
    }
    if (!IsWordChar(c)) {
      return InvalidData(fmt::format("not understood: unexpected character '{}' at column {}",
                                     text::Printable(s.substr(i, 1)), i + 1));
    }
    const std::size_t start = i;
    while (i < s.size() && IsWordChar(static_cast<unsigned char>(s[i]))) ++i;
    std::string word = text::ToLower(s.substr(start, i - start));
    // Quotes around a word ('red') are not part of it.
    while (!word.empty() && word.front() == '\'') word.erase(word.begin());
    while (!word.empty() && word.back() == '\'') word.pop_back();
    if (word.empty()) continue;
    bool expanded = false;
    for (const auto& [from, to] : kContractions) {
      if (word == from) {
        for (auto part : text::Split(to, ' ')) out.push_back({std::string(part), start + 1});
        expanded = true;
        break;
      }
    }
    if (!expanded) out.push_back({std::move(word), start + 1});
  }
  return out;
}

Result<LogicalForm> Parse(std::string_view utterance, const Lexicon& lexicon,
                          const ParseOptions& options) {
  CURIO_ASSIGN_OR_RETURN(std::vector<Token> tokens, Tokenize(utterance, options));
  LogicalForm lf;
  std::vector<std::string> words;
  std::vector<std::size_t> columns;
  std::size_t sentences = 0;
  auto flush = [&]() -> Status {
    if (words.empty()) return Status::Ok();
    if (++sentences > options.max_sentences)
      return ResourceExhausted(fmt::format(
          "not understood: more than {} sentences (ParseOptions::max_sentences)",
          options.max_sentences));
    SentenceParser parser(lexicon, std::move(words), std::move(columns));
    words.clear();
    columns.clear();
    CURIO_ASSIGN_OR_RETURN(std::vector<Clause> clauses, parser.Run());
    for (auto& c : clauses) lf.clauses.push_back(std::move(c));
    return Status::Ok();
  };
  for (const auto& t : tokens) {
    if (t.text == "." || t.text == "?" || t.text == "!") {
      CURIO_RETURN_IF_ERROR(flush());
    } else if (t.text == ",") {
      // A comma only ends a sentence after an answer particle ("No, it is green.").
      continue;
    } else {
      words.push_back(t.text);
      columns.push_back(t.column);
    }
  }
  CURIO_RETURN_IF_ERROR(flush());
  if (lf.clauses.empty()) return InvalidData("not understood: empty utterance");
  return lf;
}

}  // namespace curio::dialogue
