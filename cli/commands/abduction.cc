// SPDX-License-Identifier: MIT
// `curio abduce KB OBS`: least-cost weighted abduction (curio::abduction).
#include <fmt/format.h>

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"
#include "curio/abduction/ilp.h"
#include "curio/cli/app.h"
#include "curio/core/file.h"

namespace curio::cli {
namespace {

namespace ab = curio::abduction;

struct AbduceArgs {
  std::string kb_path;
  std::string obs_path;
  std::string problem;
  std::string dot_path;
  std::string write_native;
  std::string write_lisp;
  ab::Syntax syntax = ab::Syntax::kAuto;
  ab::KbDefaults defaults;
  ab::AbductionOptions options;
  bool ilp = false;
};

json::OrderedJson LiteralsJson(const std::vector<ab::Literal>& lits) {
  json::OrderedJson a = json::OrderedJson::array();
  for (const ab::Literal& l : lits) a.push_back(l.ToString());
  return a;
}

json::OrderedJson ProofJson(const ab::Proof& p) {
  json::OrderedJson j;
  j["cost"] = p.cost;
  json::OrderedJson assumed = json::OrderedJson::array();
  for (const ab::Assumption& a : p.assumed)
    assumed.push_back({{"literal", a.literal.ToString()}, {"cost", a.cost}});
  j["assumed"] = assumed;
  json::OrderedJson open = json::OrderedJson::array();
  for (const ab::OpenAssertion& a : p.open_assertions)
    open.push_back({{"literal", a.literal.ToString()}, {"cost", a.cost}});
  j["open_assertions"] = open;
  j["proved"] = LiteralsJson(p.proved);
  json::OrderedJson eq = json::OrderedJson::array();
  for (const auto& [x, v] : p.equalities) eq.push_back(x.ToString() + " = " + v.ToString());
  j["equalities"] = eq;
  json::OrderedJson nodes = json::OrderedJson::array();
  for (const ab::ProofNode& n : p.nodes) {
    json::OrderedJson jn = {{"literal", n.literal.ToString()},
                            {"fate", std::string(ab::FateName(n.fate))},
                            {"cost", n.cost},
                            {"depth", n.depth},
                            {"parent", n.parent}};
    if (!n.rule.empty()) jn["rule"] = n.rule;
    if (n.merged_into >= 0) jn["merged_into"] = n.merged_into;
    nodes.push_back(jn);
  }
  j["nodes"] = nodes;
  return j;
}

void PrintProof(std::ostream& out, const ab::Proof& p, int rank) {
  out << fmt::format("  proof {}: cost {:.6g}{}\n", rank, p.cost,
                     p.partial() ? " (partial: open assertions)" : "");
  for (const ab::Assumption& a : p.assumed)
    out << fmt::format("    assume  {}  ${:.4g}\n", a.literal.ToString(), a.cost);
  for (const ab::OpenAssertion& a : p.open_assertions)
    out << fmt::format("    assert  {}  ${:.4g}  (open: knowledge gap)\n", a.literal.ToString(),
                       a.cost);
  for (const ab::Literal& l : p.proved) out << fmt::format("    proved  {}\n", l.ToString());
  for (const auto& [x, v] : p.equalities)
    out << fmt::format("    bind    {} = {}\n", x.ToString(), v.ToString());
  for (const ab::ProofNode& n : p.nodes)
    if (n.fate == ab::ProofNode::Fate::kBackchained)
      out << fmt::format("    explain {} by {}\n", n.literal.ToString(), n.rule);
}

Status Run(Context& ctx, AbduceArgs& a) {
  CURIO_RETURN_IF_ERROR(a.options.Validate());
  CURIO_RETURN_IF_ERROR(a.defaults.Validate());
  CURIO_RETURN_IF_ERROR(ctx.AddInput(a.kb_path));
  CURIO_RETURN_IF_ERROR(ctx.AddInput(a.obs_path));
  CURIO_ASSIGN_OR_RETURN(ab::Document kb, ab::ReadDocument(a.kb_path, a.syntax, a.defaults));
  CURIO_ASSIGN_OR_RETURN(ab::Document obs, ab::ReadDocument(a.obs_path, a.syntax, a.defaults));
  // OBS may also carry rules and facts; they join the KB.
  ab::Document doc = kb;
  doc.kb.rules.insert(doc.kb.rules.end(), obs.kb.rules.begin(), obs.kb.rules.end());
  doc.kb.facts.insert(doc.kb.facts.end(), obs.kb.facts.begin(), obs.kb.facts.end());
  doc.problems.insert(doc.problems.end(), obs.problems.begin(), obs.problems.end());
  CURIO_RETURN_IF_ERROR(doc.kb.Validate());
  if (!a.write_native.empty())
    CURIO_RETURN_IF_ERROR(WriteFileAtomically(a.write_native, ab::WriteNative(doc)));
  if (!a.write_lisp.empty()) {
    CURIO_ASSIGN_OR_RETURN(std::string text, ab::WriteLisp(doc, /*allow_lossy=*/false));
    CURIO_RETURN_IF_ERROR(WriteFileAtomically(a.write_lisp, text));
  }
  std::vector<const ab::Problem*> problems;
  for (const ab::Problem& p : doc.problems)
    if (a.problem.empty() || p.name == a.problem) problems.push_back(&p);
  if (problems.empty())
    return NotFound(a.problem.empty()
                        ? fmt::format("{}: no observations", a.obs_path)
                        : fmt::format("{}: no problem named \"{}\"", a.obs_path, a.problem));
  a.options.progress = ctx.Progress("abduce");
  CURIO_RETURN_IF_ERROR(a.options.Validate());
  // One compilation of the KB for every problem of the file.
  CURIO_ASSIGN_OR_RETURN(ab::CompiledKb compiled, ab::CompiledKb::Compile(doc.kb, a.options.max_depth));
  std::ostream& out = ctx.out();
  json::OrderedJson jproblems = json::OrderedJson::array();
  std::string dot;
  int with_proof = 0;
  for (const ab::Problem* p : problems) {
    CURIO_ASSIGN_OR_RETURN(ab::AbductionResult r, ab::Abduce(a.options, compiled, *p));
    const ab::Summary& s = r.summary;
    out << fmt::format("problem {}: {} observation(s); {}; {} node(s), {:.3f} ms\n", p->name,
                       p->observations.size(),
                       s.usable ? (s.proven_optimal ? "proven optimal"
                                                    : fmt::format("NOT proven optimal ({}, "
                                                                  "lower bound {:.6g})",
                                                                  ab::TerminationName(s.termination),
                                                                  s.lower_bound))
                                : "no proof: " + s.message,
                       s.nodes_expanded, s.seconds * 1e3);
    for (std::size_t i = 0; i < r.proofs.size(); ++i)
      PrintProof(out, r.proofs[i], static_cast<int>(i) + 1);
    json::OrderedJson jp;
    jp["name"] = p->name;
    jp["summary"] = {{"termination", std::string(ab::TerminationName(s.termination))},
                     {"proven_optimal", s.proven_optimal},
                     {"usable", s.usable},
                     {"lower_bound", s.lower_bound},
                     {"root_lower_bound", s.root_lower_bound},
                     {"nodes_expanded", s.nodes_expanded},
                     {"nodes_generated", s.nodes_generated},
                     {"nodes_pruned", s.nodes_pruned},
                     {"nodes_transposed", s.nodes_transposed},
                     {"seconds", s.seconds},
                     {"message", s.message}};
    if (a.ilp) {  // cross-check with the ILP back-end (GLPK)
      ab::IlpOptions io;
      io.max_depth = a.options.max_depth;
      io.time_limit_s = a.options.time_limit_s;
      io.assertion_cost = a.options.assertion_cost;
      CURIO_ASSIGN_OR_RETURN(ab::IlpResult ir, ab::SolveIlp(io, doc.kb, *p));
      const bool agree = !r.proofs.empty() ? std::abs(ir.cost - r.proofs[0].cost) < 1e-6
                                           : std::isinf(ir.cost);
      out << fmt::format("  ILP (GLPK): cost {:.6g}{}; {} literals, {} variables, {} rows ({} "
                         "cuts), {:.3f} ms; {}\n",
                         ir.cost, ir.optimal ? "" : " (not proven optimal)", ir.literals,
                         ir.variables, ir.constraints, ir.cuts, ir.seconds * 1e3,
                         agree ? "agrees with the search" : "DIFFERS from the search");
      jp["ilp"] = {{"cost", std::isinf(ir.cost) ? json::OrderedJson(nullptr) : json::OrderedJson(ir.cost)},
                   {"optimal", ir.optimal},
                   {"literals", ir.literals},
                   {"variables", ir.variables},
                   {"constraints", ir.constraints},
                   {"cuts", ir.cuts},
                   {"seconds", ir.seconds},
                   {"agrees", agree}};
    }
    json::OrderedJson jproofs = json::OrderedJson::array();
    for (const ab::Proof& proof : r.proofs) jproofs.push_back(ProofJson(proof));
    jp["proofs"] = jproofs;
    jproblems.push_back(jp);
    if (!r.proofs.empty()) {
      ++with_proof;
      dot += ab::ProofToDot(r.proofs[0], p->name);
    }
  }
  ctx.results()["problems"] = jproblems;
  ctx.results()["rules"] = doc.kb.rules.size();
  ctx.results()["facts"] = doc.kb.facts.size();
  if (!a.dot_path.empty()) CURIO_RETURN_IF_ERROR(WriteFileAtomically(a.dot_path, dot));
  if (with_proof == 0) return FailedPrecondition("no proof for any problem");
  return Status::Ok();
}

}  // namespace

void Register_abduction(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<AbduceArgs>();
  CLI::App* sub = registry.Add(app, "abduce",
                               "Least-cost weighted abduction: explain observations from a KB",
                               [args](Context& ctx) { return Run(ctx, *args); });
  sub->add_option("KB", args->kb_path, "knowledge base (native or Phillip lisp format)")
      ->required();
  sub->add_option("OBS", args->obs_path, "observations (same formats; one or more problems)")
      ->required();
  registry.Bind(sub, "--depth", args->options.max_depth,
                "max backchaining steps from an observation", "max_depth");
  registry.Bind(sub, "--k", args->options.k_best, "number of best proofs", "k_best");
  registry.Bind(sub, "--time-limit", args->options.time_limit_s,
                "seconds; 0 = none (then best so far, not proven optimal)", "time_limit_s");
  registry.Bind(sub, "--max-nodes", args->options.max_nodes, "search node limit", "max_nodes");
  registry.Bind(sub, "--max-goals", args->options.max_goals,
                "goal literals of one partial proof before stopping (memory cap)", "max_goals");
  registry.BindFlag(sub, "--ilp", args->ilp,
                    "also solve each problem with the ILP back-end (GLPK) and compare costs",
                    "ilp");
  registry.Bind(sub, "--assertion-cost", args->options.assertion_cost,
                "cost of an open assertion without its own cost", "assertion_cost");
  registry.Bind(sub, "--observation-cost", args->defaults.observation_cost,
                "cost of observations that give none (Phillip: 10)", "observation_cost");
  registry.Bind(sub, "--total-weight", args->defaults.total_weight,
                "total antecedent weight split over unweighted antecedents (Phillip: 1.2)",
                "total_weight");
  registry.BindEnum(sub, "--syntax", args->syntax,
                    {{"auto", ab::Syntax::kAuto},
                     {"native", ab::Syntax::kNative},
                     {"lisp", ab::Syntax::kLisp}},
                    "input syntax", "syntax");
  registry.Bind(sub, "--problem", args->problem, "only the problem with this name", "problem");
  registry.Bind(sub, "--dot", args->dot_path, "write the best proof graph(s) as Graphviz dot",
                "dot");
  registry.Bind(sub, "--write-native", args->write_native,
                "write KB + problems in the native format", "write_native");
  registry.Bind(sub, "--write-lisp", args->write_lisp,
                "write KB + problems in the Phillip lisp format", "write_lisp");
}

}  // namespace curio::cli
