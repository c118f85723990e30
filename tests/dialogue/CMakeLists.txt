# SPDX-License-Identifier: MIT
curio_add_test(NAME dialogue_parser_test SOURCES parser_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_interpret_test SOURCES interpret_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_realise_test SOURCES realise_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_corpus_test SOURCES corpus_test.cc LIBS curio::dialogue fmt::fmt)
# The `curio parse` / `curio say` command file, run through the real CLI framework without
# linking every other library into the test.
curio_add_test(NAME dialogue_cli_test
  SOURCES cli_test.cc ${PROJECT_SOURCE_DIR}/cli/commands/dialogue.cc
  LIBS curio::dialogue curio::cli_framework curio::test_support fmt::fmt LABELS integration)
