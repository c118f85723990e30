add_library(curio_abduction
  src/logic.cc
  src/native_format.cc
  src/lisp_format.cc
  src/compile.cc
  src/state.cc
  src/abduce.cc
  src/continual.cc
  src/dot.cc
  src/synthetic.cc
  src/ilp.cc)
add_library(curio::abduction ALIAS curio_abduction)
target_include_directories(curio_abduction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_abduction PUBLIC curio::core PRIVATE curio::warnings fmt::fmt)

# Optional ILP back-end (curio/abduction/ilp.h) through GLPK (Debian libglpk-dev); without it
# SolveIlp returns Unsupported and the ILP tests skip.
option(CURIO_ABDUCTION_GLPK "Build the abduction ILP back-end with GLPK when it is found" ON)
if(CURIO_ABDUCTION_GLPK)
  find_path(GLPK_INCLUDE_DIR glpk.h)
  find_library(GLPK_LIBRARY glpk)
  if(GLPK_INCLUDE_DIR AND GLPK_LIBRARY)
    target_include_directories(curio_abduction SYSTEM PRIVATE ${GLPK_INCLUDE_DIR})
    target_link_libraries(curio_abduction PRIVATE ${GLPK_LIBRARY})
    target_compile_definitions(curio_abduction PRIVATE CURIO_HAVE_GLPK=1)
    message(STATUS "abduction: ILP back-end with GLPK (${GLPK_LIBRARY})")
  else()
    message(STATUS "abduction: GLPK not found; the ILP back-end is disabled")
  endif()
endif()
