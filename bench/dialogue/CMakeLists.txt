# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_dialogue SOURCES dialogue_bench.cc LIBS curio::dialogue)
