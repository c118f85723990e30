# SPDX-License-Identifier: MIT
# `bench_belief --eval` prints the binding accuracy table (10,000 cases); without it, Google
# Benchmark times one resolution per binder on a 6-object scene.
curio_add_benchmark(NAME bench_belief SOURCES bind_bench.cc LIBS curio::belief curio::core)
