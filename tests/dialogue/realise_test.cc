// SPDX-License-Identifier: MIT
// Realisation: every robot line of §4.1 and the Table 3 examples from their intentions; the
// certainty levels at the SYSTEM.md thresholds; verbal reference by a unique property, else
// pointing; robot questions parse back to the intention they came from.
#include <gtest/gtest.h>

#include "curio/dialogue/dialogue.h"
#include "test_util.h"

namespace curio::dialogue {
namespace {

using testing::NewState;

std::string Say(const RobotIntention& in, DialogueState& s) {
  auto r = Realise(in, s);
  if (!r.has_value()) return "error: " + r.error().message();
  return (r->point ? "[points] " : "") + r->text;
}

std::string Say(const RobotIntention& in) {
  DialogueState s = NewState();
  return Say(in, s);
}

const ObjectView kAlone{"o1", {}};

TEST(dialogueRealiseGolden, EveryRobotLineOfSection41) {
  // R: No.  (to "Do you know what this is?" when nothing is known)
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue,
                 .values = {{ConceptSet::kType, "mug", 0.1}},
                 .know_question = true}),
            "No.");
  // R: Let me see. OK.
  EXPECT_EQ(Say({.act = RobotAct::kAcknowledge, .acknowledgement = Acknowledgement::kLetMeSee}),
            "Let me see.");
  EXPECT_EQ(Say({.act = RobotAct::kAcknowledge, .acknowledgement = Acknowledgement::kOk}), "OK.");
  // R: It is red.
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue, .values = {{ConceptSet::kColour, "red", 0.9}}}),
            "It is red.");
  // R: What colour is this object?
  EXPECT_EQ(Say({.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kColour, .target = kAlone}),
            "What colour is this object?");
  // R: Is this red?
  EXPECT_EQ(Say({.act = RobotAct::kAskThisPolar,
                 .feature = ConceptSet::kColour,
                 .value = "red",
                 .target = kAlone}),
            "Is this red?");
  // R: Please, show me something blue.
  EXPECT_EQ(Say({.act = RobotAct::kAskForObject, .feature = ConceptSet::kColour, .value = "blue"}),
            "Please, show me something blue.");
  // R: Thank you.
  EXPECT_EQ(Say({.act = RobotAct::kAcknowledge, .acknowledgement = Acknowledgement::kThankYou}),
            "Thank you.");
  // R: Is the Pepsi can blue?  (two objects, the type tells them apart)
  EXPECT_EQ(Say({.act = RobotAct::kAskThisPolar,
                 .feature = ConceptSet::kColour,
                 .value = "blue",
                 .target = ObjectView{"o2", {{ConceptSet::kType, "pepsi can", 0.8}}},
                 .distractors = {ObjectView{"o3", {{ConceptSet::kType, "tea box", 0.7}}}}}),
            "Is the Pepsi can blue?");
  // R points at one object. R: What colour is this object?  (nothing tells them apart)
  EXPECT_EQ(Say({.act = RobotAct::kAskThisOpen,
                 .feature = ConceptSet::kColour,
                 .target = ObjectView{"o4", {{ConceptSet::kShape, "compact", 0.9}}},
                 .distractors = {ObjectView{"o5", {{ConceptSet::kShape, "compact", 0.8}}}}}),
            "[points] What colour is this object?");
  // R: It is a blue object.  (to "Do you know what this is?")
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue,
                 .values = {{ConceptSet::kColour, "blue", 0.8}, {ConceptSet::kType, "mug", 0.2}},
                 .know_question = true}),
            "It is a blue object.");
  // R: It is an ice tea bottle.
  EXPECT_EQ(
      Say({.act = RobotAct::kAnswerValue, .values = {{ConceptSet::kType, "ice tea bottle", 0.7}}}),
      "It is an ice tea bottle.");
  // R: It is elongated.
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue, .values = {{ConceptSet::kShape, "elongated", 0.8}}}),
            "It is elongated.");
}

TEST(dialogueRealiseGolden, Table3Examples) {
  EXPECT_EQ(Say({.act = RobotAct::kAskThisPolar,
                 .feature = ConceptSet::kType,
                 .value = "mug",
                 .target = kAlone}),
            "Is this a mug?");
  EXPECT_EQ(Say({.act = RobotAct::kAskForObject, .feature = ConceptSet::kColour, .value = "green"}),
            "Please, show me something green.");
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue, .values = {{ConceptSet::kType, "mug", 0.9}}}),
            "It is a mug.");
  EXPECT_EQ(Say({.act = RobotAct::kAskIfValue,
                 .target = ObjectView{"o1", {{ConceptSet::kType, "coffee box", 0.9},
                                             {ConceptSet::kColour, "yellow", 0.9}}},
                 .distractors = {ObjectView{"o2", {{ConceptSet::kType, "tea box", 0.8},
                                                   {ConceptSet::kColour, "yellow", 0.9}}}}}),
            "Do you mean the coffee box?");
  EXPECT_EQ(Say({.act = RobotAct::kAskIfPoint, .target = kAlone}), "[points] Do you mean this one?");
}

TEST(dialogueRealiseCertainty, LevelsFollowTheGeorgeThresholds) {
  auto answer = [](ConceptSet set, const char* v, double p) {
    return Say({.act = RobotAct::kAnswerValue, .values = {{set, v, p}}});
  };
  EXPECT_EQ(answer(ConceptSet::kColour, "red", 0.75), "It is red.");
  EXPECT_EQ(answer(ConceptSet::kColour, "red", 0.7499), "I think it is red.");
  EXPECT_EQ(answer(ConceptSet::kColour, "red", 0.4), "I think it is red.");
  EXPECT_EQ(answer(ConceptSet::kColour, "red", 0.3999), "I don't know.");
  EXPECT_EQ(answer(ConceptSet::kType, "mug", 0.66), "It is a mug.");
  EXPECT_EQ(answer(ConceptSet::kType, "mug", 0.5), "I think it is a mug.");
  EXPECT_EQ(answer(ConceptSet::kType, "mug", 0.33), "I think it is a mug.");
  EXPECT_EQ(answer(ConceptSet::kType, "mug", 0.32), "I don't know.");
  EXPECT_EQ(Say({.act = RobotAct::kAnswerValue, .values = {}}), "I don't know.");
  EXPECT_EQ(Say({.act = RobotAct::kAnswerPolar, .polarity = true, .probability = 0.9}),
            "Yes, it is.");
  EXPECT_EQ(Say({.act = RobotAct::kAnswerPolar, .polarity = false, .probability = 0.5}),
            "I don't think so.");
  EXPECT_EQ(Say({.act = RobotAct::kAnswerPolar, .polarity = false, .probability = 0.1}),
            "I don't know.");
}

TEST(dialogueRealiseReference, NeverDescribesByThePropertyAskedAbout) {
  // Colour is the only distinguishing property, but it is what is asked: point instead (the
  // George failure of §4.2.4 was disambiguating with the very property asked about).
  RobotIntention in{.act = RobotAct::kAskThisOpen,
                    .feature = ConceptSet::kColour,
                    .target = ObjectView{"o1", {{ConceptSet::kColour, "red", 0.9}}},
                    .distractors = {ObjectView{"o2", {{ConceptSet::kColour, "blue", 0.9}}}}};
  EXPECT_EQ(Say(in), "[points] What colour is this object?");
  in.feature = ConceptSet::kShape;
  EXPECT_EQ(Say(in), "What shape is the red object?");
}

TEST(dialogueRealiseReference, ADistractorWithoutABelievedValueBlocksTheDescription) {
  RobotIntention in{.act = RobotAct::kAskThisPolar,
                    .feature = ConceptSet::kShape,
                    .value = "elongated",
                    .target = ObjectView{"o1", {{ConceptSet::kColour, "red", 0.9}}},
                    .distractors = {ObjectView{"o2", {{ConceptSet::kColour, "blue", 0.3}}}}};
  EXPECT_EQ(Say(in), "[points] Is this elongated?");
  in.distractors[0].properties[0].probability = 0.6;
  EXPECT_EQ(Say(in), "Is the red object elongated?");
}

TEST(dialogueRealiseRoundTrip, RobotQuestionsParseBackToTheirContent) {
  DialogueState s = NewState();
  for (ConceptSet set : {ConceptSet::kColour, ConceptSet::kShape, ConceptSet::kType}) {
    auto r = Realise({.act = RobotAct::kAskThisOpen, .feature = set, .target = kAlone}, s);
    ASSERT_TRUE(r.has_value()) << r.error();
    auto lf = Parse(r->text, s.lexicon());
    ASSERT_TRUE(lf.has_value()) << r->text << ": " << lf.error();
    ASSERT_EQ(lf->clauses.size(), 1u);
    EXPECT_EQ(lf->clauses[0].kind, ClauseKind::kOpenQuestion);
    EXPECT_EQ(lf->clauses[0].asked, set) << r->text;
  }
  for (const auto& [set, value] : std::vector<std::pair<ConceptSet, std::string>>{
           {ConceptSet::kColour, "green"}, {ConceptSet::kShape, "compact"}, {ConceptSet::kType, "apple"}}) {
    auto r = Realise({.act = RobotAct::kAskThisPolar, .feature = set, .value = value, .target = kAlone}, s);
    ASSERT_TRUE(r.has_value()) << r.error();
    auto lf = Parse(r->text, s.lexicon());
    ASSERT_TRUE(lf.has_value()) << r->text << ": " << lf.error();
    EXPECT_EQ(lf->clauses[0].kind, ClauseKind::kPolarQuestion);
    EXPECT_EQ(lf->clauses[0].predicate, (std::vector<Constraint>{{set, value}})) << r->text;
  }
}

TEST(dialogueRealiseState, QuestionsBecomeThePendingQuestion) {
  DialogueState s = NewState();
  ASSERT_TRUE(Realise({.act = RobotAct::kAskThisPolar,
                       .feature = ConceptSet::kColour,
                       .value = "red",
                       .target = kAlone},
                      s)
                  .has_value());
  ASSERT_TRUE(s.pending_question().has_value());
  EXPECT_EQ(s.pending_question()->kind, QuestionKind::kPolar);
  EXPECT_EQ(s.pending_question()->hypothesis, "red");
  EXPECT_EQ(s.pending_question()->about_id, "o1");
}

TEST(dialogueRealiseErrors, MissingFieldsAreNamed) {
  EXPECT_EQ(Say({.act = RobotAct::kAskThisPolar, .feature = ConceptSet::kColour, .target = kAlone}),
            "error: RobotIntention::value is required for askThisPolar");
  EXPECT_EQ(Say({.act = RobotAct::kAskThisOpen, .feature = ConceptSet::kColour}),
            "error: RobotIntention::target is required for askThisOpen");
  auto bad = RobotIntentionFromJson(json::Json::parse(R"({"act":"answerValue","values":[{"set":"colour","value":"red","probability":1.5}]})"), "i.json");
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().ToString(),
            "i.json: field \"values[0].probability\": expected number in [0, 1], got 1.5");
  auto unknown = RobotIntentionFromJson(json::Json::parse(R"({"act":"dance"})"), "i.json");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().ToString(),
            "i.json: field \"act\": unknown robot act \"dance\"; expected one of askThisOpen, "
            "askThisPolar, askForObject, answerValue, answerPolar, askIfValue, askIfPoint, "
            "acknowledge");
}

}  // namespace
}  // namespace curio::dialogue
