# SPDX-License-Identifier: MIT
# Reliability (issue #12, docs/reliability.md): kill-and-resume of the long-running commands and
# resource bounds of the readers. The kill harness runs the real binary.
if(TARGET curio_mln AND TARGET curio_session)
  curio_add_test(NAME reliability_bounds_test SOURCES bounds_test.cc LIBS curio::mln curio::session fmt::fmt)
endif()
if(TARGET curio_mln AND TARGET curio_session AND TARGET curio_agent AND TARGET curio_kde)
  curio_add_test(NAME reliability_kill_resume_test SOURCES kill_resume_test.cc
    LIBS curio::core curio::mln curio::kde curio::test_support fmt::fmt LABELS integration)
  target_compile_definitions(reliability_kill_resume_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(reliability_kill_resume_test curio)
  # The long version: 20 SIGKILL moments per command (label slow: not in the ci preset).
  add_test(NAME reliability.kill_resume_20 COMMAND reliability_kill_resume_test)
  set_tests_properties(reliability.kill_resume_20 PROPERTIES LABELS slow
    ENVIRONMENT "CURIO_KILL_MOMENTS=20" TIMEOUT 3600)
endif()
