# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
# C is enabled as well because PCL's config pulls in VTK, whose MPI target needs MPI::MPI_C.
project(curio VERSION 0.1.0 DESCRIPTION "Interactive continuous learning of categorical knowledge"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CURIO_BUILD_TESTS "Build the unit and integration tests" ON)
option(CURIO_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(CURIO_USE_CCACHE "Use ccache when it is installed" ON)
option(CURIO_BUILD_FUZZERS "Build the fuzz harnesses in fuzz/ (libFuzzer with clang, corpus replay otherwise)" OFF)
set(CURIO_SANITIZERS "" CACHE STRING "Semicolon list of sanitizers (address;undefined or thread)")
set(CURIO_FIXTURES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/fixtures"
    CACHE PATH "Folder with the shared real-data fixtures (rgbd/, mln/, uci/)")
cmake_path(ABSOLUTE_PATH CURIO_FIXTURES_DIR NORMALIZE)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CurioCcache)
include(CurioWarnings)
include(CurioSanitizers)
include(CurioDependencies)
include(CurioVersion)
include(CurioTesting)

# Libraries in dependency order (SYSTEM.md). A folder is added once it has real code.
set(CURIO_LIBRARIES core kde mln abduction perception3d belief dialogue agent session)
foreach(lib IN LISTS CURIO_LIBRARIES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt")
    add_subdirectory(${lib})
  endif()
endforeach()

add_subdirectory(cli)

if(CURIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CURIO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(CURIO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# format-check: clang-format in dry-run mode over every tracked C++ file.
find_program(CURIO_CLANG_FORMAT NAMES clang-format clang-format-14)
if(CURIO_CLANG_FORMAT)
  add_custom_target(format-check
    COMMAND git ls-files -z -- "*.h" "*.cc" | xargs -0 ${CURIO_CLANG_FORMAT} --dry-run --Werror
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    COMMENT "Checking C++ formatting with clang-format" VERBATIM)
  add_custom_target(format
    COMMAND git ls-files -z -- "*.h" "*.cc" | xargs -0 ${CURIO_CLANG_FORMAT} -i
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" VERBATIM)
endif()
