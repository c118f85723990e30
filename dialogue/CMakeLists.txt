# SPDX-License-Identifier: MIT
# curio::dialogue — tutoring-language parser, lexicon, intention recognition by weighted abduction
# (the rules in data/intentions.kb) and realisation of the robot's intentions.
add_library(curio_dialogue
  src/types.cc
  src/lexicon.cc
  src/parser.cc
  src/interpret.cc
  src/realise.cc
  src/corpus.cc)
add_library(curio::dialogue ALIAS curio_dialogue)
target_include_directories(curio_dialogue PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_dialogue PUBLIC curio::core PRIVATE curio::abduction fmt::fmt
  curio::warnings)
# The intention rules are read at start-up from this folder (or $CURIO_DIALOGUE_DATA_DIR).
set(CURIO_DIALOGUE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH
    "Folder holding the dialogue intention rules (intentions.kb)")
target_compile_definitions(curio_dialogue PRIVATE
  CURIO_DIALOGUE_DATA_DIR="${CURIO_DIALOGUE_DATA_DIR}")
install(FILES data/intentions.kb DESTINATION share/curio/dialogue)
