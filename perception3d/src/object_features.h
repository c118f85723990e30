// SPDX-License-Identifier: MIT
#pragma once

// Private building blocks of the object models (object_model.cc), shared with the self-knowledge
// code (object_knowledge.cc). Not part of the public API.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "curio/perception3d/object_model.h"

namespace curio::perception3d::internal {

/// Features of one observation in its camera frame.
struct ViewFeatures {
  std::vector<Eigen::Vector2f> sift_pixels;
  std::vector<Eigen::Vector3f> sift_points;
  std::vector<int> sift_rows;
  SiftDescriptors sift;
  std::vector<Eigen::Vector3f> shot_points;
  ShotDescriptors shot;
  std::vector<Eigen::Vector3f> surface;
  std::vector<Rgb8> surface_colors;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
};

struct Match {
  int query;
  int train;
  float distance;
};

struct RigidFit {
  bool ok = false;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // maps `from` points onto `to` points.
  std::vector<int> inliers;
  double rms_m = 0.0;
};

/// SIFT and SHOT features of a segmented observation; the subsampled surface only with
/// keep_surface (views are rendered from it, scenes never are).
Result<ViewFeatures> ExtractFeatures(const ObjectModelOptions& options, const ObjectObservation& obs,
                                     double shot_leaf_m, bool keep_surface);
/// Lowe's ratio test on L2 distances.
std::vector<Match> MatchSift(const SiftDescriptors& query, const SiftDescriptors& train, double ratio,
                             DescriptorMatcher how);
/// Nearest SHOT descriptor below a squared distance that passes a 0.9 ratio test.
std::vector<Match> MatchShot(const ShotDescriptors& query, const ShotDescriptors& train,
                             double max_sq_distance, DescriptorMatcher how);
/// RANSAC over 3-point samples with Umeyama fits and inlier refits; seeded. A hypothesis scores
/// the summed weights of its inliers (all 1 when `weights` is empty).
RigidFit RansacRigid(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to,
                     int iterations, double threshold_m, std::uint64_t seed,
                     const std::vector<double>& weights = {});
/// The best view's detection of one model in a scene's features.
Detection DetectOne(const ObjectModelOptions& options, const ObjectModel& model,
                    const ViewFeatures& scene);

}  // namespace curio::perception3d::internal
