# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_session SOURCES session_bench.cc LIBS curio::session curio::agent
  SMOKE_ARGS --benchmark_min_time=0.001 --benchmark_repetitions=1 --benchmark_filter=Render|Perceive)
