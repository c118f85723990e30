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

class HullTester;

/// A plain view of a HullTester's strip table, cheap to copy into a hot loop's locals (the
/// compiler keeps it in registers; members reached through a pointer would be reloaded after
/// every byte-mask store).
struct HullStrips {
  const float* in_lo = nullptr;
  const float* in_hi = nullptr;
  const float* out_lo = nullptr;
  const float* out_hi = nullptr;
  float y_lo = 0, y_hi = 0, inv_dy = 0;
  int last = 0;               // strips - 1.
  int mode = 0;               // 0: nothing inside, 1: exact test only, 2: strips.
  const HullTester* tester = nullptr;
  inline bool Inside(const Eigen::Vector2f& q) const;
};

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
  HullTester(const HullTester&) = delete;  // the view points into this object.
  HullTester& operator=(const HullTester&) = delete;
  bool Inside(const Eigen::Vector2f& q) const { return view_.Inside(q); }
  const HullStrips& view() const { return view_; }
  /// InsideHull(hull, q, margin).
  bool Exact(const Eigen::Vector2f& q) const;

 private:
  std::vector<Eigen::Vector2f> hull_;
  float margin_ = 0;
  enum class Mode { kOutside, kExact, kStrips };
  Mode mode_ = Mode::kOutside;
  float y_lo_ = 0, y_hi_ = 0, inv_dy_ = 0;
  int strips_ = 0;
  std::vector<float> in_lo_, in_hi_, out_lo_, out_hi_;  // per strip.
  HullStrips view_;
};

inline bool HullStrips::Inside(const Eigen::Vector2f& q) const {
  if (mode != 2) return mode == 1 && tester->Exact(q);
  if (!(q.y() >= y_lo && q.y() < y_hi) || !std::isfinite(q.x())) return false;  // NaN: outside.
  const auto s = static_cast<std::size_t>(std::min(last, static_cast<int>((q.y() - y_lo) * inv_dy)));
  if (q.x() >= in_lo[s] && q.x() <= in_hi[s]) return true;
  if (q.x() < out_lo[s] || q.x() > out_hi[s]) return false;
  return tester->Exact(q);
}

}  // namespace curio::perception3d::internal
