curio_add_test(NAME abduction_search_test SOURCES search_test.cc LIBS curio::abduction LABELS unit)
curio_add_test(NAME abduction_format_test SOURCES format_test.cc LIBS curio::abduction LABELS unit)
curio_add_test(NAME abduction_continual_test SOURCES continual_test.cc LIBS curio::abduction LABELS unit)
curio_add_test(NAME abduction_ilp_test SOURCES ilp_test.cc LIBS curio::abduction LABELS unit)
