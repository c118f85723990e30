# SPDX-License-Identifier: MIT
# The git hash is read at configure time and written to a generated .cc, so touching a source file
# never rebuilds more than that file.
find_package(Git QUIET)
set(CURIO_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    OUTPUT_VARIABLE _curio_hash OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _curio_hash)
    set(CURIO_GIT_HASH "${_curio_hash}")
  endif()
endif()
