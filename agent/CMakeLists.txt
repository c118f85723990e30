# SPDX-License-Identifier: MIT
# curio::agent — goal generators, drives and attention filter, planner, executor, Table 5 checker.
# The default planning domain (data/george.domain) is compiled into the library so that the
# binary needs no data files; a domain file given at run time replaces it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/data/george.domain")
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/data/george.domain" CURIO_GEORGE_DOMAIN)
configure_file(src/george_domain.cc.in "${CMAKE_CURRENT_BINARY_DIR}/george_domain.cc" @ONLY)

add_library(curio_agent
  src/agent.cc
  src/checker.cc
  src/george.cc
  src/kde_models.cc
  src/learning.cc
  src/motivation.cc
  src/planner.cc
  src/policy.cc
  src/trace.cc
  src/world.cc
  "${CMAKE_CURRENT_BINARY_DIR}/george_domain.cc")
add_library(curio::agent ALIAS curio_agent)
target_include_directories(curio_agent PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_agent PUBLIC curio::core curio::kde PRIVATE Boost::boost curio::warnings)
# The dialogue layer interprets the tutor's words when it is built.
if(TARGET curio_dialogue)
  target_sources(curio_agent PRIVATE src/dialogue_interpreter.cc)
  target_link_libraries(curio_agent PUBLIC curio::dialogue)
  target_compile_definitions(curio_agent PUBLIC CURIO_AGENT_HAVE_DIALOGUE=1)
endif()
