// SPDX-License-Identifier: MIT
// `curio types learn|recognise|status`: view-based object-type models (seed 002 §2.4).
#include <fmt/format.h>

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/object_model.h"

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
  p3::CameraIntrinsics intrinsics;
};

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
      ctx.out() << fmt::format("{}: view {} with {} SIFT and {} SHOT features", path, r.view_index,
                               r.sift_features, r.shot_features);
      if (r.view_index > 0) {
        ctx.out() << fmt::format(", aligned on {} inliers; bundle adjustment {:.2f} -> {:.2f} px",
                                 r.alignment_inliers, r.bundle_adjustment.rms_before_px,
                                 r.bundle_adjustment.rms_after_px);
      }
      ctx.out() << "\n";
      views.push_back({{"input", path},
                       {"view", r.view_index},
                       {"sift", r.sift_features},
                       {"shot", r.shot_features},
                       {"alignment_inliers", r.alignment_inliers},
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
    for (const std::string& path : a.inputs) {
      CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
      CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud, p3::ReadPcd(path));
      auto r = p3::Recognise(a.model, ptrs, p3::ObjectObservation{&cloud, {}, a.intrinsics});
      if (!r.ok()) return r.error().WithContext(path);
      json::OrderedJson dets = json::OrderedJson::array();
      for (const p3::Detection& d : r->detections) {
        ctx.out() << fmt::format(
            "{}: {} {} (p = {:.2f}, {} of {} matches consistent, ratio {:.3f}, residual {:.1f} mm)\n",
            path, d.label, d.found ? "found" : "not found", d.probability, d.inliers,
            d.correspondences, d.inlier_ratio, d.residual_m * 1e3);
        const Eigen::Vector3d t = d.camera_T_model.translation();
        dets.push_back({{"label", d.label},
                        {"found", d.found},
                        {"probability", d.probability},
                        {"confidence", d.confidence},
                        {"inliers", d.inliers},
                        {"correspondences", d.correspondences},
                        {"inlier_ratio", d.inlier_ratio},
                        {"residual_m", d.residual_m},
                        {"best_view", d.best_view},
                        {"translation_m", {t.x(), t.y(), t.z()}}});
      }
      scenes.push_back({{"input", path}, {"detections", dets}, {"time_s", r->time_s}});
    }
    ctx.results()["scenes"] = scenes;
    return Status::Ok();
  });
  rec->add_option("inputs", args->inputs, "Scene clouds (PCD)")->required();
  rec->add_option("--model,-m", args->models, "Model file(s)")->required();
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
}

}  // namespace curio::cli
