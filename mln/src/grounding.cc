// SPDX-License-Identifier: MIT
// Grounding (docs/mln.md §Grounding). Each formula is converted to first-order CNF (quantifiers
// expanded over their domains, weight split equally over the clauses as in Alchemy), then every
// clause is grounded by a static plan that first joins the negative literals of closed-world
// predicates with the true evidence tuples (only those groundings can be unsatisfied) and only
// then enumerates the remaining variables; literals are evaluated against the evidence as soon as
// their variables are bound, so satisfied groundings are cut early.
#include "curio/mln/grounding.h"

#include <algorithm>
#include <fmt/format.h>
#include <limits>
#include <unordered_map>

#include "curio/core/text.h"

using namespace curio::text;  // NOLINT
#include "curio/core/timer.h"

namespace curio::mln {

using Kind = FormulaNode::Kind;

Status GroundingOptions::Validate() const {
  if (max_ground_clauses == 0)
    return InvalidArgument("GroundingOptions::max_ground_clauses = 0; must be >= 1");
  if (max_ground_atoms == 0)
    return InvalidArgument("GroundingOptions::max_ground_atoms = 0; must be >= 1");
  if (max_cnf_clauses_per_formula == 0)
    return InvalidArgument("GroundingOptions::max_cnf_clauses_per_formula = 0; must be >= 1");
  return Status::Ok();
}

std::uint64_t GroundNetwork::Key(const std::vector<int>& args) const {
  std::uint64_t k = 0;
  for (int a : args) k = k * radix + static_cast<std::uint64_t>(a);
  return k;
}

int GroundNetwork::FindAtom(int predicate, const std::vector<int>& args) const {
  if (predicate < 0 || static_cast<std::size_t>(predicate) >= atom_index.size()) return -1;
  for (int a : args)
    if (a < 0 || static_cast<std::uint64_t>(a) >= radix) return -1;
  const auto& m = atom_index[static_cast<std::size_t>(predicate)];
  auto it = m.find(Key(args));
  return it == m.end() ? -1 : it->second;
}

int GroundNetwork::AddUnitClause(int atom, bool negated, double w) {
  lits.push_back(MakeLit(atom, negated));
  clause_start.push_back(static_cast<int>(lits.size()));
  weight.push_back(w);
  hard.push_back(0);
  term_start.push_back(static_cast<int>(term_param.size()));
  return num_clauses() - 1;
}

int GroundNetwork::AddAtom(int predicate, const std::vector<int>& args, int value) {
  const int existing = FindAtom(predicate, args);
  if (existing >= 0) return existing;
  const int id = num_atoms();
  atom_index[static_cast<std::size_t>(predicate)].emplace(Key(args), id);
  atom_predicate.push_back(predicate);
  atom_args.push_back(args);
  atom_value.push_back(static_cast<std::int8_t>(value));
  atom_is_query.push_back(0);
  return id;
}

void GroundNetwork::ApplyParameters() {
  for (int c = 0; c < num_clauses(); ++c) {
    const int b = term_start[static_cast<std::size_t>(c)];
    const int e = term_start[static_cast<std::size_t>(c) + 1];
    if (b == e) continue;  // fixed weight (prior / RockIt conf)
    double w = 0.0;
    for (int k = b; k < e; ++k)
      w += term_coef[static_cast<std::size_t>(k)] *
           parameters[static_cast<std::size_t>(term_param[static_cast<std::size_t>(k)])];
    weight[static_cast<std::size_t>(c)] = w;
  }
}

std::vector<double> EstimateGroundings(const Mln& mln) {
  std::vector<double> out;
  for (const Formula& f : mln.formulas()) {
    double n = 1.0;
    for (int t : f.var_types) n *= static_cast<double>(mln.types()[static_cast<std::size_t>(t)].constants.size());
    out.push_back(n);
  }
  return out;
}

namespace {

struct FoTerm {
  bool var = false;
  int id = -1;
};
struct FoLit {
  bool equality = false;
  bool negated = false;
  int predicate = -1;
  std::vector<FoTerm> terms;
};
using FoClause = std::vector<FoLit>;

struct VecHash {
  std::size_t operator()(const std::vector<int>& v) const {
    std::uint64_t h = 1469598103934665603ULL;
    for (int x : v) {
      h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(x));
      h *= 1099511628211ULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

class Grounder {
 public:
  Grounder(const Mln& mln, const Database& db, const GroundingOptions& opt)
      : mln_(mln), db_(db), opt_(opt) {}

  Result<GroundNetwork> Run() {
    Timer timer;
    CURIO_RETURN_IF_ERROR(opt_.Validate());
    const std::size_t np = mln_.predicates().size();
    net_.radix = std::max<std::uint64_t>(1, mln_.constant_names().size());
    net_.atom_index.resize(np);
    // Key overflow guard.
    for (const PredicateInfo& p : mln_.predicates()) {
      double span = 1.0;
      for (std::size_t k = 0; k < p.arg_types.size(); ++k) span *= static_cast<double>(net_.radix);
      if (span > 9.0e18)
        return ResourceExhausted(fmt::format("predicate '{}' has too many possible groundings ({} "
                                             "constants, arity {})", p.name, net_.radix,
                                             p.arg_types.size()), p.where);
    }
    // Predicate modes.
    query_.assign(np, 0);
    dynamic_.assign(np, 0);
    open_.assign(np, 0);
    closed_default_.assign(np, 0);
    std::vector<char> has_evidence(np, 0), forced_closed(np, 0), forced_open(np, 0);
    for (const GroundLiteral& g : db_.atoms) has_evidence[static_cast<std::size_t>(g.predicate)] = 1;
    auto mark = [&](const std::vector<int>& ids, std::vector<char>& v, const char* what) -> Status {
      for (int p : ids) {
        if (p < 0 || static_cast<std::size_t>(p) >= np)
          return InvalidArgument(fmt::format("GroundingOptions::{} contains predicate id {}", what, p));
        v[static_cast<std::size_t>(p)] = 1;
      }
      return Status::Ok();
    };
    CURIO_RETURN_IF_ERROR(mark(opt_.query_predicates, query_, "query_predicates"));
    CURIO_RETURN_IF_ERROR(mark(opt_.dynamic_predicates, dynamic_, "dynamic_predicates"));
    CURIO_RETURN_IF_ERROR(mark(opt_.closed_world, forced_closed, "closed_world"));
    CURIO_RETURN_IF_ERROR(mark(opt_.open_world, forced_open, "open_world"));
    for (std::size_t p = 0; p < np; ++p) {
      const PredicateInfo& pi = mln_.predicates()[p];
      const bool closed_mark = pi.closed_world || forced_closed[p];
      if (query_[p] && closed_mark && !forced_open[p])
        return InvalidArgument(fmt::format("query predicate '{}' is marked closed-world", pi.name));
      open_[p] = query_[p] || forced_open[p] || (!has_evidence[p] && !closed_mark);
      // A dynamic closed-world predicate: open in the network, unlisted atoms default to false.
      if (dynamic_[p] && !open_[p]) closed_default_[p] = 1;
      if (dynamic_[p]) open_[p] = 1;
    }
    net_.predicate_closed_default = closed_default_;
    // Evidence tables.
    evidence_.resize(np);
    true_tuples_.resize(np);
    for (const GroundLiteral& g : db_.atoms) {
      auto& m = evidence_[static_cast<std::size_t>(g.predicate)];
      const std::uint64_t k = net_.Key(g.args);
      auto [it, inserted] = m.emplace(k, g.value);
      if (!inserted && it->second != g.value)
        return InvalidData(fmt::format("contradictory evidence for {}",
                                       mln_.AtomString(g.predicate, g.args)), g.where);
      if (inserted && g.value) true_tuples_[static_cast<std::size_t>(g.predicate)].push_back(g.args);
    }
    CURIO_RETURN_IF_ERROR(AddBlocks());
    CURIO_RETURN_IF_ERROR(AddQueryAtoms());
    for (std::size_t f = 0; f < mln_.formulas().size(); ++f) CURIO_RETURN_IF_ERROR(GroundFormula(f));
    net_.term_start.push_back(static_cast<int>(net_.term_param.size()));
    net_.clause_start.insert(net_.clause_start.begin(), 0);
    net_.stats.seconds = timer.ElapsedSeconds();
    return std::move(net_);
  }

 private:
  // Truth of a ground atom during grounding: 1 true, 0 false, -1 unknown (kept as a literal).
  int Truth(int p, const std::vector<int>& args) const {
    const std::size_t pu = static_cast<std::size_t>(p);
    if (dynamic_[pu]) return -1;
    const auto& m = evidence_[pu];
    auto it = m.find(net_.Key(args));
    if (it != m.end()) return it->second ? 1 : 0;
    return open_[pu] ? -1 : 0;
  }

  Result<int> GetAtom(int p, const std::vector<int>& args) {
    auto& m = net_.atom_index[static_cast<std::size_t>(p)];
    const std::uint64_t k = net_.Key(args);
    auto it = m.find(k);
    if (it != m.end()) return it->second;
    if (net_.atom_predicate.size() >= opt_.max_ground_atoms)
      return ResourceExhausted(fmt::format("grounding would exceed {} atoms (GroundingOptions::"
                                           "max_ground_atoms, --max-ground-atoms) at predicate '{}'",
                                           opt_.max_ground_atoms, mln_.predicates()[static_cast<std::size_t>(p)].name),
                               mln_.predicates()[static_cast<std::size_t>(p)].where);
    const int id = net_.num_atoms();
    m.emplace(k, id);
    net_.atom_predicate.push_back(p);
    net_.atom_args.push_back(args);
    int v = -1;
    const auto& ev = evidence_[static_cast<std::size_t>(p)];
    auto e = ev.find(k);
    if (e != ev.end()) v = e->second ? 1 : 0;
    else if (closed_default_[static_cast<std::size_t>(p)]) v = 0;
    net_.atom_value.push_back(static_cast<std::int8_t>(v));
    net_.atom_is_query.push_back(query_[static_cast<std::size_t>(p)]);
    return id;
  }

  // Calls fn(args) for every tuple of the cartesian product of the argument domains of p,
  // skipping position `skip` (set to -1 in args).
  template <typename Fn>
  Status ForEachTuple(int p, int skip, Fn&& fn) {
    const PredicateInfo& pi = mln_.predicates()[static_cast<std::size_t>(p)];
    const std::size_t n = pi.arg_types.size();
    std::vector<int> args(n, -1);
    std::vector<std::size_t> idx(n, 0);
    for (std::size_t k = 0; k < n; ++k)
      if (static_cast<int>(k) != skip && mln_.types()[static_cast<std::size_t>(pi.arg_types[k])].constants.empty())
        return Status::Ok();
    while (true) {
      for (std::size_t k = 0; k < n; ++k)
        if (static_cast<int>(k) != skip)
          args[k] = mln_.types()[static_cast<std::size_t>(pi.arg_types[k])].constants[idx[k]];
      CURIO_RETURN_IF_ERROR(fn(args));
      std::size_t k = 0;
      for (; k < n; ++k) {
        if (static_cast<int>(k) == skip) continue;
        if (++idx[k] < mln_.types()[static_cast<std::size_t>(pi.arg_types[k])].constants.size()) break;
        idx[k] = 0;
      }
      if (k == n) return Status::Ok();
    }
  }

  Status AddBlocks() {
    for (std::size_t p = 0; p < mln_.predicates().size(); ++p) {
      const PredicateInfo& pi = mln_.predicates()[p];
      if (pi.block_arg < 0 || !open_[p]) continue;
      const auto& values = mln_.types()[static_cast<std::size_t>(pi.arg_types[static_cast<std::size_t>(pi.block_arg)])].constants;
      CURIO_RETURN_IF_ERROR(ForEachTuple(static_cast<int>(p), pi.block_arg, [&](std::vector<int>& args) -> Status {
        std::vector<int> block;
        int n_true = 0;
        for (int c : values) {
          args[static_cast<std::size_t>(pi.block_arg)] = c;
          const int t = Truth(static_cast<int>(p), args);
          if (t == 1) ++n_true;
          CURIO_ASSIGN_OR_RETURN(int a, GetAtom(static_cast<int>(p), args));
          block.push_back(a);
        }
        args[static_cast<std::size_t>(pi.block_arg)] = -1;
        if (n_true > 1 && !dynamic_[p])
          return InvalidData(fmt::format("evidence makes more than one atom of the block {} true",
                                         BlockName(static_cast<int>(p), args)));
        if (n_true == 1 && !dynamic_[p]) {
          // Block decided by evidence: the other members are false (added as evidence).
          for (int a : block) {
            if (net_.atom_value[static_cast<std::size_t>(a)] != 1) {
              net_.atom_value[static_cast<std::size_t>(a)] = 0;
              evidence_[p].emplace(net_.Key(net_.atom_args[static_cast<std::size_t>(a)]), false);
            }
          }
        }
        if (!block.empty()) net_.blocks.push_back(std::move(block));
        return Status::Ok();
      }));
    }
    return Status::Ok();
  }

  std::string BlockName(int p, const std::vector<int>& args) const {
    const PredicateInfo& pi = mln_.predicates()[static_cast<std::size_t>(p)];
    std::string s = pi.name + "(";
    for (std::size_t k = 0; k < args.size(); ++k) {
      if (k) s += ',';
      s += args[k] < 0 ? "*" : mln_.constant_names()[static_cast<std::size_t>(args[k])];
    }
    return s + ")";
  }

  Status AddQueryAtoms() {
    // Every ground atom of a query predicate is created: count them first, so that a huge domain
    // fails here rather than after max_ground_atoms atoms' worth of memory.
    double query_atoms = 0.0;
    for (std::size_t p = 0; p < mln_.predicates().size(); ++p) {
      if (!query_[p]) continue;
      const PredicateInfo& pi = mln_.predicates()[p];
      double n = 1.0;
      for (int t : pi.arg_types) n *= static_cast<double>(mln_.types()[static_cast<std::size_t>(t)].constants.size());
      query_atoms += n;
      if (query_atoms > static_cast<double>(opt_.max_ground_atoms))
        return ResourceExhausted(fmt::format("grounding would exceed {} atoms (GroundingOptions::max_ground_atoms, "
                                             "--max-ground-atoms): query predicate '{}' alone has {:.4g} ground atoms",
                                             opt_.max_ground_atoms, pi.name, n),
                                 pi.where);
    }
    for (std::size_t p = 0; p < mln_.predicates().size(); ++p) {
      if (!query_[p]) continue;
      CURIO_RETURN_IF_ERROR(ForEachTuple(static_cast<int>(p), -1, [&](std::vector<int>& args) -> Status {
        CURIO_ASSIGN_OR_RETURN(int a, GetAtom(static_cast<int>(p), args));
        (void)a;
        return Status::Ok();
      }));
    }
    return Status::Ok();
  }

  // ---- CNF --------------------------------------------------------------------------------
  // env: variable -> constant (or -1 when free).
  Result<std::vector<FoClause>> Cnf(const Formula& f, int n, bool neg, std::vector<int>& env) {
    const FormulaNode& node = f.nodes[static_cast<std::size_t>(n)];
    auto term = [&](const Term& t) {
      FoTerm ft;
      if (t.is_variable && env[static_cast<std::size_t>(t.id)] < 0) {
        ft.var = true;
        ft.id = t.id;
      } else {
        ft.id = t.is_variable ? env[static_cast<std::size_t>(t.id)] : t.id;
      }
      return ft;
    };
    auto child = [&](std::size_t i, bool ng) { return Cnf(f, node.children[i], ng, env); };
    switch (node.kind) {
      case Kind::kAtom:
      case Kind::kEquals: {
        FoLit l;
        l.equality = node.kind == Kind::kEquals;
        l.negated = neg;
        l.predicate = node.predicate;
        for (const Term& t : node.terms) l.terms.push_back(term(t));
        return std::vector<FoClause>{FoClause{l}};
      }
      case Kind::kNot: return child(0, !neg);
      case Kind::kAnd:
      case Kind::kOr: {
        std::vector<std::vector<FoClause>> parts;
        for (std::size_t i = 0; i < node.children.size(); ++i) {
          CURIO_ASSIGN_OR_RETURN(auto c, child(i, neg));
          parts.push_back(std::move(c));
        }
        const bool conj = (node.kind == Kind::kAnd) != neg;
        return conj ? Concat(parts) : Product(parts, f);
      }
      case Kind::kImplies: {  // a => b  ==  !a v b
        CURIO_ASSIGN_OR_RETURN(auto na, child(0, !neg ? true : false));
        CURIO_ASSIGN_OR_RETURN(auto b, child(1, neg));
        if (!neg) return Product({na, b}, f);
        // !(a => b) == a ^ !b : child(0,false) was computed as `na` with neg=false
        return Concat({na, b});
      }
      case Kind::kIff: {
        CURIO_ASSIGN_OR_RETURN(auto a, child(0, false));
        CURIO_ASSIGN_OR_RETURN(auto na, child(0, true));
        CURIO_ASSIGN_OR_RETURN(auto b, child(1, false));
        CURIO_ASSIGN_OR_RETURN(auto nb, child(1, true));
        if (!neg) {  // (!a v b) ^ (a v !b)
          CURIO_ASSIGN_OR_RETURN(auto c1, Product({na, b}, f));
          CURIO_ASSIGN_OR_RETURN(auto c2, Product({a, nb}, f));
          return Concat({c1, c2});
        }
        CURIO_ASSIGN_OR_RETURN(auto c1, Product({a, b}, f));  // (a v b) ^ (!a v !b)
        CURIO_ASSIGN_OR_RETURN(auto c2, Product({na, nb}, f));
        return Concat({c1, c2});
      }
      case Kind::kExists:
      case Kind::kForall: {
        const bool conj = (node.kind == Kind::kForall) != neg;
        std::vector<std::vector<FoClause>> parts;
        CURIO_RETURN_IF_ERROR(ExpandQuantifier(f, node, 0, env, neg, parts));
        return conj ? Concat(parts) : Product(parts, f);
      }
    }
    return Internal("unreachable formula node");
  }

  Status ExpandQuantifier(const Formula& f, const FormulaNode& node, std::size_t k,
                          std::vector<int>& env, bool neg, std::vector<std::vector<FoClause>>& parts) {
    if (k == node.bound_vars.size()) {
      CURIO_ASSIGN_OR_RETURN(auto c, Cnf(f, node.children[0], neg, env));
      parts.push_back(std::move(c));
      if (parts.size() > opt_.max_cnf_clauses_per_formula)
        return ResourceExhausted(fmt::format("quantifier expansion exceeds GroundingOptions::"
                                             "max_cnf_clauses_per_formula = {}",
                                             opt_.max_cnf_clauses_per_formula), node.where);
      return Status::Ok();
    }
    const int v = node.bound_vars[k];
    const int saved = env[static_cast<std::size_t>(v)];
    for (int c : mln_.types()[static_cast<std::size_t>(f.var_types[static_cast<std::size_t>(v)])].constants) {
      env[static_cast<std::size_t>(v)] = c;
      CURIO_RETURN_IF_ERROR(ExpandQuantifier(f, node, k + 1, env, neg, parts));
    }
    env[static_cast<std::size_t>(v)] = saved;
    return Status::Ok();
  }

  static Result<std::vector<FoClause>> Concat(const std::vector<std::vector<FoClause>>& parts) {
    std::vector<FoClause> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
  }
  Result<std::vector<FoClause>> Product(const std::vector<std::vector<FoClause>>& parts,
                                        const Formula& f) {
    std::vector<FoClause> acc{FoClause{}};
    for (const auto& p : parts) {
      if (acc.size() * p.size() > opt_.max_cnf_clauses_per_formula)
        return ResourceExhausted(fmt::format("CNF conversion exceeds GroundingOptions::"
                                             "max_cnf_clauses_per_formula = {}",
                                             opt_.max_cnf_clauses_per_formula), f.where);
      std::vector<FoClause> next;
      next.reserve(acc.size() * p.size());
      for (const FoClause& a : acc)
        for (const FoClause& b : p) {
          FoClause c = a;
          c.insert(c.end(), b.begin(), b.end());
          next.push_back(std::move(c));
        }
      acc = std::move(next);
    }
    return acc;
  }

  // ---- per-formula grounding -------------------------------------------------------------
  Status GroundFormula(std::size_t fi) {
    const Formula& f = mln_.formulas()[fi];
    if (!f.hard && f.weight_given && f.weight == 0.0 && f.weight_variable < 0 && !opt_.keep_zero_weight_formulas)
      return Status::Ok();
    // Template (+x) variables: one parameter per combination of their constants.
    std::vector<int> plus_vars;
    for (const FormulaNode& n : f.nodes)
      for (const Term& t : n.terms)
        if (t.is_variable && t.per_constant &&
            std::find(plus_vars.begin(), plus_vars.end(), t.id) == plus_vars.end())
          plus_vars.push_back(t.id);
    std::vector<int> env(f.var_names.size(), -1);
    std::vector<std::size_t> idx(plus_vars.size(), 0);
    for (int v : plus_vars)
      if (mln_.types()[static_cast<std::size_t>(f.var_types[static_cast<std::size_t>(v)])].constants.empty())
        return Status::Ok();
    while (true) {
      std::string name = f.text;
      Formula instance;
      if (!plus_vars.empty()) instance = f;
      for (std::size_t k = 0; k < plus_vars.size(); ++k) {
        const int v = plus_vars[k];
        const int c = mln_.types()[static_cast<std::size_t>(f.var_types[static_cast<std::size_t>(v)])].constants[idx[k]];
        env[static_cast<std::size_t>(v)] = c;
        for (FormulaNode& n : instance.nodes)
          for (Term& t : n.terms)
            if (t.is_variable && t.id == v) {
              t.is_variable = false;
              t.per_constant = false;
              t.id = c;
            }
      }
      if (!plus_vars.empty()) name = mln_.FormulaString(instance);
      int param = -1;
      if (!f.hard && f.weight_variable < 0) {
        param = static_cast<int>(net_.parameters.size());
        net_.parameters.push_back(f.weight_given ? f.weight : 0.0);
        net_.parameter_name.push_back(name);
        net_.parameter_formula.push_back(static_cast<int>(fi));
      }
      CURIO_ASSIGN_OR_RETURN(std::vector<FoClause> cnf, Cnf(f, f.root, false, env));
      std::vector<FoClause> kept;
      for (FoClause& c : cnf)
        if (SimplifyFoClause(c)) kept.push_back(std::move(c));
      const double coef = kept.empty() ? 0.0 : 1.0 / static_cast<double>(cnf.size());
      for (const FoClause& c : kept) CURIO_RETURN_IF_ERROR(GroundClause(f, c, param, coef));
      std::size_t k = 0;
      for (; k < plus_vars.size(); ++k) {
        const auto& dom = mln_.types()[static_cast<std::size_t>(f.var_types[static_cast<std::size_t>(plus_vars[k])])].constants;
        if (++idx[k] < dom.size()) break;
        idx[k] = 0;
      }
      if (k == plus_vars.size()) break;
    }
    return Status::Ok();
  }

  // Removes duplicate literals and decided equalities; false if the clause is a tautology.
  static bool SimplifyFoClause(FoClause& c) {
    FoClause out;
    for (FoLit& l : c) {
      if (l.equality && !l.terms[0].var && !l.terms[1].var) {
        const bool eq = l.terms[0].id == l.terms[1].id;
        if (eq != l.negated) return false;  // literal true: clause satisfied
        continue;                            // literal false: dropped
      }
      if (l.equality && l.terms[0].var && l.terms[1].var && l.terms[0].id == l.terms[1].id) {
        if (!l.negated) return false;
        continue;
      }
      bool dup = false;
      for (const FoLit& o : out) {
        if (o.equality != l.equality || o.predicate != l.predicate) continue;
        bool same = true;
        for (std::size_t k = 0; k < l.terms.size(); ++k)
          same = same && o.terms[k].var == l.terms[k].var && o.terms[k].id == l.terms[k].id;
        if (!same) continue;
        if (o.negated == l.negated) dup = true;
        else return false;  // x v !x
      }
      if (!dup) out.push_back(std::move(l));
    }
    c = std::move(out);
    return true;
  }

  struct Step {
    int join_lit = -1;  // join with the true tuples of this (negative, closed-world) literal
    int var = -1;       // or enumerate this variable
    std::vector<int> check_lits;  // literals fully bound after this step
  };

  bool IsJoinable(const FoLit& l) const {
    return !l.equality && l.negated && !open_[static_cast<std::size_t>(l.predicate)];
  }

  Status GroundClause(const Formula& f, const FoClause& c, int param, double coef) {
    const std::size_t nv = f.var_names.size();
    // Static plan.
    std::vector<char> bound(nv, 0), used(c.size(), 0);
    std::vector<int> clause_vars;
    for (const FoLit& l : c)
      for (const FoTerm& t : l.terms)
        if (t.var && std::find(clause_vars.begin(), clause_vars.end(), t.id) == clause_vars.end())
          clause_vars.push_back(t.id);
    if (f.weight_variable >= 0 &&
        std::find(clause_vars.begin(), clause_vars.end(), f.weight_variable) == clause_vars.end())
      return InvalidData(fmt::format("weight variable '{}' must occur in every clause of the formula",
                                     f.var_names[static_cast<std::size_t>(f.weight_variable)]), f.where);
    std::vector<Step> plan;
    std::vector<char> checked(c.size(), 0);
    auto add_checks = [&](Step& s) {
      for (std::size_t k = 0; k < c.size(); ++k) {
        if (checked[k] || static_cast<int>(k) == s.join_lit) continue;
        bool all = true;
        for (const FoTerm& t : c[k].terms) all = all && (!t.var || bound[static_cast<std::size_t>(t.id)]);
        if (all) {
          checked[k] = 1;
          s.check_lits.push_back(static_cast<int>(k));
        }
      }
    };
    Step first;
    add_checks(first);  // ground literals
    plan.push_back(first);
    std::size_t n_bound = 0;
    while (n_bound < clause_vars.size()) {
      // Best join literal: most bound variables, then fewest true tuples.
      int best = -1;
      long best_score = std::numeric_limits<long>::min();
      for (std::size_t k = 0; k < c.size(); ++k) {
        if (used[k] || checked[k] || !IsJoinable(c[k])) continue;
        long nb = 0, nfree = 0;
        for (const FoTerm& t : c[k].terms) {
          if (!t.var) continue;
          if (bound[static_cast<std::size_t>(t.id)]) ++nb; else ++nfree;
        }
        if (nfree == 0) continue;
        const long score = nb * 1'000'000'000L -
                           static_cast<long>(true_tuples_[static_cast<std::size_t>(c[k].predicate)].size());
        if (score > best_score) {
          best_score = score;
          best = static_cast<int>(k);
        }
      }
      Step s;
      if (best >= 0) {
        s.join_lit = best;
        used[static_cast<std::size_t>(best)] = 1;
        checked[static_cast<std::size_t>(best)] = 1;
        for (const FoTerm& t : c[static_cast<std::size_t>(best)].terms)
          if (t.var && !bound[static_cast<std::size_t>(t.id)]) {
            bound[static_cast<std::size_t>(t.id)] = 1;
            ++n_bound;
          }
      } else {
        // Enumerate the unbound variable that occurs in most literals.
        int bv = -1, bcount = -1;
        for (int v : clause_vars) {
          if (bound[static_cast<std::size_t>(v)]) continue;
          int count = 0;
          for (const FoLit& l : c)
            for (const FoTerm& t : l.terms) count += (t.var && t.id == v) ? 1 : 0;
          if (count > bcount) {
            bcount = count;
            bv = v;
          }
        }
        s.var = bv;
        bound[static_cast<std::size_t>(bv)] = 1;
        ++n_bound;
      }
      add_checks(s);
      plan.push_back(std::move(s));
    }
    binding_.assign(nv, -1);
    ground_lits_.clear();
    return Search(f, c, plan, 0, param, coef);
  }

  // Evaluates literal k under binding_: 1 satisfied, 0 false, -1 unknown (then appends the
  // ground literal to ground_lits_).
  Result<int> EvalLit(const FoLit& l) {
    if (l.equality) {
      const int a = l.terms[0].var ? binding_[static_cast<std::size_t>(l.terms[0].id)] : l.terms[0].id;
      const int b = l.terms[1].var ? binding_[static_cast<std::size_t>(l.terms[1].id)] : l.terms[1].id;
      return ((a == b) != l.negated) ? 1 : 0;
    }
    args_.resize(l.terms.size());
    for (std::size_t k = 0; k < l.terms.size(); ++k)
      args_[k] = l.terms[k].var ? binding_[static_cast<std::size_t>(l.terms[k].id)] : l.terms[k].id;
    const int t = Truth(l.predicate, args_);
    if (t >= 0) return (t == 1) != l.negated ? 1 : 0;
    CURIO_ASSIGN_OR_RETURN(int atom, GetAtom(l.predicate, args_));
    ground_lits_.push_back(MakeLit(atom, l.negated));
    return -1;
  }

  Status Search(const Formula& f, const FoClause& c, const std::vector<Step>& plan, std::size_t s,
                int param, double coef) {
    const std::size_t mark = ground_lits_.size();
    auto check = [&]() -> Result<bool> {
      for (int k : plan[s].check_lits) {
        CURIO_ASSIGN_OR_RETURN(int v, EvalLit(c[static_cast<std::size_t>(k)]));
        if (v == 1) return false;
      }
      return true;
    };
    auto descend = [&]() -> Status {
      CURIO_ASSIGN_OR_RETURN(bool alive, check());
      if (alive) {
        if (s + 1 == plan.size()) {
          CURIO_RETURN_IF_ERROR(Emit(f, param, coef));
        } else {
          CURIO_RETURN_IF_ERROR(Search(f, c, plan, s + 1, param, coef));
        }
      }
      ground_lits_.resize(mark);
      return Status::Ok();
    };
    const Step& st = plan[s];
    if (st.join_lit < 0 && st.var < 0) return descend();
    if (st.var >= 0) {
      const auto& dom = mln_.types()[static_cast<std::size_t>(f.var_types[static_cast<std::size_t>(st.var)])].constants;
      for (int cst : dom) {
        if (++bindings_ > opt_.max_bindings)
          return ResourceExhausted(fmt::format("grounding exceeds GroundingOptions::max_bindings = {}"
                                               " (formula at {})", opt_.max_bindings, f.where.ToString()));
        binding_[static_cast<std::size_t>(st.var)] = cst;
        CURIO_RETURN_IF_ERROR(descend());
      }
      binding_[static_cast<std::size_t>(st.var)] = -1;
      return Status::Ok();
    }
    // Join with true tuples (the literal is false for them, so it is dropped from the clause).
    const FoLit& l = c[static_cast<std::size_t>(st.join_lit)];
    std::vector<int> newly;
    const auto& tuples = Matching(l);
    for (const std::vector<int>* tp : tuples) {
      const std::vector<int>& tup = *tp;
      bool ok = true;
      newly.clear();
      for (std::size_t k = 0; k < l.terms.size() && ok; ++k) {
        const FoTerm& t = l.terms[k];
        if (!t.var) {
          ok = tup[k] == t.id;
        } else {
          int& b = binding_[static_cast<std::size_t>(t.id)];
          if (b < 0) {
            if (!mln_.TypeHasConstant(f.var_types[static_cast<std::size_t>(t.id)], tup[k])) ok = false;
            else {
              b = tup[k];
              newly.push_back(t.id);
            }
          } else {
            ok = b == tup[k];
          }
        }
      }
      if (ok) {
        if (++bindings_ > opt_.max_bindings)
          return ResourceExhausted(fmt::format("grounding exceeds GroundingOptions::max_bindings = {}"
                                               " (formula at {})", opt_.max_bindings, f.where.ToString()));
        CURIO_RETURN_IF_ERROR(descend());
      }
      for (int v : newly) binding_[static_cast<std::size_t>(v)] = -1;
    }
    return Status::Ok();
  }

  // True tuples of l's predicate that agree with the currently bound arguments (hash index on
  // the bound positions, built lazily).
  const std::vector<const std::vector<int>*>& Matching(const FoLit& l) {
    std::uint64_t mask = 0;
    std::vector<int> key;
    for (std::size_t k = 0; k < l.terms.size(); ++k) {
      const FoTerm& t = l.terms[k];
      const int v = t.var ? binding_[static_cast<std::size_t>(t.id)] : t.id;
      if (v >= 0) {
        mask |= (1ULL << k);
        key.push_back(v);
      }
    }
    auto& index = join_index_[{l.predicate, mask}];
    if (!index.built) {
      index.built = true;
      for (const auto& tup : true_tuples_[static_cast<std::size_t>(l.predicate)]) {
        std::vector<int> kk;
        for (std::size_t k = 0; k < tup.size(); ++k)
          if (mask & (1ULL << k)) kk.push_back(tup[k]);
        index.map[kk].push_back(&tup);
      }
    }
    auto it = index.map.find(key);
    static const std::vector<const std::vector<int>*> kEmpty;
    return it == index.map.end() ? kEmpty : it->second;
  }

  Status Emit(const Formula& f, int param, double coef) {
    ++net_.stats.groundings_enumerated;
    std::vector<int> lits = ground_lits_;
    std::sort(lits.begin(), lits.end());
    lits.erase(std::unique(lits.begin(), lits.end()), lits.end());
    for (std::size_t k = 1; k < lits.size(); ++k)
      if (LitAtom(lits[k]) == LitAtom(lits[k - 1])) return Status::Ok();  // tautology
    double w = 0.0;
    if (f.weight_variable >= 0) {
      const int cst = binding_[static_cast<std::size_t>(f.weight_variable)];
      auto v = ParseDouble(mln_.constant_names()[static_cast<std::size_t>(cst)]);
      if (!v)
        return InvalidData(fmt::format("weight variable '{}' is bound to '{}', which is not a number",
                                       f.var_names[static_cast<std::size_t>(f.weight_variable)],
                                       mln_.constant_names()[static_cast<std::size_t>(cst)]), f.where);
      w = *v * coef;
    } else if (!f.hard) {
      w = net_.parameters[static_cast<std::size_t>(param)] * coef;
    }
    if (lits.empty()) {
      ++net_.stats.clauses_dropped_by_evidence;
      if (f.hard) {
        std::string g;
        for (std::size_t v = 0; v < binding_.size(); ++v)
          if (binding_[v] >= 0)
            g += fmt::format("{}{}={}", g.empty() ? "" : ", ", f.var_names[v],
                             mln_.constant_names()[static_cast<std::size_t>(binding_[v])]);
        return FailedPrecondition(fmt::format("hard formula '{}' is violated by the evidence{}", f.text,
                                              g.empty() ? "" : " for " + g), f.where);
      }
      return Status::Ok();
    }
    ++net_.stats.clauses_before_merge;
    auto [it, inserted] = clause_index_.emplace(lits, net_.num_clauses());
    if (inserted) {
      if (static_cast<std::size_t>(net_.num_clauses()) >= opt_.max_ground_clauses)
        return ResourceExhausted(fmt::format("grounding would exceed {} clauses (GroundingOptions::"
                                             "max_ground_clauses, --max-ground-clauses) at formula '{}'",
                                             opt_.max_ground_clauses, f.text), f.where);
      net_.lits.insert(net_.lits.end(), lits.begin(), lits.end());
      net_.clause_start.push_back(static_cast<int>(net_.lits.size()));
      net_.weight.push_back(0.0);
      net_.hard.push_back(0);
      net_.term_start.push_back(static_cast<int>(net_.term_param.size()));
      clause_terms_.emplace_back();
    } else {
      ++net_.stats.clauses_merged;
    }
    const std::size_t ci = static_cast<std::size_t>(it->second);
    if (f.hard) {
      net_.hard[ci] = 1;
    } else {
      net_.weight[ci] += w;
      if (param >= 0) AddTerm(ci, param, coef);
    }
    return Status::Ok();
  }

  void AddTerm(std::size_t ci, int param, double coef) {
    // Terms are stored contiguously per clause only if the clause is the last one; otherwise we
    // keep them aside and compact at the end.
    clause_terms_[ci].emplace_back(param, coef);
  }

 public:
  void FinishTerms() {
    net_.term_start.clear();
    net_.term_param.clear();
    net_.term_coef.clear();
    for (const auto& terms : clause_terms_) {
      net_.term_start.push_back(static_cast<int>(net_.term_param.size()));
      // merge terms of the same parameter
      std::vector<std::pair<int, double>> t = terms;
      std::sort(t.begin(), t.end());
      for (std::size_t k = 0; k < t.size(); ++k) {
        if (!net_.term_param.empty() && k > 0 && t[k].first == t[k - 1].first) {
          net_.term_coef.back() += t[k].second;
          continue;
        }
        net_.term_param.push_back(t[k].first);
        net_.term_coef.push_back(t[k].second);
      }
    }
    net_.term_start.push_back(static_cast<int>(net_.term_param.size()));
  }
  GroundNetwork& net() { return net_; }

 private:
  struct JoinIndex {
    bool built = false;
    std::unordered_map<std::vector<int>, std::vector<const std::vector<int>*>, VecHash> map;
  };
  struct PairHash {
    std::size_t operator()(const std::pair<int, std::uint64_t>& p) const {
      return std::hash<std::uint64_t>()(p.second * 1000003ULL + static_cast<std::uint64_t>(p.first));
    }
  };

  const Mln& mln_;
  const Database& db_;
  const GroundingOptions& opt_;
  GroundNetwork net_;
  std::vector<char> query_, dynamic_, open_, closed_default_;
  std::vector<std::unordered_map<std::uint64_t, bool>> evidence_;
  std::vector<std::vector<std::vector<int>>> true_tuples_;
  std::unordered_map<std::pair<int, std::uint64_t>, JoinIndex, PairHash> join_index_;
  std::unordered_map<std::vector<int>, int, VecHash> clause_index_;
  std::vector<std::vector<std::pair<int, double>>> clause_terms_;
  std::vector<int> binding_, args_, ground_lits_;
  std::uint64_t bindings_ = 0;
};

}  // namespace

Result<GroundNetwork> Ground(const Mln& mln, const Database& db, const GroundingOptions& options) {
  Grounder g(mln, db, options);
  CURIO_ASSIGN_OR_RETURN(GroundNetwork net, g.Run());
  g.net() = std::move(net);
  g.FinishTerms();
  return std::move(g.net());
}

}  // namespace curio::mln
