// SPDX-License-Identifier: MIT
// Intention recognition per tutor utterance over the generated corpus (parse + abduction), with
// parsing alone as the baseline in the same binary; and realisation of a robot question.
// Run: build/h-dialogue/bench/bench_dialogue --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdio>

#include "curio/dialogue/corpus.h"
#include "curio/dialogue/dialogue.h"

namespace {

using namespace curio::dialogue;

constexpr int kCorpusSize = 1200;

struct Fixture {
  std::vector<CorpusItem> corpus;
  std::vector<DialogueState> prepared;  // one state per item, in its context
};

const Fixture& Get() {
  static const Fixture f = [] {
    Fixture x;
    auto corpus = GenerateCorpus({.seed = 20261213, .size = kCorpusSize});
    auto base = DialogueState::Create();
    if (!corpus.has_value() || !base.has_value()) {
      std::fprintf(stderr, "bench_dialogue: cannot set up: %s\n",
                   (corpus.has_value() ? base.error() : corpus.error()).ToString().c_str());
      std::abort();
    }
    x.corpus = std::move(corpus).value();
    for (const auto& item : x.corpus) {
      DialogueState s = *base;
      PrepareState(item, s);
      x.prepared.push_back(std::move(s));
    }
    return x;
  }();
  return f;
}

// Full recognition: tokenise, parse, build observations, least-cost proof, read back.
void BM_Interpret_Corpus(benchmark::State& st) {
  const Fixture& f = Get();
  std::vector<DialogueState> states = f.prepared;
  std::size_t i = 0;
  std::int64_t failures = 0;
  for (auto _ : st) {
    if (i == states.size()) {
      st.PauseTiming();
      states = f.prepared;
      i = 0;
      st.ResumeTiming();
    }
    auto r = Interpret(f.corpus[i].utterance, states[i]);
    failures += r.has_value() ? 0 : 1;
    benchmark::DoNotOptimize(r);
    ++i;
  }
  st.counters["not_understood"] = static_cast<double>(failures);
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Interpret_Corpus)->Unit(benchmark::kMicrosecond);

// CPU time of this thread in microseconds: unlike the wall clock it does not count the time the
// thread was preempted by the other jobs of a shared machine.
double ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// One pass over the whole corpus per iteration. Each utterance keeps its fastest time over the
// passes (thread CPU time: the intrinsic cost, without the cache and scheduler noise of a shared
// machine); the slowest utterance by that measure is reported, so the per-utterance bound is
// checked item by item, not on average.
void BM_Interpret_CorpusWorstCase(benchmark::State& st) {
  const Fixture& f = Get();
  std::vector<double> best(f.corpus.size(), 1e300);
  for (auto _ : st) {
    std::vector<DialogueState> states = f.prepared;
    for (std::size_t i = 0; i < states.size(); ++i) {
      const double t0 = ThreadCpuMicros();
      auto r = Interpret(f.corpus[i].utterance, states[i]);
      const double us = ThreadCpuMicros() - t0;
      benchmark::DoNotOptimize(r);
      best[i] = std::min(best[i], us);
    }
  }
  std::size_t worst = 0;
  for (std::size_t i = 1; i < best.size(); ++i)
    if (best[i] > best[worst]) worst = i;
  st.counters["worst_cpu_us"] = best[worst];
  st.counters["worst_item"] = static_cast<double>(worst);
  st.SetLabel(f.corpus[worst].template_name + ": " + f.corpus[worst].utterance);
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(f.corpus.size()));
}
BENCHMARK(BM_Interpret_CorpusWorstCase)->Unit(benchmark::kMillisecond);

// Baseline: the parser alone (no abduction).
void BM_Parse_Corpus(benchmark::State& st) {
  const Fixture& f = Get();
  std::size_t i = 0;
  for (auto _ : st) {
    auto r = ParseUtterance(f.corpus[i].utterance, f.prepared[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) % f.corpus.size();
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Parse_Corpus)->Unit(benchmark::kMicrosecond);

// Realisation of "Is the Pepsi can blue?" (reference choice by abduction).
void BM_Realise_AskThisPolar(benchmark::State& st) {
  const Fixture& f = Get();
  DialogueState s = f.prepared.front();
  const RobotIntention in{.act = RobotAct::kAskThisPolar,
                          .feature = ConceptSet::kColour,
                          .value = "blue",
                          .target = ObjectView{"o2", {{ConceptSet::kType, "pepsi can", 0.8}}},
                          .distractors = {ObjectView{"o3", {{ConceptSet::kType, "mug", 0.7}}}}};
  for (auto _ : st) {
    auto r = Realise(in, s);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Realise_AskThisPolar)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
