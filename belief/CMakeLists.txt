# SPDX-License-Identifier: MIT
add_library(curio_belief
  src/belief.cc
  src/binder.cc
  src/fusion.cc
  src/fuzzy.cc
  src/graph.cc
  src/json_util.cc
  src/kde_bridge.cc
  src/mln_binder.cc
  src/reference.cc
  src/scene_io.cc
  src/store.cc)
add_library(curio::belief ALIAS curio_belief)
target_include_directories(curio_belief PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_belief PUBLIC curio::core curio::kde PRIVATE curio::mln Boost::boost curio::warnings)
if(CURIO_DOT_EXECUTABLE)
  set_source_files_properties(src/graph.cc PROPERTIES
    COMPILE_DEFINITIONS "CURIO_DOT_EXECUTABLE=\"${CURIO_DOT_EXECUTABLE}\"")
endif()
