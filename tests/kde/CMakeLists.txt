# SPDX-License-Identifier: MIT
foreach(name gaussian_mixture online_kde concept_learner dataset evaluation)
  curio_add_test(NAME kde_${name}_test SOURCES ${name}_test.cc LIBS curio::kde)
endforeach()
# The `curio kde` command file, run through the real CLI framework without linking every other
# library into the test.
curio_add_test(NAME kde_cli_test
  SOURCES cli_test.cc ${PROJECT_SOURCE_DIR}/cli/commands/kde.cc
  LIBS curio::kde curio::cli_framework fmt::fmt LABELS integration)
