// SPDX-License-Identifier: MIT
// `curio kde fit|eval|introspect|fewshot`: odKDE concept learners on CSV data (the UCI fixture
// format or headered CSV), streamed one sample at a time in a seeded order.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/core/json_text.h"
#include "curio/kde/concept_learner.h"
#include "curio/kde/dataset.h"
#include "curio/kde/evaluation.h"

namespace curio::cli {
namespace {

using kde::ConceptLearner;
using kde::ConceptLearnerOptions;

struct KdeState {
  ConceptLearnerOptions learner;
  kde::StreamOptions stream;
  kde::CsvOptions csv;
  bool no_standardize = false;
  bool reconstructive = false;
  std::string data_path, model_path, out_path, checkpoint_path;
  int checkpoint_every = 25;
  bool resume = false;
  int seeds = 5;
  std::vector<int> shots = {1, 2, 3, 5, 10};
};

void BindLearner(CommandRegistry& registry, CLI::App* sub, KdeState& s) {
  registry.Bind(sub, "--compression-threshold", s.learner.kde.compression_threshold,
                "reconstructive Hellinger threshold D_th", "compression_threshold");
  registry.Bind(sub, "--discrimination-threshold", s.learner.kde.discrimination_threshold,
                "odKDE posterior-Hellinger threshold", "discrimination_threshold");
  registry.Bind(sub, "--component-budget", s.learner.kde.component_budget,
                "compress above this many components (0 = automatic)", "component_budget");
  registry.Bind(sub, "--forgetting", s.learner.kde.forgetting, "forgetting factor in (0, 1]",
                "forgetting");
  registry.BindEnum(sub, "--bandwidth", s.learner.kde.bandwidth_method,
                    {{"exact", kde::BandwidthMethod::kExact},
                     {"diagonal", kde::BandwidthMethod::kDiagonal}},
                    "plug-in bandwidth: exact (published) or diagonal (Maggot v3.4)",
                    "bandwidth_method");
  registry.BindEnum(sub, "--pilot", s.learner.kde.bandwidth_pilot,
                    {{"two-stage", kde::BandwidthPilot::kTwoStage},
                     {"normal-reference", kde::BandwidthPilot::kNormalReference}},
                    "pilot of the plug-in bandwidth: two-stage (Wand & Jones 1995) or "
                    "normal-reference (Kristan et al. 2011 eq. 15)",
                    "bandwidth_pilot");
  registry.BindFlag(sub, "--reconstructive", s.reconstructive,
                    "oKDE compression instead of odKDE", "reconstructive");
  registry.BindFlag(sub, "--feature-selection", s.learner.feature_selection,
                    "select features per concept set", "feature_selection");
  registry.Bind(sub, "--unknown-scale", s.learner.unknown_scale,
                "width of the unknown model relative to the data", "unknown_scale");
}

void BindData(CommandRegistry& registry, CLI::App* sub, KdeState& s) {
  sub->add_option("data", s.data_path, "CSV data (UCI fixture format or headered CSV)")->required();
  registry.Bind(sub, "--label-column", s.csv.label_column,
                "headered CSV: label column (default: last)", "label_column");
  registry.Bind(sub, "--test-fraction", s.stream.test_fraction,
                "held-out fraction of each class", "test_fraction");
  registry.BindFlag(sub, "--no-standardize", s.no_standardize,
                    "do not z-score with the training part's statistics", "no_standardize");
}

json::OrderedJson GapsJson(const ConceptLearner& l, std::ostream& out) {
  json::OrderedJson gaps = json::OrderedJson::array();
  out << "knowledge gaps (weakest value model first):\n";
  for (const kde::ModelGain& g : l.Introspect()) {
    const std::string& name = l.values()[static_cast<std::size_t>(g.value)];
    gaps.push_back({{"value", name}, {"gain", g.gain}});
    out << fmt::format("  {:<20} gain {:.3f}\n", name, g.gain);
  }
  return gaps;
}

json::OrderedJson ModelsJson(const ConceptLearner& l, std::ostream& out) {
  json::OrderedJson models = json::OrderedJson::array();
  for (std::size_t c = 0; c < l.values().size(); ++c) {
    const kde::OnlineKde& m = l.models()[c];
    models.push_back({{"value", l.values()[c]},
                      {"samples", m.effective_sample_count()},
                      {"components", m.num_components()},
                      {"bandwidth_trace", m.bandwidth().trace()}});
    out << fmt::format("  {:<20} {:7.1f} samples  {:3d} components\n", l.values()[c],
                       m.effective_sample_count(), m.num_components());
  }
  return models;
}

Status Prepare(Context& ctx, KdeState& s, kde::Dataset& data) {
  CURIO_RETURN_IF_ERROR(ctx.AddInput(s.data_path));
  s.learner.discriminative = !s.reconstructive;
  s.learner.seed = ctx.seed();
  s.stream.seed = ctx.seed();
  s.stream.standardize = !s.no_standardize;
  CURIO_RETURN_IF_ERROR(s.learner.Validate());
  CURIO_ASSIGN_OR_RETURN(data, kde::ReadCsvDataset(s.data_path, s.csv));
  return Status::Ok();
}

// Checkpoints of `curio kde fit`: first line `curio-kde-fit-checkpoint 1 fnv1a64:<hash of the
// rest>`, then JSON {fingerprint, position, learner}. The fingerprint hashes the data file, the
// learner and stream options and the seed: a checkpoint of another fit is refused.
constexpr const char* kCheckpointMagic = "curio-kde-fit-checkpoint";

Result<std::string> FitFingerprint(const KdeState& s, std::uint64_t seed) {
  CURIO_ASSIGN_OR_RETURN(std::string data_hash, HashFile(s.data_path));
  CURIO_ASSIGN_OR_RETURN(ConceptLearner probe, ConceptLearner::Create(s.learner, 1, "class"));
  const json::Json j = {{"data", data_hash},
                        {"learner", probe.ToJson()["options"]},
                        {"seed", seed},
                        {"test_fraction", s.stream.test_fraction},
                        {"standardize", s.stream.standardize},
                        {"label_column", s.csv.label_column}};
  return Fnv1a64Hex(json::Dump(j));
}

Status SaveFitCheckpoint(const std::string& path, const std::string& fingerprint, int position,
                         const ConceptLearner& learner) {
  const json::Json j = {{"format", "curio.kde.fit_checkpoint"},
                        {"fingerprint", fingerprint},
                        {"position", position},
                        {"learner", learner.ToJson()}};
  const std::string payload = json::Dump(j) + "\n";
  return WriteFileAtomically(
      path, fmt::format("{} 1 fnv1a64:{}\n{}", kCheckpointMagic, Fnv1a64Hex(payload), payload));
}

struct FitCheckpoint {
  int position = 0;
  std::optional<ConceptLearner> learner;
};

Result<FitCheckpoint> LoadFitCheckpoint(const std::string& path, const std::string& fingerprint) {
  CURIO_ASSIGN_OR_RETURN(std::string content, ReadFile(path));
  const Location at{path, 1, 0, ""};
  const std::size_t nl = content.find('\n');
  const std::string expected_head = std::string(kCheckpointMagic) + " 1 fnv1a64:";
  if (nl == std::string::npos || content.compare(0, expected_head.size(), expected_head) != 0)
    return InvalidData(fmt::format("not a curio kde fit checkpoint (expected \"{}<hash>\")",
                                   expected_head),
                       at);
  const std::string_view payload = std::string_view(content).substr(nl + 1);
  if (content.substr(expected_head.size(), nl - expected_head.size()) != Fnv1a64Hex(payload))
    return InvalidData("corrupt or truncated checkpoint: content hash does not match its header",
                       at);
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::Parse(payload, path, 2));
  const Location where{path, 2, 0, ""};
  CURIO_ASSIGN_OR_RETURN(std::string fp, json::GetString(j, "fingerprint", where));
  if (fp != fingerprint)
    return InvalidData("the checkpoint belongs to another fit (different data, options or seed); "
                       "remove it or run without --resume",
                       Location{path, 2, 0, "fingerprint"});
  FitCheckpoint c;
  CURIO_ASSIGN_OR_RETURN(std::int64_t pos, json::GetInteger(j, "position", where));
  c.position = static_cast<int>(std::clamp<std::int64_t>(pos, -1, 1 << 30));
  CURIO_ASSIGN_OR_RETURN(const json::Json* jl, json::Member(j, "learner", where));
  CURIO_ASSIGN_OR_RETURN(ConceptLearner l,
                         ConceptLearner::FromJson(*jl, Location{path, 2, 0, "learner"}));
  c.learner = std::move(l);
  return c;
}

// Leftovers of atomic writes cut short by a kill: `<path>.tmp.XXXXXX` next to `path`.
void RemoveStaleTemporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
}

Status RunFit(Context& ctx, KdeState& s) {
  kde::Dataset data;
  CURIO_RETURN_IF_ERROR(Prepare(ctx, s, data));
  Result<ConceptLearner> learner = ConceptLearner::Create(s.learner, data.dim(), "class");
  if (!learner.ok()) return learner.error();
  // Checkpoints (when a model is written): every --checkpoint-every samples, atomically;
  // --resume continues from the last one and ends with the model of an uninterrupted run.
  std::string checkpoint_path = s.checkpoint_path;
  if (checkpoint_path.empty() && !s.model_path.empty()) checkpoint_path = s.model_path + ".checkpoint";
  if (s.resume && checkpoint_path.empty())
    return InvalidArgument("--resume needs --model or --checkpoint");
  if (s.checkpoint_every < 0)
    return InvalidArgument(fmt::format("--checkpoint-every = {}; must be >= 0", s.checkpoint_every));
  kde::StreamCheckpoint cp;
  FitCheckpoint restored;
  std::string fingerprint;
  if (!checkpoint_path.empty()) {
    CURIO_ASSIGN_OR_RETURN(fingerprint, FitFingerprint(s, ctx.seed()));
    RemoveStaleTemporaries(checkpoint_path);
    if (!s.model_path.empty()) RemoveStaleTemporaries(s.model_path);
    if (s.resume && std::filesystem::exists(checkpoint_path)) {
      CURIO_ASSIGN_OR_RETURN(restored, LoadFitCheckpoint(checkpoint_path, fingerprint));
      cp.resume = &*restored.learner;
      cp.position = restored.position;
    }
    cp.every = s.checkpoint_every;
    cp.save = [&](int position, const ConceptLearner& l) {
      return SaveFitCheckpoint(checkpoint_path, fingerprint, position, l);
    };
  }
  CURIO_ASSIGN_OR_RETURN(kde::StreamResult r,
                         kde::RunStream(s.learner, data, s.stream, &*learner, &cp));
  std::ostream& out = ctx.out();
  auto& res = ctx.results();
  out << fmt::format("{}: {} samples, {} features, {} classes ({} format)\n", s.data_path,
                     data.size(), data.dim(), data.class_names.size(), data.format);
  out << fmt::format("streamed {} training samples (seed {}), tested on {}\n", r.train_size,
                     ctx.seed(), r.test_size);
  out << fmt::format("accuracy {:.4f}  (unknown counted as error: {:.4f}; unknown wins {:.1f}%)\n",
                     r.accuracy, r.accuracy_with_unknown, 100.0 * r.unknown_rate);
  out << fmt::format("update: median {:.1f} us, mean {:.1f} us, max {:.1f} us (thread CPU)\n",
                     r.median_update_us, r.mean_update_us, r.max_update_us);
  res["data"] = {{"path", s.data_path}, {"format", data.format}, {"samples", data.size()},
                 {"features", data.dim()}, {"classes", data.class_names}};
  res["train_size"] = r.train_size;
  res["test_size"] = r.test_size;
  res["accuracy"] = r.accuracy;
  res["accuracy_with_unknown"] = r.accuracy_with_unknown;
  res["unknown_rate"] = r.unknown_rate;
  res["update_us"] = {{"median", r.median_update_us},
                      {"mean", r.mean_update_us},
                      {"max", r.max_update_us},
                      {"median_wall", r.median_update_wall_us}};
  out << "models:\n";
  res["models"] = ModelsJson(*learner, out);
  res["knowledge_gaps"] = GapsJson(*learner, out);
  if (cp.resume != nullptr) {
    res["resumed_at"] = cp.position;
    out << fmt::format("resumed from {} after {} samples\n", checkpoint_path, cp.position);
  }
  if (!s.model_path.empty()) {
    CURIO_RETURN_IF_ERROR(kde::SaveConceptLearner(s.model_path, *learner, r.scaling));
    res["model"] = s.model_path;
    out << "model written to " << s.model_path << "\n";
  }
  if (!checkpoint_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(checkpoint_path, ec);  // the fit is complete
  }
  return Status::Ok();
}

Status RunEval(Context& ctx, KdeState& s) {
  CURIO_RETURN_IF_ERROR(ctx.AddInput(s.model_path));
  CURIO_RETURN_IF_ERROR(ctx.AddInput(s.data_path));
  kde::InputScaling scaling;
  CURIO_ASSIGN_OR_RETURN(ConceptLearner learner, kde::LoadConceptLearner(s.model_path, &scaling));
  CURIO_ASSIGN_OR_RETURN(kde::Dataset data, kde::ReadCsvDataset(s.data_path, s.csv));
  if (data.dim() != learner.dim())
    return InvalidData(fmt::format("dimension mismatch: the model {} has {} features, the data has {}",
                                   s.model_path, learner.dim(), data.dim()),
                       Location{s.data_path, 0, 0, ""});
  int correct = 0, unknown = 0, unmatched = 0;
  std::vector<int> data_to_model;
  for (const std::string& c : data.class_names) {
    const Result<int> idx = learner.Find(c);
    data_to_model.push_back(idx.ok() ? *idx : -1);
  }
  for (int i = 0; i < data.size(); ++i) {
    Eigen::VectorXd x = data.x[static_cast<std::size_t>(i)];
    if (!scaling.empty()) x = ((x - scaling.mean).array() / scaling.sd.array()).matrix();
    CURIO_ASSIGN_OR_RETURN(kde::ConceptPosterior p, learner.Posterior(x));
    const int truth = data_to_model[static_cast<std::size_t>(data.y[static_cast<std::size_t>(i)])];
    unmatched += truth < 0;
    correct += p.best >= 0 && p.best == truth;
    unknown += p.best < 0;
  }
  const double n = static_cast<double>(std::max(1, data.size()));
  auto& res = ctx.results();
  res["samples"] = data.size();
  res["accuracy"] = correct / n;
  res["unknown_rate"] = unknown / n;
  res["labels_not_in_model"] = unmatched;
  ctx.out() << fmt::format("{} on {}: accuracy {:.4f}, unknown wins {:.1f}%, {} rows with labels "
                           "the model does not know\n",
                           s.model_path, s.data_path, correct / n, 100.0 * unknown / n, unmatched);
  return Status::Ok();
}

Status RunIntrospect(Context& ctx, KdeState& s) {
  CURIO_RETURN_IF_ERROR(ctx.AddInput(s.model_path));
  CURIO_ASSIGN_OR_RETURN(ConceptLearner learner, kde::LoadConceptLearner(s.model_path));
  std::ostream& out = ctx.out();
  out << fmt::format("{}: concept set \"{}\", {} features, {} values\n", s.model_path,
                     learner.name(), learner.dim(), learner.values().size());
  auto& res = ctx.results();
  res["models"] = ModelsJson(learner, out);
  res["selected_features"] = learner.selected_features();
  res["knowledge_gaps"] = GapsJson(learner, out);
  return Status::Ok();
}

Status RunFewShot(Context& ctx, KdeState& s) {
  kde::Dataset data;
  CURIO_RETURN_IF_ERROR(Prepare(ctx, s, data));
  if (s.seeds < 1) return InvalidArgument(fmt::format("--seeds = {}; must be >= 1", s.seeds));
  std::string csv = "shots_per_class,seed,accuracy,accuracy_with_unknown,unknown_rate\n";
  json::OrderedJson curve = json::OrderedJson::array();
  std::ostream& out = ctx.out();
  out << "shots  accuracy  acc(unknown=error)  unknown wins\n";
  for (int k : s.shots) {
    if (k < 1) return InvalidArgument(fmt::format("--shots value {}; must be >= 1", k));
    double a = 0, au = 0, u = 0;
    for (int seed = 0; seed < s.seeds; ++seed) {
      kde::StreamOptions so = s.stream;
      so.seed = ctx.seed() + static_cast<std::uint64_t>(seed);
      so.max_per_class = k;
      CURIO_ASSIGN_OR_RETURN(kde::StreamResult r, kde::RunStream(s.learner, data, so));
      csv += fmt::format("{},{},{:.6f},{:.6f},{:.6f}\n", k, so.seed, r.accuracy,
                         r.accuracy_with_unknown, r.unknown_rate);
      a += r.accuracy;
      au += r.accuracy_with_unknown;
      u += r.unknown_rate;
    }
    const double n = s.seeds;
    curve.push_back({{"shots_per_class", k}, {"accuracy", a / n},
                     {"accuracy_with_unknown", au / n}, {"unknown_rate", u / n}});
    out << fmt::format("{:5d}  {:8.4f}  {:18.4f}  {:11.1f}%\n", k, a / n, au / n, 100.0 * u / n);
  }
  ctx.results()["curve"] = curve;
  if (!s.out_path.empty()) {
    CURIO_RETURN_IF_ERROR(WriteFileAtomically(s.out_path, csv));
    ctx.results()["csv"] = s.out_path;
    out << "curve written to " << s.out_path << "\n";
  }
  return Status::Ok();
}

}  // namespace

void Register_kde(CLI::App& app, CommandRegistry& registry) {
  auto state = std::make_shared<KdeState>();
  CLI::App* g = registry.Add(app, "kde", "Online discriminative KDE concept learners on CSV data");
  CLI::App* fit = registry.Add(*g, "fit", "Stream the training part into odKDE learners, test the rest",
                               [state](Context& ctx) { return RunFit(ctx, *state); });
  BindData(registry, fit, *state);
  BindLearner(registry, fit, *state);
  registry.Bind(fit, "--model", state->model_path, "write the trained model here", "model");
  registry.Bind(fit, "--checkpoint", state->checkpoint_path,
                "checkpoint file (default: <model>.checkpoint when --model is given)", "checkpoint");
  registry.Bind(fit, "--checkpoint-every", state->checkpoint_every,
                "write a checkpoint every this many learned samples (0 = never)",
                "checkpoint_every");
  registry.BindFlag(fit, "--resume", state->resume,
                    "continue from the checkpoint of an interrupted fit (fresh start when there is "
                    "none); the model equals an uninterrupted run's", "resume");
  CLI::App* ev = registry.Add(*g, "eval", "Classify every row of a CSV file with a saved model",
                              [state](Context& ctx) { return RunEval(ctx, *state); });
  ev->add_option("model", state->model_path, "model file written by `curio kde fit --model`")->required();
  ev->add_option("data", state->data_path, "CSV data")->required();
  registry.Bind(ev, "--label-column", state->csv.label_column, "headered CSV: label column",
                "label_column");
  CLI::App* in = registry.Add(*g, "introspect", "Components per value and the knowledge-gap ranking",
                              [state](Context& ctx) { return RunIntrospect(ctx, *state); });
  in->add_option("model", state->model_path, "model file")->required();
  CLI::App* fs = registry.Add(*g, "fewshot",
                              "Accuracy and unknown rate with 1, 2, 3, 5, 10 samples per class",
                              [state](Context& ctx) { return RunFewShot(ctx, *state); });
  BindData(registry, fs, *state);
  BindLearner(registry, fs, *state);
  registry.Bind(fs, "--seeds", state->seeds, "number of seeds per point", "seeds");
  registry.Bind(fs, "--shots", state->shots, "samples per class", "shots");
  registry.Bind(fs, "--out", state->out_path, "write the curve as CSV", "out");
}

}  // namespace curio::cli
