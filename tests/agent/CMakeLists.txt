# SPDX-License-Identifier: MIT
curio_add_test(NAME agent_world_test SOURCES world_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_planner_test SOURCES planner_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_george_test SOURCES george_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_motivation_test SOURCES motivation_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_checker_test SOURCES checker_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_agent_test SOURCES agent_test.cc LIBS curio::agent LABELS unit)
curio_add_test(NAME agent_learning_test SOURCES learning_test.cc LIBS curio::agent LABELS unit)
