# SPDX-License-Identifier: MIT
curio_add_test(NAME mln_parser_test SOURCES parser_test.cc LIBS curio::mln)
curio_add_test(NAME mln_inference_test SOURCES inference_test.cc LIBS curio::mln)
curio_add_test(NAME mln_models_test SOURCES models_test.cc LIBS curio::mln)
