# SPDX-License-Identifier: MIT
foreach(name recording validate world tutor simulate import replay)
  curio_add_test(NAME session_${name}_test SOURCES ${name}_test.cc LIBS curio::session curio::perception3d)
endforeach()
