# SPDX-License-Identifier: MIT
foreach(name status result file json rng text plot)
  curio_add_test(NAME core_${name}_test SOURCES ${name}_test.cc LIBS curio::core)
endforeach()
