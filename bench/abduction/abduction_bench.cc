// SPDX-License-Identifier: MIT
// curio abduction speed on generated Ng & Mooney-sized plan-recognition KBs (about 180 rules,
// 10-15 observations per problem) at depths 1-3, and on a George-sized intention query.
// Counters: median_ms / max_ms = thread CPU time per problem (the machine is shared; wall time in
// median_wall_ms), optimal = problems solved to proven optimality within the time limit. The KB
// is compiled once per depth (CompiledKb) outside the timed region, as a client would.
#include <benchmark/benchmark.h>

#include <time.h>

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

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void Report(benchmark::State& state, const std::vector<double>& ms,
            const std::vector<double>& wall_ms, int optimal, std::size_t rules) {
  state.counters["median_ms"] = Median(ms);
  state.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
  state.counters["median_wall_ms"] = Median(wall_ms);
  state.counters["optimal"] = optimal;
  state.counters["problems"] = static_cast<double>(ms.size());
  state.counters["rules"] = static_cast<double>(rules);
}

void RunSet(benchmark::State& state, bool variables, bool enumerate) {
  const PlanRecognitionSet& set = Set(variables);
  AbductionOptions o;
  o.max_depth = static_cast<int>(state.range(0));
  o.time_limit_s = kTimeLimitS;
  auto compiled = CompiledKb::Compile(set.kb, o.max_depth);
  if (!compiled.ok()) {
    state.SkipWithError(compiled.error().message().c_str());
    return;
  }
  std::vector<double> ms;
  std::vector<double> wall_ms;
  int optimal = 0;
  for (auto _ : state) {
    ms.clear();
    wall_ms.clear();
    optimal = 0;
    for (const Problem& p : set.problems) {
      curio::Timer t;
      const double cpu0 = ThreadCpuSeconds();
      if (enumerate) {
        auto all = EnumerateAllProofs(o, set.kb, p, 200'000);
        benchmark::DoNotOptimize(all);
        optimal += all.ok() ? 1 : 0;
      } else {
        auto r = Abduce(o, *compiled, p);
        benchmark::DoNotOptimize(r);
        optimal += (r.ok() && r->summary.proven_optimal) ? 1 : 0;
      }
      ms.push_back((ThreadCpuSeconds() - cpu0) * 1e3);
      wall_ms.push_back(t.ElapsedSeconds() * 1e3);
    }
  }
  Report(state, ms, wall_ms, optimal, set.kb.rules.size());
}

void BM_Abduce_PlanRecognition(benchmark::State& state) { RunSet(state, false, false); }
BENCHMARK(BM_Abduce_PlanRecognition)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Abduce_PlanRecognitionVariables(benchmark::State& state) { RunSet(state, true, false); }
BENCHMARK(BM_Abduce_PlanRecognitionVariables)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

// Baseline: exhaustive enumeration of every proof (Mini-TACITUS style), same semantics;
// "optimal" counts the problems it finished within 200000 proofs.
void BM_Enumerate_PlanRecognition(benchmark::State& state) { RunSet(state, false, true); }
BENCHMARK(BM_Enumerate_PlanRecognition)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

// How promptly a search stops at its time limit (the unit tests check what it returns, not the
// wall time): depth-3 problems with a 2 ms limit; overshoot_ms = wall time beyond the limit,
// median and max over the problems that hit it (`hit`). The deadline is checked every 16 nodes.
void BM_Abduce_TimeLimitOvershoot(benchmark::State& state) {
  const PlanRecognitionSet& set = Set(false);
  AbductionOptions o;
  o.max_depth = 3;
  o.time_limit_s = 0.002;
  auto compiled = CompiledKb::Compile(set.kb, o.max_depth);
  if (!compiled.ok()) {
    state.SkipWithError(compiled.error().message().c_str());
    return;
  }
  std::vector<double> over_ms;
  for (auto _ : state) {
    over_ms.clear();
    for (const Problem& p : set.problems) {
      auto r = Abduce(o, *compiled, p);
      benchmark::DoNotOptimize(r);
      if (r.ok() && r->summary.termination == Termination::kTimeLimit)
        over_ms.push_back((r->summary.seconds - o.time_limit_s) * 1e3);
    }
  }
  state.counters["hit"] = static_cast<double>(over_ms.size());
  state.counters["problems"] = static_cast<double>(set.problems.size());
  if (!over_ms.empty()) {
    state.counters["median_overshoot_ms"] = Median(over_ms);
    state.counters["max_overshoot_ms"] = *std::max_element(over_ms.begin(), over_ms.end());
  }
}
BENCHMARK(BM_Abduce_TimeLimitOvershoot)->Unit(benchmark::kMillisecond)->Iterations(1);

// A George-sized intention query: 24 rules, 1-5 observations ("The red object is a coke can").
// Baseline: Abduce on the KnowledgeBase (validated and compiled on every call); Compiled: the
// same queries on one CompiledKb.
void GeorgeQuery(benchmark::State& state, bool compiled_kb) {
  const std::string dir = std::string(CURIO_SOURCE_DIR) + "/tests/data/abduction/";
  auto kb = ReadDocument(dir + "george_intentions.abd");
  auto obs = ReadDocument(dir + "george_utterances.abd");
  if (!kb.ok() || !obs.ok()) {
    state.SkipWithError("george data missing");
    return;
  }
  const Problem& p = obs->problems[static_cast<std::size_t>(state.range(0))];
  AbductionOptions o;
  auto compiled = CompiledKb::Compile(kb->kb, o.max_depth);
  if (!compiled.ok()) {
    state.SkipWithError(compiled.error().message().c_str());
    return;
  }
  bool optimal = true;
  for (auto _ : state) {
    auto r = compiled_kb ? Abduce(o, *compiled, p) : Abduce(o, kb->kb, p);
    optimal = optimal && r.ok() && r->summary.proven_optimal;
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(p.name);
  state.counters["optimal"] = optimal ? 1 : 0;
  state.counters["rules"] = static_cast<double>(kb->kb.rules.size());
  state.counters["observations"] = static_cast<double>(p.observations.size());
}
void BM_Abduce_GeorgeIntention(benchmark::State& state) { GeorgeQuery(state, false); }
BENCHMARK(BM_Abduce_GeorgeIntention)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);
void BM_Abduce_GeorgeIntentionCompiled(benchmark::State& state) { GeorgeQuery(state, true); }
BENCHMARK(BM_Abduce_GeorgeIntentionCompiled)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
