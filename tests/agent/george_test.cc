// SPDX-License-Identifier: MIT
// George's domain: the reference choice, question type and answer certainty come out of the
// cost-optimal plan; every plan is checked against exhaustive enumeration of action sequences.
#include "curio/agent/george.h"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace curio::agent {
namespace {

ObjectState Obj(const std::string& id, std::map<std::string, std::pair<std::string, double>> top) {
  ObjectState o;
  o.id = id;
  o.visible = true;
  o.analysed = true;
  for (const auto& [c, vp] : top) {
    Recognition r;
    r.ranked = {vp};
    r.unknown = (1.0 - vp.second) / 2.0;
    r.gain = 0.5;
    o.recognition[c] = r;
    o.features[c] = {0.0};
  }
  return o;
}

// Minimum plan cost over every action sequence of length <= depth (exhaustive enumeration).
double BruteForce(const GroundTask& task, int depth) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<GroundAction> seq;
  std::function<void(double)> rec = [&](double cost) {
    if (cost >= best) return;
    auto state = Simulate(task, seq);
    if (!state.ok()) return;
    bool goal = true;
    for (auto f : task.goal_pos) goal = goal && std::binary_search(state->begin(), state->end(), f);
    for (auto f : task.goal_neg)
      goal = goal && !std::binary_search(state->begin(), state->end(), f);
    if (goal) {
      best = cost;
      return;
    }
    if (static_cast<int>(seq.size()) >= depth) return;
    for (const auto& a : task.actions) {
      seq.push_back(a);
      rec(cost + a.cost);
      seq.pop_back();
    }
  };
  rec(0.0);
  return best;
}

struct Planned {
  std::vector<std::string> steps;
  double cost = 0.0;
  Mechanism mechanism = Mechanism::kNone;
};

Planned PlanFor(const Motive& m, const AgentBeliefs& b) {
  auto domain = GeorgeDomain();
  EXPECT_TRUE(domain.ok()) << domain.error();
  auto problem = BuildProblem(m, b, Thresholds{});
  EXPECT_TRUE(problem.ok()) << problem.error();
  auto task = Ground(*domain, *problem);
  EXPECT_TRUE(task.ok()) << task.error();
  auto plan = FindPlan(*task);
  EXPECT_TRUE(plan.ok()) << plan.error();
  Planned out;
  if (!plan.ok()) return out;
  EXPECT_DOUBLE_EQ(plan->cost, BruteForce(*task, static_cast<int>(plan->steps.size())))
      << plan->Summary();
  out.cost = plan->cost;
  for (const auto& s : plan->steps) out.steps.push_back(s.ToString());
  out.mechanism = PlanMechanism(m, plan->steps);
  return out;
}

Motive LearnMotive(const std::string& object, const std::string& c) {
  Motive m;
  m.kind = MotiveKind::kLearnObjectFeature;
  m.key = "learn:" + object + ":" + c;
  m.object = object;
  m.concept_name = c;
  return m;
}

TEST(agent_George, DomainParses) {
  auto d = GeorgeDomain();
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->name, "george");
  EXPECT_EQ(d->actions.size(), 18U);  // George's 14 + look-around, ask-for-object, ask-to-show, learn-view
}

// A confident, discriminating recognition: two values known, the top one from 3 samples, George's
// normalised uncertainty below 0.01.
ObjectState Confident(const std::string& id) {
  ObjectState o = Obj(id, {{"colour", {"red", 0.995}}});
  Recognition& r = o.recognition["colour"];
  r.ranked = {{"red", 0.995}, {"blue", 0.004}};
  r.unknown = 0.001;
  r.uncertainty = 0.005;
  r.top_samples = 3.0;
  return o;
}

TEST(agent_George, ConfidentRecognitionLearnsAutonomously) {
  AgentBeliefs b;
  b.objects = {Confident("o1")};
  auto p = PlanFor(LearnMotive("o1", "colour"), b);
  EXPECT_EQ(p.steps, (std::vector<std::string>{"(learn-autonomously o1 colour red)"}));
  EXPECT_EQ(p.mechanism, Mechanism::kAutonomous);
}

TEST(agent_George, AutonomyNeedsADiscriminatingCalibratedModel) {
  auto asks = [](const ObjectState& o) {
    AgentBeliefs b;
    b.objects = {o};
    auto p = PlanFor(LearnMotive("o1", "colour"), b);
    return p.mechanism == Mechanism::kTutorAssisted;
  };
  ObjectState one_value = Confident("o1");  // the model knows "red" only
  one_value.recognition["colour"].ranked = {{"red", 0.999}};
  EXPECT_TRUE(asks(one_value));
  ObjectState one_sample = Confident("o1");  // "red" learned from a single sample
  one_sample.recognition["colour"].top_samples = 1.0;
  EXPECT_TRUE(asks(one_sample));
  ObjectState uncertain = Confident("o1");  // Gini uncertainty above George's 0.01
  uncertain.recognition["colour"].uncertainty = 0.05;
  EXPECT_TRUE(asks(uncertain));
}

TEST(agent_George, MediumConfidenceAsksPolar) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.6}}})};
  auto p = PlanFor(LearnMotive("o1", "colour"), b);
  EXPECT_EQ(
      p.steps,
      (std::vector<std::string>{"(ask-polar o1 colour red)", "(learn-from-label o1 colour)"}));
  EXPECT_DOUBLE_EQ(p.cost, 11.0);
  EXPECT_EQ(p.mechanism, Mechanism::kTutorAssisted);
}

TEST(agent_George, TypeUsesItsOwnThresholds) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"type", {"mug", 0.45}}})};  // >= 0.4 polar for type, < 0.5 colour
  auto p = PlanFor(LearnMotive("o1", "type"), b);
  EXPECT_EQ(p.steps,
            (std::vector<std::string>{"(ask-polar o1 type mug)", "(learn-from-label o1 type)"}));
  EXPECT_DOUBLE_EQ(p.cost, 6.0);  // polar 1 + learn type 5
}

TEST(agent_George, LowConfidenceAsksOpen) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.3}}})};
  auto p = PlanFor(LearnMotive("o1", "colour"), b);
  EXPECT_EQ(p.steps,
            (std::vector<std::string>{"(ask-open o1 colour)", "(learn-from-label o1 colour)"}));
}

TEST(agent_George, SeveralObjectsInViewPointBeforeAsking) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.3}}}), Obj("o2", {{"colour", {"blue", 0.3}}})};
  auto p = PlanFor(LearnMotive("o1", "colour"), b);
  ASSERT_EQ(p.steps.size(), 4U);
  EXPECT_EQ(p.steps[0], "(point-to-object o1)");
  EXPECT_EQ(p.steps[1], "(ask-open o1 colour)");
  EXPECT_DOUBLE_EQ(p.cost, 2 + 2 + 10 + 2);
}

Motive ViewMotive(const std::string& object) {
  Motive m;
  m.kind = MotiveKind::kCompleteTypeModel;
  m.key = "view:" + object + ":1";
  m.object = object;
  m.concept_name = "type";
  return m;
}

TypeModelReport Gap(double turn_rad) {
  TypeModelReport r;
  r.type = "mug";
  r.views = 1;
  r.best_expected_gain = 0.1;
  r.best_turn_rad = turn_rad;
  r.best_side = {0.0, 0.0, -1.0};
  return r;
}

TEST(agent_George, TypeModelGapAsksToShowThenLearnsTheView) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {})};
  b.objects[0].type_model = Gap(3.0);
  auto p = PlanFor(ViewMotive("o1"), b);
  ASSERT_EQ(p.steps.size(), 2U);
  EXPECT_EQ(p.steps[0], "(ask-to-show o1)");
  EXPECT_EQ(p.steps[1], "(learn-view o1)");
  EXPECT_DOUBLE_EQ(p.cost, 2 + 5);
  EXPECT_EQ(p.mechanism, Mechanism::kViewCompletion);
  // Shown already (askToShow succeeded): only the view is left to learn.
  b.objects[0].view_shown = true;
  p = PlanFor(ViewMotive("o1"), b);
  ASSERT_EQ(p.steps.size(), 1U);
  EXPECT_EQ(p.steps[0], "(learn-view o1)");
  // The view learned (the model has two views now): nothing left but the arm.
  b.objects[0].type_model->views = 2;
  p = PlanFor(ViewMotive("o1"), b);
  EXPECT_TRUE(p.steps.empty());
  b.objects[0].type_model->views = 1;
  // Two objects in view: "its" needs pointing first.
  b.objects[0].view_shown = false;
  b.objects.push_back(Obj("o2", {}));
  p = PlanFor(ViewMotive("o1"), b);
  ASSERT_EQ(p.steps.size(), 4U);
  EXPECT_EQ(p.steps[0], "(point-to-object o1)");
  EXPECT_EQ(p.steps[1], "(ask-to-show o1)");
  // Without a type model there is nothing to plan for.
  b.objects[0].type_model.reset();
  EXPECT_EQ(BuildProblem(ViewMotive("o1"), b, Thresholds{}).error().code(),
            StatusCode::kInvalidArgument);
}

GroundAction StepOn(const std::string& name, const std::string& object) {
  GroundAction a;
  a.name = name;
  a.args = {object};
  return a;
}

TEST(agent_George, AskToShowCarriesTheSideAndSaysWhichSide) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {})};
  b.objects[0].type_model = Gap(3.0);
  auto step = StepFor(StepOn("ask-to-show", "o1"), b, Thresholds{});
  ASSERT_TRUE(step.ok()) << step.error();
  EXPECT_EQ(step->action.kind, ActionKind::kAskToShow);
  EXPECT_EQ(ActionName(step->action.kind), "askToShow");
  EXPECT_EQ(step->action.value, "mug");
  EXPECT_EQ(step->action.side, (Point3{0.0, 0.0, -1.0}));
  EXPECT_EQ(step->action.utterance, "Please show me its other side.");
  EXPECT_EQ(RealiseAskToShow(0.8), "Please show me its left side.");
  EXPECT_EQ(RealiseAskToShow(-0.8), "Please show me its right side.");
  auto learn = StepFor(StepOn("learn-view", "o1"), b, Thresholds{});
  ASSERT_TRUE(learn.ok()) << learn.error();
  EXPECT_EQ(learn->action.kind, ActionKind::kLearnView);
  EXPECT_TRUE(learn->action.utterance.empty());
}

TEST(agent_George, CorrectionUnlearnsTheRejectedValue) {
  AgentBeliefs b;
  ObjectState o = Obj("o1", {{"colour", {"red", 0.6}}});
  o.told["colour"] = "yellow";
  o.rejected["colour"] = {"red"};
  b.objects = {o};
  auto p = PlanFor(LearnMotive("o1", "colour"), b);
  EXPECT_EQ(p.steps,
            (std::vector<std::string>{"(learn-from-label o1 colour)", "(unlearn o1 colour red)"}));
}

Motive AnswerMotive(const std::string& q) {
  Motive m;
  m.kind = MotiveKind::kAnswerQuestion;
  m.key = "answer:" + q;
  m.question = q;
  return m;
}

TutorQuestion Question(const std::string& c, std::vector<std::string> candidates) {
  TutorQuestion q;
  q.id = "q1";
  q.concept_name = c;
  for (const auto& id : candidates) q.candidates.push_back({id, 1.0 / 2});
  return q;
}

TEST(agent_George, UnambiguousQuestionIsAnsweredDirectly) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"blue", 0.9}}, {"shape", {"elongated", 0.8}}})};
  b.questions = {Question("shape", {"o1"})};
  auto p = PlanFor(AnswerMotive("q1"), b);
  EXPECT_EQ(p.steps,
            (std::vector<std::string>{"(accept-sole-candidate q1 o1)",
                                      "(answer-certain q1 o1 shape elongated)"}));
  EXPECT_EQ(p.mechanism, Mechanism::kAnswer);
}

TEST(agent_George, AmbiguousQuestionIsDisambiguatedByAnotherProperty) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"yellow", 0.9}}, {"type", {"tea box", 0.8}}}),
               Obj("o2", {{"colour", {"yellow", 0.8}}, {"type", {"banana", 0.7}}})};
  b.common_ground = {"type=tea box", "type=banana", "colour=yellow"};
  b.questions = {Question("shape", {"o1", "o2"})};
  b.objects[0].recognition["shape"].ranked = {{"compact", 0.5}};
  b.objects[0].recognition["shape"].unknown = 0.1;
  auto p = PlanFor(AnswerMotive("q1"), b);
  ASSERT_EQ(p.steps.size(), 2U);
  EXPECT_EQ(p.steps[0], "(verify-reference-by-describing q1 o1 type tea_box)");
  EXPECT_EQ(p.steps[1], "(answer-belief q1 o1 shape compact)");
  EXPECT_EQ(p.mechanism, Mechanism::kAnswerVerbal);
}

TEST(agent_George, NeverDisambiguatesByThePropertyAsked) {
  // The tutor asks for the colour; the objects differ only in colour: describing by colour would
  // give the answer away (George's one failure in §4.2.4), so the robot must point.
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.9}}, {"type", {"mug", 0.8}}}),
               Obj("o2", {{"colour", {"blue", 0.9}}, {"type", {"mug", 0.8}}})};
  b.common_ground = {"colour=red", "colour=blue", "type=mug"};
  b.questions = {Question("colour", {"o1", "o2"})};
  auto p = PlanFor(AnswerMotive("q1"), b);
  ASSERT_EQ(p.steps.size(), 4U);
  EXPECT_EQ(p.steps[0], "(point-to-object o1)");
  EXPECT_EQ(p.steps[1], "(verify-reference-after-pointing q1 o1)");
  // Answering and retracting the arm commute (equal cost); both must be in the plan.
  std::vector<std::string> tail = {p.steps[2], p.steps[3]};
  std::sort(tail.begin(), tail.end());
  EXPECT_EQ(tail,
            (std::vector<std::string>{"(answer-certain q1 o1 colour red)", "(retract-arm o1)"}));
  EXPECT_DOUBLE_EQ(p.cost, 2 + 2 + 1 + 2);
  EXPECT_EQ(p.mechanism, Mechanism::kAnswerPointing);
}

TEST(agent_George, PropertyWithoutCommonGroundIsNotUsed) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"yellow", 0.9}}, {"type", {"tea box", 0.8}}}),
               Obj("o2", {{"colour", {"yellow", 0.8}}, {"type", {"banana", 0.7}}})};
  b.questions = {Question("shape", {"o1", "o2"})};  // the tutor never said "tea box"
  auto p = PlanFor(AnswerMotive("q1"), b);
  EXPECT_EQ(p.mechanism, Mechanism::kAnswerPointing);
}

TEST(agent_George, ExclusionAfterNoVerifiesTheOtherCandidate) {
  // "Do you mean this one?" - "No.": the candidate left is verified as well before the answer
  // (a "no" may be wrong; the tutor should see what is meant), here by pointing, as no unique
  // common-ground description exists.
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.9}}}), Obj("o2", {{"colour", {"blue", 0.9}}})};
  b.questions = {Question("colour", {"o1", "o2"})};
  b.questions[0].excluded = {"o1"};
  auto p = PlanFor(AnswerMotive("q1"), b);
  EXPECT_EQ(p.steps,
            (std::vector<std::string>{"(point-to-object o2)",
                                      "(verify-reference-after-pointing q1 o2)",
                                      "(retract-arm o2)",
                                      "(answer-certain q1 o2 colour blue)"}));
  EXPECT_EQ(p.mechanism, Mechanism::kAnswerPointing);
}

TEST(agent_George, StepsBecomeTable3Actions) {
  AgentBeliefs b;
  b.objects = {Obj("o1", {{"colour", {"red", 0.6}}})};
  GroundAction a{"ask-polar", {"o1", "colour", "red"}, {}, {}, {}, {}, 1.0};
  auto s = StepFor(a, b, Thresholds{});
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->action.kind, ActionKind::kAskThisPolar);
  EXPECT_EQ(s->action.utterance, "Is this object red?");
  EXPECT_TRUE(s->awaits_answer);
  GroundAction ans{"answer-belief", {"q1", "o1", "type", "milk_box"}, {}, {}, {}, {}, 1.0};
  auto t = StepFor(ans, b, Thresholds{});
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->action.utterance, "I think it is a milk box.");
  EXPECT_EQ(t->action.value, "milk box");
  EXPECT_EQ(t->action.certainty, "belief");
}

TEST(agent_Policy, CertaintyLevels) {
  Thresholds t;
  EXPECT_EQ(AnswerCertainty(t, "colour", 0.75), Certainty::kCertain);
  EXPECT_EQ(AnswerCertainty(t, "colour", 0.7499), Certainty::kBelief);
  EXPECT_EQ(AnswerCertainty(t, "shape", 0.4), Certainty::kBelief);
  EXPECT_EQ(AnswerCertainty(t, "shape", 0.3999), Certainty::kUnknown);
  EXPECT_EQ(AnswerCertainty(t, "type", 0.66), Certainty::kCertain);
  EXPECT_EQ(AnswerCertainty(t, "type", 0.65), Certainty::kBelief);
  EXPECT_EQ(AnswerCertainty(t, "type", 0.33), Certainty::kBelief);
  EXPECT_EQ(AnswerCertainty(t, "type", 0.32), Certainty::kUnknown);
  EXPECT_EQ(RealiseAnswer("colour", "red", Certainty::kCertain), "It is red.");
  EXPECT_EQ(RealiseAnswer("colour", "red", Certainty::kBelief), "I think it is red.");
  EXPECT_EQ(RealiseAnswer("colour", "red", Certainty::kUnknown), "I don't know.");
}

TEST(agent_Policy, ValidateNamesTheField) {
  Thresholds t;
  t.believe = 0.8;
  EXPECT_EQ(t.Validate().message(),
            "Thresholds::certain = 0.75; must be >= Thresholds::believe = 0.8");
  t = Thresholds{};
  t.polar = 0.0;
  EXPECT_EQ(t.Validate().message(), "Thresholds::polar = 0; must be in (0, 1]");
  t = Thresholds{};
  t.typicality = 1.5;
  EXPECT_EQ(t.Validate().message(), "Thresholds::typicality = 1.5; must be in [0, 1]");
}

TEST(agent_Policy, UniqueDescriptionNeedsBeliefAndUniqueness) {
  ObjectState a = Obj("a", {{"colour", {"yellow", 0.9}}, {"type", {"tea box", 0.35}}});
  ObjectState b = Obj("b", {{"colour", {"green", 0.9}}, {"type", {"banana", 0.9}}});
  std::set<std::string> cg = {"colour=yellow", "colour=green", "type=tea box", "type=banana"};
  std::vector<const ObjectState*> both = {&a, &b};
  Thresholds t;
  auto d = UniqueDescriptions(a, both, "shape", cg, t);
  ASSERT_EQ(d.size(), 2U);  // colour (0.9) first, then type (0.35 >= 0.33 for type)
  EXPECT_EQ(d[0].concept_name, "colour");
  EXPECT_EQ(d[1].concept_name, "type");
  // A candidate that believes the same colour blocks it, even if it is not its top value.
  b.recognition["colour"].ranked = {{"green", 0.5}, {"yellow", 0.45}};
  d = UniqueDescriptions(a, both, "shape", cg, t);
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0].concept_name, "type");
  // Asked about the type: only colour could be used, and it is shared now.
  EXPECT_TRUE(UniqueDescriptions(a, both, "type", cg, t).empty());
}

}  // namespace
}  // namespace curio::agent
