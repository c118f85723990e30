add_library(curio_abduction
  src/logic.cc
  src/native_format.cc
  src/lisp_format.cc
  src/compile.cc
  src/state.cc
  src/abduce.cc
  src/continual.cc
  src/dot.cc
  src/synthetic.cc)
add_library(curio::abduction ALIAS curio_abduction)
target_include_directories(curio_abduction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_abduction PUBLIC curio::core PRIVATE curio::warnings fmt::fmt)
