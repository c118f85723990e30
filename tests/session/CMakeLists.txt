# SPDX-License-Identifier: MIT
foreach(name recording validate world tutor simulate import replay noise perception)
  curio_add_test(NAME session_${name}_test SOURCES ${name}_test.cc LIBS curio::session curio::perception3d)
endforeach()
# The ROS 1 bag importer exists only when Debian's rosbag was found (cmake/CurioDependencies.cmake).
if(CURIO_HAVE_ROSBAG)
  curio_add_test(NAME session_import_rosbag_test SOURCES import_rosbag_test.cc
    LIBS curio::session fmt::fmt)
endif()
# The closed loop with view-based type models (issue 11) needs the agent with its kde models and
# the dialogue interpreter.
if(TARGET curio_dialogue)
  curio_add_test(NAME session_type_world_test SOURCES type_world_test.cc
    LIBS curio::session curio::agent LABELS integration)
endif()
