// SPDX-License-Identifier: MIT
#pragma once

// Plane pop-out attention (George, spec 002 §2.2, §3.2.1): what sticks out of the supporting plane
// becomes 3D spaces of interest (SOIs). Points in a height band above the plane and inside its
// hull are clustered on the image grid (union-find, depth-dependent adjacency), flying pixels at
// depth edges are rejected, and clusters below a metric minimum size are dropped. Touching objects
// are then split with colour and convexity cues, and masks are refined with GrabCut (refine.h).

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/plane.h"

namespace curio::perception3d {

/// A box in plane coordinates (PlaneFrame): centre, size (length >= width along the footprint's
/// principal axes, height along the normal) and the yaw of the length axis, radians.
struct OrientedBox {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  Eigen::Vector3f size = Eigen::Vector3f::Zero();
  float yaw_rad = 0;
};

/// A space of interest.
struct Soi {
  int id = 0;                      // per frame 0..n-1; tracking assigns persistent ids.
  std::vector<int> pixels;         // grid indices y * width + x, ascending.
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  // camera frame, metres.
  OrientedBox box;                 // plane frame.
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // image bounding box, inclusive.
  /// Image mask (1 inside) of width x height.
  std::vector<std::uint8_t> Mask(int width, int height) const;
};

struct SoiOptions {
  double min_height_m = 0.008;     // above the plane's inlier band: h > band(z) + this; >= 0.
  double max_height_m = 0.5;       // band top; > min_height_m.
  double hull_margin_m = 0.0;      // grow (+) or shrink (-) the support hull.
  double adjacency_t0_m = 0.006;   // neighbours join when |p - q| < t0 + k z^2; > 0.
  double adjacency_k_per_m = 0.012;
  double flying_t0_m = 0.01;       // a pixel whose depth jumps by more than t0 + k z^2 to a
  double flying_k_per_m = 0.03;    //   4-neighbour is a flying pixel / edge pixel; > 0.
  double min_extent_m = 0.025;     // a SOI's largest footprint extent or height; >= 0.
  int min_points = 60;             // and at least this many pixels; >= 1.
  Status Validate() const;
};

/// Extracts SOIs above `support` (from FitPlanes with `plane_options`). The cloud must be
/// organized. Complexity O(pixels).
Result<std::vector<Soi>> ExtractSois(const SoiOptions& options, const PlaneFitOptions& plane_options,
                                     const OrganizedCloud& cloud, const Plane& support);

/// Recomputes centroid, box and bounding box of a SOI from its pixels.
void ComputeSoiGeometry(const OrganizedCloud& cloud, const PlaneFrame& frame, Soi& soi);

}  // namespace curio::perception3d
