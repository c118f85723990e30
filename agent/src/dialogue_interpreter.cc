// SPDX-License-Identifier: MIT
// The Interpreter backed by curio::dialogue (parse -> abductive intention recognition, paper
// §2.5): the robot's pending question is set in the dialogue state so that "Yes." / "It is red."
// are understood as answers to it.
#include "curio/agent/dialogue_interpreter.h"

#include "curio/dialogue/dialogue.h"

namespace curio::agent {

struct DialogueInterpreter::Impl {
  dialogue::DialogueState state;
};

Result<std::unique_ptr<DialogueInterpreter>> DialogueInterpreter::Create() {
  CURIO_ASSIGN_OR_RETURN(dialogue::DialogueState state, dialogue::DialogueState::Create());
  auto out = std::unique_ptr<DialogueInterpreter>(new DialogueInterpreter());
  out->impl_ = std::make_unique<Impl>(Impl{std::move(state)});
  return out;
}

DialogueInterpreter::DialogueInterpreter() = default;
DialogueInterpreter::~DialogueInterpreter() = default;

namespace {
std::string SetName(dialogue::ConceptSet s) { return std::string(dialogue::ConceptSetName(s)); }
}  // namespace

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
    if (a.kind == TutorAct::Kind::kTeach || a.kind == TutorAct::Kind::kAnswerOpen ||
        a.kind == TutorAct::Kind::kCorrect) {
      // One act per told value ("This is a red elongated object." teaches colour and shape).
      for (const auto& c : in.asserted) {
        TutorAct t = a;
        t.concept_name = SetName(c.set);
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
