// SPDX-License-Identifier: MIT
// Self-knowledge of view-based object models (seed 002 §2.4): observed detection success p(o|c),
// predicted detection success p(o_j|θ), completeness p̂(o) and the gain g of one more view, all
// learned from virtually rendered views of the model.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "curio/core/rng.h"
#include "curio/perception3d/object_model.h"
#include "object_features.h"

namespace curio::perception3d {
namespace {

// Before calibration, p(o_j|θ) follows the usual repeatability of SIFT-like features under
// out-of-plane rotation: near 1 up to ~40°, 0.5 at 60°, near 0 past 80° (Lowe 2004 §8;
// Mikolajczyk et al. 2005). As a logistic in cos θ: a = 10, b = -5.
constexpr Logistic kPriorViewSuccess{10.0, -5.0};

// Fits p(y=1|x) = σ(a x + b) by Newton-Raphson on the log-likelihood with a small ridge
// penalty, which keeps the fit finite when the examples are separable.
Logistic FitLogistic(const std::vector<double>& x, const std::vector<int>& y) {
  Logistic l{0.0, 0.0};
  constexpr double kRidge = 1e-2;
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector2d g(-kRidge * l.a, -kRidge * l.b);
    Eigen::Matrix2d H = -kRidge * Eigen::Matrix2d::Identity();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double p = l(x[i]);
      const double e = static_cast<double>(y[i]) - p;
      g += e * Eigen::Vector2d(x[i], 1.0);
      const double w = p * (1.0 - p);
      H -= w * Eigen::Vector2d(x[i], 1.0) * Eigen::RowVector2d(x[i], 1.0);
    }
    const Eigen::Vector2d step = H.ldlt().solve(-g);
    l.a += step.x();
    l.b += step.y();
    if (step.norm() < 1e-9) break;
  }
  return l;
}

Eigen::Vector3d Perpendicular(const Eigen::Vector3d& d) {
  Eigen::Vector3d p = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (p - p.dot(d) * d).normalized();
}

// Fibonacci-sphere directions: near-uniform samples of the view sphere.
std::vector<Eigen::Vector3d> SphereDirections(int n) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    out.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return out;
}

// The camera's "down" in the model frame is +y (the first view's camera axes): directions with
// y > 0.5 look at the object from below (its underside), which the prior makes less likely.
double Prior(const CompletenessOptions& o, const Eigen::Vector3d& u) {
  return u.y() > 0.5 ? o.underside_weight : 1.0;
}

double DetectionAt(const Logistic& view_success, const std::vector<Eigen::Vector3d>& view_dirs,
                   const Eigen::Vector3d& u) {
  // Noisy-or over views: the object is found if any view is (see object_model.h).
  double miss = 1.0;
  for (const auto& d : view_dirs) miss *= 1.0 - view_success(u.dot(d));
  return 1.0 - miss;
}

double Completeness(const CompletenessOptions& o, const Logistic& view_success,
                    const std::vector<Eigen::Vector3d>& view_dirs,
                    const std::vector<Eigen::Vector3d>& sphere) {
  double num = 0.0, den = 0.0;
  for (const auto& u : sphere) {
    const double w = Prior(o, u);
    num += w * DetectionAt(view_success, view_dirs, u);
    den += w;
  }
  return den > 0.0 ? num / den : 0.0;
}

std::vector<Eigen::Vector3d> ViewDirections(const ObjectModel& m) {
  std::vector<Eigen::Vector3d> d;
  for (const auto& v : m.views) d.push_back(v.ViewDirection());
  return d;
}

}  // namespace

Status CompletenessOptions::Validate() const {
  if (sphere_samples < 8) {
    return InvalidArgument(
        fmt::format("CompletenessOptions::sphere_samples = {}; must be >= 8", sphere_samples));
  }
  if (!(underside_weight >= 0.0 && underside_weight <= 1.0)) {
    return InvalidArgument(fmt::format(
        "CompletenessOptions::underside_weight = {}; must be in [0, 1]", underside_weight));
  }
  if (!(gap_threshold > 0.0 && gap_threshold < 1.0)) {
    return InvalidArgument(
        fmt::format("CompletenessOptions::gap_threshold = {}; must be in (0, 1)", gap_threshold));
  }
  return Status::Ok();
}

Status CalibrateModel(const ObjectModelOptions& o, ObjectModel& model,
                      const std::vector<const ObjectModel*>& others) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  if (model.views.empty()) return InvalidData(fmt::format("model '{}' has no views", model.label));
  std::vector<Eigen::Vector3f> surface;
  std::vector<Rgb8> colors;
  for (const auto& v : model.views) {
    surface.insert(surface.end(), v.surface.begin(), v.surface.end());
    colors.insert(colors.end(), v.surface_colors.begin(), v.surface_colors.end());
  }
  const int w = model.intrinsics.width > 0 ? model.intrinsics.width : 640;
  const int h = model.intrinsics.height > 0 ? model.intrinsics.height : 480;
  Rng rng(o.seed, 0xCA11B);
  std::vector<double> cos_angle, confidence;
  std::vector<int> view_ok, detect_ok;
  constexpr double kAnglesDeg[] = {0.0, 20.0, 40.0, 60.0, 80.0};
  // A virtual view is detected when the model lands where it was rendered: its surface centroid
  // (near the object's centre, on the axis of a rotationally symmetric object) within 2 cm. The
  // pose's rotation is not compared: a can or a mug turned about its axis is the same surface,
  // and requiring the rendered rotation made every virtual view of them a failure (calibrated
  // completeness near 0 for the catalogue's cylinders).
  constexpr double kMaxTranslationError = 0.02;
  Eigen::Vector3d surface_centroid = Eigen::Vector3d::Zero();
  for (const auto& p : surface) surface_centroid += p.cast<double>();
  if (!surface.empty()) surface_centroid /= static_cast<double>(surface.size());
  for (std::size_t j = 0; j < model.views.size(); ++j) {
    ObjectModel single;
    single.label = model.label;
    single.intrinsics = model.intrinsics;
    single.views = {model.views[j]};
    const Eigen::Isometry3d camera_T_model = model.views[j].model_T_camera.inverse();
    const Eigen::Vector3d d = model.views[j].ViewDirection();
    const Eigen::Vector3d e1 = Perpendicular(d), e2 = d.cross(e1);
    for (double deg : kAnglesDeg) {
      const int axes = deg == 0.0 ? 1 : o.calibration_axes;
      for (int k = 0; k < axes; ++k) {
        const double phi = std::numbers::pi * k / axes;
        const Eigen::Vector3d axis = std::cos(phi) * e1 + std::sin(phi) * e2;
        Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
        rot.linear() = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis).toRotationMatrix();
        const Eigen::Isometry3d truth = camera_T_model * rot;
        OrganizedCloud rendered =
            RenderPoints(surface, colors, truth, model.intrinsics, w, h, o.surface_leaf_m);
        ObjectObservation obs{&rendered, {}, model.intrinsics};
        auto feats = internal::ExtractFeatures(o, obs, o.shot_scene_keypoint_m, /*keep_surface=*/false);
        bool success = false;
        double c = 0.0;
        if (feats.ok()) {
          Detection det = internal::DetectOne(o, single, *feats);
          c = det.confidence;
          success = det.inliers >= o.min_inliers &&
                    (det.camera_T_model * surface_centroid - truth * surface_centroid).norm() <
                        kMaxTranslationError;
        }
        cos_angle.push_back(std::cos(deg * std::numbers::pi / 180.0));
        view_ok.push_back(success ? 1 : 0);
        confidence.push_back(c);
        detect_ok.push_back(success ? 1 : 0);
      }
    }
    // Negatives for p(o|c): each other object's surface, centred where this one stands, seen
    // from this view's camera under two out-of-plane turns of the other object.
    for (const ObjectModel* other : others) {
      if (other == nullptr || other == &model || other->views.empty()) continue;
      std::vector<Eigen::Vector3f> pts;
      std::vector<Rgb8> cols;
      for (const auto& v : other->views) {
        pts.insert(pts.end(), v.surface.begin(), v.surface.end());
        cols.insert(cols.end(), v.surface_colors.begin(), v.surface_colors.end());
      }
      for (double deg : {0.0, 40.0}) {
        Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
        rot.linear() = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, e1).toRotationMatrix();
        OrganizedCloud rendered = RenderPoints(pts, cols, camera_T_model * rot, model.intrinsics, w,
                                               h, o.surface_leaf_m);
        ObjectObservation obs{&rendered, {}, model.intrinsics};
        auto feats =
            internal::ExtractFeatures(o, obs, o.shot_scene_keypoint_m, /*keep_surface=*/false);
        if (!feats.ok()) continue;
        Detection det = internal::DetectOne(o, model, *feats);
        confidence.push_back(det.confidence);
        detect_ok.push_back(0);
      }
    }
    // Negatives for p(o|c): random-texture clutter where the object is absent.
    for (int n = 0; n < 3; ++n) {
      std::vector<Eigen::Vector3f> pts;
      std::vector<Rgb8> cols;
      const double z0 = camera_T_model.translation().z();
      for (int i = 0; i < 6000; ++i) {
        pts.emplace_back(static_cast<float>(rng.Uniform(-0.15, 0.15)),
                         static_cast<float>(rng.Uniform(-0.15, 0.15)),
                         static_cast<float>(z0 + rng.Uniform(-0.05, 0.05)));
        cols.push_back(Rgb8{static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256})),
                            static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256})),
                            static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256}))});
      }
      OrganizedCloud clutter = RenderPoints(pts, cols, Eigen::Isometry3d::Identity(),
                                            model.intrinsics, w, h);
      ObjectObservation obs{&clutter, {}, model.intrinsics};
      auto feats = internal::ExtractFeatures(o, obs, o.shot_scene_keypoint_m, /*keep_surface=*/false);
      if (!feats.ok()) continue;
      Detection det = internal::DetectOne(o, model, *feats);
      confidence.push_back(det.confidence);
      detect_ok.push_back(0);
    }
  }
  model.view_success = FitLogistic(cos_angle, view_ok);
  model.confidence_calibration = FitLogistic(confidence, detect_ok);
  model.calibrated = true;
  return Status::Ok();
}

double CompletenessWithView(const CompletenessOptions& o, const ObjectModel& model,
                            const Eigen::Vector3d& direction) {
  std::vector<Eigen::Vector3d> dirs = ViewDirections(model);
  dirs.push_back(direction.normalized());
  const Logistic& vs = model.calibrated ? model.view_success : kPriorViewSuccess;
  return Completeness(o, vs, dirs, SphereDirections(o.sphere_samples));
}

double PredictedDetection(const ObjectModel& model, const Eigen::Vector3d& direction) {
  const Logistic& vs = model.calibrated ? model.view_success : kPriorViewSuccess;
  return DetectionAt(vs, ViewDirections(model), direction.normalized());
}

Result<CompletenessReport> AssessCompleteness(const CompletenessOptions& o, const ObjectModel& model) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  const Logistic& vs = model.calibrated ? model.view_success : kPriorViewSuccess;
  const std::vector<Eigen::Vector3d> sphere = SphereDirections(o.sphere_samples);
  const std::vector<Eigen::Vector3d> dirs = ViewDirections(model);
  CompletenessReport r;
  r.completeness = Completeness(o, vs, dirs, sphere);
  double covered = 0.0, total = 0.0;
  r.best_gain = -1.0;
  for (const auto& u : sphere) {
    const double w = Prior(o, u);
    const double p = DetectionAt(vs, dirs, u);
    total += w;
    std::vector<Eigen::Vector3d> more = dirs;
    more.push_back(u);
    // g = p̂_{n+1}(o) − p̂_n(o): tentatively add the empty future view with its predicted success.
    const double gain = Completeness(o, vs, more, sphere) - r.completeness;
    if (gain > r.best_gain) {
      r.best_gain = gain;
      r.best_direction = u;
    }
    if (p >= o.gap_threshold) {
      covered += w;
    } else {
      r.gaps.push_back({u, p, gain});
    }
  }
  r.covered_fraction = total > 0.0 ? covered / total : 0.0;
  std::stable_sort(r.gaps.begin(), r.gaps.end(),
                   [](const ViewGap& a, const ViewGap& b) { return a.gain > b.gain; });
  return r;
}

}  // namespace curio::perception3d
