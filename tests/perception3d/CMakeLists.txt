# SPDX-License-Identifier: MIT
curio_add_test(NAME perception3d_io_test SOURCES io_test.cc LIBS curio::perception3d)
curio_add_test(NAME perception3d_mosd_test SOURCES mosd_eval_test.cc LIBS curio::perception3d
  LABELS integration)
