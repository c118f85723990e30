# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_abduction SOURCES abduction_bench.cc LIBS curio::abduction
  SMOKE_ARGS --benchmark_filter=BM_Abduce_PlanRecognition/1 --benchmark_min_time=0.001)
