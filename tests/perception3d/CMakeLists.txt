# SPDX-License-Identifier: MIT
curio_add_test(NAME perception3d_io_test SOURCES io_test.cc LIBS curio::perception3d)
curio_add_test(NAME perception3d_mosd_test SOURCES mosd_eval_test.cc LIBS curio::perception3d
  LABELS integration)
curio_add_test(NAME perception3d_attention_test SOURCES attention_test.cc LIBS curio::perception3d)
# White-box tests of internal helpers (hull.h).
target_include_directories(perception3d_attention_test PRIVATE ${PROJECT_SOURCE_DIR}/perception3d/src)
# Object types (issue 11): synthetic multi-view models and the real milk-carton fixture.
curio_add_test(NAME perception3d_object_model_test SOURCES object_model_test.cc
  LIBS curio::perception3d LABELS integration)
# `curio attend` through the real binary: exit codes and messages per bad input, tracked sequences.
if(TARGET curio)
  curio_add_test(NAME perception3d_cli_test SOURCES cli_test.cc LIBS curio::perception3d curio::test_support
    LABELS integration)
  target_compile_definitions(perception3d_cli_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(perception3d_cli_test curio)
endif()
# Object types on the simulated catalogue (issue 11): textured session objects learned view by view.
curio_add_test(NAME perception3d_object_catalogue_test SOURCES object_catalogue_test.cc
  LIBS curio::perception3d curio::session LABELS integration)
# `curio types` through the real binary: end to end on the milk carton, exit codes per bad input.
if(TARGET curio)
  curio_add_test(NAME perception3d_object_cli_test SOURCES object_cli_test.cc
    LIBS curio::perception3d curio::test_support LABELS integration)
  target_compile_definitions(perception3d_object_cli_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(perception3d_object_cli_test curio)
endif()
