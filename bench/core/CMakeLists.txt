# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_core SOURCES rng_bench.cc LIBS curio::core)
