// SPDX-License-Identifier: MIT
// `curio validate`, `curio import`, `curio simulate`: the recording format of the session library.
#include <fmt/format.h>

#include <memory>
#include <ostream>

#include "curio/cli/app.h"
#include "curio/session/import.h"
#include "curio/session/simulate.h"
#include "curio/session/validate.h"

namespace curio::cli {
namespace {

struct ValidateArgs {
  std::string dir;
  session::ValidateOptions options;
  bool headers_only = false;
};

struct ImportArgs {
  std::string input;
  std::string out;
  session::ImportOptions options;
};

struct SimulateArgs {
  std::string out;
  bool every_tick = false;
  session::SimulateOptions options;
};

json::OrderedJson ProblemJson(const Status& s) {
  json::OrderedJson j;
  j["code"] = std::string(StatusCodeName(s.code()));
  j["file"] = s.location().file;
  if (s.location().line > 0) j["line"] = s.location().line;
  if (!s.location().field.empty()) j["field"] = s.location().field;
  j["message"] = s.message();
  return j;
}

Status RunValidate(Context& ctx, ValidateArgs& a) {
  a.options.check_images = !a.headers_only;
  const session::ValidationReport report = session::Validate(a.dir, a.options);
  auto& r = ctx.results();
  r["dir"] = a.dir;
  r["frames"] = report.frames;
  r["images_checked"] = report.images_checked;
  r["utterances"] = report.utterances;
  r["has_truth"] = report.has_truth;
  r["problems"] = json::OrderedJson::array();
  for (const Status& s : report.problems) r["problems"].push_back(ProblemJson(s));
  std::ostream& out = ctx.out();
  for (const Status& s : report.problems) out << s.ToString() << "\n";
  out << report.Summary() << "\n";
  if (report.ok()) return Status::Ok();
  const Status& first = report.problems.front();
  return Status(first.code() == StatusCode::kNotFound && report.problems.size() == 1 &&
                        report.frames == 0
                    ? StatusCode::kNotFound
                    : StatusCode::kInvalidData,
                fmt::format("{} problem{} in {}", report.problems.size(),
                            report.problems.size() == 1 ? "" : "s", a.dir));
}

Status RunImport(Context& ctx, ImportArgs& a) {
  a.options.progress = ctx.Progress("import");
  CURIO_ASSIGN_OR_RETURN(session::ImportSummary s, session::Import(a.input, a.out, a.options));
  auto& r = ctx.results();
  r["input"] = a.input;
  r["out"] = a.out;
  r["layout"] = s.layout;
  r["frames"] = s.frames;
  r["utterances"] = s.utterances;
  r["skipped"] = s.skipped;
  for (const Status& w : s.warnings) ctx.Warn(w);
  ctx.out() << s.Summary() << "\n";
  return Status::Ok();
}

Status RunSimulate(Context& ctx, SimulateArgs& a) {
  a.options.seed = ctx.seed();
  a.options.world.frames_on_change_only = !a.every_tick;
  CURIO_ASSIGN_OR_RETURN(session::SimulateSummary s,
                         session::Simulate(a.options, a.out, ctx.Progress("simulate")));
  auto& r = ctx.results();
  r["out"] = a.out;
  r["recordings"] = s.dirs;
  r["frames"] = s.frames;
  r["utterances"] = s.utterances;
  r["expected_actions"] = s.expected_actions;
  ctx.out() << s.Summary() << "\n";
  for (const auto& d : s.dirs) ctx.out() << "  " << d << "\n";
  return Status::Ok();
}

}  // namespace

void Register_session(CLI::App& app, CommandRegistry& registry) {
  auto va = std::make_shared<ValidateArgs>();
  CLI::App* v = registry.Add(app, "validate",
                             "Check a recording folder; report every problem with file, line, field",
                             [va](Context& ctx) { return RunValidate(ctx, *va); });
  registry.Bind(v, "dir", va->dir, "recording folder (holds manifest.json)")->required();
  registry.BindFlag(v, "--headers-only", va->headers_only,
                    "check that frame files exist without decoding them", "headers_only");

  auto ia = std::make_shared<ImportArgs>();
  CLI::App* im = registry.Add(
      app, "import",
      "Convert a TUM RGB-D folder, a PCD sequence, PCL ImageGrabber TIFF frames or a ROS 1 bag to a "
      "recording",
      [ia](Context& ctx) { return RunImport(ctx, *ia); });
  registry.Bind(im, "input", ia->input, "input folder (or a single .pcd / .bag file)")->required();
  registry.Bind(im, "--out", ia->out, "output recording folder")->required();
  registry.BindEnum(im, "--layout", ia->options.layout,
                    {{"auto", session::ImportLayout::kAuto},
                     {"tum", session::ImportLayout::kTum},
                     {"pcd", session::ImportLayout::kPcdSequence},
                     {"grabber", session::ImportLayout::kImageGrabber},
                     {"rosbag", session::ImportLayout::kRosbag}},
                    "input layout (auto: detect)", "layout");
  registry.Bind(im, "--transcript", ia->options.transcript,
                "transcript.jsonl to copy in (checked line by line)", "transcript");
  registry.Bind(im, "--intrinsics", ia->options.intrinsics,
                "intrinsics file (Open3D/curio JSON or PCL XML) overriding the layout's default",
                "intrinsics");
  registry.Bind(im, "--max-frames", ia->options.max_frames, "import at most this many frames (0: all)",
                "max_frames");
  registry.Bind(im, "--max-dt", ia->options.max_dt,
                "TUM, rosbag: largest |t_rgb - t_depth| for a pair, seconds", "max_dt");
  registry.Bind(im, "--depth-topic", ia->options.depth_topic,
                "rosbag: sensor_msgs/Image depth topic (16UC1 mm or 32FC1 m)", "depth_topic");
  registry.Bind(im, "--color-topic", ia->options.color_topic,
                "rosbag: sensor_msgs/Image colour topic (rgb8, bgr8, rgba8, bgra8)", "color_topic");
  registry.Bind(im, "--info-topic", ia->options.info_topic,
                "rosbag: sensor_msgs/CameraInfo topic for the intrinsics", "info_topic");
  registry.Bind(im, "--speech-topic", ia->options.speech_topic,
                "rosbag: std_msgs/String topic whose messages become tutor lines", "speech_topic");
  registry.BindFlag(im, "--overwrite", ia->options.overwrite, "replace an existing recording",
                    "overwrite");

  auto sa = std::make_shared<SimulateArgs>();
  CLI::App* s = registry.Add(app, "simulate",
                             "Simulate tutoring sessions (paper Table 4) and write recordings with truth",
                             [sa](Context& ctx) { return RunSimulate(ctx, *sa); });
  registry.Bind(s, "--scenario", sa->options.scenario, "scenario script (table4)", "scenario");
  registry.Bind(s, "--runs", sa->options.runs, "number of runs (recordings)", "runs");
  registry.Bind(s, "--out", sa->out, "output folder (one run_NNN/ per run)")->required();
  registry.Bind(s, "--answer-noise", sa->options.tutor.answer_noise,
                "probability that a tutor answer is wrong", "answer_noise");
  registry.Bind(s, "--brightness-range", sa->options.brightness_range,
                "per-run brightness shift A of P' = A + P, drawn in [-r, r]", "brightness_range");
  registry.Bind(s, "--colour-noise", sa->options.sensor.colour_noise,
                "std. dev. of colour noise (8-bit units)", "colour_noise");
  registry.BindFlag(s, "--every-tick", sa->every_tick,
                    "render a frame at every tick, not only when the view or scene changes",
                    "every_tick");
  registry.BindFlag(s, "--overwrite", sa->options.overwrite, "replace existing run folders",
                    "overwrite");
}

}  // namespace curio::cli
