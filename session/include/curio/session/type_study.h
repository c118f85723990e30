// SPDX-License-Identifier: MIT
#pragma once

// The simulated-catalogue study of object types (issue 11): catalogue objects painted with
// printed-package textures (Renderer::set_textured) stand alone on the table and turn in front of
// the Kinect-like camera. Each object's model learns views one at a time (coarse to fine
// azimuths); after every view the study measures
//   - completeness p̂(o) and the gain g predicted for the view before it was learned,
//   - detection on held-out test views (azimuths between the learned ones; object found by its
//     own model) and the measured gain in detection,
//   - recognition accuracy among all models (top detection found and of the right label),
//   - bundle adjustment's reprojection error before/after and its time,
//   - (with `calibrate`) p(o|c) of the final models, fitted on virtual renders of each model and
//     checked on the held-out test views (Brier score against the raw confidence).
// Recognition runs on the ground-truth mask of the object (the SOI the attention step would give).

#include <cstdint>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/object_model.h"

namespace curio::session {

struct TypeStudyOptions {
  /// Catalogue types; empty = coke can, ice tea bottle, milk box, corn flakes, coffee box, mug.
  std::vector<std::string> objects;
  int max_views = 12;  // learned views per object, azimuths 0, 45, ..., 315, 22.5, 67.5, ...; 1..16.
  int test_views = 8;  // held-out azimuths (k + 0.5) * 360 / test_views + 11.25; >= 1.
  bool textured = true;
  /// Calibrate every final model (CalibrateModel: p(o_j|θ) and p(o|c) from virtual renders of
  /// the model) and measure p(o|c) on the held-out test views.
  bool calibrate = true;
  std::uint64_t seed = 1;  // sensor noise of every frame derives from it.
  perception3d::ObjectModelOptions model;
  perception3d::CompletenessOptions completeness;
  Status Validate() const;
};

/// One object after learning its n-th view.
struct TypeStudyStep {
  std::string object;
  int views = 0;
  double azimuth_deg = 0.0;     // of the view just learned
  double completeness = 0.0;    // p̂_n(o)
  double predicted_gain = 0.0;  // p̂ with this view's direction, predicted from the n-1 model
  /// Share of test views where its own model finds it by a registered view: the detection that
  /// completeness p̂(o) models (it knows no θ of a waiting view).
  double detection = 0.0;
  double measured_gain = 0.0;   // detection_n - detection_{n-1}
  /// The same share by any view, waiting (unregistered) ones included: what recognition gives.
  double detection_all = 0.0;
  int alignment_inliers = 0;
  int sift_inliers = 0;         // SIFT matches agreeing with the registration pose
  bool registered = false;      // false: kept unregistered (AddView), maybe placed later
  int registered_later = 0;     // earlier unregistered views this view made registrable
  int unregistered = 0;         // views still unregistered after this step
  /// Angle between the view's registered direction (model frame, after bundle adjustment) and
  /// its true direction (from the known turn of the object): how well registration placed it.
  /// NaN when the view was not registered at this step.
  double direction_error_deg = 0.0;
  double ba_rms_before_px = 0.0, ba_rms_after_px = 0.0, ba_time_s = 0.0;  // all observations
  double ba_rms_inliers_before_px = 0.0, ba_rms_inliers_after_px = 0.0;   // the kept ones
  int ba_outliers = 0;  // observations dropped as outliers (BundleAdjust)
  double ba_cost_before = 0.0, ba_cost_after = 0.0;  // the robust RGB-D objective
  int ba_observations = 0;
  double add_view_time_s = 0.0;
};

/// One registered view of an object's final model (after all bundle adjustments).
struct TypeStudyView {
  std::string object;
  double azimuth_deg = 0.0;
  int observed_at = 0;    // the step (1-based) whose observation this view is
  int registered_at = 0;  // the step at which it was registered (later when it waited)
  double direction_error_deg = 0.0;  // final, as TypeStudyStep::direction_error_deg
};

/// One object's final model after calibration.
struct TypeCalibration {
  std::string object;
  perception3d::Logistic confidence;    // p(o|c) = σ(a c + b)
  perception3d::Logistic view_success;  // p(o_j|θ) = σ(a cos θ + b)
  double completeness_prior = 0.0;      // p̂(o) with the prior view-success curve
  double completeness_calibrated = 0.0; // p̂(o) with the calibrated one
};

/// p(o|c) on the held-out test views: every (test view, final model) pair is a case, positive
/// when the view shows the model's object. Brier score = mean (p − y)².
struct CalibrationCheck {
  int cases = 0;
  int positives = 0;
  double brier_calibrated = 0.0;  // of p(o|c)
  double brier_raw = 0.0;         // of the raw confidence c taken as a probability
  double mean_p_positive = 0.0;   // mean p(o|c) where the object is shown
  double mean_p_negative = 0.0;   // mean p(o|c) for the other models
};

struct TypeStudyResult {
  std::vector<TypeStudyStep> steps;       // object-major, views 1..max_views
  std::vector<TypeStudyView> final_views; // object-major, in model order
  /// [n-1]: recognition accuracy with n observed views per model (registered and waiting ones).
  std::vector<double> accuracy;
  std::vector<double> recognition_time_s; // [n-1]: median time of one recognition (all models)
  double gain_correlation = 0.0;          // Pearson r of predicted vs measured gain, views >= 2
  int gain_pairs = 0;
  /// The same r against the gain in detection_all: a waiting view raises detection when it is
  /// observed, but p̂(o) (and so g) only when it is registered.
  double gain_correlation_all = 0.0;
  std::vector<std::string> problems;      // views that could not be learned, located
  std::vector<TypeCalibration> calibration;  // per object, when options.calibrate
  CalibrationCheck calibration_check;
  double calibration_time_s = 0.0;  // CalibrateModel over all final models (wall)
};

/// Runs the study. InvalidArgument for bad options or unknown catalogue types.
Result<TypeStudyResult> RunTypeStudy(const TypeStudyOptions& options);

/// The steps as CSV (header line, one row per step).
std::string TypeStudyCsv(const TypeStudyResult& result);
/// The final models' views as CSV (header line, one row per registered view).
std::string TypeStudyViewsCsv(const TypeStudyResult& result);

}  // namespace curio::session
