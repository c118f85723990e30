// SPDX-License-Identifier: MIT
// `curio bind`: resolve a referring expression in a scene description (objects with posteriors)
// with the MLN, fuzzy-signature or naive binder. `curio beliefs export`: a belief-store snapshot
// to the belief-graph JSON, Graphviz DOT, or SVG (rendered by `dot`).
#include <fmt/format.h>

#include <ostream>

#include "curio/belief/graph.h"
#include "curio/belief/mln_binder.h"
#include "curio/belief/scene_io.h"
#include "curio/cli/app.h"
#include "curio/core/file.h"
#include "curio/core/json_text.h"

namespace curio::cli {
namespace {

enum class BinderKind { kMln, kFuzzy, kNaive, kAll };
enum class ExportFormat { kJson, kDot, kSvg };

struct BindArgs {
  std::string scene;
  std::string expression;
  std::string ref;
  std::string weights;
  BinderKind binder = BinderKind::kMln;
  belief::MlnBinderOptions mln;
};

struct ExportArgs {
  std::string snapshot;
  std::string output;
  ExportFormat format = ExportFormat::kJson;
};

Status RunBind(Context& ctx, BindArgs& args) {
  CURIO_RETURN_IF_ERROR(ctx.AddInput(args.scene));
  CURIO_ASSIGN_OR_RETURN(json::Json scene_json, json::ReadFile(args.scene));
  CURIO_ASSIGN_OR_RETURN(belief::Scene scene, belief::SceneFromJson(scene_json, args.scene));
  if (args.expression.empty() == args.ref.empty())
    return InvalidArgument("give exactly one of --expression FILE and --ref feature=value,...");
  belief::ReferringExpression e;
  if (!args.expression.empty()) {
    CURIO_RETURN_IF_ERROR(ctx.AddInput(args.expression));
    CURIO_ASSIGN_OR_RETURN(json::Json ej, json::ReadFile(args.expression));
    CURIO_ASSIGN_OR_RETURN(e, belief::ExpressionFromJson(ej, scene, args.expression));
  } else {
    CURIO_ASSIGN_OR_RETURN(e, belief::ExpressionFromText(args.ref, scene));
  }
  belief::BindingWeights weights;
  if (!args.weights.empty()) {
    CURIO_RETURN_IF_ERROR(ctx.AddInput(args.weights));
    CURIO_ASSIGN_OR_RETURN(json::Json wj, json::ReadFile(args.weights));
    CURIO_ASSIGN_OR_RETURN(weights,
                           belief::BindingWeightsFromJson(wj, {args.weights, 0, 0, ""}));
  }
  args.mln.seed = ctx.seed();
  CURIO_RETURN_IF_ERROR(args.mln.Validate());
  belief::MlnBinder mln(args.mln, weights);
  belief::FuzzySignatureBinder fuzzy(args.mln.ambiguity);
  belief::NaiveBinder naive(args.mln.ambiguity);
  std::vector<const belief::Binder*> binders;
  if (args.binder == BinderKind::kMln || args.binder == BinderKind::kAll) binders.push_back(&mln);
  if (args.binder == BinderKind::kFuzzy || args.binder == BinderKind::kAll)
    binders.push_back(&fuzzy);
  if (args.binder == BinderKind::kNaive || args.binder == BinderKind::kAll)
    binders.push_back(&naive);
  std::ostream& out = ctx.out();
  out << fmt::format("{} objects; expression: {}\n", scene.objects.size(),
                     e.text.empty() ? args.ref : e.text);
  json::OrderedJson results = json::OrderedJson::array();
  for (const belief::Binder* b : binders) {
    CURIO_ASSIGN_OR_RETURN(belief::BindingResult r, b->Bind(scene, e));
    results.push_back(belief::ToJson(r));
    out << fmt::format("{} ({}): {}", r.summary.binder, r.summary.inference,
                       belief::OutcomeName(r.outcome));
    if (r.outcome == belief::Outcome::kResolved) out << " -> " << r.referent;
    if (r.outcome == belief::Outcome::kAmbiguous) {
      out << " between";
      for (const auto& c : r.ambiguous_candidates) out << ' ' << c;
    }
    out << '\n';
    for (const belief::Candidate& c : r.ranked)
      out << fmt::format("  {:<16} P={:.4f}  score={:.4f}\n", c.object, c.probability, c.score);
  }
  ctx.results()["bindings"] = results;
  return Status::Ok();
}

Status RunExport(Context& ctx, const ExportArgs& args) {
  CURIO_RETURN_IF_ERROR(ctx.AddInput(args.snapshot));
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::ReadFile(args.snapshot));
  CURIO_ASSIGN_OR_RETURN(belief::BeliefStore store,
                         belief::BeliefStore::FromSnapshot(j, args.snapshot));
  belief::BeliefGraph graph = belief::BeliefGraph::FromStore(store);
  ctx.results()["nodes"] = graph.num_nodes();
  ctx.results()["edges"] = graph.num_edges();
  std::string text;
  switch (args.format) {
    case ExportFormat::kJson: text = json::Dump(graph.ToJson(), 2) + "\n"; break;
    case ExportFormat::kDot: text = graph.ToDot(); break;
    case ExportFormat::kSvg:
      if (args.output.empty()) return InvalidArgument("--format svg needs --output FILE");
      CURIO_RETURN_IF_ERROR(belief::RenderSvg(graph.ToDot(), args.output));
      ctx.results()["output"] = args.output;
      ctx.out() << fmt::format("wrote {} ({} beliefs, {} edges)\n", args.output,
                               graph.num_nodes(), graph.num_edges());
      return Status::Ok();
  }
  if (args.output.empty()) {
    if (args.format == ExportFormat::kJson) ctx.results()["graph"] = graph.ToJson();
    ctx.out() << text;
    return Status::Ok();
  }
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(args.output, text));
  ctx.results()["output"] = args.output;
  ctx.out() << fmt::format("wrote {} ({} beliefs, {} edges)\n", args.output, graph.num_nodes(),
                           graph.num_edges());
  return Status::Ok();
}

}  // namespace

void Register_belief(CLI::App& app, CommandRegistry& registry) {
  auto bind = std::make_shared<BindArgs>();
  CLI::App* b = registry.Add(
      app, "bind",
      "Resolve a referring expression in a scene: P(referent = each object), ambiguity, "
      "no referent",
      [bind](Context& ctx) { return RunBind(ctx, *bind); });
  b->add_option("scene", bind->scene, "scene JSON (docs/formats.md, ## belief)")->required();
  registry.Bind(b, "--expression", bind->expression, "referring expression JSON file");
  registry.Bind(b, "--ref", bind->ref, "inline expression, e.g. colour=blue,shape=elongated");
  registry.Bind(b, "--weights", bind->weights, "learned MLN pair weights JSON");
  registry.BindEnum(b, "--binder", bind->binder,
                    {{"mln", BinderKind::kMln},
                     {"fuzzy", BinderKind::kFuzzy},
                     {"naive", BinderKind::kNaive},
                     {"all", BinderKind::kAll}},
                    "which binder(s) to run");
  registry.BindEnum(b, "--inference", bind->mln.inference,
                    {{"auto", belief::MlnInference::kAuto},
                     {"exact", belief::MlnInference::kExact},
                     {"mc-sat", belief::MlnInference::kMcSat}},
                    "MLN inference");
  registry.Bind(b, "--samples", bind->mln.samples, "MC-SAT samples per chain");
  registry.Bind(b, "--burn-in", bind->mln.burn_in, "MC-SAT burn-in steps");
  registry.Bind(b, "--chains", bind->mln.chains, "MC-SAT chains");
  registry.Bind(b, "--gibbs-sweeps", bind->mln.gibbs_sweeps,
                "MC-SAT: block-Gibbs sweeps after each step (0 = pure MC-SAT)");
  registry.Bind(b, "--walk-sweeps", bind->mln.walk_sweeps,
                "MC-SAT: SampleSAT moves per step, in sweeps over the free atoms");
  registry.Bind(b, "--margin", bind->mln.ambiguity.margin,
                "ambiguous when the top two scores differ by less than this");
  registry.BindFlag(b, "--allow-no-referent", bind->mln.allow_no_referent,
                    "MLN: drop the 'some object is the referent' rule");

  CLI::App* group = registry.Add(app, "beliefs", "Belief-store snapshots");
  auto exp = std::make_shared<ExportArgs>();
  CLI::App* e = registry.Add(*group, "export",
                             "Export a belief-store snapshot as belief-graph JSON, DOT or SVG",
                             [exp](Context& ctx) { return RunExport(ctx, *exp); });
  e->add_option("snapshot", exp->snapshot, "belief snapshot JSON (schema curio.beliefs)")
      ->required();
  registry.BindEnum(e, "--format", exp->format,
                    {{"json", ExportFormat::kJson},
                     {"dot", ExportFormat::kDot},
                     {"svg", ExportFormat::kSvg}},
                    "output format");
  registry.Bind(e, "-o,--output", exp->output, "output file (written atomically)", "output");
}

}  // namespace curio::cli
