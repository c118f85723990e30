# SPDX-License-Identifier: MIT
# The command-line framework (parsing, JSON document, exit codes, progress) is a static library so
# that tests can exercise it; the curio binary adds one command file per library compiled in.
add_library(curio_cli_framework STATIC src/app.cc src/exit_codes.cc src/progress_bar.cc)
add_library(curio::cli_framework ALIAS curio_cli_framework)
target_include_directories(curio_cli_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(curio_cli_framework PUBLIC curio::core CLI11::CLI11 PRIVATE curio::warnings)

add_executable(curio main.cc commands/info.cc)
target_link_libraries(curio PRIVATE curio::cli_framework curio::warnings)

# Commands: cli/commands/<lib>.cc defines curio::cli::Register_<lib>(CLI::App&, CommandRegistry&)
# and is compiled in when library <lib> exists. The list is generated, so adding a library's
# commands never edits main.cc.
set(_curio_commands "CURIO_COMMAND(info)\n")
set(_curio_libs "\"core\"")
foreach(lib IN LISTS CURIO_LIBRARIES)
  if(lib STREQUAL "core")
    continue()
  endif()
  if(TARGET curio_${lib})
    string(APPEND _curio_libs ", \"${lib}\"")
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/commands/${lib}.cc")
      target_sources(curio PRIVATE commands/${lib}.cc)
      target_link_libraries(curio PRIVATE curio::${lib})
      string(APPEND _curio_commands "CURIO_COMMAND(${lib})\n")
    endif()
  endif()
endforeach()
# Command files that need several libraries (cli/commands/<name>.cc with Register_<name>),
# compiled in when all listed library targets exist.
set(CURIO_CLI_MULTI_COMMANDS "run:agent,session,belief" "eval:agent,session" "types:perception3d,session")
foreach(entry IN LISTS CURIO_CLI_MULTI_COMMANDS)
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 cmd)
  list(GET parts 1 needs)
  string(REPLACE "," ";" needs "${needs}")
  set(ok TRUE)
  foreach(lib IN LISTS needs)
    if(NOT TARGET curio_${lib})
      set(ok FALSE)
    endif()
  endforeach()
  if(ok AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/commands/${cmd}.cc")
    target_sources(curio PRIVATE commands/${cmd}.cc)
    foreach(lib IN LISTS needs)
      target_link_libraries(curio PRIVATE curio::${lib})
    endforeach()
    string(APPEND _curio_commands "CURIO_COMMAND(${cmd})\n")
  endif()
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/curio_commands.inc"
     CONTENT "${_curio_commands}")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/curio_libraries.inc"
     CONTENT "${_curio_libs}\n")
target_include_directories(curio PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_compile_definitions(curio PRIVATE
  CURIO_FIXTURES_DIR="${CURIO_FIXTURES_DIR}")
set_target_properties(curio PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
