# SPDX-License-Identifier: MIT
# curio::warnings is linked PRIVATE by every curio target; third-party headers are SYSTEM so their
# warnings do not count. Errors are switched on by the dev and ci presets through
# CMAKE_COMPILE_WARNING_AS_ERROR.
add_library(curio_warnings INTERFACE)
add_library(curio::warnings ALIAS curio_warnings)
target_compile_options(curio_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual>
  # GCC 12 at -O3 reports -Wrestrict inside std::string's char_traits for ordinary appends
  # (GCC bug 105329, a false positive); keep the warning but not as an error.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-error=restrict>)
