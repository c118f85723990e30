// SPDX-License-Identifier: MIT
// `curio attend` (plane pop-out attention on RGB-D frames) and `curio eval-segmentation`
// (scores against mOSD labels).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/timer.h"
#include "curio/perception3d/debug_image.h"
#include "curio/perception3d/evaluation.h"
#include "curio/perception3d/features.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/pipeline.h"
#include "curio/perception3d/tracking.h"

namespace curio::cli {
namespace {

namespace p3 = curio::perception3d;

void BindAttention(CommandRegistry& registry, CLI::App* sub, p3::AttentionOptions& o) {
  registry.BindEnum(sub, "--plane-method", o.plane.method,
                    {{"ransac", p3::PlaneFitMethod::kRansac}, {"pso", p3::PlaneFitMethod::kPso}},
                    "Plane hypothesis search: ransac or pso (particle swarm)", "plane_method");
  registry.Bind(sub, "--subsample-step", o.plane.subsample_step, "Plane hypotheses on every n-th pixel");
  registry.Bind(sub, "--ransac-iterations", o.plane.ransac_iterations, "RANSAC hypotheses per plane");
  registry.Bind(sub, "--inlier-t0", o.plane.inlier_t0_m, "Plane inlier band t0 (m), t(z) = t0 + k z^2");
  registry.Bind(sub, "--inlier-k", o.plane.inlier_k_per_m, "Plane inlier band k (1/m)");
  registry.Bind(sub, "--max-planes", o.plane.max_planes, "Planes extracted per frame");
  registry.Bind(sub, "--max-tilt-deg", o.plane.max_tilt_deg, "Support normal within this of up");
  registry.Bind(sub, "--min-height", o.soi.min_height_m, "SOI points this far above the band (m)");
  registry.Bind(sub, "--max-height", o.soi.max_height_m, "SOI height band top (m)");
  registry.Bind(sub, "--min-extent", o.soi.min_extent_m, "Smallest SOI extent (m)");
  registry.Bind(sub, "--min-points", o.soi.min_points, "Smallest SOI pixel count");
  registry.Bind(sub, "--split-angle-deg", o.split.normal_angle_deg, "Patch growing: normal vs patch mean");
  registry.Bind(sub, "--split-colour", o.split.colour_distance, "Patch growing: Lab Delta E vs patch mean");
  registry.Bind(sub, "--merge-colour", o.split.merge_colour_distance, "Coplanar patches merge below this Delta E");
  registry.Bind(sub, "--patch-min-points", o.split.patch_min_points, "Smaller patches join a neighbour");
  registry.BindFlag(sub, "--split,!--no-split", o.split_sois, "Split SOIs holding touching objects (colour + convexity)", "split_sois");
  registry.BindFlag(sub, "--refine,!--no-refine", o.refine_masks, "GrabCut mask refinement", "refine_masks");
  registry.Bind(sub, "--grabcut-max-side", o.refine.max_side_px,
                "GrabCut on the crop shrunk to this longer side (px; 0 = full resolution)");
}

json::OrderedJson SoiJson(const p3::Soi& s) {
  json::OrderedJson j;
  j["id"] = s.id;
  j["pixels"] = s.pixels.size();
  j["centroid_m"] = {s.centroid.x(), s.centroid.y(), s.centroid.z()};
  j["box_center_m"] = {s.box.center.x(), s.box.center.y(), s.box.center.z()};
  j["box_size_m"] = {s.box.size.x(), s.box.size.y(), s.box.size.z()};
  j["box_yaw_rad"] = s.box.yaw_rad;
  j["bbox_px"] = {s.x0, s.y0, s.x1, s.y1};
  return j;
}

const char* StateName(p3::TrackState s) {
  switch (s) {
    case p3::TrackState::kNew: return "new";
    case p3::TrackState::kStable: return "stable";
    case p3::TrackState::kLost: return "lost";
  }
  return "new";
}

json::OrderedJson FeaturesJson(const p3::SoiFeatures& f) {
  json::OrderedJson j;
  j["hue_deg"] = f.hue_deg;
  j["hue_valid"] = f.hue_valid;
  j["saturation"] = f.saturation;
  j["lightness"] = f.lightness;
  j["chromatic_fraction"] = f.chromatic_fraction;
  json::OrderedJson vec = json::OrderedJson::object();
  const Eigen::VectorXd v = p3::FeatureVector(f);
  const auto& names = p3::FeatureNames();
  for (std::size_t k = 0; k < names.size(); ++k) vec[names[k]] = v[static_cast<Eigen::Index>(k)];
  j["vector"] = vec;
  return j;
}

// The frames named by the positional inputs: a PCD file is one frame, a folder is the sequence
// of its .pcd files in name order. NotFound for a missing path, InvalidData for a folder without
// PCD files.
Result<std::vector<std::string>> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (!std::filesystem::exists(in, ec)) return NotFound("no such file or folder", {in, 0, 0, ""});
    if (!std::filesystem::is_directory(in, ec)) {
      files.push_back(in);
      continue;
    }
    std::vector<std::string> seq;
    for (const auto& e : std::filesystem::directory_iterator(in, ec))
      if (e.is_regular_file() && e.path().extension() == ".pcd") seq.push_back(e.path().string());
    if (ec) return NotFound(fmt::format("cannot list folder: {}", ec.message()), {in, 0, 0, ""});
    if (seq.empty())
      return InvalidData("folder holds no .pcd files (a PCD sequence is expected)", {in, 0, 0, ""});
    std::sort(seq.begin(), seq.end());
    files.insert(files.end(), seq.begin(), seq.end());
  }
  return files;
}

json::OrderedJson PlaneJson(const p3::Plane& p) {
  json::OrderedJson j;
  j["normal"] = {p.normal.x(), p.normal.y(), p.normal.z()};
  j["d_m"] = p.d;
  j["inliers"] = p.inliers;
  j["rms_residual_m"] = p.rms_residual_m;
  j["area_m2"] = p.area_m2;
  j["coverage"] = p.coverage;
  return j;
}

}  // namespace

void Register_perception3d(CLI::App& app, CommandRegistry& registry) {
  // ---- attend ----
  auto attend = std::make_shared<p3::AttentionOptions>();
  auto track = std::make_shared<p3::TrackOptions>();
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto src = std::make_shared<p3::RgbdSource>();
  auto debug_image = std::make_shared<std::string>();
  auto features = std::make_shared<bool>(true);
  CLI::App* a = registry.Add(
      app, "attend", "Find the supporting plane and the SOIs (spaces of interest) in RGB-D frames",
      [attend, track, inputs, src, debug_image, features](Context& ctx) -> Status {
        CURIO_RETURN_IF_ERROR(track->Validate());
        std::vector<p3::RgbdSource> frames;
        CURIO_ASSIGN_OR_RETURN(std::vector<std::string> files, ExpandInputs(*inputs));
        for (const auto& path : files) frames.push_back(p3::RgbdSource{path, "", "", "", 0});
        if (!src->depth.empty()) frames.push_back(*src);
        if (frames.empty()) return InvalidArgument("attend: give PCD files, a folder of PCD files or --depth");
        attend->plane.seed = ctx.seed();
        p3::SoiTracker tracker(*track);
        json::OrderedJson out = json::OrderedJson::array();
        std::ostream& os = ctx.out();
        int without_support = 0;
        for (std::size_t f = 0; f < frames.size(); ++f) {
          if (ctx.interrupted()) return Cancelled(fmt::format("interrupted after {} frames", f));
          const auto& fr = frames[f];
          const std::string name = fr.pcd.empty() ? fr.depth : fr.pcd;
          for (const std::string& p : {fr.pcd, fr.depth, fr.color, fr.intrinsics})
            if (!p.empty()) CURIO_RETURN_IF_ERROR(ctx.AddInput(p));
          CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud, p3::LoadRgbd(fr));
          auto r = p3::Attend(*attend, cloud);
          json::OrderedJson jf;
          jf["frame"] = f;
          jf["input"] = name;
          if (!r.ok() && r.error().code() == StatusCode::kFailedPrecondition && frames.size() > 1) {
            // A frame of a sequence without a table is reported and skipped; its tracks miss.
            ++without_support;
            ctx.Warn(r.error().WithLocation({name, 0, 0, ""}));
            CURIO_RETURN_IF_ERROR(tracker.Update(cloud, {}).status());
            jf["support"] = nullptr;
            jf["error"] = r.error().message();
            out.push_back(jf);
            os << fmt::format("{}: {}\n", name, r.error().message());
            continue;
          }
          if (!r.ok()) return r.error().WithLocation({name, 0, 0, ""});
          // Persistent ids: the SOIs take their track ids.
          CURIO_ASSIGN_OR_RETURN(std::vector<int> ids, tracker.Update(cloud, r->sois));
          for (std::size_t k = 0; k < r->sois.size(); ++k) r->sois[k].id = ids[k];
          const p3::Plane& sp = *r->planes.support();
          jf["support"] = PlaneJson(sp);
          json::OrderedJson planes = json::OrderedJson::array();
          for (const auto& p : r->planes.planes) planes.push_back(PlaneJson(p));
          jf["planes"] = planes;
          os << fmt::format("{}: supporting plane n=({:.3f}, {:.3f}, {:.3f}) d={:.3f} m, {} inliers, "
                            "{:.2f} m^2; {} SOIs\n",
                            name, sp.normal.x(), sp.normal.y(), sp.normal.z(), sp.d, sp.inliers,
                            sp.area_m2, r->sois.size());
          json::OrderedJson sois = json::OrderedJson::array();
          for (const auto& s : r->sois) {
            json::OrderedJson js = SoiJson(s);
            const auto t = std::find_if(tracker.tracks().begin(), tracker.tracks().end(),
                                        [&](const p3::Track& tr) { return tr.id == s.id; });
            const p3::TrackState state = t != tracker.tracks().end() ? t->state : p3::TrackState::kNew;
            js["track_state"] = StateName(state);
            js["frames_seen"] = t != tracker.tracks().end() ? t->frames_seen : 1;
            std::string colour;
            if (*features) {
              auto feat = p3::ComputeFeatures(cloud, s, sp);
              if (!feat.ok()) return feat.error().WithLocation({name, 0, 0, "soi"});
              js["features"] = FeaturesJson(*feat);
              colour = feat->hue_valid ? fmt::format(", hue {:.0f} deg", feat->hue_deg)
                                       : fmt::format(", achromatic (L {:.2f})", feat->lightness);
              colour += fmt::format(", elongation {:.2f}, height {:.3f} m", feat->elongation, feat->height_m);
            }
            sois.push_back(js);
            os << fmt::format("  SOI {} ({}): {} px, centroid ({:.3f}, {:.3f}, {:.3f}) m, box {:.3f} x "
                              "{:.3f} x {:.3f} m{}\n",
                              s.id, StateName(state), s.pixels.size(), s.centroid.x(), s.centroid.y(),
                              s.centroid.z(), s.box.size.x(), s.box.size.y(), s.box.size.z(), colour);
          }
          jf["sois"] = sois;
          jf["seconds"] = {{"plane", r->summary.plane_seconds}, {"soi", r->summary.soi_seconds},
                           {"split", r->summary.split_seconds}, {"refine", r->summary.refine_seconds}};
          out.push_back(jf);
          if (!debug_image->empty()) {
            std::string path = *debug_image;
            if (frames.size() > 1) {
              const std::filesystem::path dp(path);
              path = (dp.parent_path() / fmt::format("{}-{}{}", dp.stem().string(), f,
                                                      dp.extension().string())).string();
            }
            CURIO_RETURN_IF_ERROR(p3::WritePng(path, p3::RenderDebugImage(cloud, *r)));
          }
        }
        ctx.results()["frames"] = out;
        json::OrderedJson tracks = json::OrderedJson::array();
        for (const auto& t : tracker.tracks())
          tracks.push_back({{"id", t.id}, {"state", StateName(t.state)}, {"frames_seen", t.frames_seen},
                            {"misses", t.misses}});
        ctx.results()["tracks"] = tracks;
        ctx.results()["stable_ids"] = tracker.StableIds();
        ctx.results()["frames_without_support"] = without_support;
        if (frames.size() > 1) {
          os << fmt::format("{} frames, {} without a supporting plane; stable tracks:", frames.size(),
                            without_support);
          for (int id : tracker.StableIds()) os << " " << id;
          os << "\n";
        }
        return Status::Ok();
      });
  a->add_option("inputs", *inputs,
                "Organized PCD files or folders of them (a sequence, in name order, is tracked)");
  a->add_option("--depth", src->depth, "16-bit depth image (PNG/TIFF)");
  a->add_option("--color", src->color, "8-bit colour image of the same size");
  a->add_option("--intrinsics", src->intrinsics, "Intrinsics (Open3D/curio JSON or PCL XML)");
  a->add_option("--depth-scale", src->depth_metres_per_unit,
                "Metres per depth unit (TUM 0.0002, mm 0.001); default from intrinsics or 0.001");
  a->add_option("--debug-image", *debug_image,
                "Write plane, SOI masks and ids over the image (PNG; NAME-<frame>.png for a sequence)");
  registry.BindFlag(a, "--features,!--no-features", *features, "Per-SOI colour and shape features", "features");
  registry.Bind(a, "--track-stable-after", track->stable_after, "A track is stable after this many matches");
  registry.Bind(a, "--track-lost-after", track->lost_after, "A track is lost after this many misses");
  registry.Bind(a, "--track-max-distance", track->max_distance_m, "Track gate: centroid distance (m)");
  BindAttention(registry, a, *attend);

  // ---- eval-segmentation ----
  auto eval_opts = std::make_shared<p3::AttentionOptions>();
  auto eval_inputs = std::make_shared<std::vector<std::string>>();
  CLI::App* e = registry.Add(
      app, "eval-segmentation",
      "Score plane + object segmentation against labelled clouds (mOSD: 1-9 table, object = label/10)",
      [eval_opts, eval_inputs](Context& ctx) -> Status {
        eval_opts->plane.seed = ctx.seed();
        json::OrderedJson scenes = json::OrderedJson::array();
        int objects = 0, matched = 0, over = 0, under = 0;
        double min_table = 1, sum_table = 0;
        std::ostream& os = ctx.out();
        os << fmt::format("{:<28} {:>4} {:>7} {:>5} {:>6} {:>9} {:>8}\n", "scene", "gt", "matched",
                          "over", "under", "table_iou", "ms");
        for (const auto& path : *eval_inputs) {
          CURIO_RETURN_IF_ERROR(ctx.AddInput(path));
          CURIO_ASSIGN_OR_RETURN(p3::OrganizedCloud cloud, p3::ReadPcd(path));
          CURIO_RETURN_IF_ERROR(p3::RequireOrganized(cloud, path));
          if (!cloud.has_labels())
            return InvalidData("cloud has no \"label\" field to score against", {path, 0, 0, "label"});
          Timer timer;
          auto r = p3::Attend(*eval_opts, cloud);
          const double ms = timer.ElapsedSeconds() * 1e3;
          std::vector<std::vector<int>> segs;
          std::vector<std::uint8_t> table;
          if (r.ok()) {
            for (const auto& s : r->sois) segs.push_back(s.pixels);
            table = r->table_mask;
          } else if (r.error().code() != StatusCode::kFailedPrecondition) {
            return r.error().WithLocation({path, 0, 0, ""});
          }
          CURIO_ASSIGN_OR_RETURN(p3::SceneScore sc, p3::ScoreSegmentation(cloud, segs, table));
          objects += sc.objects;
          matched += sc.matched;
          over += sc.over_segmented;
          under += sc.under_segmented;
          min_table = std::min(min_table, sc.table_iou);
          sum_table += sc.table_iou;
          const std::string name = std::filesystem::path(path).stem().string();
          os << fmt::format("{:<28} {:>4} {:>7} {:>5} {:>6} {:>9.4f} {:>8.1f}\n", name, sc.objects,
                            sc.matched, sc.over_segmented, sc.under_segmented, sc.table_iou, ms);
          json::OrderedJson js;
          js["scene"] = name;
          js["objects"] = sc.objects;
          js["matched"] = sc.matched;
          js["over_segmented"] = sc.over_segmented;
          js["under_segmented"] = sc.under_segmented;
          js["segments"] = sc.segments;
          js["table_iou"] = sc.table_iou;
          js["ms"] = ms;
          json::OrderedJson po = json::OrderedJson::array();
          for (const auto& ob : sc.per_object)
            po.push_back({{"object", ob.object_id}, {"pixels", ob.pixels}, {"best_iou", ob.best_iou},
                          {"matched", ob.matched}});
          js["per_object"] = po;
          if (!r.ok()) js["error"] = r.error().ToString();
          scenes.push_back(js);
        }
        const double n = static_cast<double>(eval_inputs->size());
        os << fmt::format("total: {} of {} objects matched at IoU >= 0.5; over {}, under {}; table "
                          "IoU mean {:.4f}, min {:.4f}\n",
                          matched, objects, over, under, n > 0 ? sum_table / n : 0.0, min_table);
        ctx.results()["scenes"] = scenes;
        ctx.results()["objects"] = objects;
        ctx.results()["matched"] = matched;
        ctx.results()["over_segmented"] = over;
        ctx.results()["under_segmented"] = under;
        ctx.results()["table_iou_mean"] = n > 0 ? sum_table / n : 0.0;
        ctx.results()["table_iou_min"] = min_table;
        return Status::Ok();
      });
  e->add_option("inputs", *eval_inputs, "Labelled organized PCD files")->required();
  BindAttention(registry, e, *eval_opts);
}

}  // namespace curio::cli
