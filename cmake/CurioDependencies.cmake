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

# ROS 1 bags (optional): Debian's rosbag_storage (rosbag::Bag / rosbag::View) and the sensor_msgs
# and std_msgs headers. Its pkg-config files are broken on Debian 12 (pluginlib.pc is missing), so
# the headers and libraries are found directly. CURIO_HAVE_ROSBAG tells whether curio::rosbag
# exists; session links it PRIVATE into the one translation unit of the bag importer. The generated
# message headers use std::allocator<void>::rebind, removed in C++20: that unit is C++17.
set(CURIO_HAVE_ROSBAG OFF)
find_path(CURIO_ROSBAG_INCLUDE_DIR rosbag/view.h)
find_path(CURIO_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
find_path(CURIO_STD_MSGS_INCLUDE_DIR std_msgs/String.h)
find_path(CURIO_ROSCPP_CORE_INCLUDE_DIR ros/serialization.h)
# rosbag/bag.h includes pluginlib, which Debian installs ROS 2 style (include/<pkg>/<pkg>/...).
set(_curio_rosbag_nested)
foreach(_hdr pluginlib/class_loader.hpp class_loader/class_loader.hpp rcutils/allocator.h
    rcpputils/env.hpp ament_index_cpp/get_package_prefix.hpp)
  get_filename_component(_pkg ${_hdr} DIRECTORY)
  find_path(CURIO_ROSBAG_INCLUDE_${_pkg} ${_hdr} PATH_SUFFIXES ${_pkg})
  list(APPEND _curio_rosbag_nested CURIO_ROSBAG_INCLUDE_${_pkg})
endforeach()
set(_curio_rosbag_libs)
foreach(_lib rosbag_storage roslz4 roscpp_serialization rostime cpp_common console_bridge)
  find_library(CURIO_ROSBAG_LIB_${_lib} ${_lib})
  list(APPEND _curio_rosbag_libs CURIO_ROSBAG_LIB_${_lib})
endforeach()
set(_curio_rosbag_found ON)
foreach(_var CURIO_ROSBAG_INCLUDE_DIR CURIO_SENSOR_MSGS_INCLUDE_DIR CURIO_STD_MSGS_INCLUDE_DIR
    CURIO_ROSCPP_CORE_INCLUDE_DIR ${_curio_rosbag_nested} ${_curio_rosbag_libs})
  if(NOT ${_var})
    set(_curio_rosbag_found OFF)
  endif()
endforeach()
if(_curio_rosbag_found)
  set(CURIO_HAVE_ROSBAG ON)
  if(NOT TARGET curio::rosbag)
    add_library(curio_rosbag INTERFACE)
    add_library(curio::rosbag ALIAS curio_rosbag)
    target_include_directories(curio_rosbag SYSTEM INTERFACE ${CURIO_ROSBAG_INCLUDE_DIR}
      ${CURIO_SENSOR_MSGS_INCLUDE_DIR} ${CURIO_STD_MSGS_INCLUDE_DIR} ${CURIO_ROSCPP_CORE_INCLUDE_DIR})
    foreach(_var ${_curio_rosbag_nested})
      target_include_directories(curio_rosbag SYSTEM INTERFACE ${${_var}})
    endforeach()
    foreach(_var ${_curio_rosbag_libs})
      target_link_libraries(curio_rosbag INTERFACE ${${_var}})
    endforeach()
  endif()
  message(STATUS "curio: ROS 1 bag import enabled (${CURIO_ROSBAG_LIB_rosbag_storage})")
else()
  message(STATUS "curio: ROS 1 bag import disabled (install librosbag-storage-dev, "
    "libsensor-msgs-dev, libstd-msgs-dev: scripts/install-deps)")
endif()

find_program(CURIO_DOT_EXECUTABLE dot)
