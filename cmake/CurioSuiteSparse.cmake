# SPDX-License-Identifier: MIT
# SuiteSparse 5.12 on Debian 12 ships no CMake config: wrap CHOLMOD as SuiteSparse::cholmod.
if(NOT TARGET SuiteSparse::cholmod)
  find_path(CURIO_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
  find_library(CURIO_CHOLMOD_LIBRARY cholmod REQUIRED)
  find_library(CURIO_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
  add_library(SuiteSparse::cholmod UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::cholmod PROPERTIES
    IMPORTED_LOCATION "${CURIO_CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CURIO_CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${CURIO_SUITESPARSECONFIG_LIBRARY}")
  message(STATUS "curio: CHOLMOD ${CURIO_CHOLMOD_LIBRARY}")
endif()
