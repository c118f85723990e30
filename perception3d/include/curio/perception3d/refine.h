// SPDX-License-Identifier: MIT
#pragma once

// Splitting SOIs that hold several touching objects, and GrabCut mask refinement (Rother,
// Kolmogorov & Blake 2004) seeded from the SOI mask and the plane pixels on the colour image crop.

#include <cstdint>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/attention.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/plane.h"

namespace curio::perception3d {

struct SplitOptions {
  int patch_min_points = 30;  // smooth patches smaller than this are absorbed; >= 1.
  double normal_angle_deg = 25;  // neighbouring pixels with normals closer join a patch; (0, 180).
  double colour_distance = 1000; // and colours closer than this (CIE Lab Delta E); > 0
                                 // (large: geometry alone grows patches).
  double merge_colour_distance = 6;   // patches also merge across concave edges below this
                                      // Lab Delta E (about twice the just-noticeable 2.3); > 0.
  double min_part_area_m2 = 0.0012;   // parts smaller than this (~3.5 x 3.5 cm) join a neighbour.
  int normal_step = 2;        // normals from neighbours +-step pixels away; >= 1.
  Status Validate() const;
};

/// Splits each SOI into objects with smooth-patch growing (normals + colour), then merges patches
/// across convex connections (Stein et al. 2014, LCCP, eq. 3) when their colours agree. Needs a
/// coloured organized cloud; returns the SOIs unchanged without colour.
Result<std::vector<Soi>> SplitSois(const SplitOptions& options, const OrganizedCloud& cloud,
                                   const Plane& support, std::vector<Soi> sois);

struct RefineOptions {
  int iterations = 3;       // GrabCut iterations; >= 1.
  int margin_px = 12;       // crop margin around the SOI bounding box; >= 1.
  /// GrabCut runs on the crop shrunk so that its longer side is at most this many pixels; the
  /// result is scaled back and its border re-labelled at full resolution with GrabCut's colour
  /// models. 0 or >= 16; 0 runs at full resolution.
  int max_side_px = 80;
  Status Validate() const;
};

/// Refines each SOI mask with GrabCut on the colour crop: SOI pixels probable foreground, their
/// 2-px erosion definite foreground, plane inliers more than 4 px from the SOI definite
/// background, other pixels of the crop probable background. Pixels claimed by another SOI stay
/// background. Large crops are processed coarse-to-fine (see max_side_px). A result below half or
/// above twice the SOI's size keeps the SOI mask. Needs colour.
Result<std::vector<Soi>> RefineMasks(const RefineOptions& options, const OrganizedCloud& cloud,
                                     const std::vector<std::uint8_t>& plane_mask,
                                     std::vector<Soi> sois);

}  // namespace curio::perception3d
