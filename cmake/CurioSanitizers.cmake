# SPDX-License-Identifier: MIT
# Sanitizers are enabled only through presets or -DCURIO_SANITIZERS=address;undefined.
add_library(curio_sanitizers INTERFACE)
add_library(curio::sanitizers ALIAS curio_sanitizers)
if(CURIO_SANITIZERS)
  list(JOIN CURIO_SANITIZERS "," _curio_san)
  target_compile_options(curio_sanitizers INTERFACE -fsanitize=${_curio_san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(curio_sanitizers INTERFACE -fsanitize=${_curio_san})
  message(STATUS "curio: sanitizers ${_curio_san}")
endif()
