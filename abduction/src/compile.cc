// SPDX-License-Identifier: MIT
// Interning of a KB and a problem, and the lower-bound tables of the search.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>

#include "engine.h"

namespace curio::abduction::internal {
namespace {

class Compiler {
 public:
  explicit Compiler(Compiled& c) : c_(c) {}

  int Symbol(const std::string& s) {
    auto [it, inserted] = c_.symbol_ids.emplace(s, static_cast<int>(c_.symbols.size()));
    if (inserted) c_.symbols.push_back(s);
    return it->second;
  }
  int Pred(const std::string& name, int arity) {
    const std::string key = fmt::format("{}/{}", name, arity);
    auto [it, inserted] = c_.pred_ids.emplace(key, static_cast<int>(c_.pred_names.size()));
    if (inserted) {
      c_.pred_names.push_back(name);
      c_.pred_arity.push_back(arity);
      c_.rules_by_pred.emplace_back();
      c_.facts_by_pred.emplace_back();
    }
    return it->second;
  }

  // Variables are numbered through `vars` (name -> index).
  CTerm Convert(const Term& t, std::map<std::string, int>& vars) {
    CTerm out;
    out.kind = t.kind;
    if (t.kind == Term::Kind::kVariable) {
      auto [it, inserted] = vars.emplace(t.name, static_cast<int>(vars.size()));
      out.var = it->second;
      return out;
    }
    out.sym = Symbol(t.name);
    for (const Term& a : t.args) out.args.push_back(Convert(a, vars));
    return out;
  }
  CLit Convert(const Literal& l, std::map<std::string, int>& vars) {
    CLit out;
    out.eq = l.IsEquality();
    out.neq = l.IsInequality();
    if (!l.IsBuiltin()) out.pred = Pred(l.predicate, l.arity());
    for (const Term& a : l.args) out.args.push_back(Convert(a, vars));
    return out;
  }

 private:
  Compiled& c_;
};

// Replaces variable `var` by `by` everywhere in `t`.
void Substitute(CTerm& t, int var, const CTerm& by) {
  if (t.kind == Term::Kind::kVariable) {
    if (t.var == var) t = by;
    return;
  }
  for (CTerm& a : t.args) Substitute(a, var, by);
}
void Substitute(CLit& l, int var, const CTerm& by) {
  for (CTerm& a : l.args) Substitute(a, var, by);
}
bool SameTerm(const CTerm& a, const CTerm& b) {
  if (a.kind != b.kind || a.sym != b.sym || a.var != b.var || a.args.size() != b.args.size())
    return false;
  for (std::size_t i = 0; i < a.args.size(); ++i)
    if (!SameTerm(a.args[i], b.args[i])) return false;
  return true;
}

void ComputeBoundTables(Compiled& c) {
  const int p_count = c.PredCount();
  const int d1 = c.max_depth + 1;
  c.words = std::max(1, (p_count + 63) / 64);
  const auto w = static_cast<std::size_t>(c.words);
  c.reach.assign(static_cast<std::size_t>(p_count * d1), std::vector<std::uint64_t>(w, 0));
  c.lbw.assign(static_cast<std::size_t>(p_count), std::vector<double>(
                                                      static_cast<std::size_t>(d1), 1.0));
  auto idx = [&](int p, int r) { return static_cast<std::size_t>(p * d1 + r); };
  for (int p = 0; p < p_count; ++p)
    c.reach[idx(p, 0)][static_cast<std::size_t>(p / 64)] |= std::uint64_t{1} << (p % 64);
  for (int r = 1; r < d1; ++r)
    for (int p = 0; p < p_count; ++p) {
      std::vector<std::uint64_t>& set = c.reach[idx(p, r)];
      set = c.reach[idx(p, 0)];
      for (int ri : c.rules_by_pred[static_cast<std::size_t>(p)])
        for (const CAnte& a : c.rules[static_cast<std::size_t>(ri)].body) {
          if (a.lit.pred == kNone) continue;
          const auto& sub = c.reach[idx(a.lit.pred, r - 1)];
          for (std::size_t k = 0; k < w; ++k) set[k] |= sub[k];
        }
    }
  // Leaves and the future-cost tables of the leaf bound (State::LowerBound).
  const double inf = std::numeric_limits<double>::infinity();
  const auto pc = static_cast<std::size_t>(p_count);
  c.leaf.assign(pc, 0);
  for (int p = 0; p < p_count; ++p)
    c.leaf[static_cast<std::size_t>(p)] =
        c.rules_by_pred[static_cast<std::size_t>(p)].empty() &&
        c.facts_by_pred[static_cast<std::size_t>(p)].empty();
  c.fixed_min.assign(pc, inf);
  for (const CRule& r : c.rules)
    for (const CAnte& a : r.body)
      if (a.lit.pred != kNone && a.fixed_cost)
        c.fixed_min[static_cast<std::size_t>(a.lit.pred)] =
            std::min(c.fixed_min[static_cast<std::size_t>(a.lit.pred)], *a.fixed_cost);
  c.mm.assign(pc * pc * static_cast<std::size_t>(d1), inf);
  auto mm = [&](int q, int r) {
    return c.mm.begin() + static_cast<std::ptrdiff_t>((static_cast<std::size_t>(q * d1 + r)) * pc);
  };
  for (int r = 1; r < d1; ++r)
    for (int q = 0; q < p_count; ++q) {
      auto row = mm(q, r);
      std::copy(mm(q, r - 1), mm(q, r - 1) + static_cast<std::ptrdiff_t>(pc), row);
      for (int ri : c.rules_by_pred[static_cast<std::size_t>(q)])
        for (const CAnte& a : c.rules[static_cast<std::size_t>(ri)].body) {
          const int b = a.lit.pred;
          if (b == kNone || a.fixed_cost || a.mode != Mode::kAssume) continue;
          row[b] = std::min(row[b], a.weight);
          if (r >= 2) {
            auto sub = mm(b, r - 1);
            for (std::size_t p = 0; p < pc; ++p)
              row[static_cast<std::ptrdiff_t>(p)] =
                  std::min(row[static_cast<std::ptrdiff_t>(p)],
                           a.weight * sub[static_cast<std::ptrdiff_t>(p)]);
          }
        }
    }
  // How many places can produce a literal of each predicate: observations and body positions.
  std::vector<int> producers(static_cast<std::size_t>(p_count), 0);
  for (const CLit& o : c.obs)
    if (o.pred != kNone) ++producers[static_cast<std::size_t>(o.pred)];
  for (const CRule& r : c.rules)
    for (const CAnte& a : r.body)
      if (a.lit.pred != kNone) ++producers[static_cast<std::size_t>(a.lit.pred)];
  auto has_fact = [&](int p) { return !c.facts_by_pred[static_cast<std::size_t>(p)].empty(); };
  auto in_set = [&](const std::vector<std::uint64_t>& s, int p) {
    return ((s[static_cast<std::size_t>(p / 64)] >> (p % 64)) & 1U) != 0;
  };
  // lbw[p][r]: lower bound on (cost paid in the subtree of a goal p) / (goal cost), valid when
  // the goal cannot be factored with another literal. A body literal that some other place could
  // also produce, or that lies on a cycle back to p, may factor and is bounded by 0.
  for (int p = 0; p < p_count; ++p)
    if (has_fact(p)) c.lbw[static_cast<std::size_t>(p)][0] = 0.0;
  for (int r = 1; r < d1; ++r)
    for (int p = 0; p < p_count; ++p) {
      double best = has_fact(p) ? 0.0 : 1.0;
      for (int ri : c.rules_by_pred[static_cast<std::size_t>(p)]) {
        double sum = 0.0;
        for (const CAnte& a : c.rules[static_cast<std::size_t>(ri)].body) {
          const int q = a.lit.pred;
          if (q == kNone || a.mode != Mode::kAssume || a.fixed_cost) continue;
          if (has_fact(q) || producers[static_cast<std::size_t>(q)] >= 2 ||
              in_set(c.reach[idx(q, r - 1)], p))
            continue;
          sum += a.weight * c.lbw[static_cast<std::size_t>(q)][static_cast<std::size_t>(r - 1)];
        }
        best = std::min(best, sum);
      }
      c.lbw[static_cast<std::size_t>(p)][static_cast<std::size_t>(r)] = best;
    }
}

}  // namespace

Result<Compiled> Compile(const KnowledgeBase& kb, const Problem& problem, int max_depth) {
  Compiled c;
  c.max_depth = max_depth;
  Compiler comp(c);
  // Arity clashes between the problem and the KB (the KB itself was validated).
  std::map<std::string, int> arity;
  for (const Rule& r : kb.rules) {
    for (const Literal& h : r.head) arity.emplace(h.predicate, h.arity());
    for (const Antecedent& a : r.body) arity.emplace(a.literal.predicate, a.literal.arity());
  }
  for (const Literal& f : kb.facts) arity.emplace(f.predicate, f.arity());
  auto check = [&](const Literal& l, const std::string& what) -> Status {
    if (l.IsBuiltin()) {
      if (l.arity() != 2)
        return InvalidData(fmt::format("problem \"{}\": {} {}: built-in takes 2 arguments",
                                       problem.name, what, l.ToString()),
                           problem.where);
      return Status::Ok();
    }
    auto [it, inserted] = arity.emplace(l.predicate, l.arity());
    if (!inserted && it->second != l.arity())
      return InvalidData(fmt::format("problem \"{}\": {} {}: arity clash: predicate \"{}\" has {} "
                                     "argument(s) here and {} in the knowledge base",
                                     problem.name, what, l.ToString(), l.predicate, l.arity(),
                                     it->second),
                         problem.where);
    return Status::Ok();
  };
  for (const Observation& o : problem.observations) {
    CURIO_RETURN_IF_ERROR(check(o.literal, "observation"));
    if (!std::isfinite(o.cost) || o.cost < 0.0)
      return InvalidData(fmt::format("problem \"{}\": observation {}: cost {} must be finite and "
                                     ">= 0",
                                     problem.name, o.literal.ToString(), o.cost),
                         problem.where);
  }
  for (const Literal& f : problem.facts) {
    CURIO_RETURN_IF_ERROR(check(f, "fact"));
    if (!f.IsGround() || f.IsBuiltin())
      return InvalidData(fmt::format("problem \"{}\": fact {} must be a ground non-built-in "
                                     "literal",
                                     problem.name, f.ToString()),
                         problem.where);
  }
  for (const Literal& f : problem.negative_facts) {
    CURIO_RETURN_IF_ERROR(check(f, "negative fact"));
    if (!f.IsGround() || f.IsBuiltin())
      return InvalidData(fmt::format("problem \"{}\": negative fact {} must be ground",
                                     problem.name, f.ToString()),
                         problem.where);
  }

  // Observations share one variable namespace.
  std::map<std::string, int> obs_vars;
  for (const Observation& o : problem.observations) {
    c.obs.push_back(comp.Convert(o.literal, obs_vars));
    c.obs_cost.push_back(o.cost);
  }
  c.obs_var_names.resize(obs_vars.size());
  for (const auto& [name, i] : obs_vars) c.obs_var_names[static_cast<std::size_t>(i)] = name;

  for (const Rule& r : kb.rules) {
    std::map<std::string, int> vars;
    std::vector<CLit> heads;
    std::vector<CAnte> body;
    for (const Antecedent& a : r.body) {
      CAnte ca;
      ca.lit = comp.Convert(a.literal, vars);
      ca.mode = a.mode;
      ca.weight = a.weight.value_or(0.0);
      ca.fixed_cost = a.fixed_cost;
      body.push_back(std::move(ca));
    }
    std::vector<std::pair<CTerm, CTerm>> head_eqs;
    for (const Literal& h : r.head) {
      CLit l = comp.Convert(h, vars);
      if (l.eq)
        head_eqs.emplace_back(l.args[0], l.args[1]);
      else
        heads.push_back(std::move(l));
    }
    // Head equalities R = O identify the two terms in the whole rule.
    for (std::size_t k = 0; k < head_eqs.size(); ++k) {
      CTerm a = head_eqs[k].first;
      CTerm b = head_eqs[k].second;
      if (SameTerm(a, b)) continue;
      if (a.kind != Term::Kind::kVariable) std::swap(a, b);
      if (a.kind != Term::Kind::kVariable)
        return InvalidData(fmt::format("rule \"{}\": head equality between two non-variables can "
                                       "never be used",
                                       r.name),
                           r.where);
      const int v = a.var;
      for (CLit& h : heads) Substitute(h, v, b);
      for (CAnte& an : body) Substitute(an.lit, v, b);
      for (std::size_t m = k + 1; m < head_eqs.size(); ++m) {
        Substitute(head_eqs[m].first, v, b);
        Substitute(head_eqs[m].second, v, b);
      }
    }
    for (CLit& h : heads) {
      CRule cr;
      cr.name = r.name;
      cr.head = std::move(h);
      cr.body = body;
      cr.num_vars = static_cast<int>(vars.size());
      for (const CAnte& a : cr.body) {
        std::pair<int, int> key{kNone, kNone};
        for (std::size_t bp = 0; bp < a.lit.args.size() && key.first == kNone; ++bp) {
          if (a.lit.args[bp].kind != Term::Kind::kVariable) continue;
          for (std::size_t hp = 0; hp < cr.head.args.size(); ++hp)
            if (cr.head.args[hp].kind == Term::Kind::kVariable &&
                cr.head.args[hp].var == a.lit.args[bp].var) {
              key = {static_cast<int>(bp), static_cast<int>(hp)};
              break;
            }
        }
        cr.body_key.push_back(key);
      }
      c.rules_by_pred[static_cast<std::size_t>(cr.head.pred)].push_back(
          static_cast<int>(c.rules.size()));
      c.rules.push_back(std::move(cr));
    }
  }
  auto add_fact = [&](const Literal& f) {
    std::map<std::string, int> none;
    CLit l = comp.Convert(f, none);
    c.facts_by_pred[static_cast<std::size_t>(l.pred)].push_back(static_cast<int>(c.facts.size()));
    c.facts.push_back(std::move(l));
  };
  for (const Literal& f : kb.facts) add_fact(f);
  for (const Literal& f : problem.facts) add_fact(f);
  for (const Literal& f : problem.negative_facts) {
    std::map<std::string, int> none;
    c.negative.push_back(comp.Convert(f, none));
  }
  ComputeBoundTables(c);
  return c;
}

}  // namespace curio::abduction::internal
