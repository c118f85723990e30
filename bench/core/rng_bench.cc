// SPDX-License-Identifier: MIT
// Baseline: std::mt19937_64 with std::normal_distribution, in the same run as curio::Rng.
#include <benchmark/benchmark.h>

#include <random>

#include "curio/core/rng.h"

namespace {

void BM_Rng_Uniform(benchmark::State& state) {
  curio::Rng rng(42);
  for (auto _ : state) benchmark::DoNotOptimize(rng.Uniform());
}
BENCHMARK(BM_Rng_Uniform);

void BM_Rng_Normal(benchmark::State& state) {
  curio::Rng rng(42);
  for (auto _ : state) benchmark::DoNotOptimize(rng.Normal());
}
BENCHMARK(BM_Rng_Normal);

void BM_StdMt19937_Normal(benchmark::State& state) {
  std::mt19937_64 gen(42);
  std::normal_distribution<double> dist;
  for (auto _ : state) benchmark::DoNotOptimize(dist(gen));
}
BENCHMARK(BM_StdMt19937_Normal);

}  // namespace

BENCHMARK_MAIN();
