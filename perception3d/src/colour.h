// SPDX-License-Identifier: MIT
#pragma once

// Colour conversions shared by splitting, features and the colour-only pipeline.

#include <Eigen/Core>

#include <vector>

#include "curio/perception3d/image.h"

namespace curio::perception3d::internal {

/// sRGB (D65) to CIE L*a*b* (CIE 15:2004), L in [0, 100].
Eigen::Vector3f RgbToLab(Rgb8 c);
std::vector<Eigen::Vector3f> ToLab(const std::vector<Rgb8>& colors);

/// RGB to HSL: hue in degrees [0, 360), saturation and lightness in [0, 1].
Eigen::Vector3f RgbToHsl(Rgb8 c);

}  // namespace curio::perception3d::internal
