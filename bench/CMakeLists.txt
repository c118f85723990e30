# SPDX-License-Identifier: MIT
# Benchmarks: bench/<lib>/ per library (Google Benchmark, BM_<Unit>_<Case>, medians printed,
# the baseline run in the same binary). Each bench_<name> also gets a ctest smoke test (label
# bench-smoke) that runs one short repetition, so CI notices a benchmark that no longer runs;
# timings are never checked by tests.
function(curio_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;SMOKE_ARGS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} benchmark::benchmark curio::warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE CURIO_FIXTURES_DIR="${CURIO_FIXTURES_DIR}"
    CURIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  if(CURIO_BUILD_TESTS)
    if(NOT ARG_SMOKE_ARGS)
      set(ARG_SMOKE_ARGS --benchmark_min_time=0.001 --benchmark_repetitions=1)
    endif()
    add_test(NAME ${ARG_NAME}.smoke COMMAND ${ARG_NAME} ${ARG_SMOKE_ARGS})
    set_tests_properties(${ARG_NAME}.smoke PROPERTIES LABELS "bench-smoke" TIMEOUT 300)
  endif()
endfunction()

foreach(lib IN LISTS CURIO_LIBRARIES)
  if(TARGET curio_${lib} AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt")
    add_subdirectory(${lib})
  endif()
endforeach()
