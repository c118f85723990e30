# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_kde SOURCES kde_bench.cc LIBS curio::kde
  SMOKE_ARGS --benchmark_filter=BM_OnlineKde_Update/2 --benchmark_min_time=0.001)
