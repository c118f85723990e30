# SPDX-License-Identifier: MIT
# curio_add_test(NAME <name> SOURCES <files...> LIBS <targets...> [LABELS unit|integration|slow])
# builds one gtest executable per test file and registers its cases with gtest_discover_tests.
# Every test gets CURIO_FIXTURES_DIR (shared real data), CURIO_TEST_DATA_DIR (tests/data) and
# CURIO_TEST_OUTPUT_DIR (a folder in the build tree) as compile definitions.
include(GoogleTest)
function(curio_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
    curio::warnings curio::sanitizers)
  set(_out "${CMAKE_BINARY_DIR}/test-output/${ARG_NAME}")
  file(MAKE_DIRECTORY "${_out}")
  target_compile_definitions(${ARG_NAME} PRIVATE
    CURIO_FIXTURES_DIR="${CURIO_FIXTURES_DIR}"
    CURIO_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    CURIO_TEST_OUTPUT_DIR="${_out}"
    CURIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${ARG_NAME}
    PROPERTIES LABELS "${ARG_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()
