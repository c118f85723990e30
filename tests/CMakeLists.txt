# SPDX-License-Identifier: MIT
# tests/<lib>/ mirrors each library; a folder is added when its library is built.
# Header-only helpers shared by the suites (tests/support/include/curio/testing/).
add_library(curio_test_support INTERFACE)
add_library(curio::test_support ALIAS curio_test_support)
target_include_directories(curio_test_support INTERFACE
  "${CMAKE_CURRENT_SOURCE_DIR}/support/include")
add_subdirectory(core)
add_subdirectory(cli)
foreach(lib IN LISTS CURIO_LIBRARIES)
  if(NOT lib STREQUAL "core" AND TARGET curio_${lib}
     AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt")
    add_subdirectory(${lib})
  endif()
endforeach()
add_subdirectory(reliability)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt")
  add_subdirectory(integration)
endif()
