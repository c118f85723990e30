// SPDX-License-Identifier: MIT
// `curio types learn|recognise|status`: view-based object-type models (seed 002 §2.4).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/file.h"
#include "curio/core/plot.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/object_model.h"
#include "curio/perception3d/pipeline.h"
#include "curio/session/type_study.h"

namespace curio::cli {
namespace {

namespace p3 = curio::perception3d;

struct TypesArgs {
  p3::ObjectModelOptions model;
  p3::CompletenessOptions completeness;
  std::vector<std::string> inputs;
  std::vector<std::string> models;
  std::string label;
  std::string out;
  bool calibrate = false;
  bool sois = false;           // recognise on the attention pipeline's SOIs, not whole scenes.
  double support_max_distance_m = 2.0;
  double support_min_coverage = 0.25;
  p3::CameraIntrinsics intrinsics;
  session::TypeStudyOptions study;
  std::string study_dir;
};

json::OrderedJson DetectionJson(const p3::Detection& d) {
  const Eigen::Vector3d t = d.camera_T_model.translation();
  return {{"label", d.label},
          {"found", d.found},
          {"probability", d.probability},
          {"confidence", d.confidence},
          {"inliers", d.inliers},
          {"correspondences", d.correspondences},
          {"inlier_ratio", d.inlier_ratio},
          {"residual_m", d.residual_m},
          {"best_view", d.best_view},
          // false: found by a view still waiting for registration; the pose is in its own frame.
          {"registered", d.registered},
          {"found_registered", d.found_registered},
          {"translation_m", {t.x(), t.y(), t.z()}}};
}

// The study's figures: CSV of every step, accuracy per view count, and three SVG plots.
Status WriteStudy(const std::string& dir, const session::TypeStudyResult& r,
                  const session::TypeStudyOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(fmt::format("{}: cannot create the folder: {}", dir, ec.message()));
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/types-study.csv", session::TypeStudyCsv(r)));
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/types-views.csv", session::TypeStudyViewsCsv(r)));
  std::string acc = "views,accuracy,median_recognition_ms\n";
  PlotSeries accuracy{"recognition accuracy", {}, {}};
  for (std::size_t n = 0; n < r.accuracy.size(); ++n) {
    acc += fmt::format("{},{:.4f},{:.2f}\n", n + 1, r.accuracy[n], 1e3 * r.recognition_time_s[n]);
    accuracy.x.push_back(static_cast<double>(n + 1));
    accuracy.y.push_back(r.accuracy[n]);
  }
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/types-accuracy.csv", acc));
  std::vector<PlotSeries> completeness, detection;
  PlotSeries gains{"", {}, {}};
  for (const session::TypeStudyStep& s : r.steps) {
    if (completeness.empty() || completeness.back().name != s.object) {
      completeness.push_back({s.object, {}, {}});
      detection.push_back({s.object + " (detection)", {}, {}});
    }
    completeness.back().x.push_back(s.views);
    completeness.back().y.push_back(s.completeness);
    if (s.views >= 2) {
      gains.x.push_back(s.predicted_gain);
      gains.y.push_back(s.measured_gain);
    }
  }
  // Scatter: each (predicted, measured) pair alone, separated by breaks.
  PlotSeries scatter{"", {}, {}};
  for (std::size_t i = 0; i < gains.x.size(); ++i) {
    scatter.x.push_back(gains.x[i]);
    scatter.y.push_back(gains.y[i]);
    scatter.x.push_back(gains.x[i]);
    scatter.y.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  PlotOptions pa;
  pa.title = fmt::format("Recognition accuracy vs learned views ({} objects x {} test views)",
                         completeness.size(), o.test_views);
  pa.x_label = "learned views per model";
  pa.y_label = "accuracy";
  pa.y_min = 0.0;
  pa.y_max = 1.0;
  pa.markers = true;
  CURIO_ASSIGN_OR_RETURN(std::string svg_a, LinePlotSvg(pa, {accuracy}));
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/types-accuracy.svg", svg_a));
  PlotOptions pc = pa;
  pc.title = "Model completeness p(o) after each learned view";
  pc.y_label = "completeness";
  CURIO_ASSIGN_OR_RETURN(std::string svg_c, LinePlotSvg(pc, completeness));
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(dir + "/types-completeness.svg", svg_c));
  PlotOptions pg;
  pg.title = fmt::format("Predicted gain g vs measured gain in detection (r = {:.2f}, {} views)",
                         r.gain_correlation, r.gain_pairs);
  pg.x_label = "predicted gain g = p_n+1(o) - p_n(o)";
  pg.y_label = "measured gain in detection";
  pg.markers = true;
  CURIO_ASSIGN_OR_RETURN(std::string svg_g, LinePlotSvg(pg, {scatter}));
  return WriteFileAtomically(dir + "/types-gain.svg", svg_g);
}

json::OrderedJson CompletenessJson(const p3::CompletenessReport& r) {
  json::OrderedJson j;
  j["completeness"] = r.completeness;
  j["covered_fraction"] = r.covered_fraction;
  j["best_gain"] = r.best_gain;
  j["best_direction"] = {r.best_direction.x(), r.best_direction.y(), r.best_direction.z()};
  json::OrderedJson gaps = json::OrderedJson::array();
  for (std::size_t i = 0; i < r.gaps.size() && i < 10; ++i) {
    const auto& g = r.gaps[i];
    gaps.push_back({{"direction", {g.direction.x(), g.direction.y(), g.direction.z()}},
                    {"detection", g.detection},
                    {"gain", g.gain}});
  }
  j["gaps"] = gaps;
  j["gaps_total"] = r.gaps.size();
  return j;
}

void PrintCompleteness(std::ostream& out, const p3::CompletenessReport& r) {
  out << fmt::format(
      "completeness {:.3f}, view sphere covered {:.0f}%, {} gap directions; best next view "
      "from ({:.2f}, {:.2f}, {:.2f}) would gain {:.3f}\n",
      r.completeness, 100.0 * r.covered_fraction, r.gaps.size(), r.best_direction.x(),
      r.best_direction.y(), r.best_direction.z(), r.best_gain);
}

void BindCommon(CommandRegistry& reg, CLI::App* sub, TypesArgs& a) {
  reg.Bind(sub, "--sift-features", a.model.sift_features, "Max SIFT keypoints per view");
  reg.Bind(sub, "--ransac-iterations", a.model.ransac_iterations, "RANSAC iterations");
  reg.Bind(sub, "--inlier-threshold-m", a.model.inlier_threshold_m, "RANSAC inlier distance, metres");
  reg.Bind(sub, "--min-inliers", a.model.min_inliers, "Inliers needed for a detection");
  reg.Bind(sub, "--fx", a.intrinsics.fx, "Focal length x (pixels) for unorganized clouds");
  reg.Bind(sub, "--fy", a.intrinsics.fy, "Focal length y (pixels)");
  reg.Bind(sub, "--cx", a.intrinsics.cx, "Principal point x (pixels)");
  reg.Bind(sub, "--cy", a.intrinsics.cy, "Principal point y (pixels)");
}

}  // namespace

void Register_types(CLI::App& app, CommandRegistry& registry) {
  CLI::App* group = registry.Add(app, "types", "View-based 3D object-type models (SIFT + SHOT)");
  auto args = std::make_shared<TypesArgs>();
  args->intrinsics.width = 640;
  args->intrinsics.height = 480;

  CLI::App* learn = registry.Add(*group, "learn", "Learn a model from segmented views (PCD files)",
                                 [args](Context& ctx) -> Status {
    TypesArgs& a = *args;
    a.model.seed = ctx.seed();
    CURIO_RETURN_IF_ERROR(a.model.Validate());
    p3::ObjectModel model;
    model.label = a.label;
    json::OrderedJson views = json::OrderedJson::array();
    for (const std::string& path : a.inputs) {
      CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
      CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud, p3::ReadPcd(path));
      auto added = p3::AddView(a.model, p3::ObjectObservation{&cloud, {}, a.intrinsics}, model);
      if (!added.ok()) return added.error().WithContext(path);
      const auto& r = *added;
      if (!r.registered) {
        // Kept in the model file: a later view may place it (AddView retries it).
        ctx.Warn(FailedPrecondition(r.why_unregistered).WithContext(path));
      }
      ctx.out() << fmt::format("{}: {} {} with {} SIFT and {} SHOT features", path,
                               r.registered ? "view" : "unregistered view", r.view_index,
                               r.sift_features, r.shot_features);
      if (!r.registered_from_pending.empty()) {
        ctx.out() << fmt::format(", placed {} waiting view(s)", r.registered_from_pending.size());
      }
      if (r.registered && r.view_index > 0) {
        ctx.out() << fmt::format(", aligned on {} inliers; bundle adjustment {:.2f} -> {:.2f} px",
                                 r.alignment_inliers, r.bundle_adjustment.rms_before_px,
                                 r.bundle_adjustment.rms_after_px);
      }
      ctx.out() << "\n";
      views.push_back({{"input", path},
                       {"registered", r.registered},
                       {"registered_from_pending", r.registered_from_pending},
                       {"view", r.view_index},
                       {"sift", r.sift_features},
                       {"shot", r.shot_features},
                       {"alignment_inliers", r.alignment_inliers},
                       {"sift_inliers", r.sift_inliers},
                       {"ba_rms_before_px", r.bundle_adjustment.rms_before_px},
                       {"ba_rms_after_px", r.bundle_adjustment.rms_after_px},
                       {"time_s", r.time_s}});
    }
    if (a.calibrate) CURIO_RETURN_IF_ERROR(p3::CalibrateModel(a.model, model));
    CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport rep, p3::AssessCompleteness(a.completeness, model));
    CURIO_RETURN_IF_ERROR(p3::SaveObjectModel(a.out, model));
    PrintCompleteness(ctx.out(), rep);
    ctx.out() << "model written to " << a.out << "\n";
    ctx.results()["label"] = model.label;
    ctx.results()["views"] = views;
    ctx.results()["unregistered_views"] = model.unregistered.size();
    ctx.results()["calibrated"] = model.calibrated;
    ctx.results()["completeness"] = CompletenessJson(rep);
    ctx.results()["model"] = a.out;
    return Status::Ok();
  });
  learn->add_option("inputs", args->inputs, "Segmented views of one object, in order (PCD)")
      ->required();
  learn->add_option("--label", args->label, "Object type name, e.g. \"milk carton\"")->required();
  learn->add_option("--out,-o", args->out, "Model file to write (atomically)")->required();
  registry.BindFlag(learn, "--calibrate", args->calibrate,
                    "Learn p(o|c) and p(o_j|theta) from virtual views (slower)");
  BindCommon(registry, learn, *args);

  CLI::App* rec = registry.Add(*group, "recognise", "Recognise learned models in a scene (PCD)",
                               [args](Context& ctx) -> Status {
    TypesArgs& a = *args;
    a.model.seed = ctx.seed();
    CURIO_RETURN_IF_ERROR(a.model.Validate());
    std::vector<p3::ObjectModel> models;
    for (const std::string& path : a.models) {
      CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
      CURIO_ASSIGN_OR_RETURN(p3::ObjectModel m, p3::LoadObjectModel(path));
      models.push_back(std::move(m));
    }
    std::vector<const p3::ObjectModel*> ptrs;
    for (const auto& m : models) ptrs.push_back(&m);
    json::OrderedJson scenes = json::OrderedJson::array();
    p3::AttentionOptions attention;
    attention.plane.max_support_distance_m = a.support_max_distance_m;
    attention.plane.min_support_coverage = a.support_min_coverage;
    CURIO_RETURN_IF_ERROR(attention.Validate());
    for (const std::string& path : a.inputs) {
      CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
      CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud, p3::ReadPcd(path));
      // The regions to recognise: the whole cloud, or each SOI of the attention step.
      std::vector<std::vector<std::uint8_t>> masks;
      json::OrderedJson regions = json::OrderedJson::array();
      if (a.sois) {
        auto att = p3::Attend(attention, cloud);
        if (!att.ok()) return att.error().WithContext(path);
        for (const p3::Soi& soi : att->sois) {
          masks.push_back(soi.Mask(cloud.width, cloud.height));
          regions.push_back({{"soi", soi.id}, {"pixels", soi.pixels.size()},
                             {"box", {soi.x0, soi.y0, soi.x1, soi.y1}}});
        }
      } else {
        masks.emplace_back();
        regions.push_back({{"soi", nullptr}});
      }
      json::OrderedJson dets = json::OrderedJson::array();
      double time_s = 0.0;
      for (std::size_t k = 0; k < masks.size(); ++k) {
        auto r = p3::Recognise(a.model, ptrs, p3::ObjectObservation{&cloud, masks[k], a.intrinsics});
        if (!r.ok()) return r.error().WithContext(a.sois ? fmt::format("{}: SOI {}", path, k) : path);
        time_s += r->time_s;
        for (const p3::Detection& d : r->detections) {
          ctx.out() << fmt::format(
              "{}{}: {} {} (p = {:.2f}, {} of {} matches consistent, ratio {:.3f}, residual {:.1f} mm{})\n",
              path, a.sois ? fmt::format(" SOI {}", k) : "", d.label, d.found ? "found" : "not found",
              d.probability, d.inliers, d.correspondences, d.inlier_ratio, d.residual_m * 1e3,
              d.registered ? "" : "; by an unregistered view, pose in its own frame");
          json::OrderedJson j = DetectionJson(d);
          j["region"] = regions[k];
          dets.push_back(j);
        }
      }
      scenes.push_back({{"input", path}, {"regions", masks.size()}, {"detections", dets}, {"time_s", time_s}});
    }
    ctx.results()["scenes"] = scenes;
    return Status::Ok();
  });
  rec->add_option("inputs", args->inputs, "Scene clouds (PCD)")->required();
  rec->add_option("--model,-m", args->models, "Model file(s)")->required();
  registry.BindFlag(rec, "--sois", args->sois,
                    "Recognise on each SOI of the attention step (plane pop-out) instead of the whole cloud");
  registry.Bind(rec, "--support-max-distance-m", args->support_max_distance_m,
                "With --sois: farthest supporting plane, metres");
  registry.Bind(rec, "--support-min-coverage", args->support_min_coverage,
                "With --sois: least share of its hull a supporting plane's inliers cover");
  BindCommon(registry, rec, *args);

  CLI::App* status = registry.Add(*group, "status", "Completeness and gaps of a model",
                                  [args](Context& ctx) -> Status {
    TypesArgs& a = *args;
    json::OrderedJson out = json::OrderedJson::array();
    for (const std::string& path : a.models) {
      CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
      CURIO_ASSIGN_OR_RETURN(p3::ObjectModel m, p3::LoadObjectModel(path));
      CURIO_ASSIGN_OR_RETURN(p3::CompletenessReport rep, p3::AssessCompleteness(a.completeness, m));
      ctx.out() << path << ": '" << m.label << "', " << m.views.size() << " views, "
                << (m.calibrated ? "calibrated" : "not calibrated (prior view model)") << "\n  ";
      PrintCompleteness(ctx.out(), rep);
      json::OrderedJson j = CompletenessJson(rep);
      j["model"] = path;
      j["label"] = m.label;
      j["views"] = m.views.size();
      j["calibrated"] = m.calibrated;
      out.push_back(j);
    }
    ctx.results()["models"] = out;
    return Status::Ok();
  });
  status->add_option("models", args->models, "Model file(s)")->required();
  registry.Bind(status, "--sphere-samples", args->completeness.sphere_samples,
                "Directions sampled on the view sphere");

  CLI::App* study = registry.Add(*group, "study",
                                 "Simulated-catalogue study: accuracy, completeness and gain per learned view",
                                 [args](Context& ctx) -> Status {
    TypesArgs& a = *args;
    a.study.seed = ctx.seed();
    a.study.model.seed = ctx.seed();
    auto r = session::RunTypeStudy(a.study);
    if (!r.ok()) return r.error();
    for (const std::string& p : r->problems) ctx.Warn(InvalidData(p));
    for (std::size_t n = 0; n < r->accuracy.size(); ++n) {
      ctx.out() << fmt::format("{:2} views: accuracy {:.3f}, median recognition {:.1f} ms\n", n + 1,
                               r->accuracy[n], 1e3 * r->recognition_time_s[n]);
    }
    double before = 0.0, after = 0.0, inliers_before = 0.0, inliers_after = 0.0, ba_ms = 0.0;
    int ba_views = 0, ba_outliers = 0, ba_observations = 0;
    json::OrderedJson steps = json::OrderedJson::array();
    for (const session::TypeStudyStep& s : r->steps) {
      if (s.ba_observations > 0) {
        before += s.ba_rms_before_px;
        after += s.ba_rms_after_px;
        inliers_before += s.ba_rms_inliers_before_px;
        inliers_after += s.ba_rms_inliers_after_px;
        ba_outliers += s.ba_outliers;
        ba_observations += s.ba_observations;
        ba_ms += 1e3 * s.ba_time_s;
        ++ba_views;
      }
      steps.push_back({{"object", s.object}, {"views", s.views}, {"azimuth_deg", s.azimuth_deg},
                       {"registered", s.registered}, {"registered_later", s.registered_later},
                       {"unregistered", s.unregistered},
                       {"direction_error_deg", std::isnan(s.direction_error_deg)
                                                   ? json::OrderedJson(nullptr)
                                                   : json::OrderedJson(s.direction_error_deg)},
                       {"completeness", s.completeness}, {"predicted_gain", s.predicted_gain},
                       {"detection", s.detection}, {"measured_gain", s.measured_gain},
                       {"detection_all", s.detection_all},
                       {"ba_rms_before_px", s.ba_rms_before_px}, {"ba_rms_after_px", s.ba_rms_after_px},
                       {"ba_rms_inliers_before_px", s.ba_rms_inliers_before_px},
                       {"ba_rms_inliers_after_px", s.ba_rms_inliers_after_px},
                       {"ba_outliers", s.ba_outliers}, {"ba_time_s", s.ba_time_s}});
    }
    const double n_ba = std::max(1, ba_views);
    ctx.out() << fmt::format(
        "predicted vs measured gain: r = {:.3f} over {} views (detection by registered views; "
        "{:.3f} by all views, waiting ones included); bundle adjustment mean reprojection "
        "{:.3f} -> {:.3f} px ({:.3f} -> {:.3f} px over the {} of {} observations kept as inliers), "
        "{:.2f} ms per view ({} views)\n",
        r->gain_correlation, r->gain_pairs, r->gain_correlation_all, before / n_ba, after / n_ba, inliers_before / n_ba,
        inliers_after / n_ba, ba_observations - ba_outliers, ba_observations, ba_ms / n_ba, ba_views);
    // Registration against the renderer's truth, per object: the final views' direction errors.
    json::OrderedJson registration = json::OrderedJson::array();
    for (std::size_t i = 0; i < r->final_views.size();) {
      const std::string& object = r->final_views[i].object;
      double sum = 0.0, worst = 0.0;
      int n = 0;
      for (; i < r->final_views.size() && r->final_views[i].object == object; ++i, ++n) {
        sum += r->final_views[i].direction_error_deg;
        worst = std::max(worst, r->final_views[i].direction_error_deg);
      }
      ctx.out() << fmt::format("{}: {} registered views, direction error mean {:.1f} deg, max {:.1f} deg\n",
                               object, n, sum / n, worst);
      registration.push_back({{"object", object}, {"views", n}, {"direction_error_mean_deg", sum / n},
                              {"direction_error_max_deg", worst}});
    }
    ctx.results()["registration"] = registration;
    json::OrderedJson calibration = json::OrderedJson::array();
    for (const session::TypeCalibration& c : r->calibration) {
      ctx.out() << fmt::format(
          "{}: p(o|c) = sigmoid({:.2f} c {:+.2f}), p(o_j|theta) = sigmoid({:.2f} cos {:+.2f}); "
          "completeness {:.3f} (prior curve) -> {:.3f} (calibrated)\n",
          c.object, c.confidence.a, c.confidence.b, c.view_success.a, c.view_success.b,
          c.completeness_prior, c.completeness_calibrated);
      calibration.push_back({{"object", c.object},
                             {"confidence_a", c.confidence.a},
                             {"confidence_b", c.confidence.b},
                             {"view_success_a", c.view_success.a},
                             {"view_success_b", c.view_success.b},
                             {"completeness_prior", c.completeness_prior},
                             {"completeness_calibrated", c.completeness_calibrated}});
    }
    const session::CalibrationCheck& k = r->calibration_check;
    if (k.cases > 0) {
      ctx.out() << fmt::format(
          "held-out p(o|c) over {} (test view, model) cases ({} showing the object): Brier {:.4f} "
          "(raw confidence {:.4f}); mean p {:.3f} where shown, {:.3f} otherwise; calibration "
          "{:.1f} s\n",
          k.cases, k.positives, k.brier_calibrated, k.brier_raw, k.mean_p_positive,
          k.mean_p_negative, r->calibration_time_s);
    }
    ctx.results()["calibration"] = calibration;
    ctx.results()["calibration_check"] = {{"cases", k.cases},
                                          {"positives", k.positives},
                                          {"brier_calibrated", k.brier_calibrated},
                                          {"brier_raw", k.brier_raw},
                                          {"mean_p_positive", k.mean_p_positive},
                                          {"mean_p_negative", k.mean_p_negative}};
    if (!a.study_dir.empty()) {
      CURIO_RETURN_IF_ERROR(WriteStudy(a.study_dir, *r, a.study));
      ctx.out() << "figures written to " << a.study_dir << "\n";
    }
    ctx.results()["accuracy"] = r->accuracy;
    ctx.results()["recognition_time_s"] = r->recognition_time_s;
    ctx.results()["gain_correlation"] = r->gain_correlation;
    ctx.results()["gain_pairs"] = r->gain_pairs;
    ctx.results()["gain_correlation_all"] = r->gain_correlation_all;
    ctx.results()["ba_mean_rms_before_px"] = before / n_ba;
    ctx.results()["ba_mean_rms_after_px"] = after / n_ba;
    ctx.results()["ba_mean_rms_inliers_before_px"] = inliers_before / n_ba;
    ctx.results()["ba_mean_rms_inliers_after_px"] = inliers_after / n_ba;
    ctx.results()["ba_outlier_observations"] = ba_outliers;
    ctx.results()["ba_observations"] = ba_observations;
    ctx.results()["ba_mean_time_s"] = ba_ms / n_ba / 1e3;
    ctx.results()["steps"] = steps;
    return Status::Ok();
  });
  study->add_option("--objects", args->study.objects,
                    "Catalogue types (default: coke can, ice tea bottle, milk box, corn flakes, coffee box, mug)");
  registry.Bind(study, "--views", args->study.max_views, "Learned views per object (1..16)");
  registry.Bind(study, "--test-views", args->study.test_views, "Held-out test views per object");
  study->add_option("--out-dir", args->study_dir, "Folder for types-study.csv, types-accuracy.csv and SVG plots");
  registry.Bind(study, "--ransac-iterations", args->study.model.ransac_iterations, "RANSAC iterations");
  registry.Bind(study, "--calibrate", args->study.calibrate,
                "Calibrate the final models' p(o|c) on virtual renders and check it on the test views");
}

}  // namespace curio::cli
