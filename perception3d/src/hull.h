// SPDX-License-Identifier: MIT
#pragma once

// Convex hulls in plane coordinates and a constant-time point-in-hull test for per-pixel use.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace curio::perception3d::internal {

/// Andrew's monotone chain convex hull (Andrew 1979), counter-clockwise, without collinear points.
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> pts);

/// Area of a simple polygon (shoelace formula).
double PolygonArea(const std::vector<Eigen::Vector2f>& polygon);

/// Point-in-hull test equivalent to InsideHull(hull, q, margin) (plane.h) at O(1) per query for
/// almost every point. The grown (or shrunk) hull is the intersection of the edge half-planes
/// shifted by `margin`; it is computed explicitly by clipping, cut into horizontal strips, and each
/// strip stores the x-interval that is inside for the whole strip (a convex region's left border
/// is convex in y, so its maximum over a strip is at an end) and the interval outside of which
/// nothing of the strip lies (ends plus the vertices inside the strip). Only points between the
/// two fall back to the exact O(edges) test.
class HullTester {
 public:
  HullTester(const std::vector<Eigen::Vector2f>& hull, float margin, int strips = 512);
  bool Inside(const Eigen::Vector2f& q) const {
    if (mode_ != Mode::kStrips) return mode_ == Mode::kExact && Exact(q);
    if (!(q.y() >= y_lo_ && q.y() < y_hi_) || !std::isfinite(q.x())) return false;  // NaN: outside.
    const auto s = static_cast<std::size_t>(
        std::min(strips_ - 1, static_cast<int>((q.y() - y_lo_) * inv_dy_)));
    if (q.x() >= in_lo_[s] && q.x() <= in_hi_[s]) return true;
    if (q.x() < out_lo_[s] || q.x() > out_hi_[s]) return false;
    return Exact(q);
  }

 private:
  bool Exact(const Eigen::Vector2f& q) const;
  std::vector<Eigen::Vector2f> hull_;
  float margin_ = 0;
  enum class Mode { kOutside, kExact, kStrips };
  Mode mode_ = Mode::kOutside;
  float y_lo_ = 0, y_hi_ = 0, inv_dy_ = 0;
  int strips_ = 0;
  std::vector<float> in_lo_, in_hi_, out_lo_, out_hi_;  // per strip.
};

}  // namespace curio::perception3d::internal
