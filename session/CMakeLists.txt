# SPDX-License-Identifier: MIT
# curio::session — recording format (reader, writer, validator), importers, the tabletop world
# simulator and the scripted tutor of the paper's §4.2 scenario.
add_library(curio_session
  src/json_lines.cc
  src/fields.cc
  src/recording.cc
  src/catalogue.cc
  src/render.cc
  src/texture.cc
  src/type_study.cc
  src/type_world.cc
  src/writer.cc
  src/validate.cc
  src/tutor.cc
  src/sim_world.cc
  src/simulate.cc
  src/import.cc
  src/replay.cc)
add_library(curio::session ALIAS curio_session)
# Only the agent's World interface (agent/include/curio/agent/world.h: plain structs and an
# abstract class, no out-of-line code) is used, so session takes the header and not the library.
target_include_directories(curio_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/agent/include)
target_link_libraries(curio_session
  PUBLIC curio::core curio::perception3d Eigen3::Eigen
  PRIVATE fmt::fmt curio::warnings)
# The ROS 1 bag importer is compiled only when Debian's rosbag is found. The ROS headers stay in one
# translation unit, src/import_rosbag.cc, built as C++17 (ROS 1's generated message headers need
# std::allocator<void>::rebind, gone in C++20) behind the plain interface of src/rosbag_io.h.
if(CURIO_HAVE_ROSBAG)
  add_library(curio_session_rosbag OBJECT src/import_rosbag.cc)
  set_target_properties(curio_session_rosbag PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(curio_session_rosbag PRIVATE curio::rosbag curio::warnings)
  target_sources(curio_session PRIVATE src/import_bag.cc)
  target_sources(curio_session PRIVATE $<TARGET_OBJECTS:curio_session_rosbag>)
  target_link_libraries(curio_session PRIVATE curio::rosbag)
  target_compile_definitions(curio_session PRIVATE CURIO_HAVE_ROSBAG=1)
endif()
