# SPDX-License-Identifier: MIT
# Every dependency comes from Debian 12's packages, found with its version. Heavy ones (PCL, OpenCV,
# Ceres) are found here once but linked only by the libraries that need them.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)  # Boost.Graph is header-only.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
include(CurioSuiteSparse)
if(CURIO_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
endif()
if(CURIO_BUILD_BENCHMARKS)
  find_package(benchmark 1.7 REQUIRED)
endif()

# PCL drags in VTK, OpenNI and many Boost components; wrap it as one imported target, linked
# PRIVATE by perception3d only. Its "png/pcap features disabled" warnings are harmless.
find_package(PCL 1.13 QUIET REQUIRED COMPONENTS common io search kdtree sample_consensus
  segmentation features filters octree)
if(NOT TARGET curio::pcl)
  add_library(curio_pcl INTERFACE)
  add_library(curio::pcl ALIAS curio_pcl)
  target_include_directories(curio_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(curio_pcl INTERFACE ${PCL_LIBRARIES})
  target_compile_definitions(curio_pcl INTERFACE ${PCL_DEFINITIONS})
endif()

find_program(CURIO_DOT_EXECUTABLE dot)
