// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "curio/session/tutor.h"

namespace curio::session {
namespace {

using agent::ActionKind;

const ObjectModel& M(const ScenarioDraw& d, int k) {
  return Catalogue()[d.objects[static_cast<std::size_t>(k)].model];
}

TEST(DrawTable4, SatisfiesTheScenarioConstraints) {
  const Table table = Table::Default();
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng(seed);
    const ScenarioDraw d = DrawTable4(rng);
    std::set<std::size_t> models;
    for (const auto& o : d.objects) models.insert(o.model);
    ASSERT_EQ(models.size(), 3u) << seed;
    // Exactly one pair shares colour and shape; the third has a colour of its own.
    int pairs = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        if (M(d, i).colour == M(d, j).colour) {
          ++pairs;
          EXPECT_EQ(M(d, i).shape, M(d, j).shape) << seed;
        }
    EXPECT_EQ(pairs, 1) << seed;
    EXPECT_GE(std::abs(table.FindPlace(d.places[0])->y - table.FindPlace(d.places[1])->y), 0.89);
    EXPECT_NE(d.places[2], d.places[0]);
    EXPECT_NE(d.places[2], d.places[1]);
    EXPECT_EQ(d.questions[0].script_line, 20);
    // Line 20: the referring colour names one object only; 22 and 26: two objects.
    auto count = [&](const std::string& colour) {
      int n = 0;
      for (int k = 0; k < 3; ++k) n += M(d, k).colour == colour;
      return n;
    };
    EXPECT_EQ(count(d.questions[0].ref_value), 1);
    EXPECT_EQ(count(d.questions[1].ref_value), 2);
    EXPECT_EQ(count(d.questions[2].ref_value), 2);
    EXPECT_NE(d.questions[1].referent, d.questions[2].referent);
    EXPECT_EQ(d.questions[1].disambiguator, d.Value(d.questions[1].referent, "type"));
    EXPECT_EQ(d.questions[2].concept_name, "type");
  }
  Rng a(42), b(42);
  EXPECT_EQ(DrawTable4(a).ToJson(), DrawTable4(b).ToJson());
}

TEST(Texts, FollowThePaperExamples) {
  EXPECT_EQ(TellThisText("colour", "red"), "This is a red object.");
  EXPECT_EQ(TellThisText("type", "ice tea bottle"), "This is an ice tea bottle.");
  EXPECT_EQ(AskValueText("shape", "yellow"), "What shape is the yellow object?");
  EXPECT_EQ(AskValueText("type", "yellow"), "What is the yellow object?");
  EXPECT_EQ(AskThisOpenText("colour"), "What colour is this object?");
  EXPECT_EQ(AskThisPolarText("type", "mug"), "Is this a mug?");
  EXPECT_EQ(AskForObjectText("colour", "green"), "Please, show me something green.");
  EXPECT_EQ(AnswerValueText("type", "mug"), "It is a mug.");
  EXPECT_EQ(AskIfValueText("type", "coffee box"), "Do you mean the coffee box?");
  EXPECT_EQ(AnswerOpenText("colour", "yellow"), "It is yellow.");
}

class SimWorldTest : public ::testing::Test {
 protected:
  SimWorld Make(double noise = 0.0, std::uint64_t seed = 3) {
    Rng rng(seed);
    TutorOptions t;
    t.answer_noise = noise;
    SimWorldOptions w;
    w.max_time = 1e5;
    return SimWorld(DrawTable4(rng), t, w, SensorModel{}, seed);
  }
  static agent::RobotAction Act(ActionKind k, std::string o, std::string c = "", std::string v = "") {
    agent::RobotAction a;
    a.kind = k;
    a.object = std::move(o);
    a.concept_name = std::move(c);
    a.value = std::move(v);
    return a;
  }
  /// Observes until the tutor says something; returns it.
  static std::string Hear(SimWorld& w) {
    for (int i = 0; i < 200; ++i) {
      auto obs = w.Observe();
      EXPECT_TRUE(obs.ok());
      if (!obs->utterances.empty()) return obs->utterances.front().text;
    }
    return "";
  }
  /// Plays the script's first part — attend o1 and o2, ask for an elongated object, attend o3 and
  /// learn about it — up to the tutor's first question (line 20). Returns what the tutor said
  /// when o3 was attended.
  static std::string PlayToFirstQuestion(SimWorld& w) {
    for (const char* o : {"o1", "o2"}) {
      EXPECT_TRUE(w.Execute(Act(ActionKind::kAttend, o)).ok());
      EXPECT_TRUE(w.Execute(Act(ActionKind::kUpdate, o, "colour", "x")).ok());
    }
    EXPECT_TRUE(w.Execute(Act(ActionKind::kAskForObject, "", "shape", "elongated")).ok());
    for (int i = 0; i < 10 && w.scene().objects.size() < 3; ++i) EXPECT_TRUE(w.Observe().ok());
    EXPECT_EQ(w.scene().objects.size(), 3u);
    EXPECT_TRUE(w.Execute(Act(ActionKind::kAttend, "o3")).ok());
    std::string told = Hear(w);
    EXPECT_TRUE(w.Execute(Act(ActionKind::kUpdate, "o3", "shape", "x")).ok());
    EXPECT_TRUE(w.Execute(Act(ActionKind::kUpdate, "o3", "colour", "x")).ok());
    return told;
  }
};

TEST_F(SimWorldTest, StartsWithOnlyTheFirstObjectInView) {
  SimWorld w = Make();
  auto obs = w.Observe();
  ASSERT_TRUE(obs.ok());
  ASSERT_TRUE(obs->frame.has_value());
  EXPECT_EQ(obs->frame->width, 640);
  EXPECT_EQ(w.scene().objects.size(), 2u);
  ASSERT_EQ(obs->percepts.size(), 1u);
  EXPECT_EQ(obs->percepts[0].id, "o1");
  EXPECT_EQ(obs->percepts[0].features.at("colour").size(), 3u);
  // No change: no new frame, the percepts stay.
  auto again = w.Observe();
  EXPECT_FALSE(again->frame.has_value());
  EXPECT_EQ(again->percepts.size(), 1u);
}

TEST_F(SimWorldTest, AnswersQuestionsFromTruth) {
  SimWorld w = Make();
  const ScenarioDraw& d = w.tutor().draw();
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAttend, "o1")).ok());
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskThisOpen, "o1", "colour")).ok());
  EXPECT_EQ(Hear(w), AnswerOpenText("colour", d.Value("o1", "colour")));
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskThisPolar, "o1", "shape", d.Value("o1", "shape"))).ok());
  EXPECT_EQ(Hear(w), "Yes.");
  const std::string wrong = d.Value("o1", "shape") == "compact" ? "elongated" : "compact";
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskThisPolar, "o1", "shape", wrong)).ok());
  EXPECT_EQ(Hear(w), "No. " + TellThisText("shape", d.Value("o1", "shape")));
}

TEST_F(SimWorldTest, TakesTheInitiativeWhenTheRobotWaits) {
  SimWorld w = Make();
  const ScenarioDraw& d = w.tutor().draw();
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAttend, "o1")).ok());
  const std::string c = d.learn_concept[0];
  EXPECT_EQ(Hear(w), TellThisText(c, d.Value("o1", c)));
}

TEST_F(SimWorldTest, ShowsTheRequestedObjectAndAnswersTheScript) {
  SimWorld w = Make();
  const std::string told = PlayToFirstQuestion(w);
  ASSERT_FALSE(HasFailure());
  const ScenarioDraw& d = w.tutor().draw();
  EXPECT_EQ(told, TellThisText(d.request_concept, d.Value("o3", d.request_concept)));
  const TutorQuestion& q20 = d.questions[0];
  EXPECT_EQ(Hear(w), AskValueText(q20.concept_name, q20.ref_value));
  // Right answers (a wrong one is corrected first: "No. It is ...", see the next test).
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAnswerValue, q20.referent, q20.concept_name,
                            d.Value(q20.referent, q20.concept_name)))
                  .ok());
  const TutorQuestion& q22 = d.questions[1];
  EXPECT_EQ(Hear(w), AskValueText("shape", q22.ref_value));
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskIfValue, "", "type", q22.disambiguator)).ok());
  EXPECT_EQ(Hear(w), "Yes.");
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAnswerValue, q22.referent, "shape", d.Value(q22.referent, "shape"))).ok());
  const TutorQuestion& q26 = d.questions[2];
  EXPECT_EQ(Hear(w), AskValueText("type", q26.ref_value));
  // Pointing at the wrong object first: "No."; at the referent: "Yes.".
  ASSERT_TRUE(w.Execute(Act(ActionKind::kPoint, q22.referent)).ok());
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskIfPoint, q22.referent)).ok());
  EXPECT_EQ(Hear(w), "No.");
  ASSERT_TRUE(w.Execute(Act(ActionKind::kPoint, q26.referent)).ok());
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAskIfPoint, q26.referent)).ok());
  EXPECT_EQ(Hear(w), "Yes.");
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAnswerValue, q26.referent, "type", d.Value(q26.referent, "type"))).ok());
  for (int i = 0; i < 10 && !w.Finished(); ++i) ASSERT_TRUE(w.Observe().ok());
  EXPECT_TRUE(w.Finished());
  EXPECT_EQ(w.Observe().error().code(), StatusCode::kFailedPrecondition);
}

TEST_F(SimWorldTest, CorrectsAWrongAnswerBeforeTheNextQuestion) {
  SimWorld w = Make();
  PlayToFirstQuestion(w);
  ASSERT_FALSE(HasFailure());
  const ScenarioDraw& d = w.tutor().draw();
  const TutorQuestion& q20 = d.questions[0];
  EXPECT_EQ(Hear(w), AskValueText(q20.concept_name, q20.ref_value));
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAnswerValue, q20.referent, q20.concept_name, "no such value")).ok());
  const std::string heard = Hear(w);
  EXPECT_EQ(heard.rfind("No. ", 0), 0u) << heard;
  EXPECT_NE(heard.find(d.Value(q20.referent, q20.concept_name)), std::string::npos) << heard;
}

TEST_F(SimWorldTest, AnswerNoiseRate) {
  SimWorld w = Make(0.3, 5);
  const ScenarioDraw& d = w.tutor().draw();
  const std::string truth = AnswerOpenText("colour", d.Value("o1", "colour"));
  int wrong = 0;
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(w.Execute(Act(ActionKind::kAskThisOpen, "o1", "colour")).ok());
    wrong += Hear(w) != truth;
  }
  EXPECT_NEAR(static_cast<double>(wrong) / n, 0.3, 0.06);
}

TEST_F(SimWorldTest, AttendMovesTheCameraAndFailsForUnknownObjects) {
  SimWorld w = Make();
  const auto view0 = w.camera().view;
  ASSERT_TRUE(w.Execute(Act(ActionKind::kAttend, "o2")).ok());
  EXPECT_NE(w.camera().view.pan, view0.pan);
  auto obs = w.Observe();
  ASSERT_TRUE(obs->frame.has_value());
  ASSERT_EQ(obs->percepts.size(), 1u);
  EXPECT_EQ(obs->percepts[0].id, "o2");
  EXPECT_TRUE(obs->percepts[0].foveated);
  auto r = w.Execute(Act(ActionKind::kAttend, "o3"));  // not on the table yet
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, agent::ActionOutcome::kFailed);
}

}  // namespace
}  // namespace curio::session
