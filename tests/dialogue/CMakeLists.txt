# SPDX-License-Identifier: MIT
curio_add_test(NAME dialogue_parser_test SOURCES parser_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_interpret_test SOURCES interpret_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_realise_test SOURCES realise_test.cc LIBS curio::dialogue)
curio_add_test(NAME dialogue_corpus_test SOURCES corpus_test.cc LIBS curio::dialogue fmt::fmt)
