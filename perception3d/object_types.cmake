# SPDX-License-Identifier: MIT
# Object types (issue 11): view-based 3D models with SIFT (OpenCV) and SHOT (PCL) features,
# bundle adjustment (Ceres on SuiteSparse) and self-knowledge measures. Included by
# perception3d/CMakeLists.txt; kept in its own file so the attention pipeline's list stays short.
target_sources(curio_perception3d PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/object_model.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/object_knowledge.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/object_model_io.cc)
target_link_libraries(curio_perception3d PRIVATE Ceres::ceres)
