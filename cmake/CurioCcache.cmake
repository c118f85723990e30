# SPDX-License-Identifier: MIT
# Use ccache as the compiler launcher when it is installed (rebuilds and CI re-runs get cheaper).
if(CURIO_USE_CCACHE)
  find_program(CURIO_CCACHE_PROGRAM ccache)
  if(CURIO_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER "${CURIO_CCACHE_PROGRAM}")
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CURIO_CCACHE_PROGRAM}")
    message(STATUS "curio: using ccache at ${CURIO_CCACHE_PROGRAM}")
  endif()
endif()
