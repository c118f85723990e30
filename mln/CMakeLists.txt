# SPDX-License-Identifier: MIT
add_library(curio_mln
  src/lexer.cc
  src/model.cc
  src/grounding.cc
  src/problem.cc
  src/inference.cc
  src/engine.cc
  src/learning.cc)
add_library(curio::mln ALIAS curio_mln)
target_include_directories(curio_mln PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_mln PUBLIC curio::core Eigen3::Eigen PRIVATE curio::warnings fmt::fmt Ceres::ceres)
