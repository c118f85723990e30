// SPDX-License-Identifier: MIT
// Weight learning with L-BFGS (ceres::GradientProblemSolver, line search, LBFGS direction).
//  * PLL (Richardson & Domingos 2006, eq. 5-6): sum over atoms (or exactly-one blocks, as one
//    categorical variable) of log P(x_l | MB(x_l)); gradient n_i(x) - E_{x_l}[n_i].
//  * Discriminative CLL (Singla & Domingos 2005, eq. 2): log P(y | e) with gradient
//    n_i(x, y) - E_w[n_i(x, y)]. Components of at most inference.exact_max_atoms free atoms:
//    expectations and log Z by exact enumeration. Larger components: Monte Carlo maximum
//    likelihood (Geyer & Thompson 1992) — MC-SAT samples y_s at the current weights w0 turn
//    log Z(w) - log Z(w0) into log mean_s exp((w - w0) . n(y_s)), a smooth convex surrogate whose
//    gradient at w0 is the sampled expected count; L-BFGS minimises it (with a proximal term
//    |w - w0|^2 / 2 and a step cut while the importance weights' ESS < S/4), then the chain is
//    re-run at the new weights, until the weights move less than outer_tolerance. The fixed point
//    is the CLL optimum up to Monte Carlo error.
// Objective = -(log-likelihood) + sum_i (w_i - mu)^2 / (2 sigma^2).
#include "curio/mln/learning.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <limits>
#include <memory>

#include "curio/core/timer.h"
#include "problem.h"

namespace curio::mln {

Status LearningOptions::Validate() const {
  if (max_iterations < 1)
    return InvalidArgument(fmt::format("LearningOptions::max_iterations = {}; must be >= 1", max_iterations));
  if (!std::isfinite(prior_mean)) return InvalidArgument("LearningOptions::prior_mean must be finite");
  if (!std::isfinite(prior_stddev)) return InvalidArgument("LearningOptions::prior_stddev must be finite");
  if (!(gradient_tolerance > 0.0))
    return InvalidArgument(fmt::format("LearningOptions::gradient_tolerance = {}; must be > 0", gradient_tolerance));
  if (max_outer_iterations < 1)
    return InvalidArgument(fmt::format("LearningOptions::max_outer_iterations = {}; must be >= 1", max_outer_iterations));
  if (!(outer_tolerance > 0.0))
    return InvalidArgument(fmt::format("LearningOptions::outer_tolerance = {}; must be > 0", outer_tolerance));
  if (checkpoint_every < 0)
    return InvalidArgument(fmt::format("LearningOptions::checkpoint_every = {}; must be >= 0", checkpoint_every));
  CURIO_RETURN_IF_ERROR(inference.Validate());
  return grounding.Validate();
}

namespace {

std::string HexDouble(double v) { return fmt::format("{:a}", v); }

Result<double> ParseHexDouble(const std::string& text, const Location& at) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    return InvalidData(fmt::format("\"{}\" is not a finite hexadecimal float", text), at);
  return v;
}

Result<double> ReadHexDouble(const json::Json& j, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(std::string text, json::GetString(j, key, where));
  Location at = where;
  at.field = json::Field(where.field, key);
  return ParseHexDouble(text, at);
}

Result<int> ReadCount(const json::Json& j, std::string_view key, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(std::int64_t v, json::GetInteger(j, key, where));
  if (v < 0 || v > std::numeric_limits<int>::max()) {
    Location at = where;
    at.field = json::Field(where.field, key);
    return InvalidData(fmt::format("{} is out of range", v), at);
  }
  return static_cast<int>(v);
}

// The seed of sampling round `round`'s chains.
std::uint64_t RoundSeed(std::uint64_t seed, int round) {
  return seed * 1000003ULL + static_cast<std::uint64_t>(round);
}

}  // namespace

json::OrderedJson LearningStateToJson(const LearningState& state) {
  json::OrderedJson j;
  j["steps"] = state.steps;
  j["lbfgs_steps"] = state.lbfgs_steps;
  j["next_seed"] = std::to_string(state.next_seed);
  const LearningResult& r = state.result;
  json::OrderedJson w = json::OrderedJson::array();
  for (double v : r.weights) w.push_back(HexDouble(v));
  j["weights"] = std::move(w);
  j["initial_objective"] = HexDouble(r.initial_objective);
  j["objective"] = HexDouble(r.objective);
  j["iterations"] = r.iterations;
  j["rounds"] = r.rounds;
  j["converged"] = r.converged;
  j["message"] = r.message;
  return j;
}

Result<LearningState> LearningStateFromJson(const json::Json& j, const Location& where) {
  if (!j.is_object()) return InvalidData(fmt::format("expected an object, got {}", json::TypeName(j)), where);
  LearningState s;
  CURIO_ASSIGN_OR_RETURN(s.steps, ReadCount(j, "steps", where));
  CURIO_ASSIGN_OR_RETURN(s.lbfgs_steps, ReadCount(j, "lbfgs_steps", where));
  CURIO_ASSIGN_OR_RETURN(std::string seed, json::GetString(j, "next_seed", where));
  {
    Location at = where;
    at.field = json::Field(where.field, "next_seed");
    errno = 0;
    char* end = nullptr;
    s.next_seed = std::strtoull(seed.c_str(), &end, 10);
    if (seed.empty() || seed[0] == '-' || end != seed.c_str() + seed.size() || errno == ERANGE)
      return InvalidData(fmt::format("\"{}\" is not an unsigned 64-bit integer", seed), at);
  }
  LearningResult& r = s.result;
  CURIO_ASSIGN_OR_RETURN(const json::Json* w, json::Member(j, "weights", where));
  Location wat = where;
  wat.field = json::Field(where.field, "weights");
  if (!w->is_array()) return InvalidData(fmt::format("expected an array, got {}", json::TypeName(*w)), wat);
  for (std::size_t i = 0; i < w->size(); ++i) {
    Location at = wat;
    at.field += fmt::format("[{}]", i);
    if (!(*w)[i].is_string()) return InvalidData(fmt::format("expected a string, got {}", json::TypeName((*w)[i])), at);
    CURIO_ASSIGN_OR_RETURN(double v, ParseHexDouble((*w)[i].get<std::string>(), at));
    r.weights.push_back(v);
  }
  CURIO_ASSIGN_OR_RETURN(r.initial_objective, ReadHexDouble(j, "initial_objective", where));
  CURIO_ASSIGN_OR_RETURN(r.objective, ReadHexDouble(j, "objective", where));
  CURIO_ASSIGN_OR_RETURN(r.iterations, ReadCount(j, "iterations", where));
  CURIO_ASSIGN_OR_RETURN(r.rounds, ReadCount(j, "rounds", where));
  CURIO_ASSIGN_OR_RETURN(r.converged, json::GetBool(j, "converged", where));
  CURIO_ASSIGN_OR_RETURN(r.message, json::GetString(j, "message", where));
  return s;
}

namespace {

// Clause c's weight as a function of the parameters: sum_k coef_k * theta[param_k] (+ const).
struct Objective {
  const GroundNetwork* net = nullptr;
  std::vector<std::int8_t> world;  // training values per atom
  double mu = 0, sigma = 0;
  // PLL
  std::vector<std::vector<int>> atom_clauses;
  std::vector<int> atom_block;
  // discriminative
  GroundNetwork* work = nullptr;  // copy with the query atoms of exact components unknown
  InferenceOptions inference;
  mutable Status error;
  // discriminative, sampled components: features n(y_s) of the samples drawn at theta0, the
  // observed features, and the proximal weight.
  std::vector<std::vector<double>> sample_features;
  std::vector<double> observed_features;
  std::vector<double> theta0;
  double proximal = 1.0;

  // -(log-likelihood) surrogate of the sampled components (constant terms dropped).
  double NegSampled(const double* theta, double* grad) const {
    const std::size_t np = theta0.size();
    const std::size_t ns = sample_features.size();
    if (ns == 0) return 0.0;
    std::vector<double> logw(ns);
    double mx = -std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < ns; ++s) {
      double v = 0;
      for (std::size_t i = 0; i < np; ++i) v += (theta[i] - theta0[i]) * sample_features[s][i];
      logw[s] = v;
      mx = std::max(mx, v);
    }
    double z = 0;
    for (double& v : logw) z += (v = std::exp(v - mx));
    double f = mx + std::log(z / static_cast<double>(ns));
    for (std::size_t i = 0; i < np; ++i) {
      f -= (theta[i] - theta0[i]) * observed_features[i];
      const double d = theta[i] - theta0[i];
      f += proximal * d * d / 2.0;
      if (!grad) continue;
      double e = 0;
      for (std::size_t s = 0; s < ns; ++s) e += logw[s] * sample_features[s][i];
      grad[i] += e / z - observed_features[i] + proximal * d;
    }
    return f;
  }
  // Effective sample size of the importance weights exp((theta - theta0) . n(y_s)).
  double ImportanceEss(const std::vector<double>& theta) const {
    std::vector<double> logw(sample_features.size());
    double mx = -std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < logw.size(); ++s) {
      double v = 0;
      for (std::size_t i = 0; i < theta0.size(); ++i) v += (theta[i] - theta0[i]) * sample_features[s][i];
      logw[s] = v;
      mx = std::max(mx, v);
    }
    double sum = 0, sumsq = 0;
    for (double v : logw) {
      const double w = std::exp(v - mx);
      sum += w;
      sumsq += w * w;
    }
    return sumsq > 0 ? sum * sum / sumsq : 0.0;
  }

  bool Sat(int c, int changed_a = -1, int changed_v = -1, int changed_b = -1, int changed_bv = -1) const {
    for (int k = net->clause_start[static_cast<std::size_t>(c)]; k < net->clause_start[static_cast<std::size_t>(c) + 1]; ++k) {
      const int l = net->lits[static_cast<std::size_t>(k)];
      const int a = LitAtom(l);
      int v = world[static_cast<std::size_t>(a)];
      if (a == changed_a) v = changed_v;
      if (a == changed_b) v = changed_bv;
      if ((v == 1) != LitNegated(l)) return true;
    }
    return false;
  }
  double Prior(const double* theta, double* grad, std::size_t n) const {
    if (sigma <= 0) return 0.0;
    double f = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = theta[i] - mu;
      f += d * d / (2 * sigma * sigma);
      if (grad) grad[i] += d / (sigma * sigma);
    }
    return f;
  }
  void AddClauseGrad(int c, double scale, double* grad) const {
    for (int k = net->term_start[static_cast<std::size_t>(c)]; k < net->term_start[static_cast<std::size_t>(c) + 1]; ++k)
      grad[net->term_param[static_cast<std::size_t>(k)]] += scale * net->term_coef[static_cast<std::size_t>(k)];
  }
  double Weight(int c, const double* theta) const {
    const int b = net->term_start[static_cast<std::size_t>(c)], e = net->term_start[static_cast<std::size_t>(c) + 1];
    if (b == e) return net->weight[static_cast<std::size_t>(c)];
    double w = 0;
    for (int k = b; k < e; ++k) w += net->term_coef[static_cast<std::size_t>(k)] * theta[net->term_param[static_cast<std::size_t>(k)]];
    return w;
  }

  // Negative PLL. Each free variable: an atom outside blocks, or a block (categorical).
  double NegPll(const double* theta, double* grad) const {
    double f = 0;
    const int na = net->num_atoms();
    std::vector<double> score, prob;
    auto variable = [&](const std::vector<std::pair<int, int>>& options_pairs, const std::vector<int>& clauses, int observed) {
      // options_pairs[j] = (atom set true, atom set false) describing alternative j.
      const std::size_t m = options_pairs.size();
      score.assign(m, 0.0);
      std::vector<char> allowed(m, 1);
      for (std::size_t j = 0; j < m; ++j)
        for (int c : clauses) {
          const bool s = Sat(c, options_pairs[j].first, 1, options_pairs[j].second, 0);
          if (net->hard[static_cast<std::size_t>(c)]) { if (!s) allowed[j] = 0; continue; }
          if (s) score[j] += Weight(c, theta);
        }
      if (!allowed[static_cast<std::size_t>(observed)]) return;  // training world violates a hard clause
      double mx = -1e300;
      for (std::size_t j = 0; j < m; ++j) if (allowed[j]) mx = std::max(mx, score[j]);
      double z = 0;
      prob.assign(m, 0.0);
      for (std::size_t j = 0; j < m; ++j) if (allowed[j]) { prob[j] = std::exp(score[j] - mx); z += prob[j]; }
      for (double& p : prob) p /= z;
      f -= score[static_cast<std::size_t>(observed)] - mx - std::log(z);
      if (!grad) return;
      for (int c : clauses) {
        if (net->hard[static_cast<std::size_t>(c)]) continue;
        double expected = 0;
        for (std::size_t j = 0; j < m; ++j)
          if (prob[j] > 0 && Sat(c, options_pairs[j].first, 1, options_pairs[j].second, 0)) expected += prob[j];
        const double observed_sat = Sat(c, options_pairs[static_cast<std::size_t>(observed)].first, 1,
                                        options_pairs[static_cast<std::size_t>(observed)].second, 0) ? 1.0 : 0.0;
        AddClauseGrad(c, -(observed_sat - expected), grad);
      }
    };
    std::vector<std::pair<int, int>> alts;
    for (int a = 0; a < na; ++a) {
      if (atom_block[static_cast<std::size_t>(a)] >= 0) continue;
      alts = {{-1, a}, {a, -1}};  // alternative 0: a false; 1: a true
      variable(alts, atom_clauses[static_cast<std::size_t>(a)], world[static_cast<std::size_t>(a)] == 1 ? 1 : 0);
    }
    for (const auto& block : net->blocks) {
      int t = -1;
      for (int a : block) if (world[static_cast<std::size_t>(a)] == 1) t = a;
      if (t < 0) continue;  // training world violates the block: skip it
      alts.clear();
      std::vector<int> clauses;
      int observed = 0;
      for (std::size_t j = 0; j < block.size(); ++j) {
        alts.emplace_back(block[j], block[j] == t ? -1 : t);
        if (block[j] == t) observed = static_cast<int>(j);
        const auto& ac = atom_clauses[static_cast<std::size_t>(block[j])];
        clauses.insert(clauses.end(), ac.begin(), ac.end());
      }
      std::sort(clauses.begin(), clauses.end());
      clauses.erase(std::unique(clauses.begin(), clauses.end()), clauses.end());
      variable(alts, clauses, observed);
    }
    return f;
  }

  bool NegCll(const double* theta, double* grad, double* f) const {
    *f = NegSampled(theta, grad);
    if (!work) return true;
    for (std::size_t i = 0; i < work->parameters.size(); ++i) work->parameters[i] = theta[i];
    work->ApplyParameters();
    InferenceOptions o = inference;
    o.method = Method::kExact;
    o.keep_clause_probabilities = true;
    auto m = Infer(*work, o);
    if (!m.ok()) {
      error = m.status();
      return false;
    }
    double numer = 0;
    for (int c = 0; c < net->num_clauses(); ++c) {
      if (net->hard[static_cast<std::size_t>(c)]) continue;
      const bool s = Sat(c);
      if (s) numer += Weight(c, theta);
      if (grad) AddClauseGrad(c, -((s ? 1.0 : 0.0) - m->clause_probability[static_cast<std::size_t>(c)]), grad);
    }
    *f += -(numer - m->log_partition);
    return true;
  }
};

class Function : public ceres::FirstOrderFunction {
 public:
  Function(const Objective* o, bool discriminative, int n) : o_(o), disc_(discriminative), n_(n) {}
  bool Evaluate(const double* theta, double* cost, double* gradient) const override {
    if (gradient) std::fill(gradient, gradient + n_, 0.0);
    double f = 0;
    if (disc_) {
      if (!o_->NegCll(theta, gradient, &f)) return false;
    } else {
      f = o_->NegPll(theta, gradient);
    }
    f += o_->Prior(theta, gradient, static_cast<std::size_t>(n_));
    *cost = f;
    return std::isfinite(f);
  }
  int NumParameters() const override { return n_; }

 private:
  const Objective* o_;
  bool disc_;
  int n_;
};

}  // namespace

Result<LearningResult> LearnWeights(const Mln& mln, const Database& db,
                                    const std::vector<int>& query_predicates,
                                    const LearningOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Timer timer;
  const bool disc = options.method == LearningMethod::kDiscriminative;
  if (disc && query_predicates.empty())
    return InvalidArgument("discriminative learning needs the query predicates");
  // Training network: every atom of the learned predicates is a variable of the objective, so
  // their evidence must not prune clauses (dynamic); values come from the training world.
  GroundingOptions g = options.grounding;
  std::vector<char> is_query(mln.predicates().size(), 0);
  for (int p : query_predicates) is_query[static_cast<std::size_t>(p)] = 1;
  for (std::size_t p = 0; p < mln.predicates().size(); ++p) {
    if (disc && !is_query[p]) continue;
    g.dynamic_predicates.push_back(static_cast<int>(p));
  }
  // The training world is complete: atoms not listed are false (unknown values read as 0).
  g.query_predicates = query_predicates;
  g.keep_zero_weight_formulas = true;
  CURIO_ASSIGN_OR_RETURN(GroundNetwork net, Ground(mln, db, g));
  Objective obj;
  obj.net = &net;
  obj.mu = options.prior_mean;
  obj.sigma = options.prior_stddev;
  obj.world.resize(static_cast<std::size_t>(net.num_atoms()));
  for (int a = 0; a < net.num_atoms(); ++a) obj.world[static_cast<std::size_t>(a)] = net.atom_value[static_cast<std::size_t>(a)] == 1 ? 1 : 0;
  obj.atom_clauses.resize(static_cast<std::size_t>(net.num_atoms()));
  for (int c = 0; c < net.num_clauses(); ++c)
    for (int k = net.clause_start[static_cast<std::size_t>(c)]; k < net.clause_start[static_cast<std::size_t>(c) + 1]; ++k)
      obj.atom_clauses[static_cast<std::size_t>(LitAtom(net.lits[static_cast<std::size_t>(k)]))].push_back(c);
  obj.atom_block.assign(static_cast<std::size_t>(net.num_atoms()), -1);
  for (std::size_t b = 0; b < net.blocks.size(); ++b)
    for (int a : net.blocks[b]) obj.atom_block[static_cast<std::size_t>(a)] = static_cast<int>(b);
  // Discriminative: the conditional model splits into components; the small ones are solved
  // exactly in `work` (with the atoms of the others fixed at their training values), the large
  // ones are sampled in `sampled` (with the atoms of the small ones fixed).
  GroundNetwork work, sampled;
  bool any_sampled = false, any_exact = false;
  std::vector<int> sampled_clauses;
  if (disc) {
    work = net;
    for (int a = 0; a < work.num_atoms(); ++a)
      if (is_query[static_cast<std::size_t>(work.atom_predicate[static_cast<std::size_t>(a)])]) work.atom_value[static_cast<std::size_t>(a)] = -1;
    std::vector<std::int8_t> values = work.atom_value;
    CURIO_ASSIGN_OR_RETURN(std::vector<internal::Problem> comps, internal::Decompose(work, values, nullptr, nullptr));
    std::vector<char> atom_sampled(static_cast<std::size_t>(net.num_atoms()), 0);
    const Method m = options.inference.method;
    for (const internal::Problem& p : comps) {
      const bool sample = m == Method::kMcSat || m == Method::kGibbs ||
                          (m == Method::kAuto && p.n > options.inference.exact_max_atoms);
      if (!sample) {
        any_exact = true;
        continue;
      }
      any_sampled = true;
      for (int ga : p.global) atom_sampled[static_cast<std::size_t>(ga)] = 1;
    }
    if (any_sampled) {
      sampled = work;
      for (int a = 0; a < net.num_atoms(); ++a) {
        const auto au = static_cast<std::size_t>(a);
        if (atom_sampled[au]) work.atom_value[au] = obj.world[au];
        else if (sampled.atom_value[au] < 0) sampled.atom_value[au] = obj.world[au];
      }
      for (int c = 0; c < net.num_clauses(); ++c) {
        const auto cu = static_cast<std::size_t>(c);
        if (net.hard[cu] || net.term_start[cu] == net.term_start[cu + 1]) continue;
        for (int k = net.clause_start[cu]; k < net.clause_start[cu + 1]; ++k)
          if (atom_sampled[static_cast<std::size_t>(LitAtom(net.lits[static_cast<std::size_t>(k)]))]) {
            sampled_clauses.push_back(c);
            break;
          }
      }
    }
    obj.work = any_exact ? &work : nullptr;
    obj.inference = options.inference;
  }
  const int n = static_cast<int>(net.parameters.size());
  LearningResult r;
  r.weights = net.parameters;
  if (!options.start_from_file) std::fill(r.weights.begin(), r.weights.end(), 0.0);
  LearningState state;
  state.next_seed = RoundSeed(options.inference.seed, 0);
  if (options.resume) {
    state = *options.resume;
    if (options.checkpoint_every <= 0)
      return InvalidArgument("LearningOptions::resume needs checkpoint_every > 0 (the run that wrote it had checkpoints)");
    if (state.result.weights.size() != static_cast<std::size_t>(n))
      return FailedPrecondition(fmt::format("the checkpoint holds {} weights but the model has {} parameters",
                                            state.result.weights.size(), n));
    if (state.next_seed != RoundSeed(options.inference.seed, state.steps))
      return FailedPrecondition(fmt::format(
          "the checkpoint's sampler seed {} is not that of round {} with seed {}: another --seed?",
          state.next_seed, state.steps, options.inference.seed));
    if (state.lbfgs_steps > options.max_iterations)
      return FailedPrecondition(fmt::format("the checkpoint is past the end of this run ({} of {} L-BFGS iterations)",
                                            state.lbfgs_steps, options.max_iterations));
    r = state.result;
  }
  r.parameter_name = net.parameter_name;
  r.parameter_formula = net.parameter_formula;
  r.seconds = 0.0;
  auto save = [&]() -> Status {
    if (!options.on_checkpoint) return Status::Ok();
    state.result = r;
    state.result.parameter_name.clear();
    state.result.parameter_formula.clear();
    return options.on_checkpoint(state);
  };
  if (n == 0) {
    r.converged = true;
    r.seconds = timer.ElapsedSeconds();
    return r;
  }
  ceres::GradientProblem problem(new Function(&obj, disc, n));
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = options.max_iterations;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  auto solve = [&](std::vector<double>& theta, ceres::GradientProblemSolver::Summary& summary) -> Status {
    ceres::Solve(so, problem, theta.data(), &summary);
    if (!obj.error.ok()) return obj.error;
    if (summary.termination_type == ceres::FAILURE) return Internal("L-BFGS failed: " + summary.message);
    r.iterations += static_cast<int>(summary.iterations.size());
    r.message = summary.message;
    return Status::Ok();
  };
  ceres::GradientProblemSolver::Summary summary;
  if (!any_sampled && options.checkpoint_every <= 0) {
    CURIO_RETURN_IF_ERROR(solve(r.weights, summary));
    r.initial_objective = summary.initial_cost;
    r.objective = summary.final_cost;
    r.converged = summary.termination_type == ceres::CONVERGENCE;
    r.seconds = timer.ElapsedSeconds();
    return r;
  }
  if (!any_sampled) {
    // Restarted L-BFGS: segments of checkpoint_every iterations, a checkpoint between segments.
    for (;;) {
      so.max_num_iterations = std::min(options.checkpoint_every, options.max_iterations - state.lbfgs_steps);
      CURIO_RETURN_IF_ERROR(solve(r.weights, summary));
      if (state.steps == 0) r.initial_objective = summary.initial_cost;
      r.objective = summary.final_cost;
      const int used = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
      state.lbfgs_steps += used;
      ++state.steps;
      state.next_seed = RoundSeed(options.inference.seed, state.steps);  // unused: no sampling
      r.converged = summary.termination_type == ceres::CONVERGENCE;
      if (r.converged || used == 0 || state.lbfgs_steps >= options.max_iterations) break;
      CURIO_RETURN_IF_ERROR(save());
    }
    r.seconds = timer.ElapsedSeconds();
    return r;
  }
  // Monte Carlo maximum likelihood rounds.
  auto features = [&](const std::vector<std::int8_t>& y, std::vector<double>& f) {
    f.assign(static_cast<std::size_t>(n), 0.0);
    for (int c : sampled_clauses) {
      const auto cu = static_cast<std::size_t>(c);
      bool sat = false;
      for (int k = net.clause_start[cu]; k < net.clause_start[cu + 1] && !sat; ++k) {
        const int l = net.lits[static_cast<std::size_t>(k)];
        sat = (y[static_cast<std::size_t>(LitAtom(l))] == 1) != LitNegated(l);
      }
      if (sat) obj.AddClauseGrad(c, 1.0, f.data());
    }
  };
  features(obj.world, obj.observed_features);
  InferenceOptions io = options.inference;
  std::vector<double> f;
  for (int round = state.steps; round < options.max_outer_iterations; ++round) {
    sampled.parameters = r.weights;
    sampled.ApplyParameters();
    io.seed = RoundSeed(options.inference.seed, round);
    obj.sample_features.clear();
    CURIO_RETURN_IF_ERROR(SampleWorlds(sampled, io, [&](const std::vector<std::int8_t>& y) {
      features(y, f);
      obj.sample_features.push_back(f);
    }));
    obj.theta0 = r.weights;
    std::vector<double> theta = r.weights;
    CURIO_RETURN_IF_ERROR(solve(theta, summary));
    if (round == 0) r.initial_objective = summary.initial_cost;
    r.objective = summary.final_cost;
    // Trust the surrogate only where the samples still represent the new weights.
    const double min_ess = 0.25 * static_cast<double>(obj.sample_features.size());
    for (int cut = 0; cut < 30 && obj.ImportanceEss(theta) < min_ess; ++cut)
      for (int i = 0; i < n; ++i) theta[static_cast<std::size_t>(i)] = 0.5 * (theta[static_cast<std::size_t>(i)] + obj.theta0[static_cast<std::size_t>(i)]);
    double moved = 0.0;
    for (int i = 0; i < n; ++i) moved = std::max(moved, std::fabs(theta[static_cast<std::size_t>(i)] - obj.theta0[static_cast<std::size_t>(i)]));
    r.weights = theta;
    ++r.rounds;
    if (moved < options.outer_tolerance) {
      r.converged = true;
      break;
    }
    state.steps = round + 1;
    state.next_seed = RoundSeed(options.inference.seed, round + 1);
    if (options.checkpoint_every > 0 && state.steps % options.checkpoint_every == 0 &&
        state.steps < options.max_outer_iterations)
      CURIO_RETURN_IF_ERROR(save());
  }
  r.seconds = timer.ElapsedSeconds();
  return r;
}

std::string WriteLearnedMln(const Mln& mln, const LearningResult& result) {
  std::string out = "// weights learned by curio mln learn\n";
  for (const TypeInfo& t : mln.types()) {
    if (!t.declared) continue;
    out += t.name + " = {";
    for (std::size_t i = 0; i < t.constants.size(); ++i)
      out += (i ? ", " : "") + mln.constant_names()[static_cast<std::size_t>(t.constants[i])];
    out += "}\n";
  }
  out += "\n";
  for (const PredicateInfo& p : mln.predicates()) {
    out += (p.closed_world ? "*" : "") + p.name + "(";
    for (std::size_t i = 0; i < p.arg_types.size(); ++i)
      out += (i ? ", " : "") + mln.types()[static_cast<std::size_t>(p.arg_types[i])].name +
             (static_cast<int>(i) == p.block_arg ? "!" : "");
    out += ")\n";
  }
  out += "\n";
  for (std::size_t i = 0; i < result.weights.size(); ++i)
    out += fmt::format("{:.6f}  {}\n", result.weights[i], result.parameter_name[i]);
  for (const Formula& f : mln.formulas())
    if (f.hard) out += f.text + ".\n";
  return out;
}

}  // namespace curio::mln
