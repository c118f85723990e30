// SPDX-License-Identifier: MIT
// `curio mln infer|map|learn`: Alchemy-like front end of curio::mln (docs/mln.md §CLI).
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <sstream>

#include "curio/cli/app.h"
#include "curio/core/file.h"
#include "curio/core/log.h"
#include "curio/core/text.h"
#include "curio/core/version.h"
#include "curio/core/json_text.h"
#include "curio/mln/engine.h"
#include "curio/mln/learning.h"

namespace curio::cli {
namespace {

using namespace curio::mln;  // NOLINT

struct MlnArgs {
  std::string model;
  std::string evidence;  // comma-separated
  std::string query;     // comma-separated predicates or atoms
  std::string query_file;
  std::string results;
  std::string closed_world, open_world;
  InferenceOptions inference;
  GroundingOptions grounding;
  LearningOptions learning;
  std::string output;
  int checkpoint_every = 25;  // learn: L-BFGS iterations or sampling rounds between checkpoints
  bool resume = false;
  bool overwrite = false;
};

struct Loaded {
  Mln mln;
  Database db;
  std::vector<QueryPattern> patterns;
  GroundingOptions grounding;
};

Result<std::vector<int>> PredicateList(const Mln& mln, const std::string& list, const char* flag) {
  std::vector<int> out;
  for (std::string_view s : text::Split(list, ',')) {
    s = text::Trim(s);
    if (s.empty()) continue;
    const int p = mln.FindPredicate(s);
    if (p < 0) return InvalidArgument(fmt::format("{}: unknown predicate '{}'", flag, s));
    out.push_back(p);
  }
  return out;
}

Result<Loaded> Load(Context& ctx, const MlnArgs& a, bool need_query) {
  Loaded l;
  if (a.model.empty()) return InvalidArgument("-i model.mln is required");
  CURIO_RETURN_IF_ERROR(ctx.AddInput(a.model));
  CURIO_RETURN_IF_ERROR(l.mln.ParseFile(a.model));
  for (std::string_view e : text::Split(a.evidence, ',')) {
    e = text::Trim(e);
    if (e.empty()) continue;
    CURIO_RETURN_IF_ERROR(ctx.AddInput(std::string(e)));
    CURIO_RETURN_IF_ERROR(l.db.ParseFile(l.mln, std::string(e)));
  }
  std::string qtext = a.query;
  // -q takes comma-separated predicates or atoms; commas inside parentheses belong to atoms.
  std::string normalized;
  int depth = 0;
  for (char c : qtext) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    normalized += (c == ',' && depth == 0) ? ' ' : c;
  }
  if (!normalized.empty()) {
    CURIO_ASSIGN_OR_RETURN(l.patterns, ParseQuery(l.mln, normalized, "-q"));
  }
  if (!a.query_file.empty()) {
    CURIO_RETURN_IF_ERROR(ctx.AddInput(a.query_file));
    CURIO_ASSIGN_OR_RETURN(std::string qf, ReadFile(a.query_file));
    CURIO_ASSIGN_OR_RETURN(auto more, ParseQuery(l.mln, qf, a.query_file));
    l.patterns.insert(l.patterns.end(), more.begin(), more.end());
  }
  if (need_query && l.patterns.empty()) return InvalidArgument("give the query predicates with -q or --query-file");
  l.grounding = a.grounding;
  for (const QueryPattern& q : l.patterns) l.grounding.query_predicates.push_back(q.predicate);
  CURIO_ASSIGN_OR_RETURN(l.grounding.closed_world, PredicateList(l.mln, a.closed_world, "--cw"));
  CURIO_ASSIGN_OR_RETURN(l.grounding.open_world, PredicateList(l.mln, a.open_world, "--ow"));
  return l;
}

bool Matches(const QueryPattern& q, int pred, const std::vector<int>& args) {
  if (q.predicate != pred) return false;
  for (std::size_t k = 0; k < args.size(); ++k)
    if (q.args[k] >= 0 && q.args[k] != args[k]) return false;
  return true;
}

Status Emit(Context& ctx, const std::string& path, const std::string& text) {
  if (path.empty()) {
    ctx.out() << text;
    return Status::Ok();
  }
  return WriteFileAtomically(path, text);
}

void ReportGrounding(Context& ctx, const GroundNetwork& net) {
  auto& g = ctx.results()["grounding"];
  g["atoms"] = net.num_atoms();
  g["clauses"] = net.num_clauses();
  g["blocks"] = net.blocks.size();
  g["groundings_enumerated"] = net.stats.groundings_enumerated;
  g["clauses_merged"] = net.stats.clauses_merged;
  g["seconds"] = net.stats.seconds;
  log::Info("mln", "grounded: {} atoms, {} clauses ({} merged), {} blocks in {:.3f} s", net.num_atoms(),
            net.num_clauses(), net.stats.clauses_merged, net.blocks.size(), net.stats.seconds);
}

void ReportSummary(Context& ctx, const InferenceSummary& s) {
  auto& j = ctx.results()["summary"];
  j["method"] = s.method;
  j["components"] = s.components;
  j["exact_components"] = s.exact_components;
  j["sampled_components"] = s.sampled_components;
  j["largest_component_atoms"] = s.largest_component_atoms;
  j["free_atoms"] = s.free_atoms;
  j["fixed_by_propagation"] = s.fixed_by_propagation;
  j["live_clauses"] = s.live_clauses;
  j["max_rhat"] = s.max_rhat;
  j["min_ess"] = s.min_ess;
  j["seconds"] = s.seconds;
  j["seconds_per_sample"] = s.seconds_per_sample;
}

void BindInference(CommandRegistry& r, CLI::App* sub, MlnArgs& a) {
  r.Bind(sub, "-i,--model", a.model, "input .mln file")->required();
  r.Bind(sub, "-e,--evidence", a.evidence, "evidence .db files (comma-separated)");
  r.Bind(sub, "-q,--query", a.query, "query predicates or atoms, comma-separated (e.g. Smokes,Cancer(A))");
  r.Bind(sub, "--query-file", a.query_file, "file of query atoms (Tuffy's -queryFile)");
  r.Bind(sub, "-r,--results", a.results, "results file (default: standard output)");
  r.Bind(sub, "--cw", a.closed_world, "closed-world predicates (comma-separated)");
  r.Bind(sub, "--ow", a.open_world, "open-world predicates (comma-separated)");
  r.BindEnum(sub, "--method", a.inference.method,
             {{"auto", Method::kAuto}, {"exact", Method::kExact}, {"mcsat", Method::kMcSat}, {"gibbs", Method::kGibbs}},
             "inference method", "method");
  r.Bind(sub, "--samples", a.inference.samples, "samples per chain", "samples");
  r.Bind(sub, "--burn-in", a.inference.burn_in, "burn-in steps per chain", "burn_in");
  r.Bind(sub, "--chains", a.inference.chains, "independent chains (split RNG streams)", "chains");
  r.Bind(sub, "--exact-max-atoms", a.inference.exact_max_atoms, "largest component solved exactly by --method auto", "exact_max_atoms");
  r.Bind(sub, "--walk-sweeps", a.inference.walk_sweeps, "SampleSAT moves in the solution set per step, in sweeps of the component", "walk_sweeps");
  r.Bind(sub, "--walk-steps", a.inference.walk_steps, "SampleSAT moves in the solution set per step, fixed part", "walk_steps");
  r.Bind(sub, "--gibbs-sweeps", a.inference.gibbs_sweeps, "block-Gibbs sweeps after each MC-SAT step (0 = pure MC-SAT)", "gibbs_sweeps");
  r.Bind(sub, "--max-ground-clauses", a.grounding.max_ground_clauses, "grounding limit (clauses)", "max_ground_clauses");
  r.Bind(sub, "--max-ground-atoms", a.grounding.max_ground_atoms, "grounding limit (atoms)", "max_ground_atoms");
}

Status RunInfer(Context& ctx, MlnArgs& a, bool map) {
  CURIO_ASSIGN_OR_RETURN(Loaded l, Load(ctx, a, true));
  a.inference.seed = ctx.seed();
  a.inference.progress = ctx.Progress("mln");
  CURIO_ASSIGN_OR_RETURN(GroundNetwork net, Ground(l.mln, l.db, l.grounding));
  ReportGrounding(ctx, net);
  std::ostringstream out;
  // Built apart and stored last: ordered_json keeps members in a vector, so a reference into
  // results() would dangle once ReportSummary adds a member.
  json::OrderedJson atoms = json::OrderedJson::object();
  auto emit_atoms = [&](auto value_of) {
    for (int i = 0; i < net.num_atoms(); ++i) {
      const int p = net.atom_predicate[static_cast<std::size_t>(i)];
      const auto& args = net.atom_args[static_cast<std::size_t>(i)];
      bool match = false;
      for (const QueryPattern& q : l.patterns) match = match || Matches(q, p, args);
      if (!match) continue;
      const std::string name = l.mln.AtomString(p, args);
      value_of(i, name);
    }
  };
  if (map) {
    CURIO_ASSIGN_OR_RETURN(MapResult m, Map(net, a.inference));
    ReportSummary(ctx, m.summary);
    ctx.results()["cost"] = m.cost;
    ctx.results()["hard_satisfied"] = m.hard_satisfied;
    emit_atoms([&](int i, const std::string& name) {
      const int v = m.value[static_cast<std::size_t>(i)] > 0 ? 1 : 0;
      out << name << ' ' << v << '\n';
      atoms[name] = v;
    });
  } else {
    CURIO_ASSIGN_OR_RETURN(Marginals m, Infer(net, a.inference));
    ReportSummary(ctx, m.summary);
    emit_atoms([&](int i, const std::string& name) {
      const double p = m.probability[static_cast<std::size_t>(i)];
      out << name << ' ' << fmt::format("{:.6g}", p) << '\n';
      atoms[name] = p;
    });
  }
  ctx.results()[map ? "map" : "marginals"] = std::move(atoms);
  return Emit(ctx, a.results, out.str());
}

constexpr const char* kLearnCheckpointSchema = "curio.mln-learn-checkpoint";

/// What decides the learned weights: the inputs' content, the options and the build (compared on
/// --resume, so a checkpoint is never continued under other conditions).
Result<json::OrderedJson> LearnIdentity(const MlnArgs& a, std::uint64_t seed) {
  json::OrderedJson j;
  j["model"] = a.model;
  CURIO_ASSIGN_OR_RETURN(j["model_hash"], HashFile(a.model));
  json::OrderedJson dbs = json::OrderedJson::array();
  for (std::string_view e : text::Split(a.evidence, ',')) {
    e = text::Trim(e);
    if (e.empty()) continue;
    CURIO_ASSIGN_OR_RETURN(std::string h, HashFile(std::string(e)));
    dbs.push_back({{"path", std::string(e)}, {"hash", h}});
  }
  j["train"] = std::move(dbs);
  j["query"] = a.query;
  j["method"] = a.learning.method == LearningMethod::kPseudoLikelihood ? "pll" : "discriminative";
  j["prior_stddev"] = a.learning.prior_stddev;
  j["max_iterations"] = a.learning.max_iterations;
  j["samples"] = a.learning.inference.samples;
  j["exact_max_atoms"] = a.learning.inference.exact_max_atoms;
  j["rounds"] = a.learning.max_outer_iterations;
  j["checkpoint_every"] = a.checkpoint_every;
  j["max_ground_clauses"] = a.grounding.max_ground_clauses;
  j["max_ground_atoms"] = a.grounding.max_ground_atoms;
  j["seed"] = std::to_string(seed);
  j["build"] = fmt::format("{} {} {}", Version(), GitHash(), BuildType());
  return j;
}

Result<LearningState> ReadLearnCheckpoint(const std::string& path, const json::OrderedJson& identity) {
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::ReadFile(path));
  Location where;
  where.file = path;
  CURIO_ASSIGN_OR_RETURN(std::string schema, json::GetString(j, "schema", where));
  if (schema != kLearnCheckpointSchema)
    return InvalidData(fmt::format("schema \"{}\" is not {}", schema, kLearnCheckpointSchema), where);
  CURIO_ASSIGN_OR_RETURN(const json::Json* id, json::Member(j, "identity", where));
  if (json::Json::parse(json::Dump(identity)) != *id)
    return FailedPrecondition(fmt::format(
        "{}: the interrupted run had other inputs, options or build ({}); resume with the same ones "
        "or start again with --overwrite", path, id->dump()));
  CURIO_ASSIGN_OR_RETURN(const json::Json* state, json::Member(j, "state", where));
  where.field = "state";
  return LearningStateFromJson(*state, where);
}

/// -o FILE: the checkpoint is FILE.checkpoint.json. Refuses to start over an interrupted run
/// without --resume or --overwrite, and removes temporaries of atomic writes cut short by a kill.
Result<std::optional<LearningState>> PrepareLearnCheckpoint(const MlnArgs& a, const std::string& checkpoint,
                                                            const json::OrderedJson& identity) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool has_checkpoint = fs::exists(checkpoint, ec);
  if (a.resume && !has_checkpoint) {
    if (fs::exists(a.output, ec))
      return FailedPrecondition(fmt::format("{}: the learning run has completed; nothing to resume", a.output));
    return NotFound(fmt::format("{}: no checkpoint to resume from", checkpoint));
  }
  if (!a.resume && !a.overwrite && has_checkpoint)
    return FailedPrecondition(fmt::format(
        "{}: holds an interrupted learning run; use --resume to continue it or --overwrite to start again",
        checkpoint));
  const fs::path dir = fs::path(a.output).parent_path().empty() ? fs::path(".") : fs::path(a.output).parent_path();
  const std::string out_name = fs::path(a.output).filename().string() + ".tmp.";
  const std::string ckpt_name = fs::path(checkpoint).filename().string() + ".tmp.";
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string f = e.path().filename().string();
      if (f.rfind(out_name, 0) == 0 || f.rfind(ckpt_name, 0) == 0) fs::remove(e.path(), ec);
    }
  if (!a.resume) {
    fs::remove(checkpoint, ec);
    return std::optional<LearningState>();
  }
  CURIO_ASSIGN_OR_RETURN(LearningState s, ReadLearnCheckpoint(checkpoint, identity));
  return std::optional<LearningState>(std::move(s));
}

Status RunLearn(Context& ctx, MlnArgs& a) {
  if (a.checkpoint_every < 0)
    return InvalidArgument(fmt::format("--checkpoint-every = {}; must be >= 0", a.checkpoint_every));
  if (a.resume && a.overwrite) return InvalidArgument("--resume and --overwrite exclude each other");
  if (a.resume && (a.output.empty() || a.checkpoint_every == 0))
    return InvalidArgument("--resume needs -o and checkpoints (--checkpoint-every > 0)");
  CURIO_ASSIGN_OR_RETURN(Loaded l, Load(ctx, a, a.learning.method == LearningMethod::kDiscriminative));
  if (a.evidence.empty()) return InvalidArgument("-t/-e training database is required");
  a.learning.inference.seed = ctx.seed();
  std::vector<int> query;
  for (const QueryPattern& q : l.patterns) query.push_back(q.predicate);
  const std::string checkpoint = a.output + ".checkpoint.json";
  const bool checkpoints = !a.output.empty() && a.checkpoint_every > 0;
  if (checkpoints) {
    CURIO_ASSIGN_OR_RETURN(json::OrderedJson identity, LearnIdentity(a, ctx.seed()));
    CURIO_ASSIGN_OR_RETURN(a.learning.resume, PrepareLearnCheckpoint(a, checkpoint, identity));
    if (a.learning.resume)
      log::Info("mln", "resuming from {} after {} steps ({} L-BFGS iterations)", checkpoint,
                a.learning.resume->steps, a.learning.resume->lbfgs_steps);
    a.learning.checkpoint_every = a.checkpoint_every;
    a.learning.on_checkpoint = [&ctx, checkpoint, identity](const LearningState& s) -> Status {
      json::OrderedJson c;
      c["schema"] = kLearnCheckpointSchema;
      c["schema_version"] = 1;
      c["identity"] = identity;
      c["state"] = LearningStateToJson(s);
      CURIO_RETURN_IF_ERROR(json::WriteAtomically(checkpoint, c));
      if (ctx.interrupted())
        return Cancelled(fmt::format("interrupted after {} steps; checkpoint {} written, continue with --resume",
                                     s.steps, checkpoint));
      return Status::Ok();
    };
  }
  CURIO_ASSIGN_OR_RETURN(LearningResult r, LearnWeights(l.mln, l.db, query, a.learning));
  auto& j = ctx.results()["learning"];
  j["method"] = a.learning.method == LearningMethod::kPseudoLikelihood ? "pll" : "discriminative";
  j["iterations"] = r.iterations;
  j["rounds"] = r.rounds;
  j["objective"] = r.objective;
  j["initial_objective"] = r.initial_objective;
  j["converged"] = r.converged;
  j["seconds"] = r.seconds;
  auto& w = j["weights"];
  w = json::OrderedJson::array();
  for (std::size_t i = 0; i < r.parameter_name.size(); ++i)
    w.push_back({{"formula", r.parameter_name[i]}, {"weight", r.weights[i]}});
  const std::string text = WriteLearnedMln(l.mln, r);
  if (a.output.empty()) {
    ctx.out() << text;
    return Status::Ok();
  }
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(a.output, text));
  // Only once the result is on disk: a kill before this leaves a checkpoint to resume from.
  std::error_code ec;
  if (checkpoints) std::filesystem::remove(checkpoint, ec);
  if (ec) return IoError(fmt::format("{}: cannot remove: {}", checkpoint, ec.message()));
  return Status::Ok();
}

}  // namespace

void Register_mln(CLI::App& app, CommandRegistry& registry) {
  CLI::App* group = registry.Add(app, "mln", "Markov logic networks (Alchemy .mln/.db): inference, MAP, weight learning");
  auto infer = std::make_shared<MlnArgs>();
  CLI::App* i = registry.Add(*group, "infer", "Marginal probabilities of the query atoms (exact / MC-SAT / Gibbs)",
                             [infer](Context& ctx) { return RunInfer(ctx, *infer, false); });
  BindInference(registry, i, *infer);
  auto map = std::make_shared<MlnArgs>();
  CLI::App* m = registry.Add(*group, "map", "Most probable state of the query atoms (exact / MaxWalkSAT)",
                             [map](Context& ctx) { return RunInfer(ctx, *map, true); });
  BindInference(registry, m, *map);
  registry.Bind(m, "--tries", map->inference.map_tries, "MaxWalkSAT restarts", "map_tries");
  registry.Bind(m, "--flips", map->inference.map_flips, "MaxWalkSAT flips per try", "map_flips");
  auto learn = std::make_shared<MlnArgs>();
  CLI::App* l = registry.Add(*group, "learn", "Learn formula weights (pseudo-log-likelihood or discriminative, L-BFGS)",
                             [learn](Context& ctx) { return RunLearn(ctx, *learn); });
  registry.Bind(l, "-i,--model", learn->model, "input .mln file")->required();
  registry.Bind(l, "-t,-e,--train", learn->evidence, "training databases (comma-separated)")->required();
  registry.Bind(l, "-q,--query", learn->query, "query (non-evidence) predicates for discriminative learning");
  registry.Bind(l, "-o,--output", learn->output, "output .mln with the learned weights (default: standard output)");
  registry.BindEnum(l, "--method", learn->learning.method,
                    {{"pll", LearningMethod::kPseudoLikelihood}, {"discriminative", LearningMethod::kDiscriminative}},
                    "objective", "method");
  registry.Bind(l, "--prior-stddev", learn->learning.prior_stddev, "Gaussian prior standard deviation (<= 0: none)", "prior_stddev");
  registry.Bind(l, "--max-iterations", learn->learning.max_iterations, "L-BFGS iterations", "max_iterations");
  registry.Bind(l, "--samples", learn->learning.inference.samples, "MC-SAT samples per round (discriminative, large components)", "samples");
  registry.Bind(l, "--exact-max-atoms", learn->learning.inference.exact_max_atoms, "largest component whose expected counts are exact (discriminative)", "exact_max_atoms");
  registry.Bind(l, "--rounds", learn->learning.max_outer_iterations, "most sampling rounds (discriminative, large components)", "max_outer_iterations");
  registry.Bind(l, "--checkpoint-every", learn->checkpoint_every,
                "with -o: L-BFGS iterations (PLL, exact) or sampling rounds between checkpoints in OUTPUT.checkpoint.json (0: none)",
                "checkpoint_every");
  registry.BindFlag(l, "--resume", learn->resume, "continue an interrupted run from OUTPUT.checkpoint.json", "resume");
  registry.BindFlag(l, "--overwrite", learn->overwrite, "start again over an interrupted run's checkpoint", "overwrite");
}

}  // namespace curio::cli
