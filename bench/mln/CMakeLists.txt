# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_mln SOURCES mln_bench.cc LIBS curio::mln
  SMOKE_ARGS --benchmark_filter=BM_Binding --benchmark_min_time=0.001)
