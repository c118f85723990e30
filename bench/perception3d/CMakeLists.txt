# SPDX-License-Identifier: MIT
# curio's plane pop-out vs the PCL tutorial pipeline (VoxelGrid + SACSegmentation +
# EuclideanClusterExtraction) on the same frames in the same run.
curio_add_benchmark(NAME bench_perception3d SOURCES perception3d_bench.cc
  LIBS curio::perception3d curio::pcl
  SMOKE_ARGS --benchmark_min_time=0.001 --benchmark_repetitions=1 --benchmark_filter=Curio)
# Object-type recognition per SOI on a real frame (issue 11), brute force vs k-d tree matching.
curio_add_benchmark(NAME bench_types SOURCES types_bench.cc LIBS curio::perception3d
  SMOKE_ARGS --benchmark_min_time=0.001 --benchmark_repetitions=1 --benchmark_filter=Carton_BruteForce)
