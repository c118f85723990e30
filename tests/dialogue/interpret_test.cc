// SPDX-License-Identifier: MIT
// Golden tests: every tutor line of the George paper (§4.1 example dialogue, Table 2, §3.2.2 and
// the issue's examples) gives the intended intention in its dialogue context.
#include <gtest/gtest.h>

#include "curio/dialogue/dialogue.h"
#include "test_util.h"

namespace curio::dialogue {
namespace {

using testing::Brief;
using testing::NewState;

ObjectView Obj(std::string id, std::vector<ValueBelief> props) {
  return ObjectView{std::move(id), std::move(props)};
}

// The robot says something (which sets the pending question and the previous referent).
void RobotSays(DialogueState& s, RobotIntention in, const std::string& expected) {
  auto r = Realise(in, s);
  ASSERT_TRUE(r.has_value()) << r.error();
  EXPECT_EQ(r->text, expected);
}

std::string Tutor(DialogueState& s, const std::string& line) {
  auto r = Interpret(line, s);
  if (!r.has_value()) return "error: " + r.error().message();
  return Brief(*r);
}

TEST(dialogueInterpretGolden, Section41ExampleDialogue) {
  DialogueState s = NewState();
  const ObjectView alone = Obj("o1", {});
  // H: Do you know what this is?  (R: No.)
  EXPECT_EQ(Tutor(s, "Do you know what this is?"),
            "askOpen f=- h= a=[] p=- about=this[] act= ans=-");
  // H: This is a red object.  (R: Let me see. OK.)
  EXPECT_EQ(Tutor(s, "This is a red object."),
            "teach f=colour h= a=[colour=red] p=1 about=this[] act= ans=-");
  // H: What colour is the coke can?  (R: It is red.)
  EXPECT_EQ(Tutor(s, "What colour is the coke can?"),
            "askOpen f=colour h= a=[] p=- about=definite[type=coke can] act= ans=-");
  // R: What colour is this object?  H: It is yellow.
  RobotSays(s, {.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kColour, .target = alone},
            "What colour is this object?");
  EXPECT_EQ(Tutor(s, "It is yellow."),
            "answerOpen f=colour h= a=[colour=yellow] p=1 about=this[] act= ans=open");
  EXPECT_FALSE(s.pending_question().has_value());
  // R: Is this red?  H: No. This is yellow.
  RobotSays(s,
            {.act = RobotAct::kAskThisPolar, .feature = ConceptSet::kColour, .value = "red",
             .target = alone},
            "Is this red?");
  EXPECT_EQ(Tutor(s, "No. This is yellow."),
            "correct f=colour h=red a=[colour=yellow] p=0 about=this[] act= ans=polar");
  // R: Please, show me something blue.  H: This is a blue object.
  RobotSays(s, {.act = RobotAct::kAskForObject, .feature = ConceptSet::kColour, .value = "blue"},
            "Please, show me something blue.");
  EXPECT_EQ(Tutor(s, "This is a blue object."),
            "teach f=colour h= a=[colour=blue] p=1 about=this[] act= ans=-");
  // R: Is the Pepsi can blue?  H: Yes, it is.
  const ObjectView pepsi = Obj("o2", {{ConceptSet::kType, "pepsi can", 0.8}});
  const ObjectView mug = Obj("o3", {{ConceptSet::kType, "mug", 0.7}});
  RobotSays(s,
            {.act = RobotAct::kAskThisPolar, .feature = ConceptSet::kColour, .value = "blue",
             .target = pepsi, .distractors = {mug}},
            "Is the Pepsi can blue?");
  auto yes = Interpret("Yes, it is.", s);
  ASSERT_TRUE(yes.has_value()) << yes.error();
  EXPECT_EQ(Brief(*yes),
            "answerPolar f=colour h=blue a=[] p=1 about=definite[type=pepsi can] act= ans=polar");
  EXPECT_EQ(yes->about_id, "o2");
  // R points at one object. R: What colour is this object?  H: It is yellow.
  const ObjectView a = Obj("o4", {{ConceptSet::kColour, "yellow", 0.3}});
  const ObjectView b = Obj("o5", {{ConceptSet::kColour, "yellow", 0.3}});
  RobotSays(s,
            {.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kColour, .target = a,
             .distractors = {b}},
            "What colour is this object?");
  auto it = Interpret("It is yellow.", s);
  ASSERT_TRUE(it.has_value()) << it.error();
  EXPECT_EQ(Brief(*it), "answerOpen f=colour h= a=[colour=yellow] p=1 about=this[] act= ans=open");
  EXPECT_EQ(it->about_id, "o4");
  // H: Do you know what this is?  H: What is the green object?  H: What shape it is?
  EXPECT_EQ(Tutor(s, "Do you know what this is?"),
            "askOpen f=- h= a=[] p=- about=this[] act= ans=-");
  EXPECT_EQ(Tutor(s, "What is the green object?"),
            "askOpen f=type h= a=[] p=- about=definite[colour=green] act= ans=-");
  auto shape = Interpret("What shape it is?", s);
  ASSERT_TRUE(shape.has_value()) << shape.error();
  EXPECT_EQ(Brief(*shape), "askOpen f=shape h= a=[] p=- about=definite[colour=green] act= ans=-");
  EXPECT_TRUE(shape->anaphoric);
}

TEST(dialogueInterpretGolden, Table2TutorActions) {
  DialogueState s = NewState();
  // tellThis(v)
  EXPECT_EQ(Tutor(s, "This is a red object."),
            "teach f=colour h= a=[colour=red] p=1 about=this[] act= ans=-");
  // askValue(c, v)
  EXPECT_EQ(Tutor(s, "What shape is the yellow object?"),
            "askOpen f=shape h= a=[] p=- about=definite[colour=yellow] act= ans=-");
  // answerPolar (to a pending polar question)
  RobotSays(s,
            {.act = RobotAct::kAskThisPolar, .feature = ConceptSet::kType, .value = "mug",
             .target = Obj("o1", {})},
            "Is this a mug?");
  EXPECT_EQ(Tutor(s, "Yes."), "answerPolar f=type h=mug a=[] p=1 about=this[] act= ans=polar");
  // answerOpen(v)
  RobotSays(s,
            {.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kColour,
             .target = Obj("o1", {})},
            "What colour is this object?");
  EXPECT_EQ(Tutor(s, "It is yellow."),
            "answerOpen f=colour h= a=[colour=yellow] p=1 about=this[] act= ans=open");
}

TEST(dialogueInterpretGolden, Section322AndIssueExamples) {
  DialogueState s = NewState();
  EXPECT_EQ(Tutor(s, "The red object is a coke can."),
            "teach f=type h= a=[type=coke can] p=1 about=definite[colour=red] act= ans=-");
  EXPECT_EQ(Tutor(s, "What colour is the coke can?"),
            "askOpen f=colour h= a=[] p=- about=definite[type=coke can] act= ans=-");
  EXPECT_EQ(Tutor(s, "Is the coke can blue?"),
            "askPolar f=colour h=blue a=[] p=- about=definite[type=coke can] act= ans=-");
  EXPECT_EQ(Tutor(s, "The blue object is a bottle. It is elongated."),
            "teach f=type h= a=[type=bottle,shape=elongated] p=1 about=definite[colour=blue] "
            "act= ans=-");
  EXPECT_EQ(Tutor(s, "What colour is the tea box?"),
            "askOpen f=colour h= a=[] p=- about=definite[type=tea box] act= ans=-");
  EXPECT_EQ(Tutor(s, "What shape is it?"),
            "askOpen f=shape h= a=[] p=- about=definite[type=tea box] act= ans=-");
  EXPECT_EQ(Tutor(s, "What shape is the yellow elongated object?"),
            "askOpen f=shape h= a=[] p=- about=definite[colour=yellow,shape=elongated] act= ans=-");
  EXPECT_EQ(Tutor(s, "Is that one red?"),
            "askPolar f=colour h=red a=[] p=- about=that[] act= ans=-");
  EXPECT_EQ(Tutor(s, "Show me something green."),
            "request f=colour h= a=[] p=- about=indefinite[colour=green] act=show ans=-");
  EXPECT_EQ(Tutor(s, "Please point at the coke can."),
            "request f=type h= a=[] p=- about=definite[type=coke can] act=point ans=-");
  EXPECT_EQ(Tutor(s, "Look around."), "request f=- h= a=[] p=- about=none[] act=look around ans=-");
}

TEST(dialogueInterpretAssertions, ReferentPropertiesAndAskedValueAreLeftToCheck) {
  DialogueState s = NewState();
  auto r = Interpret("What shape is the yellow object?", s);
  ASSERT_TRUE(r.has_value()) << r.error();
  // The referring part is a fact for the binder to check; the asked value stays open.
  EXPECT_EQ(r->rule, "ask_open");
  ASSERT_EQ(r->assertions.size(), 2u) << ::testing::PrintToString(r->assertions);
  EXPECT_NE(std::find(r->assertions.begin(), r->assertions.end(), "has(r, colour, yellow)"),
            r->assertions.end())
      << ::testing::PrintToString(r->assertions);
}

TEST(dialogueInterpretAssertions, AnswerWithoutPendingQuestionLeavesTheQuestionOpen) {
  DialogueState s = NewState();
  auto r = Interpret("Yes.", s);
  ASSERT_TRUE(r.has_value()) << r.error();
  EXPECT_EQ(r->kind, IntentionKind::kAnswerPolar);
  EXPECT_EQ(r->rule, "answer_polar_open");
  EXPECT_FALSE(r->answers.has_value());
  ASSERT_EQ(r->assertions.size(), 1u);
  EXPECT_EQ(r->assertions[0].rfind("pending(", 0), 0u) << r->assertions[0];
}

TEST(dialogueInterpretContext, AnswerToAPolarQuestionWithAnotherValueIsACorrection) {
  DialogueState s = NewState();
  RobotIntention ask{.act = RobotAct::kAskThisPolar, .feature = ConceptSet::kColour,
                     .value = "red", .target = ObjectView{"o1", {}}};
  ASSERT_TRUE(Realise(ask, s).has_value());
  EXPECT_EQ(Tutor(s, "It is green."),
            "correct f=colour h=red a=[colour=green] p=0 about=this[] act= ans=polar");
  ASSERT_TRUE(Realise(ask, s).has_value());
  EXPECT_EQ(Tutor(s, "No, it is not."), "answerPolar f=colour h=red a=[] p=0 about=this[] act= ans=polar");
}

TEST(dialogueInterpretOpenVocabulary, NewNounBecomesATypeValueAndJoinsTheLexicon) {
  DialogueState s = NewState();
  EXPECT_FALSE(s.lexicon().Contains(ConceptSet::kType, "stapler"));
  auto r = Interpret("This is a stapler.", s);
  ASSERT_TRUE(r.has_value()) << r.error();
  EXPECT_EQ(Brief(*r), "teach f=type h= a=[type=stapler] p=1 about=this[] act= ans=-");
  ASSERT_EQ(r->new_values.size(), 1u);
  EXPECT_TRUE(s.lexicon().Contains(ConceptSet::kType, "stapler"));
  // Now the word is known and may be used to refer.
  EXPECT_EQ(Tutor(s, "What colour is the stapler?"),
            "askOpen f=colour h= a=[] p=- about=definite[type=stapler] act= ans=-");
}

TEST(dialogueInterpretOpenVocabulary, NewAdjectiveTakesTheSetOfThePendingQuestion) {
  DialogueState s = NewState();
  EXPECT_EQ(Tutor(s, "This is a mauve object."),
            "teach f=colour h= a=[colour=mauve] p=1 about=this[] act= ans=-");
  RobotIntention ask{.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kShape,
                     .target = ObjectView{"o1", {}}};
  ASSERT_TRUE(Realise(ask, s).has_value());
  EXPECT_EQ(Tutor(s, "It is conical."),
            "answerOpen f=shape h= a=[shape=conical] p=1 about=this[] act= ans=open");
  EXPECT_TRUE(s.lexicon().Contains(ConceptSet::kShape, "conical"));
  EXPECT_EQ(Tutor(s, "Its colour is teal."),
            "teach f=colour h= a=[colour=teal] p=1 about=this[] act= ans=-");
}

TEST(dialogueInterpretErrors, OutOfLanguageUtterancesAreNotUnderstoodAndLeaveTheStateAlone) {
  DialogueState s = NewState();
  const std::size_t before = s.lexicon().size();
  for (const char* line : {"", "banana the is what", "What colour is the zorg?", "Is this a zorg?",
                           "#!?", "the the the", "Yes yes"}) {
    auto r = Interpret(line, s);
    ASSERT_FALSE(r.has_value()) << line << " -> " << Brief(*r);
    EXPECT_EQ(r.error().message().rfind("not understood: ", 0), 0u) << r.error();
  }
  EXPECT_EQ(s.lexicon().size(), before);
  EXPECT_FALSE(s.previous_referent().has_value());
}

TEST(dialogueInterpretAll, TwoActsAboutDifferentReferentsGiveTwoIntentions) {
  DialogueState s = NewState();
  auto r = InterpretAll("This is red. The mug is blue.", s);
  ASSERT_TRUE(r.has_value()) << r.error();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(Brief((*r)[1]), "teach f=colour h= a=[colour=blue] p=1 about=definite[type=mug] act= ans=-");
  auto one = Interpret("This is red. The mug is blue.", s);
  ASSERT_FALSE(one.has_value());
  EXPECT_NE(one.error().message().find("say them one at a time"), std::string::npos);
}

TEST(dialogueRules, BrokenRuleFilesAreRefusedWithTheirLocation) {
  const std::string dir = std::string(CURIO_TEST_DATA_DIR) + "/dialogue/";
  auto missing = LoadIntentionRules(dir + "missing_rule.kb");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(missing.error().message(),
            dir + "missing_rule.kb: intention rule \"teach\" is missing (docs/dialogue.md lists "
                  "the rules Interpret reads back)");
  auto malformed = LoadIntentionRules(dir + "malformed.kb");
  ASSERT_FALSE(malformed.has_value());
  EXPECT_EQ(malformed.error().code(), StatusCode::kInvalidData);
  // The unclosed "asks(" of line 3 runs to the end of the file (line 4, column 1).
  EXPECT_EQ(malformed.error().location().line, 4) << malformed.error();
  EXPECT_NE(malformed.error().message().find("\"asks\", got end of input"), std::string::npos)
      << malformed.error();
  auto absent = LoadIntentionRules(dir + "no_such.kb");
  ASSERT_FALSE(absent.has_value());
  EXPECT_EQ(absent.error().code(), StatusCode::kNotFound) << absent.error();
  DialogueOptions bad;
  bad.realiser.believe_type = 0.9;
  EXPECT_EQ(DialogueState::Create(bad).error().message(),
            "RealiserOptions::believe_type = 0.9; must be in (0, certain_type]");
}

}  // namespace
}  // namespace curio::dialogue
