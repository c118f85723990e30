// SPDX-License-Identifier: MIT
#pragma once

// View-based 3D object models that measure their own completeness (seed 002 §2.4, after
// Zillich, Prankl, Mörwald & Vincze 2011). A model is a series of registered views; each view holds
// SIFT features (Lowe 2004) from the colour image and SHOT features (Salti, Tombari & Di Stefano
// 2014) from the point cloud, both with 3D positions on the object surface in the model frame.
// Views are added incrementally from segmented RGB-D observations, aligned by RANSAC on feature
// correspondences and refined by sparse bundle adjustment (Ceres, SPARSE_SCHUR on SuiteSparse).
//
// Recognition matches the SIFT and SHOT features of a scene region against every stored view and
// finds a consistent rigid pose by RANSAC. The model also knows how good it is:
//   observed detection success  p(o|c)     logistic calibration of the raw confidence c,
//   predicted detection success p(o_j|θ)   per view j and out-of-plane rotation θ,
//   completeness                p̂(o) = Σ_θ p(θ) p(o|θ),  p(o|θ) = 1 − Π_j (1 − p(o_j|θ)),
//   knowledge gain              g = p̂_{n+1}(o) − p̂_n(o) of one more view,
// all learned from virtually rendered views of the model itself. (The paper writes Σ_{θ,j}; a plain
// sum over views double-counts overlapping views and can exceed 1, so views are combined by
// noisy-or — a documented deviation.)

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/image.h"

namespace curio::perception3d {

inline constexpr int kSiftDims = 128;
/// Colour SHOT (CSHOT): 352 shape bins + 992 colour bins. Colour is what tells the sides of a
/// symmetric textured box apart.
inline constexpr int kShotDims = 1344;

using SiftDescriptors = Eigen::Matrix<float, Eigen::Dynamic, kSiftDims, Eigen::RowMajor>;
using ShotDescriptors = Eigen::Matrix<float, Eigen::Dynamic, kShotDims, Eigen::RowMajor>;

/// Logistic curve p = 1 / (1 + exp(-(a x + b))), fitted by Newton's method on virtual examples.
struct Logistic {
  double a = 0.0;
  double b = 0.0;
  double operator()(double x) const;
};

/// One registered view of an object.
struct ObjectView {
  Eigen::Isometry3d model_T_camera = Eigen::Isometry3d::Identity();  // camera pose, model frame.
  std::vector<Eigen::Vector2f> sift_pixels;   // keypoint positions in the view's image.
  std::vector<Eigen::Vector3f> sift_points;   // their 3D positions, model frame.
  SiftDescriptors sift;                       // one row per keypoint.
  std::vector<Eigen::Vector3f> shot_points;   // SHOT keypoints, model frame.
  ShotDescriptors shot;                       // one row per SHOT keypoint.
  std::vector<Eigen::Vector3f> surface;       // subsampled surface points (model frame), for
  std::vector<Rgb8> surface_colors;           // virtual rendering.
  /// Unit vector from the model origin towards this view's camera, model frame.
  Eigen::Vector3d ViewDirection() const;
};

/// A view-based model of one object type, plus its learned self-knowledge.
struct ObjectModel {
  std::string label;
  CameraIntrinsics intrinsics;
  std::vector<ObjectView> views;
  /// Views that could not be registered yet (the print did not confirm any pose), each in its
  /// own camera frame (model_T_camera = identity). AddView retries them after every view it
  /// registers, so a later view between them and the model bridges the gap. Recognition matches
  /// every view on its own (§2.4), so it uses these too (Detection::registered = false); the
  /// self-knowledge (completeness, gaps, gain) uses only `views`, the ones with a known θ.
  std::vector<ObjectView> unregistered;
  /// p(o_j|θ) as a function of cos(angle between θ and view j's direction).
  Logistic view_success;
  /// p(o|c): calibrated observed detection success given the raw confidence.
  Logistic confidence_calibration;
  bool calibrated = false;
};

/// A segmented observation: an organized cloud (metres, camera frame) with colours, and a mask
/// (size width*height, non-zero = object). An empty mask means every valid point. An unorganized
/// cloud (a segmented model, height 1) is projected with `intrinsics` into a virtual image.
struct ObjectObservation {
  const OrganizedCloud* cloud = nullptr;
  std::vector<std::uint8_t> mask;
  CameraIntrinsics intrinsics;
};

/// How descriptors are matched. Both are exact nearest-neighbour searches and give the same
/// matches; brute force is one matrix product (fast for the few hundred features of an SOI), the
/// k-d tree is FLANN's exact index (PCL's correspondence-grouping choice for SHOT).
enum class DescriptorMatcher : std::uint8_t { kBruteForce, kKdTree };

struct ObjectModelOptions {
  int sift_features = 400;           // max SIFT keypoints per view; >= 0.
  double sift_ratio = 0.8;           // Lowe's ratio test; in (0, 1].
  DescriptorMatcher matcher = DescriptorMatcher::kBruteForce;
  double shot_keypoint_m = 0.01;     // uniform-sampling leaf for SHOT keypoints (model), > 0.
  double shot_scene_keypoint_m = 0.03;  // the same on scenes (PCL tutorial: 3 cm); > 0.
  double shot_radius_m = 0.03;       // SHOT support radius; > 0.
  double normal_radius_m = 0.015;    // radius of the normals SHOT needs; > 0.
  double shot_max_distance = 0.25;   // max squared descriptor distance of a SHOT match; > 0.
  double surface_leaf_m = 0.002;     // subsampling of surface points kept for rendering; > 0.
  double shot_surface_leaf_m = 0.004;  // subsampling of the surface normals/SHOT work on; > 0.
  int ransac_iterations = 2000;      // at most; stops early once 0.999-sure (adaptive); >= 1.
  double inlier_threshold_m = 0.01;  // RANSAC inlier distance; > 0.
  int min_inliers = 10;              // fewer inliers = not found / view not aligned; >= 3.
  bool bundle_adjust = true;         // refine all views after adding one.
  int ba_max_iterations = 50;        // >= 1.
  /// Farthest apart (model frame, current poses) two matched SIFT keypoints of two views may be to
  /// join one bundle-adjustment track; > 0. Bundle adjustment can then correct pose errors up to
  /// about this much. 5 mm: at 2 cm, 4.4 % of the observations in the catalogue study were wrong
  /// joins (look-alike print nearby); at 5 mm 0.02 %.
  double ba_track_radius_m = 0.005;
  int calibration_axes = 6;          // virtual rotations per angle when calibrating; >= 1.
  std::uint64_t seed = 0;            // all randomness (RANSAC, virtual views) derives from it.
  Status Validate() const;
};

struct BundleAdjustmentSummary {
  int views = 0;
  int landmarks = 0;
  int observations = 0;          // of tracks seen in two views or more
  int outlier_observations = 0;  // dropped after the first solve (see BundleAdjust)
  // Plain reprojection RMS over all `observations`, and over the kept (non-outlier) ones, at the
  // poses before and after; each pair is over one set.
  double rms_before_px = 0.0;
  double rms_after_px = 0.0;
  double rms_inliers_before_px = 0.0;
  double rms_inliers_after_px = 0.0;
  // The robust objective Ceres minimises (reprojection + depth terms), over all observations
  // before and after the first solve (the second, without outliers, is over fewer terms).
  double cost_before = 0.0;
  double cost_after = 0.0;
  int iterations = 0;
  double time_s = 0.0;
  bool usable = false;
  std::string termination;
};

struct AddViewResult {
  /// False when the view was kept in `ObjectModel::unregistered` instead (see AddView).
  bool registered = false;
  std::string why_unregistered;  // the refusal, when !registered
  int view_index = -1;           // in `views` when registered, else in `unregistered`
  int sift_features = 0;
  int shot_features = 0;
  int alignment_inliers = 0;     // 0 for the first view.
  int sift_inliers = 0;          // SIFT matches that agree with the chosen pose
  /// Earlier unregistered views that this view made registrable, as indices into `unregistered`
  /// as it was before the call; they were appended to `views` after this view, in this order.
  std::vector<int> registered_from_pending;
  BundleAdjustmentSummary bundle_adjustment;
  double time_s = 0.0;
};

/// Adds one observed view to `model` (the first view defines the model frame: origin at the
/// object's centroid, axes of the camera). Later views are aligned to the model by RANSAC on
/// SIFT matches; SHOT alone decides only for a view with little texture (plain objects). On a
/// textured view a SHOT-only pose is refused: local shape does not tell the turns of a
/// rotationally symmetric object apart (a can, a square box), so such poses stack views in the
/// wrong place. A refused view is kept in `model.unregistered` (registered = false) and retried
/// whenever a later view is registered. After a registration all views are refined by bundle
/// adjustment. Fails with InvalidData when the mask is empty or the view has too few features.
Result<AddViewResult> AddView(const ObjectModelOptions& options, const ObjectObservation& view,
                              ObjectModel& model);

/// Refines all view poses and the SIFT landmarks (features matched in two or more views: mutual
/// ratio-test matches within ba_track_radius_m, at most one keypoint per view and track) by
/// RGB-D bundle adjustment: reprojection error in pixels plus the measured depth weighted by the
/// Kinect noise model, Huber-robustified, first view fixed (gauge), Ceres SPARSE_SCHUR. After the
/// first solve, observations with a reprojection error above 4 px or a depth residual above 4
/// sigma (wrong track joins, mismatches) are dropped and the problem is solved once more.
BundleAdjustmentSummary BundleAdjust(const ObjectModelOptions& options, ObjectModel& model);

struct Detection {
  std::string label;
  bool found = false;
  /// The pose of the model frame in the scene camera, when `registered`; for a detection by an
  /// unregistered view, the pose of that view's own camera frame (it has no place in the model).
  Eigen::Isometry3d camera_T_model = Eigen::Isometry3d::Identity();
  int best_view = -1;       // index into `views` when `registered`, else into `unregistered`
  bool registered = true;   // the best view is a registered one
  /// Found by the registered views alone: what completeness p̂(o) predicts (it knows no θ of a
  /// waiting view). Equals `found` when the best view is registered.
  bool found_registered = false;
  int correspondences = 0;  // SIFT + SHOT matches tried by RANSAC.
  int inliers = 0;
  double inlier_ratio = 0.0;
  double residual_m = 0.0;   // RMS 3D distance of the inliers after refinement.
  double confidence = 0.0;   // raw confidence c in [0, 1].
  double probability = 0.0;  // p(o|c); equals confidence when the model is not calibrated.
};

struct RecognitionResult {
  std::vector<Detection> detections;  // one per model, best first.
  double time_s = 0.0;
};

/// Recognises each model in a segmented scene observation (the mask of a stable SOI, or the whole
/// cloud when the mask is empty), matching each registered and each waiting (unregistered) view
/// on its own. Fails with InvalidData on an empty cloud or mask.
Result<RecognitionResult> Recognise(const ObjectModelOptions& options,
                                    const std::vector<const ObjectModel*>& models,
                                    const ObjectObservation& scene);

struct CompletenessOptions {
  int sphere_samples = 256;      // Fibonacci-sphere directions θ; >= 8.
  double underside_weight = 0.1; // prior weight of directions from below (z_model > 0.5); [0, 1].
  double gap_threshold = 0.5;    // directions with p(o|θ) below this are gaps; (0, 1).
  Status Validate() const;
};

struct ViewGap {
  Eigen::Vector3d direction;  // unit, model frame.
  double detection = 0.0;     // p(o|θ) there.
  double gain = 0.0;          // g of learning a view from this direction.
};

struct CompletenessReport {
  double completeness = 0.0;   // p̂(o).
  double best_gain = 0.0;      // max over candidate directions of g.
  Eigen::Vector3d best_direction = Eigen::Vector3d::UnitZ();
  double covered_fraction = 0.0;  // prior mass with p(o|θ) >= gap_threshold.
  std::vector<ViewGap> gaps;      // uncovered directions, largest gain first.
};

/// Learns p(o_j|θ) and p(o|c) from virtually rendered views of the model (each view's surface
/// points rendered under out-of-plane rotations, then recognised against the model). The renders
/// that should not match are colour clutter and, when given, the `others` (other known objects'
/// models) rendered where this object stands: p(o|c) is then the probability that it is this
/// object rather than one of the others, which random clutter alone (c ≈ 0) cannot teach.
Status CalibrateModel(const ObjectModelOptions& options, ObjectModel& model,
                      const std::vector<const ObjectModel*>& others = {});

/// Completeness p̂(o), the gaps on the view sphere, and the gain of the best next view.
Result<CompletenessReport> AssessCompleteness(const CompletenessOptions& options,
                                              const ObjectModel& model);
/// p̂(o) of the model with an extra (future) view from `direction` (model frame).
double CompletenessWithView(const CompletenessOptions& options, const ObjectModel& model,
                            const Eigen::Vector3d& direction);
/// Predicted detection success p(o|θ) = 1 − Π_j (1 − p(o_j|θ)) from direction `direction`
/// (model frame; normalised here).
double PredictedDetection(const ObjectModel& model, const Eigen::Vector3d& direction);

/// Renders coloured points with a z-buffer into an organized cloud as a depth camera at
/// camera_T_points would see them. Each point is splatted as a square of about
/// point_spacing_m * fx / z pixels (at least one), so a surface sampled every point_spacing_m
/// renders without holes; one hole-filling pass closes remaining pinholes.
OrganizedCloud RenderPoints(const std::vector<Eigen::Vector3f>& points,
                            const std::vector<Rgb8>& colors, const Eigen::Isometry3d& camera_T_points,
                            const CameraIntrinsics& intrinsics, int width, int height,
                            double point_spacing_m = 0.0);

/// Versioned binary model file ("CURIOOBJ", version, payload, FNV-1a checksum), written
/// atomically. Reading refuses truncated, corrupt or newer-version files with a message naming
/// the file and the problem.
Status SaveObjectModel(const std::string& path, const ObjectModel& model);
Result<ObjectModel> LoadObjectModel(const std::string& path);

}  // namespace curio::perception3d
