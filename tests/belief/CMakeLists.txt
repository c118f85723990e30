# SPDX-License-Identifier: MIT
# Test suites are named belief_<file> so that `ctest -R '^belief'` selects exactly this library.
set(BELIEF_TESTS fuzzy binder fusion store)
foreach(name ${BELIEF_TESTS})
  curio_add_test(NAME belief_${name}_test SOURCES ${name}_test.cc LIBS curio::belief)
endforeach()
