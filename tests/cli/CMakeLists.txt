# SPDX-License-Identifier: MIT
curio_add_test(NAME cli_app_test SOURCES app_test.cc LIBS curio::cli_framework)
# End-to-end checks of the real binary: exit codes, --version, --json.
add_test(NAME cli.version COMMAND curio --version)
set_tests_properties(cli.version PROPERTIES LABELS integration
  PASS_REGULAR_EXPRESSION "curio [0-9]+\\.[0-9]+\\.[0-9]+ \\(git [0-9a-f]+|unknown\\)")
add_test(NAME cli.unknown_command_exits_64
  COMMAND ${CMAKE_COMMAND} -DCURIO=$<TARGET_FILE:curio> -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
set_tests_properties(cli.unknown_command_exits_64 PROPERTIES LABELS integration)
add_test(NAME cli.json_info_is_one_document
  COMMAND ${CMAKE_COMMAND} -DCURIO=$<TARGET_FILE:curio> -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_json.cmake)
set_tests_properties(cli.json_info_is_one_document PROPERTIES LABELS integration)
# The bundled demo recording must stay a valid recording (format v1).
if(TARGET curio_session)
  add_test(NAME cli.validate_bundled_demo COMMAND curio validate ${PROJECT_SOURCE_DIR}/datasets/demo)
  set_tests_properties(cli.validate_bundled_demo PROPERTIES LABELS integration)
endif()
# `curio run` end to end on the demo recording, including SIGKILL + --resume.
if(TARGET curio_agent AND TARGET curio_session AND TARGET curio_belief)
  curio_add_test(NAME cli_run_test SOURCES run_test.cc LIBS curio::core curio::test_support LABELS integration)
  target_compile_definitions(cli_run_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(cli_run_test curio)
endif()
# `curio eval table5` / `curio eval learning` end to end (small configurations).
if(TARGET curio_agent AND TARGET curio_session)
  curio_add_test(NAME cli_eval_test SOURCES eval_test.cc LIBS curio::core curio::test_support LABELS integration)
  target_compile_definitions(cli_eval_test PRIVATE CURIO_BINARY="$<TARGET_FILE:curio>")
  add_dependencies(cli_eval_test curio)
endif()
