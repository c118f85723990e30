// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "curio/core/status.h"

namespace curio::perception3d::internal {

/// The location of a whole input file (no line, column or field).
inline Location At(const std::string& file) { return Location{file, 0, 0, ""}; }

}  // namespace curio::perception3d::internal
