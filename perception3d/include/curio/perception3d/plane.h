// SPDX-License-Identifier: MIT
#pragma once

// Supporting-plane detection on organized clouds: hypotheses on a pixel subsample (every 4th pixel
// in x and y), scored on a strided part of it, refined by least squares on the subsample's
// inliers, then one classification pass over all pixels, with depth-dependent inlier bands
// t(z) = t0 + k z^2 (Kinect depth noise grows with z^2; Khoshelham & Elberink 2012, eq. 9).
// Several planes are extracted one after another (inliers removed), and the supporting one is
// chosen by orientation (about horizontal given an up vector), size and coverage. The subsample
// holds ~19k of 307k points; a least-squares plane from it differs from the full-resolution one by
// far less than the sensor noise, and the per-pixel work is then a single pass.

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

/// A plane n.p + d = 0 with unit normal n oriented towards the camera (so the camera origin has
/// positive signed distance d > 0, and "height above the plane" is n.p + d).
struct Plane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float d = 0.0f;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  // mean of the inliers, metres.
  std::size_t inliers = 0;  // full-resolution inliers (pixels this plane claims, PlaneFitResult::labels).
  double rms_residual_m = 0;  // of the full-resolution inliers.
  /// Convex hull of the subsample inliers (the plane's sizeable connected pieces) in plane
  /// coordinates (see PlaneFrame), counter-clockwise.
  std::vector<Eigen::Vector2f> hull;
  double area_m2 = 0;  // area of the hull.
  /// Fraction of the hull covered by inliers: sum over inliers of the pixel footprint on the
  /// plane, z^3 / (f^2 d), divided by area_m2. A seen surface is dense (mOSD tables 0.4-0.7);
  /// a plane made of scattered coplanar pixels (a floor glimpsed between furniture) is not.
  double coverage = 0;

  /// Signed distance (metres) of p above the plane (positive on the camera side).
  float Height(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
};

/// An orthonormal frame on a plane: origin at the inlier centroid, z along the normal.
/// plane_T_camera maps camera-frame points into plane coordinates (x, y in the plane, z height).
struct PlaneFrame {
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  // rows: axis_x, axis_y, normal.
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f ToPlane(const Eigen::Vector3f& p) const { return rotation * (p - origin); }
  Eigen::Vector3f ToCamera(const Eigen::Vector3f& q) const {
    return rotation.transpose() * q + origin;
  }
};
/// The frame of a plane; axis_x is the camera x axis projected into the plane (deterministic).
PlaneFrame MakePlaneFrame(const Plane& plane);

/// True when point q (plane coordinates) is inside the convex hull grown by `margin_m` (false
/// for a non-finite q or a hull of fewer than 3 points).
bool InsideHull(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& q, float margin_m);

enum class PlaneFitMethod {
  kRansac,  // seeded RANSAC (Fischler & Bolles 1981) on the subsample.
  kPso,     // particle swarm over (theta, phi, d) (Zhou, Zillich, Vincze, Vrecko & Skocaj 2011).
};

struct PlaneFitOptions {
  PlaneFitMethod method = PlaneFitMethod::kRansac;
  int subsample_step = 4;            // hypothesise/score on every n-th pixel in x and y; >= 1.
  int ransac_iterations = 200;       // hypotheses per plane (RANSAC); >= 1.
  int pso_particles = 40;            // swarm size (PSO); >= 4.
  int pso_iterations = 25;           // swarm updates (PSO); >= 1.
  double inlier_t0_m = 0.006;        // inlier band t(z) = t0 + k z^2; > 0.
  double inlier_k_per_m = 0.006;     // k, metres^-1; >= 0.
  int refine_rounds = 2;             // least-squares refits on the subsample's inliers; >= 0.
  int max_planes = 3;                // planes extracted one after another; in [1, 64].
  /// Stop extracting once a plane qualifies as the support (judged on subsample estimates of
  /// its coverage). Planes come out largest first, so later ones would not be chosen anyway;
  /// false extracts max_planes planes whenever they exist.
  bool stop_at_support = true;
  double min_plane_fraction = 0.10;  // a plane needs this fraction of the valid points (the
                                     // robot looks at the surface it works on); (0, 1].
  double max_range_m = 3.5;          // ignore points farther than this (Kinect noise); > 0.
  /// Expected "up" direction in the camera frame (unit length after normalisation), e.g. from
  /// head kinematics; unset: camera -y (image up), which holds for a level or tilted-down camera.
  std::optional<Eigen::Vector3f> up;
  double max_tilt_deg = 60;          // a supporting plane's normal lies within this of up; (0, 90].
  /// Without `up`, the camera may pitch (up to max_tilt_deg) but hardly roll: the normal's
  /// camera-x component is at most sin(max_roll_deg); (0, 90].
  double max_roll_deg = 25;
  double min_support_area_m2 = 0.04; // a supporting plane's hull covers at least this; >= 0.
  double min_support_coverage = 0.25;  // and its inliers cover this fraction of it; [0, 1].
  double max_support_distance_m = 2.0;  // camera-to-plane distance d at most this; > 0.
  std::uint64_t seed = 0;
  Status Validate() const;
};

struct PlaneFitSummary {
  int hypotheses = 0;        // plane hypotheses scored (all planes).
  std::size_t valid_points = 0;
  std::size_t sample_points = 0;  // subsample size.
  double seconds = 0;
  std::string why_no_support;     // set when no supporting plane was found.
};

struct PlaneFitResult {
  std::vector<Plane> planes;          // in extraction order (largest first).
  std::optional<int> supporting;      // index into planes.
  /// Per pixel (y * width + x): the index of the first plane, in extraction order, whose band
  /// holds the point, or -1 (hole, out of range, or on no plane).
  std::vector<std::int8_t> labels;
  PlaneFitSummary summary;
  const Plane* support() const { return supporting ? &planes[static_cast<std::size_t>(*supporting)] : nullptr; }
};

/// Inlier band t(z) of the options at depth z (metres).
inline float InlierBand(const PlaneFitOptions& o, float z) {
  return static_cast<float>(o.inlier_t0_m + o.inlier_k_per_m * static_cast<double>(z) * z);
}

/// Finds planes in an organized cloud and chooses the supporting one. Preconditions checked:
/// options valid (InvalidArgument), RequireOrganized (InvalidData). No supporting plane is not an
/// error: `supporting` is empty and `summary.why_no_support` says why. Cost: O(iterations x
/// subsample) + one O(pixels x planes) pass.
Result<PlaneFitResult> FitPlanes(const PlaneFitOptions& options, const OrganizedCloud& cloud);

/// Least-squares plane (total least squares: normal = eigenvector of the smallest eigenvalue of
/// the scatter matrix) through points; nullopt for fewer than 3 points or a degenerate set.
std::optional<Plane> FitPlaneLeastSquares(const std::vector<Eigen::Vector3f>& points);

/// Per-pixel mask (1 = inlier) of a plane at full resolution with the options' band.
std::vector<std::uint8_t> PlaneInlierMask(const PlaneFitOptions& options, const Plane& plane,
                                          const OrganizedCloud& cloud);

}  // namespace curio::perception3d
