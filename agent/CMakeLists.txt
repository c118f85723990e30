# SPDX-License-Identifier: MIT
# curio::agent — goal generators, drives and attention filter, planner, executor, Table 5 checker.
add_library(curio_agent
  src/planner.cc
  src/world.cc)
add_library(curio::agent ALIAS curio_agent)
target_include_directories(curio_agent PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_agent PUBLIC curio::core PRIVATE curio::warnings)
