# SPDX-License-Identifier: MIT
curio_add_test(NAME perception3d_io_test SOURCES io_test.cc LIBS curio::perception3d)
