// SPDX-License-Identifier: MIT
// The agent loop in a small closed-loop world: a table of objects with one-dimensional colour
// features, a tutor that answers from the truth, and an interpreter of a machine-readable form of
// the tutor's acts. Checks the behaviour of paper §3 end to end and determinism.
#include "curio/agent/agent.h"

#include <gtest/gtest.h>

#include <algorithm>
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
  std::string said = "";  // what the tutor answers about its colour, when not the truth (a noisy tutor)
};

// Closed loop: the tutor answers every question 1 s later; "questions" scheduled by time.
class MiniWorld : public World {
 public:
  MiniWorld(std::vector<MiniObject> objects, std::uint64_t seed)
      : objects_(std::move(objects)), rng_(seed) {}
  void Schedule(double t, std::string text) {
    // In time order (stable), so that a reply is not held back behind a later scripted line.
    auto it = std::upper_bound(script_.begin(), script_.end(), t, [](double x, const auto& u) {
      return x < u.time;
    });
    script_.insert(it, {t, std::move(text), 0});
  }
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
    const std::string said = o == nullptr ? "" : (o->said.empty() ? o->colour : o->said);
    if (a.kind == ActionKind::kAskThisOpen && o != nullptr)
      Schedule(now_ + 1.0, "answer colour " + said);
    // A wrong answer is corrected, as a tutor does ("No. It is red.").
    if (a.kind == ActionKind::kAnswerValue && o != nullptr && a.value != o->colour)
      Schedule(now_ + 1.0, "correct colour " + o->colour);
    if (a.kind == ActionKind::kAskThisPolar && o != nullptr)
      Schedule(now_ + 1.0, said == a.value ? "yes" : "correct colour " + said);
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
// "ask colour colour=red" (askValue about the object whose colour is red) |
// "askthis colour" (about the object in view).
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
    } else if (w == "askthis") {
      a.kind = TutorAct::Kind::kAskOpen;
      in >> a.concept_name;  // "What colour is this?": the object in view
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

// KdeModels that log every Learn / Unlearn as "learn colour red" / "unlearn colour blue".
class LoggingModels : public KdeModels {
 public:
  explicit LoggingModels(std::vector<std::string>* log) : log_(log) {}
  Status Learn(const std::string& c, const std::vector<double>& x, const std::string& v) override {
    log_->push_back("learn " + c + " " + v);
    return KdeModels::Learn(c, x, v);
  }
  Status Unlearn(const std::string& c, const std::vector<double>& x, const std::string& v) override {
    log_->push_back("unlearn " + c + " " + v);
    return KdeModels::Unlearn(c, x, v);
  }

 private:
  std::vector<std::string>* log_;
};

std::vector<std::string> RunMini(std::uint64_t seed,
                                 std::vector<MiniObject> objects,
                                 std::vector<std::pair<double, std::string>> script,
                                 std::vector<RobotAction>* actions = nullptr,
                                 std::vector<std::string>* model_log = nullptr,
                                 std::map<std::string, std::string>* recognised = nullptr) {
  const std::vector<MiniObject> truth = objects;
  MiniWorld world(std::move(objects), seed);
  for (auto& [t, s] : script) world.Schedule(t, s);
  AgentOptions options;
  options.views = {{0.6, 0.6}, {0.0, 0.6}, {-0.6, 0.6}};
  std::vector<std::string> ignored;
  auto agent = Agent::Create(options,
                             std::make_unique<LoggingModels>(model_log ? model_log : &ignored),
                             std::make_unique<MachineInterpreter>());
  EXPECT_TRUE(agent.ok()) << agent.error();
  std::vector<std::string> trace;
  Status st = agent->Run(world, [&](const TraceRecord& r) { trace.push_back(TraceLine(r)); });
  EXPECT_TRUE(st.ok()) << st;
  if (actions != nullptr) *actions = world.actions();
  if (recognised != nullptr)
    for (const auto& m : truth) {
      auto r = agent->models().Recognise("colour", {m.hue});
      EXPECT_TRUE(r.ok());
      if (r.ok()) (*recognised)[m.id] = r->Top().first;
    }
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
  // Idle again after the request (nobody brings an object): the robot looks around and asks
  // again once the cooldown is over. (The cooldown used to fail the motive's planning, which
  // made "show" impossible for good: one request per run.)
  EXPECT_GE(std::count(names.begin(), names.end(), "askForObject"), 2);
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

TEST(agent_Agent, CorrectionAfterAWrongAnswerUnlearnsTheWrongValueAndLearnsTheRightOne) {
  // The tutor misnames o1 (truly yellow) as "red" when the robot asks; the robot learns red. At
  // 30 s the tutor asks "What colour is this?"; the robot answers "red"; the tutor corrects it
  // ("No. It is yellow."): the robot unlearns red from o1's sample and learns yellow, and then
  // recognises o1 as yellow.
  std::vector<RobotAction> actions;
  std::vector<std::string> log;
  std::map<std::string, std::string> recognised;
  RunMini(9,
          {{"o1", "yellow", 0.16, 0.0, "red"}},
          {{30.0, "askthis colour"}},
          &actions,
          &log,
          &recognised);
  const auto names = Names(actions);
  auto at = [&](ActionKind k, const std::string& value, std::size_t from = 0) {
    for (std::size_t i = from; i < actions.size(); ++i)
      if (actions[i].kind == k && actions[i].value == value) return i;
    return actions.size();
  };
  const std::size_t learn_red = at(ActionKind::kUpdate, "red");
  const std::size_t answer_red = at(ActionKind::kAnswerValue, "red");
  ASSERT_LT(learn_red, answer_red) << testing::PrintToString(names);
  const std::size_t unlearn_red = at(ActionKind::kUnlearn, "red", answer_red);
  ASSERT_LT(unlearn_red, actions.size()) << testing::PrintToString(names);
  EXPECT_EQ(actions[unlearn_red].object, "o1");
  EXPECT_EQ(actions[unlearn_red].concept_name, "colour");
  // Both follow the correction; their order is the planner's (equal costs), the end state is one.
  const std::size_t learn_yellow = at(ActionKind::kUpdate, "yellow", answer_red);
  ASSERT_LT(learn_yellow, actions.size()) << testing::PrintToString(names);
  EXPECT_EQ(actions[learn_yellow].object, "o1");
  // The models saw exactly that: learn red, then unlearn red and learn yellow.
  ASSERT_EQ(log.size(), 3U) << testing::PrintToString(log);
  EXPECT_EQ(log[0], "learn colour red");
  EXPECT_TRUE(std::is_permutation(log.begin() + 1, log.end(),
                                  std::vector<std::string>{"unlearn colour red",
                                                           "learn colour yellow"}.begin()))
      << testing::PrintToString(log);
  EXPECT_EQ(recognised.at("o1"), "yellow");
}

TEST(agent_Agent, UnderstandsNothingWithoutCrashing) {
  std::vector<RobotAction> actions;
  RunMini(5, {{"o1", "red", 0.0, 0.0}}, {{2.0, "gibberish"}, {3.0, ""}}, &actions);
  EXPECT_FALSE(actions.empty());
}

}  // namespace
}  // namespace curio::agent
