# SPDX-License-Identifier: MIT
# perception3d: plane pop-out attention on organized RGB-D clouds. PCL and OpenCV are private
# (used in src/ only; public headers expose Eigen and curio types).
add_library(curio_perception3d
  src/image.cc
  src/pcd_io.cc
  src/image_io.cc
  src/intrinsics_io.cc
  src/grid.cc
  src/hull.cc
  src/colour.cc
  src/plane.cc
  src/soi.cc
  src/split.cc
  src/refine.cc
  src/evaluation.cc
  src/pipeline.cc
  src/debug_image.cc
  src/tracking.cc
  src/features.cc
  src/colour_segmentation.cc)
add_library(curio::perception3d ALIAS curio_perception3d)
target_include_directories(curio_perception3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_perception3d
  PUBLIC curio::core Eigen3::Eigen
  PRIVATE curio::pcl ${OpenCV_LIBS} fmt::fmt curio::warnings)
include(${CMAKE_CURRENT_SOURCE_DIR}/object_types.cmake)
