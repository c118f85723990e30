// SPDX-License-Identifier: MIT
// Speed of the agent: planning a George answer (A* with h_max vs blind search, the baseline in
// the same binary) and one agent cycle (observe 30 Hz percepts, motivate, plan, act) on a
// three-object world, to compare with the 33 ms a 30 Hz recording allows per frame.
#include <benchmark/benchmark.h>

#include <cmath>
#include <deque>

#include "curio/agent/agent.h"
#include "curio/agent/george.h"
#include "curio/agent/kde_models.h"
#include "curio/core/rng.h"

namespace curio::agent {
namespace {

ObjectState Obj(const std::string& id, const std::string& colour, const std::string& type) {
  ObjectState o;
  o.id = id;
  o.visible = true;
  o.analysed = true;
  o.recognition["colour"].ranked = {{colour, 0.9}};
  o.recognition["type"].ranked = {{type, 0.8}};
  o.recognition["shape"].ranked = {{"compact", 0.8}};
  for (auto& [c, r] : o.recognition) r.unknown = 0.05;
  return o;
}

void PlanAnswer(benchmark::State& state, Heuristic h) {
  AgentBeliefs b;
  b.objects = {Obj("o1", "yellow", "mug"), Obj("o2", "yellow", "mug"), Obj("o3", "red", "box")};
  TutorQuestion q;
  q.id = "q1";
  q.concept_name = "shape";
  q.candidates = {{"o1", 0.5}, {"o2", 0.5}};
  b.questions = {q};
  Motive m;
  m.kind = MotiveKind::kAnswerQuestion;
  m.key = "answer:q1";
  m.question = "q1";
  auto domain = GeorgeDomain();
  PlannerOptions po;
  po.heuristic = h;
  for (auto _ : state) {
    auto p = BuildProblem(m, b, Thresholds{});
    auto task = Ground(*domain, *p);
    auto plan = FindPlan(*task, po);
    benchmark::DoNotOptimize(plan);
  }
}
void BM_Plan_AnswerByPointing_HMax(benchmark::State& s) { PlanAnswer(s, Heuristic::kHMax); }
void BM_Plan_AnswerByPointing_Blind(benchmark::State& s) { PlanAnswer(s, Heuristic::kBlind); }
BENCHMARK(BM_Plan_AnswerByPointing_HMax);
BENCHMARK(BM_Plan_AnswerByPointing_Blind);

// Open-loop world delivering percepts of three objects at 30 Hz and a tutor line every 5 s.
class FrameWorld : public World {
 public:
  double Now() const override { return now_; }
  Result<Observation> Observe() override {
    now_ += 1.0 / 30.0;
    Observation o;
    o.time = now_;
    o.percepts_given = true;
    const char* colours[] = {"red", "green", "blue"};
    for (int i = 0; i < 3; ++i) {
      Percept p;
      p.id = "o" + std::to_string(i + 1);
      p.direction = {0.1 * (i - 1), 0.6};
      p.foveated = i == 1;
      p.features["colour"] = {0.3 * i + rng_.Normal(0.0, 0.02), 0.5, 0.5};
      o.percepts.push_back(p);
    }
    if (now_ - last_line_ > 5.0) {
      last_line_ = now_;
      o.utterances.push_back({now_, std::string("teach colour ") + colours[line_++ % 3], 0});
    }
    return o;
  }
  Result<ActionResult> Execute(const RobotAction&) override {
    return ActionResult{ActionOutcome::kSucceeded, 0.0, ""};
  }
  bool Finished() const override { return false; }
  bool ClosedLoop() const override { return false; }

 private:
  double now_ = 0.0, last_line_ = 0.0;
  int line_ = 0;
  Rng rng_{1};
};

class Teach : public Interpreter {
 public:
  Result<std::vector<TutorAct>> Interpret(const std::string& text,
                                          const std::optional<RobotAction>&) override {
    TutorAct a;
    a.kind = TutorAct::Kind::kTeach;
    a.concept_name = "colour";
    a.value = text.substr(text.rfind(' ') + 1);
    return std::vector<TutorAct>{a};
  }
};

void BM_Agent_CycleAt30Hz(benchmark::State& state) {
  FrameWorld world;
  auto agent =
      Agent::Create(AgentOptions{}, std::make_unique<KdeModels>(), std::make_unique<Teach>());
  for (auto _ : state) {
    Status s = agent->Step(world, nullptr);
    benchmark::DoNotOptimize(s);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Agent_CycleAt30Hz)->Iterations(3000);

}  // namespace
}  // namespace curio::agent

BENCHMARK_MAIN();
