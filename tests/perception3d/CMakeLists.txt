# SPDX-License-Identifier: MIT
curio_add_test(NAME perception3d_io_test SOURCES io_test.cc LIBS curio::perception3d)
curio_add_test(NAME perception3d_mosd_test SOURCES mosd_eval_test.cc LIBS curio::perception3d
  LABELS integration)
curio_add_test(NAME perception3d_attention_test SOURCES attention_test.cc LIBS curio::perception3d)
# Object types (issue 11): synthetic multi-view models and the real milk-carton fixture.
curio_add_test(NAME perception3d_object_model_test SOURCES object_model_test.cc
  LIBS curio::perception3d LABELS integration)
