// SPDX-License-Identifier: MIT
// The simulated-catalogue study of object types (type_study.h).
#include "curio/session/type_study.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "curio/core/timer.h"
#include "curio/session/world.h"

namespace curio::session {
namespace {

namespace p3 = perception3d;

// Azimuths in learning order: a ring in 45° steps (each view overlaps the one before, which
// incremental registration needs), then the ring again at 22.5° offsets (views between two
// learned ones: little left to gain, so completeness saturates).
double LearnAzimuth(int k) { return k < 8 ? 45.0 * k : 22.5 + 45.0 * (k - 8); }

struct Observation {
  p3::OrganizedCloud cloud;
  std::vector<std::uint8_t> mask;
};

// The object alone on the table at azimuth (yaw) `deg`, seen by the default camera turned
// towards it; the mask is the renderer's truth for the object.
Result<Observation> Observe(const Renderer& renderer, std::size_t model, double deg,
                            std::uint64_t seed, std::uint64_t frame) {
  Scene scene;
  PlacedObject o;
  o.id = "o1";
  o.model = model;
  o.xy = {0.75, 0.0};
  o.yaw = deg * std::numbers::pi / 180.0;
  scene.objects.push_back(o);
  Camera camera;
  camera.view = camera.LookAt({0.75, 0.0, Catalogue()[model].size.z() / 2});
  Rng rng(seed, frame);
  RenderedFrame f = renderer.Render(scene, camera, rng);
  CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud,
                         p3::BackProject(f.depth, camera.intrinsics, &f.color, "simulated frame"));
  Observation out{std::move(cloud), std::vector<std::uint8_t>(f.labels.size())};
  for (std::size_t i = 0; i < f.labels.size(); ++i) out.mask[i] = f.labels[i] == 1 ? 1 : 0;
  return out;
}

// The true direction of the camera in the model frame for the object turned by `deg` when the
// first view was taken at `deg0`: the model frame has the first camera's axes (AddView), and the
// object turning by +deg moves the camera by -deg about the vertical in object coordinates.
double DirectionErrorDeg(std::size_t model, double deg, double deg0, const Eigen::Vector3d& registered) {
  const Eigen::Vector3d centre(0.75, 0.0, Catalogue()[model].size.z() / 2);
  Camera camera;
  camera.view = camera.LookAt(centre);
  Eigen::Vector3d right, down, forward;
  camera.Axes(&right, &down, &forward);
  Eigen::Matrix3d base_R_model;
  base_R_model << right, down, forward;
  const double turn = (deg - deg0) * std::numbers::pi / 180.0;
  const Eigen::Vector3d truth = base_R_model.transpose() *
                                Eigen::AngleAxisd(-turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                (camera.position - centre).normalized();
  const double c = std::clamp(truth.dot(registered.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) return 0.0;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

Status TypeStudyOptions::Validate() const {
  if (max_views < 1 || max_views > 16) {
    return InvalidArgument(fmt::format("TypeStudyOptions::max_views = {}; must be in 1..16", max_views));
  }
  if (test_views < 1) {
    return InvalidArgument(fmt::format("TypeStudyOptions::test_views = {}; must be >= 1", test_views));
  }
  CURIO_RETURN_IF_ERROR(model.Validate());
  return completeness.Validate();
}

Result<TypeStudyResult> RunTypeStudy(const TypeStudyOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  std::vector<std::string> names = options.objects;
  if (names.empty()) {
    names = {"coke can", "ice tea bottle", "milk box", "corn flakes", "coffee box", "mug"};
  }
  std::vector<std::size_t> ids;
  for (const std::string& n : names) {
    auto id = FindModel(n);
    if (!id.ok()) return InvalidArgument(fmt::format("TypeStudyOptions::objects: {}", id.error().message()));
    ids.push_back(*id);
  }
  Renderer renderer;
  renderer.set_textured(options.textured);
  const p3::CameraIntrinsics& K = Camera{}.intrinsics;
  const int nv = options.max_views;
  const std::size_t no = ids.size();
  TypeStudyResult result;

  // Learn every model view by view, keeping the model after each view (history[o][n-1]).
  std::vector<std::vector<p3::ObjectModel>> history(no);
  std::uint64_t frame = 0;
  for (std::size_t o = 0; o < no; ++o) {
    p3::ObjectModel model;
    model.label = names[o];
    double completeness = 0.0;
    // Per model view and per unregistered view: (azimuth, step observed, step registered).
    struct Seen {
      double azimuth_deg;
      int observed_at;
      int registered_at;
    };
    std::vector<Seen> placed, waiting;
    for (int k = 0; k < nv; ++k) {
      const double az = LearnAzimuth(k);
      CURIO_ASSIGN_OR_RETURN(Observation obs, Observe(renderer, ids[o], az, options.seed, frame++));
      p3::ObjectModel before = model;
      auto added = p3::AddView(options.model, p3::ObjectObservation{&obs.cloud, obs.mask, K}, model);
      TypeStudyStep s;
      s.object = names[o];
      s.azimuth_deg = az;
      s.direction_error_deg = std::numeric_limits<double>::quiet_NaN();
      if (!added.ok()) {
        result.problems.push_back(
            fmt::format("{} at azimuth {}: {}", names[o], az, added.error().message()));
      } else if (!added->registered) {
        s.alignment_inliers = added->alignment_inliers;
        s.sift_inliers = added->sift_inliers;
        s.add_view_time_s = added->time_s;
        // Not a problem of the study: the view waits by design (steps record it), and a warning
        // would make `curio types study` exit 1 ("records were skipped") on every run.
        waiting.push_back({az, k + 1, 0});
      } else {
        placed.push_back({az, k + 1, k + 1});
        for (int i : added->registered_from_pending) {
          placed.push_back({waiting[static_cast<std::size_t>(i)].azimuth_deg,
                            waiting[static_cast<std::size_t>(i)].observed_at, k + 1});
        }
        std::vector<Seen> still;
        for (std::size_t i = 0; i < waiting.size(); ++i) {
          if (std::find(added->registered_from_pending.begin(), added->registered_from_pending.end(),
                        static_cast<int>(i)) == added->registered_from_pending.end()) {
            still.push_back(waiting[i]);
          }
        }
        waiting = std::move(still);
        s.registered = true;
        s.registered_later = static_cast<int>(added->registered_from_pending.size());
        s.alignment_inliers = added->alignment_inliers;
        s.sift_inliers = added->sift_inliers;
        s.ba_rms_before_px = added->bundle_adjustment.rms_before_px;
        s.ba_rms_after_px = added->bundle_adjustment.rms_after_px;
        s.ba_rms_inliers_before_px = added->bundle_adjustment.rms_inliers_before_px;
        s.ba_rms_inliers_after_px = added->bundle_adjustment.rms_inliers_after_px;
        s.ba_outliers = added->bundle_adjustment.outlier_observations;
        s.ba_time_s = added->bundle_adjustment.time_s;
        s.ba_observations = added->bundle_adjustment.observations;
        s.ba_cost_before = added->bundle_adjustment.cost_before;
        s.ba_cost_after = added->bundle_adjustment.cost_after;
        s.add_view_time_s = added->time_s;
        const Eigen::Vector3d dir = model.views[static_cast<std::size_t>(added->view_index)].ViewDirection();
        s.direction_error_deg = DirectionErrorDeg(ids[o], az, LearnAzimuth(0), dir);
        // g of the views this step adds (the new one and any it placed), predicted from the
        // model before the step with the directions they were registered at: the tentative
        // views of §2.4, one after another.
        if (!before.views.empty()) {
          p3::ObjectModel tentative = before;
          tentative.unregistered.clear();
          for (std::size_t v = before.views.size(); v < model.views.size(); ++v) {
            p3::ObjectView future;
            future.model_T_camera.translation() = model.views[v].ViewDirection();
            tentative.views.push_back(std::move(future));
          }
          CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport pred,
                                 p3::AssessCompleteness(options.completeness, tentative));
          s.predicted_gain = pred.completeness - completeness;
        }
        CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport rep,
                               p3::AssessCompleteness(options.completeness, model));
        if (before.views.empty()) s.predicted_gain = rep.completeness;
        completeness = rep.completeness;
      }
      s.views = static_cast<int>(model.views.size());
      s.unregistered = static_cast<int>(model.unregistered.size());
      s.completeness = completeness;
      result.steps.push_back(s);
      history[o].push_back(model);
    }
    for (std::size_t v = 0; v < placed.size() && v < model.views.size(); ++v) {
      result.final_views.push_back(
          {names[o], placed[v].azimuth_deg, placed[v].observed_at, placed[v].registered_at,
           DirectionErrorDeg(ids[o], placed[v].azimuth_deg, LearnAzimuth(0), model.views[v].ViewDirection())});
    }
  }

  // Test views between the learned azimuths, recognised against all models with n views.
  // Found by the own model's registered views, and by any of its views.
  std::vector<std::vector<int>> own_found(no, std::vector<int>(static_cast<std::size_t>(nv), 0));
  std::vector<std::vector<int>> own_found_all(no, std::vector<int>(static_cast<std::size_t>(nv), 0));
  std::vector<int> correct(static_cast<std::size_t>(nv), 0);
  std::vector<std::vector<double>> times(static_cast<std::size_t>(nv));
  for (std::size_t o = 0; o < no; ++o) {
    for (int t = 0; t < options.test_views; ++t) {
      const double az = (t + 0.5) * 360.0 / options.test_views + 11.25;
      CURIO_ASSIGN_OR_RETURN(Observation obs, Observe(renderer, ids[o], az, options.seed, frame++));
      for (int n = 0; n < nv; ++n) {
        std::vector<const p3::ObjectModel*> models;
        for (std::size_t m = 0; m < no; ++m) {
          if (!history[m][static_cast<std::size_t>(n)].views.empty()) models.push_back(&history[m][static_cast<std::size_t>(n)]);
        }
        auto r = p3::Recognise(options.model, models, p3::ObjectObservation{&obs.cloud, obs.mask, K});
        if (!r.ok()) {
          result.problems.push_back(fmt::format("{} test azimuth {}: {}", names[o], az, r.error().message()));
          continue;
        }
        times[static_cast<std::size_t>(n)].push_back(r->time_s);
        const p3::Detection& top = r->detections.front();
        if (top.found && top.label == names[o]) ++correct[static_cast<std::size_t>(n)];
        for (const p3::Detection& d : r->detections) {
          if (d.label != names[o]) continue;
          if (d.found_registered) ++own_found[o][static_cast<std::size_t>(n)];
          if (d.found) ++own_found_all[o][static_cast<std::size_t>(n)];
        }
      }
    }
  }
  // p(o|c): calibrate each final model on its own virtual renders, then score the held-out
  // test views (which the calibration never saw) against every calibrated model.
  if (options.calibrate) {
    Timer timer;
    std::vector<p3::ObjectModel> final_models;
    std::vector<const p3::ObjectModel*> uncalibrated;
    for (std::size_t o = 0; o < no; ++o) uncalibrated.push_back(&history[o].back());
    for (std::size_t o = 0; o < no; ++o) {
      p3::ObjectModel m = history[o].back();
      TypeCalibration c;
      c.object = names[o];
      if (m.views.empty()) continue;
      CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport prior,
                             p3::AssessCompleteness(options.completeness, m));
      std::vector<const p3::ObjectModel*> others;
      for (std::size_t q = 0; q < no; ++q)
        if (q != o) others.push_back(uncalibrated[q]);
      CURIO_RETURN_IF_ERROR(p3::CalibrateModel(options.model, m, others));
      CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport cal,
                             p3::AssessCompleteness(options.completeness, m));
      c.confidence = m.confidence_calibration;
      c.view_success = m.view_success;
      c.completeness_prior = prior.completeness;
      c.completeness_calibrated = cal.completeness;
      result.calibration.push_back(c);
      final_models.push_back(std::move(m));
    }
    result.calibration_time_s = timer.ElapsedSeconds();
    std::vector<const p3::ObjectModel*> models;
    for (const auto& m : final_models) models.push_back(&m);
    CalibrationCheck& k = result.calibration_check;
    double sum_pos = 0.0, sum_neg = 0.0;
    for (std::size_t o = 0; o < no && !models.empty(); ++o) {
      for (int t = 0; t < options.test_views; ++t) {
        const double az = (t + 0.5) * 360.0 / options.test_views + 11.25;
        // The same frames as the accuracy test above (same frame numbers: same noise).
        const std::uint64_t test_frame = static_cast<std::uint64_t>(no) * static_cast<std::uint64_t>(nv) +
                                         o * static_cast<std::uint64_t>(options.test_views) +
                                         static_cast<std::uint64_t>(t);
        CURIO_ASSIGN_OR_RETURN(Observation obs,
                               Observe(renderer, ids[o], az, options.seed, test_frame));
        auto r = p3::Recognise(options.model, models, p3::ObjectObservation{&obs.cloud, obs.mask, K});
        if (!r.ok()) continue;
        for (const p3::Detection& d : r->detections) {
          const int y = d.label == names[o] ? 1 : 0;
          ++k.cases;
          k.positives += y;
          k.brier_calibrated += (d.probability - y) * (d.probability - y);
          k.brier_raw += (d.confidence - y) * (d.confidence - y);
          (y == 1 ? sum_pos : sum_neg) += d.probability;
        }
      }
    }
    if (k.cases > 0) {
      k.brier_calibrated /= k.cases;
      k.brier_raw /= k.cases;
    }
    if (k.positives > 0) k.mean_p_positive = sum_pos / k.positives;
    if (k.cases > k.positives) k.mean_p_negative = sum_neg / (k.cases - k.positives);
  }

  std::vector<double> predicted, measured, measured_all;
  for (std::size_t o = 0; o < no; ++o) {
    double previous = 0.0, previous_all = 0.0;
    for (int n = 0; n < nv; ++n) {
      TypeStudyStep& s = result.steps[o * static_cast<std::size_t>(nv) + static_cast<std::size_t>(n)];
      s.detection = static_cast<double>(own_found[o][static_cast<std::size_t>(n)]) / options.test_views;
      s.detection_all = static_cast<double>(own_found_all[o][static_cast<std::size_t>(n)]) / options.test_views;
      s.measured_gain = s.detection - previous;
      if (n >= 1) {
        predicted.push_back(s.predicted_gain);
        measured.push_back(s.measured_gain);
        measured_all.push_back(s.detection_all - previous_all);
      }
      previous = s.detection;
      previous_all = s.detection_all;
    }
  }
  for (int n = 0; n < nv; ++n) {
    result.accuracy.push_back(static_cast<double>(correct[static_cast<std::size_t>(n)]) /
                              static_cast<double>(no * static_cast<std::size_t>(options.test_views)));
    result.recognition_time_s.push_back(Median(times[static_cast<std::size_t>(n)]));
  }
  result.gain_correlation = Pearson(predicted, measured);
  result.gain_correlation_all = Pearson(predicted, measured_all);
  result.gain_pairs = static_cast<int>(predicted.size());
  return result;
}

std::string TypeStudyCsv(const TypeStudyResult& r) {
  std::string out =
      "object,views,azimuth_deg,registered,registered_later,unregistered,completeness,predicted_gain,"
      "detection,measured_gain,alignment_inliers,sift_inliers,direction_error_deg,ba_observations,"
      "ba_outliers,ba_rms_before_px,ba_rms_after_px,ba_rms_inliers_before_px,ba_rms_inliers_after_px,"
      "ba_cost_before,ba_cost_after,ba_time_ms,add_view_ms,detection_all\n";
  for (const TypeStudyStep& s : r.steps) {
    // An unregistered view has no direction: the field stays empty.
    const std::string dir = std::isnan(s.direction_error_deg) ? "" : fmt::format("{:.1f}", s.direction_error_deg);
    out += fmt::format("{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.2f},{:.2f},{:.2f},{:.1f},{:.4f}\n",
                       s.object, s.views, s.azimuth_deg, s.registered ? 1 : 0, s.registered_later,
                       s.unregistered, s.completeness, s.predicted_gain,
                       s.detection, s.measured_gain, s.alignment_inliers, s.sift_inliers, dir,
                       s.ba_observations, s.ba_outliers, s.ba_rms_before_px, s.ba_rms_after_px,
                       s.ba_rms_inliers_before_px, s.ba_rms_inliers_after_px, s.ba_cost_before, s.ba_cost_after,
                       1e3 * s.ba_time_s, 1e3 * s.add_view_time_s, s.detection_all);
  }
  return out;
}

std::string TypeStudyViewsCsv(const TypeStudyResult& r) {
  std::string out = "object,azimuth_deg,observed_at,registered_at,direction_error_deg\n";
  for (const TypeStudyView& v : r.final_views) {
    out += fmt::format("{},{},{},{},{:.1f}\n", v.object, v.azimuth_deg, v.observed_at, v.registered_at,
                       v.direction_error_deg);
  }
  return out;
}

}  // namespace curio::session
