// SPDX-License-Identifier: MIT
#include "curio/belief/mln_binder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include <fmt/format.h>

#include "curio/belief/json_util.h"
#include "curio/core/timer.h"
#include "curio/mln/grounding.h"
#include "curio/mln/inference.h"
#include "curio/mln/model.h"

namespace curio::belief {

// ---- weights ------------------------------------------------------------------------------

double BindingWeights::Get(const std::string& feature, const std::string& perceived,
                           const std::string& attributed) const {
  auto it = pairs.find({feature, perceived, attributed});
  if (it != pairs.end()) return it->second;
  return perceived == attributed ? agree : disagree;
}

double BindingWeights::GetNegative(const std::string& feature, const std::string& perceived,
                                   const std::string& attributed) const {
  auto it = negative_pairs.find({feature, perceived, attributed});
  if (it != negative_pairs.end()) return it->second;
  return -Get(feature, perceived, attributed);
}

double BindingWeights::PriorScale(const std::string& feature) const {
  auto it = prior_scale.find(feature);
  return it != prior_scale.end() ? it->second : 1.0;
}

json::OrderedJson ToJson(const BindingWeights& w) {
  json::OrderedJson j;
  j["agree"] = w.agree;
  j["disagree"] = w.disagree;
  auto list = [](const auto& m) {
    json::OrderedJson pairs = json::OrderedJson::array();
    for (const auto& [key, weight] : m)
      pairs.push_back({{"feature", std::get<0>(key)},
                       {"perceived", std::get<1>(key)},
                       {"attributed", std::get<2>(key)},
                       {"weight", weight}});
    return pairs;
  };
  j["pairs"] = list(w.pairs);
  if (!w.negative_pairs.empty()) j["negative_pairs"] = list(w.negative_pairs);
  if (!w.prior_scale.empty()) {
    json::OrderedJson ps = json::OrderedJson::object();
    for (const auto& [f, a] : w.prior_scale) ps[f] = a;
    j["prior_scale"] = ps;
  }
  return j;
}

Result<BindingWeights> BindingWeightsFromJson(const json::Json& j, const Location& where) {
  if (!j.is_object())
    return InvalidData(fmt::format("expected weights object, got {}", json::TypeName(j)), where);
  BindingWeights w;
  if (j.contains("agree")) {
    CURIO_ASSIGN_OR_RETURN(w.agree, json::GetNumber(j, "agree", where));
  }
  if (j.contains("disagree")) {
    CURIO_ASSIGN_OR_RETURN(w.disagree, json::GetNumber(j, "disagree", where));
  }
  for (const char* member : {"pairs", "negative_pairs"}) {
    if (!j.contains(member)) continue;
    auto& out = std::string_view(member) == "pairs" ? w.pairs : w.negative_pairs;
    const json::Json& ps = j[member];
    if (!ps.is_array()) return InvalidData("expected array", At(where, member));
    for (std::size_t i = 0; i < ps.size(); ++i) {
      Location at = At(where, fmt::format("{}[{}]", member, i));
      if (!ps[i].is_object()) return InvalidData("expected object", at);
      CURIO_ASSIGN_OR_RETURN(std::string f, json::GetString(ps[i], "feature", at));
      CURIO_ASSIGN_OR_RETURN(std::string p, json::GetString(ps[i], "perceived", at));
      CURIO_ASSIGN_OR_RETURN(std::string a, json::GetString(ps[i], "attributed", at));
      CURIO_ASSIGN_OR_RETURN(double v, json::GetNumber(ps[i], "weight", at));
      out[{f, p, a}] = v;
    }
  }
  if (j.contains("prior_scale")) {
    const json::Json& ps = j["prior_scale"];
    if (!ps.is_object()) return InvalidData("expected object", At(where, "prior_scale"));
    for (const auto& [f, v] : ps.items()) {
      if (!v.is_number())
        return InvalidData(fmt::format("expected number, got {}", json::TypeName(v)),
                           At(where, "prior_scale." + f));
      w.prior_scale[f] = v.get<double>();
    }
  }
  return w;
}

std::string_view MlnInferenceName(MlnInference m) {
  switch (m) {
    case MlnInference::kAuto: return "auto";
    case MlnInference::kExact: return "exact";
    case MlnInference::kMcSat: return "mc-sat";
  }
  return "?";
}

Status MlnBinderOptions::Validate() const {
  if (exact_max_objects < 1)
    return InvalidArgument(fmt::format(
        "MlnBinderOptions::exact_max_objects = {}; must be >= 1", exact_max_objects));
  if (exact_max_objects > 20)
    return InvalidArgument(fmt::format(
        "MlnBinderOptions::exact_max_objects = {}; must be <= 20 (2^n conditioning)",
        exact_max_objects));
  if (samples < 1)
    return InvalidArgument(fmt::format("MlnBinderOptions::samples = {}; must be >= 1", samples));
  if (burn_in < 0)
    return InvalidArgument(fmt::format("MlnBinderOptions::burn_in = {}; must be >= 0", burn_in));
  if (chains < 1)
    return InvalidArgument(fmt::format("MlnBinderOptions::chains = {}; must be >= 1", chains));
  if (!(prior_floor > 0.0 && prior_floor < 0.5))
    return InvalidArgument(fmt::format(
        "MlnBinderOptions::prior_floor = {}; must be in (0, 0.5)", prior_floor));
  if (!(walk_sweeps >= 0.0) || walk_steps < 0)
    return InvalidArgument(fmt::format(
        "MlnBinderOptions::walk_sweeps = {}, walk_steps = {}; must be >= 0", walk_sweeps,
        walk_steps));
  if (gibbs_sweeps < 0)
    return InvalidArgument(
        fmt::format("MlnBinderOptions::gibbs_sweeps = {}; must be >= 0", gibbs_sweeps));
  if (placeholders < 1)
    return InvalidArgument(
        fmt::format("MlnBinderOptions::placeholders = {}; must be >= 1", placeholders));
  return ambiguity.Validate();
}

// ---- the grounded model -------------------------------------------------------------------

using PairKey = std::tuple<std::string, std::string, std::string>;
using FeatureValue = std::pair<std::string, std::string>;

struct MlnBinder::Model {
  mln::Mln mln;
  mln::GroundNetwork net;
  int capacity = 0;
  std::vector<int> percept_atom;     // per placeholder
  std::vector<int> resolution_atom;  // per placeholder
  std::map<FeatureValue, int> attribute_atom;
  std::vector<std::map<FeatureValue, int>> prior_clause;  // per placeholder
  // Per placeholder and feature: its value atoms (an exactly-one block).
  std::vector<std::map<std::string, std::vector<int>>> value_atoms;
  // Learnable pair weights: index 2k is w of pair k ("=> resolution"), 2k+1 its u.
  std::vector<PairKey> pairs;
  // Per clause: (parameter index, d weight / d parameter).
  std::vector<std::vector<std::pair<int, double>>> clause_pairs;
};

namespace {

std::string Num(double w) { return fmt::format("{:.17g}", w); }

// Constants for values must be MLN identifiers: P<i> / A<i> in vocabulary order.
struct Vocabulary {
  std::vector<FeatureValue> values;  // (feature, value) in scene order
  int Index(const std::string& f, const std::string& v) const {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (values[i].first == f && values[i].second == v) return static_cast<int>(i);
    return -1;
  }
};

Vocabulary VocabularyOf(const Scene& scene) {
  Vocabulary voc;
  for (const auto& [f, values] : scene.features)
    for (const auto& v : values) voc.values.emplace_back(f, v);
  return voc;
}

std::string CacheKey(const Scene& scene, int capacity) {
  std::string key = fmt::format("{}|", capacity);
  for (const auto& [f, values] : scene.features) {
    key += f + "=";
    for (const auto& v : values) key += v + ",";
    key += ";";
  }
  return key;
}

// Exact marginals by conditioning on the cutset (the resolution atoms): for each assignment of
// the cutset, the remaining clauses fall apart into components that are enumerated.
struct ExactOut {
  std::vector<double> cut_probability;
  std::vector<double> clause_satisfied;  // if requested
  double log_z = 0.0;
};

double LogAdd(double a, double b) {
  if (a == -INFINITY) return b;
  if (b == -INFINITY) return a;
  const double m = std::max(a, b);
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

Result<ExactOut> ConditionedExact(const mln::GroundNetwork& net, const std::vector<int>& cutset,
                                  bool want_clauses, const std::vector<int>* clamp = nullptr) {
  const int num_atoms = net.num_atoms();
  const int num_clauses = net.num_clauses();
  std::vector<int> cut_pos(static_cast<std::size_t>(num_atoms), -1);
  std::vector<int> free_cut;  // cutset atoms that are free
  for (int a : cutset) {
    if (net.atom_value[static_cast<std::size_t>(a)] < 0) {
      cut_pos[static_cast<std::size_t>(a)] = static_cast<int>(free_cut.size());
      free_cut.push_back(a);
    }
  }
  if (free_cut.size() > 20)
    return ResourceExhausted(fmt::format("exact binding over {} candidate objects (limit 20)",
                                         free_cut.size()));
  if (!net.blocks.empty())
    return Unsupported("exact binding does not handle exactly-one blocks; use hard clauses");
  // Per clause: satisfied by evidence, cutset literals, other free literals.
  std::vector<char> evid_sat(static_cast<std::size_t>(num_clauses), 0);
  std::vector<std::vector<int>> cut_lits(static_cast<std::size_t>(num_clauses));
  std::vector<std::vector<int>> free_lits(static_cast<std::size_t>(num_clauses));
  for (int c = 0; c < num_clauses; ++c) {
    const auto cs = static_cast<std::size_t>(c);
    for (int k = net.clause_start[cs]; k < net.clause_start[cs + 1]; ++k) {
      const int lit = net.lits[static_cast<std::size_t>(k)];
      const int a = mln::LitAtom(lit);
      const int v = net.atom_value[static_cast<std::size_t>(a)];
      if (v >= 0) {
        if ((v == 1) != mln::LitNegated(lit)) evid_sat[cs] = 1;
      } else if (cut_pos[static_cast<std::size_t>(a)] >= 0) {
        cut_lits[cs].push_back(lit);
      } else {
        free_lits[cs].push_back(lit);
      }
    }
  }
  // Hard clauses over cutset atoms alone (e.g. "at most one referent"): checked first, so the
  // infeasible assignments of the cutset are dropped before the clause loop.
  std::vector<int> cut_only_hard;
  for (int c = 0; c < num_clauses; ++c) {
    const auto cs = static_cast<std::size_t>(c);
    if (net.hard[cs] && !evid_sat[cs] && free_lits[cs].empty()) cut_only_hard.push_back(c);
  }
  std::vector<int> other_free;
  std::vector<int> local(static_cast<std::size_t>(num_atoms), -1);
  for (int a = 0; a < num_atoms; ++a)
    if (net.atom_value[static_cast<std::size_t>(a)] < 0 && cut_pos[static_cast<std::size_t>(a)] < 0) {
      local[static_cast<std::size_t>(a)] = static_cast<int>(other_free.size());
      other_free.push_back(a);
    }
  const std::size_t masks = std::size_t{1} << free_cut.size();
  std::vector<double> log_w(masks, -INFINITY);
  std::vector<std::vector<double>> sat(want_clauses ? masks : 0);
  std::vector<int> parent(other_free.size());
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  std::vector<int> residual;
  std::vector<char> in_comp(other_free.size());
  std::size_t want = 0;
  if (clamp != nullptr)
    for (std::size_t i = 0; i < cutset.size(); ++i) {
      const int cp = cut_pos[static_cast<std::size_t>(cutset[i])];
      if (cp >= 0 && (*clamp)[i] != 0) want |= std::size_t{1} << cp;
    }
  for (std::size_t m = 0; m < masks; ++m) {
    if (clamp != nullptr && m != want) continue;
    auto cut_value = [&](int lit) {
      const bool v = ((m >> cut_pos[static_cast<std::size_t>(mln::LitAtom(lit))]) & 1u) != 0;
      return v != mln::LitNegated(lit);
    };
    bool feasible = true;
    for (std::size_t k = 0; k < cut_only_hard.size() && feasible; ++k) {
      const auto& cl = cut_lits[static_cast<std::size_t>(cut_only_hard[k])];
      feasible = std::any_of(cl.begin(), cl.end(), cut_value);
    }
    if (!feasible) continue;
    double base = 0.0;
    residual.clear();
    std::vector<double> sat_m;
    if (want_clauses) sat_m.assign(static_cast<std::size_t>(num_clauses), 0.0);
    for (int c = 0; c < num_clauses && feasible; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      bool s = evid_sat[cs] != 0;
      for (std::size_t k = 0; !s && k < cut_lits[cs].size(); ++k) s = cut_value(cut_lits[cs][k]);
      if (s) {
        if (!net.hard[cs]) base += net.weight[cs];
        if (want_clauses) sat_m[cs] = 1.0;
      } else if (free_lits[cs].empty()) {
        if (net.hard[cs]) feasible = false;
      } else {
        residual.push_back(c);
      }
    }
    if (!feasible) continue;
    std::iota(parent.begin(), parent.end(), 0);
    std::fill(in_comp.begin(), in_comp.end(), 0);
    for (int c : residual) {
      const auto& fl = free_lits[static_cast<std::size_t>(c)];
      const int r0 = find(local[static_cast<std::size_t>(mln::LitAtom(fl[0]))]);
      in_comp[static_cast<std::size_t>(r0)] = 1;
      for (std::size_t k = 1; k < fl.size(); ++k) {
        const int r = find(local[static_cast<std::size_t>(mln::LitAtom(fl[k]))]);
        parent[static_cast<std::size_t>(r)] = r0;
      }
      for (int lit : fl) in_comp[static_cast<std::size_t>(local[static_cast<std::size_t>(mln::LitAtom(lit))])] = 1;
    }
    std::map<int, std::pair<std::vector<int>, std::vector<int>>> comps;  // root -> atoms, clauses
    int isolated = 0;
    for (std::size_t i = 0; i < other_free.size(); ++i) {
      if (!in_comp[i]) {
        ++isolated;
        continue;
      }
      comps[find(static_cast<int>(i))].first.push_back(static_cast<int>(i));
    }
    for (int c : residual)
      comps[find(local[static_cast<std::size_t>(mln::LitAtom(free_lits[static_cast<std::size_t>(c)][0]))])]
          .second.push_back(c);
    double total = base + isolated * std::log(2.0);
    for (auto& [root, comp] : comps) {
      const auto& atoms = comp.first;
      const auto& clauses = comp.second;
      if (atoms.size() > 20)
        return ResourceExhausted(fmt::format(
            "exact binding: a component of {} atoms after conditioning (limit 20)", atoms.size()));
      std::vector<int> pos(other_free.size(), -1);
      for (std::size_t i = 0; i < atoms.size(); ++i) pos[static_cast<std::size_t>(atoms[i])] = static_cast<int>(i);
      double lz = -INFINITY;
      std::vector<double> lsat(want_clauses ? clauses.size() : 0, -INFINITY);
      const std::size_t states = std::size_t{1} << atoms.size();
      std::vector<char> csat(clauses.size());
      for (std::size_t s = 0; s < states; ++s) {
        double score = 0.0;
        bool ok = true;
        for (std::size_t k = 0; k < clauses.size() && ok; ++k) {
          const auto cs = static_cast<std::size_t>(clauses[k]);
          bool cl = false;
          for (int lit : free_lits[cs]) {
            const int p = pos[static_cast<std::size_t>(local[static_cast<std::size_t>(mln::LitAtom(lit))])];
            const bool v = ((s >> p) & 1u) != 0;
            if (v != mln::LitNegated(lit)) {
              cl = true;
              break;
            }
          }
          csat[k] = cl;
          if (cl && !net.hard[cs]) score += net.weight[cs];
          if (!cl && net.hard[cs]) ok = false;
        }
        if (!ok) continue;
        lz = LogAdd(lz, score);
        if (want_clauses)
          for (std::size_t k = 0; k < clauses.size(); ++k)
            if (csat[k]) lsat[k] = LogAdd(lsat[k], score);
      }
      if (lz == -INFINITY) {
        feasible = false;
        break;
      }
      total += lz;
      if (want_clauses)
        for (std::size_t k = 0; k < clauses.size(); ++k)
          sat_m[static_cast<std::size_t>(clauses[k])] = std::exp(lsat[k] - lz);
    }
    if (!feasible) continue;
    log_w[m] = total;
    if (want_clauses) sat[m] = std::move(sat_m);
  }
  ExactOut out;
  out.log_z = -INFINITY;
  for (double lw : log_w) out.log_z = LogAdd(out.log_z, lw);
  if (out.log_z == -INFINITY)
    return FailedPrecondition("the binding model's hard constraints cannot be satisfied");
  out.cut_probability.assign(cutset.size(), 0.0);
  if (want_clauses) out.clause_satisfied.assign(static_cast<std::size_t>(num_clauses), 0.0);
  for (std::size_t m = 0; m < masks; ++m) {
    if (log_w[m] == -INFINITY) continue;
    const double p = std::exp(log_w[m] - out.log_z);
    for (std::size_t i = 0; i < cutset.size(); ++i) {
      const int a = cutset[i];
      const int v = net.atom_value[static_cast<std::size_t>(a)];
      const bool on = v >= 0 ? v == 1 : ((m >> cut_pos[static_cast<std::size_t>(a)]) & 1u) != 0;
      if (on) out.cut_probability[i] += p;
    }
    if (want_clauses)
      for (int c = 0; c < num_clauses; ++c)
        out.clause_satisfied[static_cast<std::size_t>(c)] += p * sat[m][static_cast<std::size_t>(c)];
  }
  return out;
}

}  // namespace

MlnBinder::MlnBinder(MlnBinderOptions options, BindingWeights weights)
    : options_(std::move(options)),
      weights_(std::move(weights)),
      mutex_(std::make_unique<std::mutex>()) {}
MlnBinder::~MlnBinder() = default;
MlnBinder::MlnBinder(MlnBinder&&) noexcept = default;
MlnBinder& MlnBinder::operator=(MlnBinder&&) noexcept = default;

std::string MlnBinder::ModelText(const Scene& scene, int objects) const {
  const Vocabulary voc = VocabularyOf(scene);
  std::string t = "// George's reference-resolution model (george-code.md §2.3), generated by curio.\n";
  t += "// Values: ";
  for (std::size_t i = 0; i < voc.values.size(); ++i)
    t += fmt::format("{}P{}/A{} = {}:{}", i ? ", " : "", i, i, voc.values[i].first,
                     voc.values[i].second);
  t += "\nobj = {";
  for (int i = 1; i <= objects; ++i) t += fmt::format("{}O{}", i > 1 ? ", " : "", i);
  t += "}\npval = {";
  for (std::size_t i = 0; i < voc.values.size(); ++i) t += fmt::format("{}P{}", i ? ", " : "", i);
  t += "}\naval = {";
  for (std::size_t i = 0; i < voc.values.size(); ++i) t += fmt::format("{}A{}", i ? ", " : "", i);
  t += "}\npercept(obj)\nfeature(obj, pval)\nattribute(aval)\nresolution(obj)\n\n";
  for (std::size_t j = 0; j < voc.values.size(); ++j)
    for (std::size_t i = 0; i < voc.values.size(); ++i) {
      const auto& [feature, attributed] = voc.values[j];
      if (voc.values[i].first != feature) continue;
      const std::string& perceived = voc.values[i].second;
      t += fmt::format("{} percept(p) ^ feature(p, P{}) ^ attribute(A{}) => resolution(p)\n",
                       Num(weights_.Get(feature, perceived, attributed)), i, j);
      t += fmt::format("{} percept(p) ^ feature(p, P{}) ^ attribute(A{}) => !resolution(p)\n",
                       Num(weights_.GetNegative(feature, perceived, attributed)), i, j);
    }
  t += "\n// Exactly one perceived value per object and feature.\n";
  for (const auto& [f, values] : scene.features) {
    std::string alo;
    for (const auto& v : values) {
      const int i = voc.Index(f, v);
      alo += fmt::format("{}feature(p, P{})", alo.empty() ? "" : " v ", i);
      for (const auto& v2 : values) {
        const int k = voc.Index(f, v2);
        if (k > i) t += fmt::format("!feature(p, P{}) v !feature(p, P{}).\n", i, k);
      }
    }
    t += alo + ".\n";
  }
  t += "\nresolution(p1) ^ resolution(p2) => p1 = p2.\n";
  t += "resolution(p) => percept(p).\n";
  t += "resolution(p) => EXIST a attribute(a).\n";
  if (!options_.allow_no_referent) t += "EXIST p resolution(p).\n";
  return t;
}

Result<MlnBinder::Model*> MlnBinder::ModelFor(const Scene& scene) const {
  const int n = static_cast<int>(scene.objects.size());
  const int capacity = std::max(options_.placeholders, n);
  const std::string key = CacheKey(scene, capacity);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second.get();
  auto model = std::make_unique<Model>();
  model->capacity = capacity;
  const std::string text = ModelText(scene, capacity);
  CURIO_RETURN_IF_ERROR(model->mln.Parse(text, "<binding model>"));
  mln::GroundingOptions g;
  const int percept = model->mln.FindPredicate("percept");
  const int feature = model->mln.FindPredicate("feature");
  const int attribute = model->mln.FindPredicate("attribute");
  const int resolution = model->mln.FindPredicate("resolution");
  CURIO_CHECK(percept >= 0 && feature >= 0 && attribute >= 0 && resolution >= 0);
  g.query_predicates = {resolution};
  g.keep_zero_weight_formulas = true;  // a shifted weight of 0 must stay learnable.
  g.dynamic_predicates = {percept, attribute};
  mln::Database db;
  CURIO_ASSIGN_OR_RETURN(model->net, mln::Ground(model->mln, db, g));
  const Vocabulary voc = VocabularyOf(scene);
  auto constant = [&](const std::string& name) {
    const int c = model->mln.FindConstant(name);
    CURIO_CHECK(c >= 0) << name;
    return c;
  };
  auto atom = [&](int pred, std::vector<int> args) {
    int a = model->net.FindAtom(pred, args);
    if (a < 0) a = model->net.AddAtom(pred, args, -1);
    return a;
  };
  model->prior_clause.resize(static_cast<std::size_t>(capacity));
  model->value_atoms.resize(static_cast<std::size_t>(capacity));
  for (int i = 0; i < capacity; ++i) {
    const int o = constant(fmt::format("O{}", i + 1));
    model->percept_atom.push_back(atom(percept, {o}));
    model->resolution_atom.push_back(atom(resolution, {o}));
    for (std::size_t v = 0; v < voc.values.size(); ++v) {
      const int fa = atom(feature, {o, constant(fmt::format("P{}", v))});
      model->prior_clause[static_cast<std::size_t>(i)][voc.values[v]] =
          model->net.AddUnitClause(fa, false, 0.0);
      model->value_atoms[static_cast<std::size_t>(i)][voc.values[v].first].push_back(fa);
    }
  }
  for (std::size_t v = 0; v < voc.values.size(); ++v)
    model->attribute_atom[voc.values[v]] = atom(attribute, {constant(fmt::format("A{}", v))});
  // Which learnable pair each weighted formula stands for (formulas are generated in pairs,
  // "=> resolution" with +w then "=> !resolution" with -w).
  std::vector<std::pair<int, double>> formula_pair(model->mln.formulas().size(), {-1, 0.0});
  int f = 0;
  for (std::size_t j = 0; j < voc.values.size(); ++j)
    for (std::size_t i = 0; i < voc.values.size(); ++i) {
      if (voc.values[i].first != voc.values[j].first) continue;
      const int pair = static_cast<int>(model->pairs.size());
      model->pairs.emplace_back(voc.values[i].first, voc.values[i].second, voc.values[j].second);
      formula_pair[static_cast<std::size_t>(f++)] = {2 * pair, 1.0};
      formula_pair[static_cast<std::size_t>(f++)] = {2 * pair + 1, 1.0};
    }
  const mln::GroundNetwork& net = model->net;
  model->clause_pairs.resize(static_cast<std::size_t>(net.num_clauses()));
  for (int c = 0; c + 1 < static_cast<int>(net.term_start.size()) && c < net.num_clauses(); ++c) {
    const auto cs = static_cast<std::size_t>(c);
    for (int k = net.term_start[cs]; k < net.term_start[cs + 1]; ++k) {
      const int param = net.term_param[static_cast<std::size_t>(k)];
      const int formula = net.parameter_formula[static_cast<std::size_t>(param)];
      if (formula < 0 || static_cast<std::size_t>(formula) >= formula_pair.size()) continue;
      const auto [pair, sign] = formula_pair[static_cast<std::size_t>(formula)];
      if (pair >= 0)
        model->clause_pairs[cs].emplace_back(pair, sign * net.term_coef[static_cast<std::size_t>(k)]);
    }
  }
  Model* raw = model.get();
  cache_[key] = std::move(model);
  return raw;
}

namespace {

// Writes the scene and expression into the model's evidence and priors.
void SetEvidence(MlnBinder::Model& m, const Scene& scene, const ReferringExpression& e,
                 const BindingWeights& w, double floor);
// ln p(v) of the prior clause of (object, feature value), clamped to the floor.
double LogPrior(const SceneObject& o, const FeatureValue& fv, double floor);

}  // namespace

Result<BindingResult> MlnBinder::Bind(const Scene& scene, const ReferringExpression& e) const {
  return Bind(scene, e, options_.inference);
}

Result<BindingResult> MlnBinder::Bind(const Scene& scene, const ReferringExpression& e,
                                      MlnInference method) const {
  Timer timer;
  CURIO_RETURN_IF_ERROR(options_.Validate());
  CURIO_RETURN_IF_ERROR(ValidateScene(scene));
  CURIO_RETURN_IF_ERROR(ValidateExpression(scene, e));
  BindingResult result;
  if (scene.objects.empty()) {
    result = Decide(options_.ambiguity, {});
    result.summary = {"mln", "none", 0, timer.ElapsedSeconds()};
    return result;
  }
  std::lock_guard<std::mutex> lock(*mutex_);
  CURIO_ASSIGN_OR_RETURN(Model * m, ModelFor(scene));
  SetEvidence(*m, scene, e, weights_, options_.prior_floor);
  const int n = static_cast<int>(scene.objects.size());
  if (method == MlnInference::kAuto)
    method = n <= options_.exact_max_objects ? MlnInference::kExact : MlnInference::kMcSat;
  std::vector<double> p(static_cast<std::size_t>(n), 0.0);
  int samples = 0;
  if (method == MlnInference::kExact) {
    CURIO_ASSIGN_OR_RETURN(ExactOut out, ConditionedExact(m->net, m->resolution_atom, false));
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = out.cut_probability[static_cast<std::size_t>(i)];
  } else {
    mln::InferenceOptions io;
    io.method = mln::Method::kMcSat;
    io.samples = options_.samples;
    io.burn_in = options_.burn_in;
    io.chains = options_.chains;
    io.seed = options_.seed;
    io.walk_sweeps = options_.walk_sweeps;
    io.walk_steps = options_.walk_steps;
    io.gibbs_sweeps = options_.gibbs_sweeps;
    io.rao_blackwell = options_.rao_blackwell;
    // The exactly-one constraints as blocks: the referent among the present objects, and each
    // placeholder's value per feature.
    mln::GroundNetwork net = m->net;
    for (const auto& per_feature : m->value_atoms)
      for (const auto& [f, atoms] : per_feature) net.blocks.push_back(atoms);
    if (!options_.allow_no_referent)
      net.blocks.emplace_back(m->resolution_atom.begin(), m->resolution_atom.begin() + n);
    CURIO_ASSIGN_OR_RETURN(mln::Marginals marg, mln::Infer(net, io));
    for (int i = 0; i < n; ++i)
      p[static_cast<std::size_t>(i)] =
          marg.probability[static_cast<std::size_t>(m->resolution_atom[static_cast<std::size_t>(i)])];
    samples = options_.samples * options_.chains;
  }
  std::vector<Candidate> cands;
  for (int i = 0; i < n; ++i)
    cands.push_back({scene.objects[static_cast<std::size_t>(i)].id, p[static_cast<std::size_t>(i)],
                     p[static_cast<std::size_t>(i)]});
  result = Decide(options_.ambiguity, std::move(cands));
  result.summary = {"mln", std::string(MlnInferenceName(method)), samples, timer.ElapsedSeconds()};
  return result;
}

namespace {

double LogPrior(const SceneObject& o, const FeatureValue& fv, double floor) {
  double p = 0.0;
  auto f = o.posteriors.find(fv.first);
  if (f != o.posteriors.end()) {
    auto v = f->second.find(fv.second);
    if (v != f->second.end()) p = v->second;
  }
  return std::log(std::clamp(p, floor, 1.0));
}

void SetEvidence(MlnBinder::Model& m, const Scene& scene, const ReferringExpression& e,
                 const BindingWeights& weights, double floor) {
  mln::GroundNetwork& net = m.net;
  const int n = static_cast<int>(scene.objects.size());
  for (int i = 0; i < m.capacity; ++i) {
    const auto is = static_cast<std::size_t>(i);
    net.atom_value[static_cast<std::size_t>(m.percept_atom[is])] = i < n ? 1 : 0;
    for (const auto& [fv, clause] : m.prior_clause[is]) {
      double w = 0.0;  // absent placeholders: no prior (they cannot be the referent anyway).
      if (i < n) w = weights.PriorScale(fv.first) * LogPrior(scene.objects[is], fv, floor);
      net.weight[static_cast<std::size_t>(clause)] = w;
    }
  }
  for (const auto& [fv, a] : m.attribute_atom) net.atom_value[static_cast<std::size_t>(a)] = 0;
  for (const Constraint& c : e.constraints)
    net.atom_value[static_cast<std::size_t>(m.attribute_atom.at({c.feature, c.value}))] = 1;
}

}  // namespace

// ---- learning -----------------------------------------------------------------------------

Status WeightLearningOptions::Validate() const {
  if (iterations < 1)
    return InvalidArgument(
        fmt::format("WeightLearningOptions::iterations = {}; must be >= 1", iterations));
  if (!(learning_rate > 0.0))
    return InvalidArgument(
        fmt::format("WeightLearningOptions::learning_rate = {}; must be > 0", learning_rate));
  if (!(l2 >= 0.0))
    return InvalidArgument(fmt::format("WeightLearningOptions::l2 = {}; must be >= 0", l2));
  return Status::Ok();
}

Result<BindingWeights> LearnBindingWeights(const MlnBinderOptions& binder_options,
                                           const WeightLearningOptions& options,
                                           const std::vector<ConfirmedReference>& examples,
                                           const BindingWeights& initial,
                                           WeightLearningSummary* summary) {
  CURIO_RETURN_IF_ERROR(binder_options.Validate());
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (examples.empty()) return InvalidArgument("weight learning needs at least one example");
  for (std::size_t k = 0; k < examples.size(); ++k) {
    const ConfirmedReference& ex = examples[k];
    Location where{"", 0, 0, fmt::format("examples[{}]", k)};
    CURIO_RETURN_IF_ERROR(ValidateScene(ex.scene, where));
    CURIO_RETURN_IF_ERROR(ValidateExpression(ex.scene, ex.expression, where));
    bool found = false;
    for (const SceneObject& o : ex.scene.objects) found = found || o.id == ex.referent;
    if (!found)
      return InvalidArgument(fmt::format("examples[{}]: referent \"{}\" is not in the scene", k,
                                         ex.referent));
    if (static_cast<int>(ex.scene.objects.size()) > binder_options.exact_max_objects)
      return InvalidArgument(fmt::format(
          "examples[{}]: {} objects; exact learning handles at most exact_max_objects = {}", k,
          ex.scene.objects.size(), binder_options.exact_max_objects));
  }
  BindingWeights w = initial;
  // Every pair of every vocabulary becomes explicit (w and u) so it can move; so does every
  // feature's prior scale. The Gaussian prior pulls towards the initial values.
  std::map<PairKey, double> prior_w, prior_u;
  std::map<std::string, double> prior_alpha;
  for (const ConfirmedReference& ex : examples)
    for (const auto& [f, values] : ex.scene.features) {
      prior_alpha[f] = w.prior_scale[f] = initial.PriorScale(f);
      for (const auto& pv : values)
        for (const auto& av : values) {
          prior_w[{f, pv, av}] = w.pairs[{f, pv, av}] = initial.Get(f, pv, av);
          prior_u[{f, pv, av}] = w.negative_pairs[{f, pv, av}] = initial.GetNegative(f, pv, av);
        }
    }
  WeightLearningSummary s;
  s.examples = static_cast<int>(examples.size());
  const double scale = 1.0 / static_cast<double>(examples.size());
  for (int it = 0; it <= options.iterations; ++it) {
    MlnBinder binder(binder_options, w);
    std::map<PairKey, double> grad_w, grad_u;
    std::map<std::string, double> grad_alpha;
    double ll = 0.0;
    for (const ConfirmedReference& ex : examples) {
      CURIO_ASSIGN_OR_RETURN(MlnBinder::Model * m, binder.ModelFor(ex.scene));
      SetEvidence(*m, ex.scene, ex.expression, w, binder_options.prior_floor);
      CURIO_ASSIGN_OR_RETURN(ExactOut free, ConditionedExact(m->net, m->resolution_atom, true));
      std::vector<int> clamp(m->resolution_atom.size(), 0);
      for (std::size_t i = 0; i < ex.scene.objects.size(); ++i)
        if (ex.scene.objects[i].id == ex.referent) clamp[i] = 1;
      CURIO_ASSIGN_OR_RETURN(ExactOut clamped,
                             ConditionedExact(m->net, m->resolution_atom, true, &clamp));
      ll += clamped.log_z - free.log_z;
      for (int c = 0; c < m->net.num_clauses(); ++c) {
        const auto cs = static_cast<std::size_t>(c);
        const double d = clamped.clause_satisfied[cs] - free.clause_satisfied[cs];
        if (d == 0.0) continue;
        for (const auto& [param, coef] : m->clause_pairs[cs]) {
          const PairKey& key = m->pairs[static_cast<std::size_t>(param / 2)];
          (param % 2 == 0 ? grad_w : grad_u)[key] += coef * d;
        }
      }
      // d(prior clause weight)/d alpha = ln p(v).
      for (std::size_t i = 0; i < ex.scene.objects.size(); ++i)
        for (const auto& [fv, clause] : m->prior_clause[i]) {
          const auto cs = static_cast<std::size_t>(clause);
          const double d = clamped.clause_satisfied[cs] - free.clause_satisfied[cs];
          if (d != 0.0)
            grad_alpha[fv.first] +=
                d * LogPrior(ex.scene.objects[i], fv, binder_options.prior_floor);
        }
    }
    ll *= scale;
    if (it == 0) s.initial_log_likelihood = ll;
    s.final_log_likelihood = ll;
    if (it == options.iterations) break;
    auto step = [&](auto& values, auto& grads, const auto& priors) {
      for (auto& [key, value] : values) {
        auto p = priors.find(key);
        if (p == priors.end()) continue;
        value += options.learning_rate *
                 (grads[key] * scale - options.l2 * (value - p->second));
      }
    };
    step(w.pairs, grad_w, prior_w);
    step(w.negative_pairs, grad_u, prior_u);
    step(w.prior_scale, grad_alpha, prior_alpha);
    s.iterations = it + 1;
  }
  if (summary != nullptr) *summary = s;
  return w;
}

}  // namespace curio::belief
