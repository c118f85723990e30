# SPDX-License-Identifier: MIT
# Fuzz harnesses, one per reader (docs/reliability.md). Each <name>_fuzz.cc defines
# LLVMFuzzerTestOneInput. With CURIO_FUZZ_ENGINE=libfuzzer (the `fuzz` preset: clang,
# -fsanitize=fuzzer-no-link,address,undefined on every curio target) the harness links libFuzzer;
# otherwise it links replay_main.cc, which runs every file given on the command line once.
# Either way ctest replays corpus/<name>/ and regressions/<name>/ (label fuzz-replay).
set(CURIO_FUZZ_ENGINE "replay" CACHE STRING "libfuzzer (clang only) or replay (corpus replay driver)")
set_property(CACHE CURIO_FUZZ_ENGINE PROPERTY STRINGS replay libfuzzer)
if(CURIO_FUZZ_ENGINE STREQUAL "libfuzzer" AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CURIO_FUZZ_ENGINE=libfuzzer needs clang (use the fuzz preset)")
endif()

enable_testing()
add_custom_target(fuzz)
if(NOT CURIO_FUZZ_ENGINE STREQUAL "libfuzzer")
  # Compiled once and linked into every harness.
  add_library(curio_fuzz_replay STATIC replay_main.cc)
  target_link_libraries(curio_fuzz_replay PRIVATE curio::warnings curio::sanitizers)
endif()
set(CURIO_FUZZ_HARNESSES "")

# curio_add_fuzzer(NAME <name> LIBS <targets...>) builds <name>_fuzz from <name>_fuzz.cc.
function(curio_add_fuzzer)
  cmake_parse_arguments(ARG "" "NAME" "LIBS" ${ARGN})
  set(_exe ${ARG_NAME}_fuzz)
  add_executable(${_exe} ${ARG_NAME}_fuzz.cc)
  target_include_directories(${_exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${_exe} PRIVATE ${ARG_LIBS} curio::warnings)
  set(_dirs "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${ARG_NAME}")
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${ARG_NAME}")
    list(APPEND _dirs "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${ARG_NAME}")
  endif()
  if(CURIO_FUZZ_ENGINE STREQUAL "libfuzzer")
    target_link_options(${_exe} PRIVATE -fsanitize=fuzzer)
    # -runs=0: execute every input of the folders once, no mutation.
    add_test(NAME fuzz_replay_${ARG_NAME} COMMAND ${_exe} -runs=0 ${_dirs})
  else()
    target_link_libraries(${_exe} PRIVATE curio_fuzz_replay)
    add_test(NAME fuzz_replay_${ARG_NAME} COMMAND ${_exe} ${_dirs})
  endif()
  set_tests_properties(fuzz_replay_${ARG_NAME} PROPERTIES LABELS fuzz-replay TIMEOUT 120
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(fuzz ${_exe})
  set(CURIO_FUZZ_HARNESSES ${CURIO_FUZZ_HARNESSES} ${ARG_NAME} PARENT_SCOPE)
endfunction()

curio_add_fuzzer(NAME mln LIBS curio::mln)
curio_add_fuzzer(NAME abduction LIBS curio::abduction)
curio_add_fuzzer(NAME kde LIBS curio::kde)
curio_add_fuzzer(NAME session LIBS curio::session)
curio_add_fuzzer(NAME perception3d_pcd LIBS curio::perception3d)
curio_add_fuzzer(NAME perception3d_image LIBS curio::perception3d)
curio_add_fuzzer(NAME perception3d_intrinsics LIBS curio::perception3d)
curio_add_fuzzer(NAME dialogue LIBS curio::dialogue)
curio_add_fuzzer(NAME dialogue_interpret LIBS curio::dialogue)
curio_add_fuzzer(NAME belief LIBS curio::belief)
curio_add_fuzzer(NAME agent LIBS curio::agent)

# fuzz-run: every harness for CURIO_FUZZ_SECONDS seconds (scripts/fuzz; libFuzzer builds only).
set(CURIO_FUZZ_SECONDS 60 CACHE STRING "Seconds per harness for the fuzz-run target")
if(CURIO_FUZZ_ENGINE STREQUAL "libfuzzer")
  add_custom_target(fuzz-run
    COMMAND ${CMAKE_COMMAND} -E env CURIO_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}
            "${PROJECT_SOURCE_DIR}/scripts/fuzz" ${CURIO_FUZZ_SECONDS} ${CURIO_FUZZ_HARNESSES}
    DEPENDS fuzz USES_TERMINAL
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" COMMENT "Running every fuzz harness")
endif()
