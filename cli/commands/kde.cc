// SPDX-License-Identifier: MIT
// `curio kde fit|eval|introspect|fewshot`: odKDE concept learners on CSV data (the UCI fixture
// format or headered CSV), streamed one sample at a time in a seeded order.
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/file.h"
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
  std::string data_path, model_path, out_path;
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

Status RunFit(Context& ctx, KdeState& s) {
  kde::Dataset data;
  CURIO_RETURN_IF_ERROR(Prepare(ctx, s, data));
  Result<ConceptLearner> learner = ConceptLearner::Create(s.learner, data.dim(), "class");
  if (!learner.ok()) return learner.error();
  CURIO_ASSIGN_OR_RETURN(kde::StreamResult r, kde::RunStream(s.learner, data, s.stream, &*learner));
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
  if (!s.model_path.empty()) {
    CURIO_RETURN_IF_ERROR(kde::SaveConceptLearner(s.model_path, *learner, r.scaling));
    res["model"] = s.model_path;
    out << "model written to " << s.model_path << "\n";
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
