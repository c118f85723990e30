# SPDX-License-Identifier: MIT
configure_file(src/version.cc.in "${CMAKE_CURRENT_BINARY_DIR}/version.cc" @ONLY)

add_library(curio_core
  src/file.cc
  src/json.cc
  src/log.cc
  src/plot.cc
  src/rng.cc
  src/status.cc
  src/text.cc
  "${CMAKE_CURRENT_BINARY_DIR}/version.cc")
add_library(curio::core ALIAS curio_core)
target_include_directories(curio_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(curio_core PUBLIC cxx_std_20)
# json.h and log.h expose nlohmann and spdlog (and through it fmt) in their public API.
target_link_libraries(curio_core
  PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
  # Sanitizer flags propagate to every target that links core (that is, all of curio).
  curio::sanitizers
  PRIVATE curio::warnings)
