// SPDX-License-Identifier: MIT
// The Interpreter backed by curio::dialogue (parse -> abductive intention recognition, paper
// §2.5): the robot's pending question is set in the dialogue state so that "Yes." / "It is red."
// are understood as answers to it.
#include "curio/agent/dialogue_interpreter.h"

#include <algorithm>
#include <cctype>

#include "curio/core/text.h"
#include "curio/dialogue/dialogue.h"

namespace curio::agent {

struct DialogueInterpreter::Impl {
  dialogue::DialogueState state;
};

namespace {
std::vector<std::string> Words(const std::string& s) {
  std::vector<std::string> out;
  // Named: in a range-for the temporary of ToLower would die before the loop reads the views
  // into it (C++20 [stmt.ranged]; ASan: stack-use-after-scope).
  const std::string lower = text::ToLower(s);
  for (std::string_view w : text::Split(lower, ' '))
    if (!w.empty()) out.emplace_back(w);
  return out;
}

std::string SetName(dialogue::ConceptSet s) { return std::string(dialogue::ConceptSetName(s)); }

// A told value that is a word of two sets ("orange": a colour and a fruit) is read as the set the
// robot's pending question asked about; without one, as an object name when it stands as the noun
// of its phrase ("This is an orange."), as an adjective when a noun follows ("an orange object").
dialogue::ConceptSet ReadAmbiguous(const dialogue::Constraint& c,
                                   const dialogue::Lexicon& lex,
                                   const std::string& text,
                                   const std::optional<dialogue::ConceptSet>& asked) {
  using CS = dialogue::ConceptSet;
  std::vector<CS> sets;
  for (CS s : {CS::kColour, CS::kShape, CS::kType})
    if (lex.Contains(s, c.value)) sets.push_back(s);
  if (sets.size() < 2) return c.set;
  if (asked && std::find(sets.begin(), sets.end(), *asked) != sets.end()) return *asked;
  if (std::find(sets.begin(), sets.end(), CS::kType) == sets.end()) return c.set;
  const std::vector<std::string> words = Words(text);
  const std::vector<std::string> value = Words(c.value);
  for (std::size_t i = 0; i + value.size() <= words.size(); ++i) {
    bool match = true;
    for (std::size_t k = 0; k < value.size() && match; ++k) {
      std::string w = words[i + k];
      while (!w.empty() && std::ispunct(static_cast<unsigned char>(w.back()))) w.pop_back();
      match = w == value[k];
    }
    if (!match) continue;
    const std::string& last = words[i + value.size() - 1];
    const bool phrase_ends = i + value.size() == words.size() ||
                             std::ispunct(static_cast<unsigned char>(last.back()));
    const bool after_article = i > 0 && (words[i - 1] == "a" || words[i - 1] == "an");
    if (phrase_ends && after_article) return CS::kType;
  }
  return c.set;
}
}  // namespace

Result<std::unique_ptr<DialogueInterpreter>> DialogueInterpreter::Create() { return Create({}); }

Result<std::unique_ptr<DialogueInterpreter>> DialogueInterpreter::Create(
    const std::vector<std::pair<std::string, std::string>>& vocabulary) {
  CURIO_ASSIGN_OR_RETURN(dialogue::DialogueState state, dialogue::DialogueState::Create());
  for (const auto& [c, v] : vocabulary) {
    auto set = dialogue::ParseConceptSet(c);
    if (!set.ok() || *set == dialogue::ConceptSet::kOpen)
      return InvalidArgument("DialogueInterpreter vocabulary: unknown concept \"" + c + "\"");
    std::vector<std::string> words = Words(v);
    if (words.empty())
      return InvalidArgument("DialogueInterpreter vocabulary: empty value for " + c);
    for (const auto& w : words)
      if (dialogue::Lexicon::IsFunctionWord(w))
        return InvalidArgument("DialogueInterpreter vocabulary: \"" + v + "\" (" + c +
                               ") contains the function word \"" + w + "\"");
    std::string joined;
    for (const auto& w : words) joined += (joined.empty() ? "" : " ") + w;
    state.lexicon().Add(*set, joined);
  }
  auto out = std::unique_ptr<DialogueInterpreter>(new DialogueInterpreter());
  out->impl_ = std::make_unique<Impl>(Impl{std::move(state)});
  return out;
}

DialogueInterpreter::DialogueInterpreter() = default;
DialogueInterpreter::~DialogueInterpreter() = default;


Result<std::vector<TutorAct>> DialogueInterpreter::Interpret(
    const std::string& text, const std::optional<RobotAction>& pending) {
  dialogue::DialogueState& st = impl_->state;
  if (pending) {
    dialogue::PendingQuestion q;
    switch (pending->kind) {
      case ActionKind::kAskThisPolar: q.kind = dialogue::QuestionKind::kPolar; break;
      case ActionKind::kAskIfValue: q.kind = dialogue::QuestionKind::kIfValue; break;
      case ActionKind::kAskIfPoint: q.kind = dialogue::QuestionKind::kIfPoint; break;
      default: q.kind = dialogue::QuestionKind::kOpen; break;
    }
    if (!pending->concept_name.empty()) {
      auto set = dialogue::ParseConceptSet(pending->concept_name);
      if (set.ok()) q.feature = *set;
    }
    q.hypothesis = pending->value;
    q.about.deixis = dialogue::Deixis::kThis;
    q.about_id = pending->object;
    st.SetPendingQuestion(q);
  } else {
    st.ClearPendingQuestion();
  }
  std::optional<dialogue::ConceptSet> asked;
  if (pending && !pending->concept_name.empty()) {
    auto set = dialogue::ParseConceptSet(pending->concept_name);
    if (set.ok()) asked = *set;
  }
  CURIO_ASSIGN_OR_RETURN(std::vector<dialogue::Intention> intentions,
                         dialogue::InterpretAll(text, st));
  std::vector<TutorAct> out;
  for (const dialogue::Intention& in : intentions) {
    TutorAct a;
    using IK = dialogue::IntentionKind;
    switch (in.kind) {
      case IK::kTeach: a.kind = TutorAct::Kind::kTeach; break;
      case IK::kAskOpen: a.kind = TutorAct::Kind::kAskOpen; break;
      case IK::kAskPolar: a.kind = TutorAct::Kind::kAskPolar; break;
      case IK::kAnswerPolar: a.kind = TutorAct::Kind::kAnswerPolar; break;
      case IK::kAnswerOpen: a.kind = TutorAct::Kind::kAnswerOpen; break;
      case IK::kCorrect: a.kind = TutorAct::Kind::kCorrect; break;
      case IK::kRequest: a.kind = TutorAct::Kind::kOther; break;
    }
    if (in.feature) a.concept_name = SetName(*in.feature);
    a.polarity = in.asserted_polarity.value_or(true);
    a.deictic =
        in.about.deixis == dialogue::Deixis::kThis || in.about.deixis == dialogue::Deixis::kThat ||
        in.about.deixis == dialogue::Deixis::kIt || in.about.deixis == dialogue::Deixis::kNone;
    for (const auto& c : in.about.constraints) a.referring.push_back({SetName(c.set), c.value});
    if (a.kind == TutorAct::Kind::kAskPolar) a.value = in.hypothesis;
    // "No. It is compact." with no robot question pending corrects what the robot just said.
    if (a.kind == TutorAct::Kind::kAnswerPolar && !pending && !in.asserted.empty() &&
        !a.polarity)
      a.kind = TutorAct::Kind::kCorrect;
    if (a.kind == TutorAct::Kind::kTeach || a.kind == TutorAct::Kind::kAnswerOpen ||
        a.kind == TutorAct::Kind::kCorrect) {
      // One act per told value ("This is a red elongated object." teaches colour and shape).
      for (const auto& c : in.asserted) {
        TutorAct t = a;
        const dialogue::ConceptSet set = ReadAmbiguous(c, st.lexicon(), text, asked);
        t.concept_name = SetName(set);
        // An ambiguous word read as the asked concept makes a teaching an answer to the question.
        if (set != c.set && asked && set == *asked && t.kind == TutorAct::Kind::kTeach)
          t.kind = TutorAct::Kind::kAnswerOpen;
        t.value = c.value;
        out.push_back(std::move(t));
      }
      if (in.asserted.empty() && a.kind == TutorAct::Kind::kCorrect) {
        a.kind = TutorAct::Kind::kAnswerPolar;
        a.polarity = false;
        out.push_back(a);
      }
      continue;
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace curio::agent
