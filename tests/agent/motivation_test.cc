// SPDX-License-Identifier: MIT
// The drive hierarchy as an attention filter, goal ranking by gain / cost, queued interaction and
// the motive lifecycle.
#include "curio/agent/motivation.h"

#include <gtest/gtest.h>

#include <set>

namespace curio::agent {
namespace {

ObjectState Visible(const std::string& id, bool analysed) {
  ObjectState o;
  o.id = id;
  o.visible = true;
  o.analysed = analysed;
  return o;
}

Result<double> UnitCost(const Motive&) { return 1.0; }

TEST(agent_Motivation, TableOneDrives) {
  EXPECT_EQ(DriveOf(MotiveKind::kAnswerQuestion), Drive::kInteraction);
  EXPECT_EQ(DriveOf(MotiveKind::kTutorDrivenLearning), Drive::kInteraction);
  EXPECT_EQ(DriveOf(MotiveKind::kAnalyseProtoObject), Drive::kExtrospection);
  EXPECT_EQ(DriveOf(MotiveKind::kLearnObjectFeature), Drive::kExtrospection);
  EXPECT_EQ(DriveOf(MotiveKind::kExploreScene), Drive::kExtrospection);
  EXPECT_EQ(DriveOf(MotiveKind::kNonSituatedLearning), Drive::kIntrospection);
  EXPECT_EQ(DriveOf(MotiveKind::kCompleteTypeModel), Drive::kExtrospection);
}

TypeModelReport Report(int views, double expected_gain) {
  TypeModelReport r;
  r.type = "mug";
  r.views = views;
  r.completeness = 0.3;
  r.best_expected_gain = expected_gain;
  r.best_gain = 2 * expected_gain;
  return r;
}

TEST(agent_Motivation, TypeModelGapsRaiseAMotiveOnlyWhenAskedFor) {
  AgentBeliefs b;
  b.objects = {Visible("o1", true), Visible("o2", true), Visible("o3", true), Visible("o4", false)};
  b.objects[0].type_model = Report(1, 0.12);
  b.objects[1].type_model = Report(3, 0.2);    // has max_type_views views already
  b.objects[2].type_model = Report(1, 0.005);  // nothing worth a view
  b.objects[3].type_model = Report(1, 0.3);    // not analysed
  EXPECT_TRUE(GenerateTypeModelMotives(b, {}).empty());  // off by default (eval table5)
  MotivationOptions o;
  o.max_type_views = 3;
  const auto ms = GenerateTypeModelMotives(b, o);
  ASSERT_EQ(ms.size(), 1U);
  EXPECT_EQ(ms[0].key, "view:o1:1");  // a learned view makes the next gap a new motive
  EXPECT_EQ(ms[0].kind, MotiveKind::kCompleteTypeModel);
  EXPECT_DOUBLE_EQ(ms[0].gain, 0.12);
  EXPECT_EQ(ms[0].value, "mug");
  b.objects[0].visible = false;  // out of view: nothing to show
  EXPECT_TRUE(GenerateTypeModelMotives(b, o).empty());
  o.max_type_views = -1;
  EXPECT_EQ(o.Validate().message(), "MotivationOptions::max_type_views = -1; must be >= 0");
}

TEST(agent_Motivation, TypeModelMotivesAreRankedByGainWithTheOtherLearningGoals) {
  AgentBeliefs b;
  b.objects = {Visible("o1", true)};
  b.objects[0].features["colour"] = {0.0};
  Recognition r;
  r.gain = 0.05;
  b.objects[0].recognition["colour"] = r;
  b.objects[0].type_model = Report(1, 0.2);
  MotivationOptions o;
  o.max_type_views = 4;
  MotiveManager mm(o);
  mm.Update(GenerateMotives(b, o), 0.0);
  Motive* m = mm.Select(UnitCost, 0.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MotiveKind::kCompleteTypeModel);  // 0.2 beats the colour gain 0.05
}

// George's 'self_verified' rule with the band 0.01 < uncertainty <= 0.1: no question and no
// learning in between, a question above it or when "unknown" wins.
TEST(agent_Motivation, NoQuestionBandSkipsFairlyCertainValuesButNotUnknownOnes) {
  AgentBeliefs b;
  b.objects = {Visible("o1", true)};
  ObjectState& obj = b.objects[0];
  auto recognition = [](std::vector<std::pair<std::string, double>> ranked, double unknown,
                        double uncertainty) {
    Recognition r;
    r.ranked = std::move(ranked);
    r.unknown = unknown;
    r.uncertainty = uncertainty;
    r.gain = 0.3;
    return r;
  };
  for (const char* c : {"colour", "shape", "type"}) obj.features[c] = {0.0};
  obj.recognition["colour"] = recognition({{"red", 0.97}, {"blue", 0.03}}, 0.0, 0.06);  // band
  obj.recognition["shape"] = recognition({{"compact", 0.7}, {"elongated", 0.3}}, 0.0, 0.4);
  obj.recognition["type"] = recognition({{"mug", 0.006}}, 0.994, 0.012);  // a new type
  MotivationOptions o;
  o.ask_uncertainty = 0.1;
  std::set<std::string> keys;
  for (const Motive& m : GenerateLearningMotives(b, o)) keys.insert(m.key);
  EXPECT_EQ(keys, (std::set<std::string>{"learn:o1:shape", "learn:o1:type"}));
  // Below autonomous_uncertainty the value is learned alone: a motive again.
  obj.recognition["colour"].uncertainty = 0.005;
  EXPECT_EQ(GenerateLearningMotives(b, o).size(), 3U);
  // Without a band (ask_uncertainty 0, eval table5) every open concept raises a motive.
  obj.recognition["colour"].uncertainty = 0.06;
  EXPECT_EQ(GenerateLearningMotives(b, {}).size(), 3U);
  // A novel percept (far outside red's spread) is asked about in the band too.
  obj.recognition["colour"].typicality = 1e-6;
  EXPECT_EQ(GenerateLearningMotives(b, o).size(), 3U);
}

TEST(agent_Motivation, HigherDriveSuppressesLower) {
  AgentBeliefs b;
  b.objects = {Visible("o1", false)};
  b.questions.push_back(TutorQuestion{"q1", 0.0, 20, "colour", "", {{"o1", 1.0}}, "", {}, {}});
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  Motive* m = mm.Select(UnitCost, 0.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MotiveKind::kAnswerQuestion);
  for (const auto& x : mm.motives())
    if (x.kind == MotiveKind::kAnalyseProtoObject) {
      EXPECT_EQ(x.status, MotiveStatus::kUnsurfaced);
    }
}

TEST(agent_Motivation, ActiveExtrospectionIsSuspendedByInteraction) {
  AgentBeliefs b;
  b.objects = {Visible("o1", false)};
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  Motive* m = mm.Select(UnitCost, 0.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MotiveKind::kAnalyseProtoObject);
  const auto attend_id = m->id;
  b.questions.push_back(TutorQuestion{"q1", 1.0, 20, "colour", "", {{"o1", 1.0}}, "", {}, {}});
  mm.Update(GenerateMotives(b, {}), 1.0);
  m = mm.Select(UnitCost, 1.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, MotiveKind::kAnswerQuestion);
  EXPECT_EQ(mm.Find(attend_id)->status, MotiveStatus::kUnsurfaced);
  // The question answered, the attention motive comes back.
  mm.Complete(m->id, 2.0);
  b.questions.clear();
  mm.Update(GenerateMotives(b, {}), 2.0);
  m = mm.Select(UnitCost, 2.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->id, attend_id);
}

TEST(agent_Motivation, InteractionDuringInteractionIsQueuedNotLost) {
  AgentBeliefs b;
  b.objects = {Visible("o1", true)};
  b.questions.push_back(TutorQuestion{"q1", 0.0, 20, "colour", "", {{"o1", 1.0}}, "", {}, {}});
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  Motive* first = mm.Select(UnitCost, 0.0);
  ASSERT_NE(first, nullptr);
  const auto q1 = first->id;
  b.questions.push_back(TutorQuestion{"q2", 0.5, 22, "shape", "", {{"o1", 1.0}}, "", {}, {}});
  b.questions.push_back(TutorQuestion{"q3", 0.6, 26, "type", "", {{"o1", 1.0}}, "", {}, {}});
  mm.Update(GenerateMotives(b, {}), 0.6);
  // q1 stays active although q2 and q3 arrived; they wait, surfaced.
  EXPECT_EQ(mm.Select(UnitCost, 0.6)->id, q1);
  std::size_t waiting = 0;
  for (const auto& x : mm.motives())
    if (x.kind == MotiveKind::kAnswerQuestion && x.id != q1) {  // NOLINT
      EXPECT_NE(x.status, MotiveStatus::kCompleted);
      ++waiting;
    }
  EXPECT_EQ(waiting, 2U);
  // First come, first served even when a later one would be cheaper.
  mm.Complete(q1, 1.0);
  b.questions.erase(b.questions.begin());
  mm.Update(GenerateMotives(b, {}), 1.0);
  auto cost = [](const Motive& m) -> Result<double> { return m.question == "q3" ? 1.0 : 9.0; };
  EXPECT_EQ(mm.Select(cost, 1.0)->question, "q2");
}

TEST(agent_Motivation, RanksByGainOverCost) {
  AgentBeliefs b;
  ObjectState o = Visible("o1", true);
  o.features["colour"] = {0.1};
  o.features["shape"] = {0.2};
  o.recognition["colour"].gain = 0.9;
  o.recognition["shape"].gain = 0.3;
  b.objects = {o};
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  // colour: 0.9 / 12 = 0.075; shape: 0.3 / 2 = 0.15 -> shape wins on gain per cost.
  auto cost = [](const Motive& m) -> Result<double> {
    return m.concept_name == "colour" ? 12.0 : 2.0;
  };
  Motive* m = mm.Select(cost, 0.0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->concept_name, "shape");
  EXPECT_DOUBLE_EQ(m->rank, 0.15);
}

TEST(agent_Motivation, ImpossibleWhenNoPlan) {
  AgentBeliefs b;
  b.objects = {Visible("o1", false)};
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  auto none = [](const Motive&) -> Result<double> { return FailedPrecondition("no plan"); };
  EXPECT_EQ(mm.Select(none, 0.0), nullptr);
  EXPECT_EQ(mm.Count(MotiveStatus::kImpossible), 1U);
  // Not regenerated under the same key.
  mm.Update(GenerateMotives(b, {}), 1.0);
  EXPECT_EQ(mm.motives().size(), 1U);
}

TEST(agent_Motivation, FailureRetriesThenGivesUp) {
  AgentBeliefs b;
  b.objects = {Visible("o1", false)};
  MotivationOptions o;
  o.max_tries = 2;
  MotiveManager mm(o);
  mm.Update(GenerateMotives(b, o), 0.0);
  Motive* m = mm.Select(UnitCost, 0.0);
  const auto id = m->id;
  mm.Fail(id, 1.0);
  EXPECT_EQ(mm.Find(id)->status, MotiveStatus::kSurfaced);
  ASSERT_EQ(mm.Select(UnitCost, 1.0)->id, id);
  mm.Fail(id, 2.0);
  EXPECT_EQ(mm.Find(id)->status, MotiveStatus::kImpossible);
}

TEST(agent_Motivation, ExplorationAfterInactivityThenIntrospection) {
  AgentBeliefs b;
  b.unviewed = {{0.6, 0.6}};
  b.models = {{"colour", "green", 0.7}, {"colour", "red", 0.2}};
  MotivationOptions o;
  o.exploration_window = 2.0;
  b.now = 1.0;
  EXPECT_TRUE(GenerateExplorationMotives(b, o).empty());  // not idle long enough
  b.now = 2.5;
  ASSERT_EQ(GenerateExplorationMotives(b, o).size(), 1U);
  EXPECT_TRUE(GenerateNonSituatedMotives(b, o).empty());  // scene not explored yet
  b.unviewed.clear();
  EXPECT_TRUE(GenerateExplorationMotives(b, o).empty());
  auto ns = GenerateNonSituatedMotives(b, o);
  ASSERT_EQ(ns.size(), 1U);
  EXPECT_EQ(ns[0].value, "green");  // the weakest model
  // Not again within request_cooldown of the last askForObject; again after it.
  b.last_request = b.now - 0.5 * o.request_cooldown;
  EXPECT_TRUE(GenerateNonSituatedMotives(b, o).empty());
  b.last_request = b.now - 1.5 * o.request_cooldown;
  EXPECT_EQ(GenerateNonSituatedMotives(b, o).size(), 1U);
  b.last_request = -1e9;
  // An unanalysed object suppresses introspection through the filter.
  b.objects = {Visible("o1", false)};
  MotiveManager mm(o);
  mm.Update(GenerateMotives(b, o), b.now);
  EXPECT_EQ(mm.Select(UnitCost, b.now)->kind, MotiveKind::kAnalyseProtoObject);
}

TEST(agent_Motivation, SatisfiedMotivesComplete) {
  AgentBeliefs b;
  b.objects = {Visible("o1", false)};
  MotiveManager mm;
  mm.Update(GenerateMotives(b, {}), 0.0);
  b.objects[0].analysed = true;
  mm.Update(GenerateAttentionMotives(b, {}), 1.0);
  EXPECT_EQ(mm.motives()[0].status, MotiveStatus::kCompleted);
}

TEST(agent_Motivation, OptionsValidate) {
  MotivationOptions o;
  o.max_tries = 0;
  EXPECT_EQ(o.Validate().message(), "MotivationOptions::max_tries = 0; must be >= 1");
}

}  // namespace
}  // namespace curio::agent
