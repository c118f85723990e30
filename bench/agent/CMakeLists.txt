# SPDX-License-Identifier: MIT
curio_add_benchmark(NAME bench_agent SOURCES agent_bench.cc LIBS curio::agent)
