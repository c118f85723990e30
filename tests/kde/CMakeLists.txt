# SPDX-License-Identifier: MIT
foreach(name gaussian_mixture online_kde concept_learner dataset evaluation)
  curio_add_test(NAME kde_${name}_test SOURCES ${name}_test.cc LIBS curio::kde)
endforeach()
# The `curio kde` command file, run through the real CLI framework without linking every other
# library into the test.
curio_add_test(NAME kde_cli_test
  SOURCES cli_test.cc ${PROJECT_SOURCE_DIR}/cli/commands/kde.cc
  LIBS curio::kde curio::cli_framework curio::test_support fmt::fmt LABELS integration)
# `curio kde fit` killed with SIGKILL and resumed: needs the real binary.
if(TARGET curio)
  curio_add_test(NAME kde_fit_resume_test SOURCES fit_resume_test.cc LIBS curio::core curio::test_support
    LABELS integration)
  target_compile_definitions(kde_fit_resume_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(kde_fit_resume_test curio)
endif()
