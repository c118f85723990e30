# SPDX-License-Identifier: MIT
# Test suites are named belief_<file> so that `ctest -R '^belief'` selects exactly this library.
set(BELIEF_TESTS fuzzy binder fusion store scene_io kde_bridge)
curio_add_test(NAME belief_worked_example_test SOURCES worked_example_test.cc LIBS curio::belief)
foreach(name ${BELIEF_TESTS})
  curio_add_test(NAME belief_${name}_test SOURCES ${name}_test.cc LIBS curio::belief)
endforeach()
curio_add_test(NAME belief_mln_binder_test SOURCES mln_binder_test.cc LIBS curio::belief curio::mln)
if(TARGET curio)
  curio_add_test(NAME belief_cli_test SOURCES cli_test.cc LIBS curio::belief curio::test_support
    LABELS integration)
  target_compile_definitions(belief_cli_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(belief_cli_test curio)
endif()
