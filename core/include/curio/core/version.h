// SPDX-License-Identifier: MIT
#pragma once

#include <string_view>

namespace curio {

/// Semantic version of this build, e.g. "0.1.0".
std::string_view Version();
/// Short git hash of the source tree at configure time, or "unknown".
std::string_view GitHash();
/// Compiler id and version, e.g. "GNU 12.2.0".
std::string_view CompilerId();
/// Build type, e.g. "Release".
std::string_view BuildType();

}  // namespace curio
