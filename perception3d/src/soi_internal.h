// SPDX-License-Identifier: MIT
#pragma once

// The per-pixel SOI candidate test and the clustering of candidates, shared by ExtractSois and
// the fused full-resolution pass of Attend.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "curio/perception3d/attention.h"
#include "curio/perception3d/plane.h"
#include "hull.h"

namespace curio::perception3d::internal {

/// A pixel is a SOI candidate when it lies in the height band above the support, is not a flying
/// pixel (no depth jump beyond t0 + k z^2 to a 4-neighbour) and projects inside the support's
/// hull (grown by hull_margin_m). Plain values, to be copied into a hot loop.
struct CandidateParams {
  Eigen::Vector3f normal, ax, ay, origin;
  float d, band0, band_k, max_h, fly0, fly_k;
  HullStrips hull;

  float Height(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
  /// Pixel i = (x, y) of a w x h grid `pts` with point p (0 < z < max range) and height ht.
  bool operator()(const Eigen::Vector3f* pts, int w, int h, int x, int y, std::size_t i,
                  const Eigen::Vector3f& p, float ht, Eigen::Vector2f& uv) const {
    const float z = p.z();
    if (!(ht > band0 + band_k * z * z && ht < max_h)) return false;
    return NotFlyingOverHull(pts, w, h, x, y, i, p, uv);
  }
  /// The rest of the test for a pixel in the height band; sets uv, the point's plane coordinates.
  bool NotFlyingOverHull(const Eigen::Vector3f* pts, int w, int h, int x, int y, std::size_t i,
                         const Eigen::Vector3f& p, Eigen::Vector2f& uv) const {
    const float z = p.z();
    const float t = fly0 + fly_k * z * z;
    const auto sw = static_cast<std::size_t>(w);
    // A NaN neighbour compares false: holes do not make a pixel flying.
    if ((x > 0 && std::abs(pts[i - 1].z() - z) > t) || (x + 1 < w && std::abs(pts[i + 1].z() - z) > t) ||
        (y > 0 && std::abs(pts[i - sw].z() - z) > t) || (y + 1 < h && std::abs(pts[i + sw].z() - z) > t))
      return false;
    const Eigen::Vector3f r = p - origin;
    uv = {ax.dot(r), ay.dot(r)};
    return hull.Inside(uv);
  }
};

/// The SOI candidates of a frame: a per-pixel mask and, per candidate in raster order, its pixel
/// and its point in plane coordinates (u, v, height) with its depth, contiguous, so that the
/// clustering and the SOI geometry read candidates only.
class Candidates {
 public:
  explicit Candidates(std::size_t pixels)
      : mask_(pixels, 0), number_(std::make_unique_for_overwrite<int[]>(pixels)) {
    pixels_.reserve(pixels / 8);
    points_.reserve(pixels / 8);
  }
  void Add(std::size_t i, const Eigen::Vector2f& uv, float height, float z) {
    mask_[i] = 1;
    number_[i] = static_cast<int>(pixels_.size());
    pixels_.push_back(static_cast<int>(i));
    points_.push_back({uv.x(), uv.y(), height, z});
  }
  std::size_t size() const { return pixels_.size(); }
  const std::vector<std::uint8_t>& mask() const { return mask_; }
  /// Candidate number of pixel i; defined only where mask()[i] is set.
  int number(std::size_t i) const { return number_[i]; }
  const std::vector<int>& pixels() const { return pixels_; }
  struct Point {
    float u, v, h, z;
  };
  const std::vector<Point>& points() const { return points_; }

 private:
  std::vector<std::uint8_t> mask_;
  std::unique_ptr<int[]> number_;  // written only at candidates.
  std::vector<int> pixels_;        // ascending.
  std::vector<Point> points_;
};

/// Owns the hull table behind CandidateParams.
class CandidateTest {
 public:
  CandidateTest(const SoiOptions& o, const PlaneFitOptions& po, const Plane& support)
      : frame_(MakePlaneFrame(support)), hull_(support.hull, static_cast<float>(o.hull_margin_m)) {
    params_.normal = support.normal;
    params_.d = support.d;
    params_.ax = frame_.rotation.row(0).transpose();
    params_.ay = frame_.rotation.row(1).transpose();
    params_.origin = frame_.origin;
    params_.band0 = static_cast<float>(po.inlier_t0_m + o.min_height_m);
    params_.band_k = static_cast<float>(po.inlier_k_per_m);
    params_.max_h = static_cast<float>(o.max_height_m);
    params_.fly0 = static_cast<float>(o.flying_t0_m);
    params_.fly_k = static_cast<float>(o.flying_k_per_m);
    params_.hull = hull_.view();
  }
  CandidateTest(const CandidateTest&) = delete;
  CandidateTest& operator=(const CandidateTest&) = delete;
  const CandidateParams& params() const { return params_; }
  const PlaneFrame& frame() const { return frame_; }

 private:
  PlaneFrame frame_;
  HullTester hull_;
  CandidateParams params_{};
};

/// Clusters the candidates into SOIs: union-find over 8-neighbours with depth-dependent
/// adjacency, minimum pixel count and metric extent; centroid and boxes from the candidates'
/// plane coordinates (as ComputeSoiGeometry gives them, up to float rounding).
std::vector<Soi> ClusterCandidates(const SoiOptions& o, const OrganizedCloud& cloud,
                                   const PlaneFrame& frame, const Candidates& cand);

}  // namespace curio::perception3d::internal
