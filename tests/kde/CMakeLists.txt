# SPDX-License-Identifier: MIT
foreach(name gaussian_mixture online_kde concept_learner dataset evaluation)
  curio_add_test(NAME kde_${name}_test SOURCES ${name}_test.cc LIBS curio::kde)
endforeach()
