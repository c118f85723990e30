// SPDX-License-Identifier: MIT
#pragma once

// Features of a SOI / proto-object for the concept learners (spec 002 §2.2): colour (median HSL
// with a circular hue median, hue histogram) and shape (PCA extents, elongation, compactness,
// height). FeatureVector() gives them as one Eigen::VectorXd in the order of FeatureNames().

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/attention.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/plane.h"

namespace curio::perception3d {

inline constexpr int kHueBins = 12;  // 30-degree hue bins, plus 3 achromatic bins (dark, grey, light).

struct SoiFeatures {
  // Colour over the mask. Hue is a circular median (the hue minimising the summed angular
  // distance) over pixels with saturation > 0.2 and lightness in (0.1, 0.9); when fewer than
  // 10 % of the pixels qualify the object is achromatic and hue_valid is false (hue 0).
  double hue_deg = 0;
  double saturation = 0;   // median, [0, 1].
  double lightness = 0;    // median, [0, 1].
  bool hue_valid = false;
  double chromatic_fraction = 0;
  std::array<double, kHueBins + 3> colour_histogram{};  // sums to 1.
  // Shape from the 3D points: PCA standard deviations * 4 ("extents", metres), sorted.
  Eigen::Vector3d extents_m = Eigen::Vector3d::Zero();
  double elongation = 1;   // sqrt(lambda1 / lambda2) >= 1 (Zillich: compact vs elongated).
  double flatness = 1;     // sqrt(lambda2 / lambda3) >= 1.
  double compactness = 0;  // 4 pi area / perimeter^2 of the image mask, (0, 1].
  double height_m = 0;     // highest point above the supporting plane.
};

/// Computes the features of a SOI. InvalidData when the SOI has fewer than 3 valid points.
/// Without colour the colour features stay at their defaults (histogram all 0).
Result<SoiFeatures> ComputeFeatures(const OrganizedCloud& cloud, const Soi& soi, const Plane& support);

/// Names of the feature vector's entries, in order: hue_cos, hue_sin (unit circle encoding of the
/// hue, 0 when achromatic), saturation, lightness, hist_h00..hist_h11, hist_dark, hist_grey,
/// hist_light, extent_1_m, extent_2_m, extent_3_m, elongation, flatness, compactness, height_m.
const std::vector<std::string>& FeatureNames();

/// The feature vector (size FeatureNames().size()) that the concept learners (kde) consume.
Eigen::VectorXd FeatureVector(const SoiFeatures& features);

/// Circular median of angles in degrees: argmin over the samples of the summed angular distance
/// (Fisher 1993, §2.3.2). 0 for an empty input. O(n log n + 360 n / 360) via a 1-degree histogram.
double CircularMedianDeg(const std::vector<float>& angles_deg);

}  // namespace curio::perception3d
