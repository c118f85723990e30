// SPDX-License-Identifier: MIT
// curio abduction speed on generated Ng & Mooney-sized plan-recognition KBs (about 180 rules,
// 10-15 observations per problem) at depths 1-3, and on a George-sized intention query.
// Counters: median_ms / max_ms per problem, optimal = problems solved to proven optimality.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"
#include "curio/abduction/synthetic.h"
#include "curio/core/timer.h"

namespace {

using namespace curio::abduction;

constexpr int kProblems = 10;
// Per-problem time limit; a problem that hits it counts as not proven optimal.
constexpr double kTimeLimitS = 1.0;

const PlanRecognitionSet& Set(bool variables) {
  static const PlanRecognitionSet constants = [] {
    PlanKbOptions o;
    o.seed = 1992;
    return *GeneratePlanRecognition(o, kProblems);
  }();
  static const PlanRecognitionSet vars = [] {
    PlanKbOptions o;
    o.seed = 1992;
    o.variable_entities = true;
    return *GeneratePlanRecognition(o, kProblems);
  }();
  return variables ? vars : constants;
}

void Report(benchmark::State& state, std::vector<double> ms, int optimal, std::size_t rules) {
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["max_ms"] = ms.back();
  state.counters["optimal"] = optimal;
  state.counters["problems"] = static_cast<double>(ms.size());
  state.counters["rules"] = static_cast<double>(rules);
}

void RunSet(benchmark::State& state, bool variables, bool enumerate) {
  const PlanRecognitionSet& set = Set(variables);
  AbductionOptions o;
  o.max_depth = static_cast<int>(state.range(0));
  o.time_limit_s = kTimeLimitS;
  std::vector<double> ms;
  int optimal = 0;
  for (auto _ : state) {
    ms.clear();
    optimal = 0;
    for (const Problem& p : set.problems) {
      curio::Timer t;
      if (enumerate) {
        auto all = EnumerateAllProofs(o, set.kb, p, 200'000);
        benchmark::DoNotOptimize(all);
        optimal += all.ok() ? 1 : 0;
      } else {
        auto r = Abduce(o, set.kb, p);
        benchmark::DoNotOptimize(r);
        optimal += (r.ok() && r->summary.proven_optimal) ? 1 : 0;
      }
      ms.push_back(t.ElapsedSeconds() * 1e3);
    }
  }
  Report(state, ms, optimal, set.kb.rules.size());
}

void BM_Abduce_PlanRecognition(benchmark::State& state) { RunSet(state, false, false); }
BENCHMARK(BM_Abduce_PlanRecognition)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Abduce_PlanRecognitionVariables(benchmark::State& state) { RunSet(state, true, false); }
BENCHMARK(BM_Abduce_PlanRecognitionVariables)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

// Baseline: exhaustive enumeration of every proof (Mini-TACITUS style), same semantics;
// "optimal" counts the problems it finished within 200000 proofs.
void BM_Enumerate_PlanRecognition(benchmark::State& state) { RunSet(state, false, true); }
BENCHMARK(BM_Enumerate_PlanRecognition)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

// A George-sized intention query: 24 rules, 5 observations ("The red object is a coke can").
void BM_Abduce_GeorgeIntention(benchmark::State& state) {
  const std::string dir = std::string(CURIO_SOURCE_DIR) + "/tests/data/abduction/";
  auto kb = ReadDocument(dir + "george_intentions.abd");
  auto obs = ReadDocument(dir + "george_utterances.abd");
  if (!kb.ok() || !obs.ok()) {
    state.SkipWithError("george data missing");
    return;
  }
  const Problem& p = obs->problems[static_cast<std::size_t>(state.range(0))];
  AbductionOptions o;
  bool optimal = true;
  for (auto _ : state) {
    auto r = Abduce(o, kb->kb, p);
    optimal = optimal && r.ok() && r->summary.proven_optimal;
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(p.name);
  state.counters["optimal"] = optimal ? 1 : 0;
  state.counters["rules"] = static_cast<double>(kb->kb.rules.size());
  state.counters["observations"] = static_cast<double>(p.observations.size());
}
BENCHMARK(BM_Abduce_GeorgeIntention)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
