// SPDX-License-Identifier: MIT
// The agent loop in a small closed-loop world: a table of objects with one-dimensional colour
// features, a tutor that answers from the truth, and an interpreter of a machine-readable form of
// the tutor's acts. Checks the behaviour of paper §3 end to end and determinism.
#include "curio/agent/agent.h"

#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <sstream>

#include "curio/agent/kde_models.h"
#include "curio/core/rng.h"

namespace curio::agent {
namespace {

struct MiniObject {
  std::string id;
  std::string colour;
  double hue;
  double pan;
};

// Closed loop: the tutor answers every question 1 s later; "questions" scheduled by time.
class MiniWorld : public World {
 public:
  MiniWorld(std::vector<MiniObject> objects, std::uint64_t seed)
      : objects_(std::move(objects)), rng_(seed) {}
  void Schedule(double t, std::string text) { script_.push_back({t, std::move(text), 0}); }
  double Now() const override { return now_; }
  Result<Observation> Observe() override {
    now_ += 0.5;
    Observation o;
    o.time = now_;
    o.view = view_;
    o.percepts_given = true;
    for (const auto& m : objects_) {
      if (std::abs(m.pan - view_.pan) > 0.35) continue;  // out of view
      Percept p;
      p.id = m.id;
      p.direction = {m.pan, 0.6};
      p.foveated = std::abs(m.pan - view_.pan) < 0.05;
      p.features["colour"] = {m.hue + rng_.Normal(0.0, 0.01)};
      o.percepts.push_back(p);
    }
    while (!script_.empty() && script_.front().time <= now_) {
      o.utterances.push_back(script_.front());
      script_.pop_front();
    }
    return o;
  }
  Result<ActionResult> Execute(const RobotAction& a) override {
    actions_.push_back(a);
    if (a.kind == ActionKind::kAttend || a.kind == ActionKind::kLookAround) view_ = a.view;
    const MiniObject* o = nullptr;
    for (const auto& m : objects_)
      if (m.id == a.object) o = &m;
    if (a.kind == ActionKind::kAskThisOpen && o != nullptr)
      Schedule(now_ + 1.0, "answer colour " + o->colour);
    if (a.kind == ActionKind::kAskThisPolar && o != nullptr)
      Schedule(now_ + 1.0, o->colour == a.value ? "yes" : "correct colour " + o->colour);
    if ((a.kind == ActionKind::kAskIfValue || a.kind == ActionKind::kAskIfPoint) && o != nullptr)
      Schedule(now_ + 1.0, "yes");
    now_ += 1.0;
    return ActionResult{ActionOutcome::kSucceeded, 1.0, ""};
  }
  bool Finished() const override { return now_ > 120.0; }
  bool ClosedLoop() const override { return true; }
  const std::vector<RobotAction>& actions() const { return actions_; }

 private:
  std::vector<MiniObject> objects_;
  Rng rng_;
  double now_ = 0.0;
  ViewDirection view_{0.0, 0.6};
  std::deque<TutorUtterance> script_;
  std::vector<RobotAction> actions_;
};

// "teach colour red" | "answer colour red" | "yes" | "no" | "correct colour red" |
// "ask colour colour=red" (askValue about the object whose colour is red).
class MachineInterpreter : public Interpreter {
 public:
  Result<std::vector<TutorAct>> Interpret(const std::string& text,
                                          const std::optional<RobotAction>&) override {
    std::istringstream in(text);
    std::string w;
    in >> w;
    TutorAct a;
    if (w == "teach" || w == "answer" || w == "correct") {
      a.kind = w == "teach"
                   ? TutorAct::Kind::kTeach
                   : (w == "answer" ? TutorAct::Kind::kAnswerOpen : TutorAct::Kind::kCorrect);
      in >> a.concept_name >> a.value;
    } else if (w == "yes" || w == "no") {
      a.kind = TutorAct::Kind::kAnswerPolar;
      a.polarity = w == "yes";
    } else if (w == "ask") {
      a.kind = TutorAct::Kind::kAskOpen;
      std::string ref;
      in >> a.concept_name >> ref;
      a.deictic = false;
      a.referring.push_back({ref.substr(0, ref.find('=')), ref.substr(ref.find('=') + 1)});
    } else {
      return InvalidData("not understood: " + text);
    }
    return std::vector<TutorAct>{a};
  }
};

std::vector<std::string> RunMini(std::uint64_t seed,
                                 std::vector<MiniObject> objects,
                                 std::vector<std::pair<double, std::string>> script,
                                 std::vector<RobotAction>* actions = nullptr) {
  MiniWorld world(std::move(objects), seed);
  for (auto& [t, s] : script) world.Schedule(t, s);
  AgentOptions options;
  options.views = {{0.6, 0.6}, {0.0, 0.6}, {-0.6, 0.6}};
  auto agent =
      Agent::Create(options, std::make_unique<KdeModels>(), std::make_unique<MachineInterpreter>());
  EXPECT_TRUE(agent.ok()) << agent.error();
  std::vector<std::string> trace;
  Status st = agent->Run(world, [&](const TraceRecord& r) { trace.push_back(TraceLine(r)); });
  EXPECT_TRUE(st.ok()) << st;
  if (actions != nullptr) *actions = world.actions();
  return trace;
}

std::vector<std::string> Names(const std::vector<RobotAction>& actions) {
  std::vector<std::string> out;
  for (const auto& a : actions)
    out.push_back(std::string(ActionName(a.kind)) + (a.object.empty() ? "" : "(" + a.object + ")"));
  return out;
}

TEST(agent_Agent, AttendsAsksLearnsExploresAndRequests) {
  std::vector<RobotAction> actions;
  RunMini(7, {{"o1", "red", 0.0, 0.0}, {"o2", "blue", 0.66, 0.6}}, {}, &actions);
  const auto names = Names(actions);
  ASSERT_GE(names.size(), 7U);
  EXPECT_EQ(names[0], "attend(o1)");
  EXPECT_EQ(names[1], "askThisOpen(o1)");  // nothing known yet: open question
  EXPECT_EQ(names[2], "update(o1)");
  EXPECT_EQ(actions[2].value, "red");
  EXPECT_EQ(names[3], "lookAround");  // o2 is out of view until the robot looks around
  auto find = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) - names.begin();
  };
  EXPECT_LT(find("attend(o2)"), static_cast<long>(names.size()));
  EXPECT_LT(find("update(o2)"), static_cast<long>(names.size()));
  EXPECT_GT(find("askForObject"), find("update(o2)"));  // introspection last
}

TEST(agent_Agent, AnswersTheTutorsQuestionAndQueuesTheSecond) {
  std::vector<RobotAction> actions;
  // Two questions arrive at once while the robot is busy: both get answered, in order.
  RunMini(3,
          {{"o1", "red", 0.0, 0.0}},
          {{15.0, "ask colour colour=red"}, {15.0, "ask colour colour=red"}},
          &actions);
  int answers = 0;
  for (const auto& a : actions)
    if (a.kind == ActionKind::kAnswerValue) {
      ++answers;
      EXPECT_EQ(a.object, "o1");
    }
  EXPECT_EQ(answers, 2);
}

TEST(agent_Agent, SameSeedSameTrace) {
  auto a = RunMini(11, {{"o1", "red", 0.0, 0.0}, {"o2", "blue", 0.66, 0.6}}, {});
  auto b = RunMini(11, {{"o1", "red", 0.0, 0.0}, {"o2", "blue", 0.66, 0.6}}, {});
  EXPECT_EQ(a, b);
  EXPECT_FALSE(a.empty());
}

TEST(agent_Agent, UnderstandsNothingWithoutCrashing) {
  std::vector<RobotAction> actions;
  RunMini(5, {{"o1", "red", 0.0, 0.0}}, {{2.0, "gibberish"}, {3.0, ""}}, &actions);
  EXPECT_FALSE(actions.empty());
}

}  // namespace
}  // namespace curio::agent
