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

// The key position of each predicate: the argument that rule bodies most often fill with a head
// variable or a constant, so that literals created by backchaining on goals with different
// constants there fall into disjoint classes.
void ComputeKeys(Compiled& c, RuleTables& tables) {
  const auto pc = static_cast<std::size_t>(c.PredCount());
  std::vector<std::vector<int>> votes(pc);
  for (std::size_t p = 0; p < pc; ++p) votes[p].assign(static_cast<std::size_t>(c.pred_arity[p]), 0);
  auto head_pos = [](const CRule& r, const CTerm& t) {
    if (t.kind != Term::Kind::kVariable) return kNone;
    for (std::size_t hp = 0; hp < r.head.args.size(); ++hp)
      if (r.head.args[hp].kind == Term::Kind::kVariable && r.head.args[hp].var == t.var)
        return static_cast<int>(hp);
    return kNone;
  };
  for (const CRule& r : c.rules)
    for (const CAnte& a : r.body) {
      if (a.lit.pred == kNone) continue;
      for (std::size_t i = 0; i < a.lit.args.size(); ++i)
        if (a.lit.args[i].kind == Term::Kind::kConstant || head_pos(r, a.lit.args[i]) != kNone)
          ++votes[static_cast<std::size_t>(a.lit.pred)][i];
    }
  tables.canon_pos.assign(pc, kNone);
  for (std::size_t p = 0; p < pc; ++p) {
    int best = 0;
    for (std::size_t i = 0; i < votes[p].size(); ++i)
      if (votes[p][i] > best) {
        best = votes[p][i];
        tables.canon_pos[p] = static_cast<int>(i);
      }
  }
  for (CRule& r : c.rules) {
    for (CAnte& a : r.body) {
      if (a.lit.pred == kNone) continue;
      const auto q = static_cast<std::size_t>(a.lit.pred);
      const int pos = tables.canon_pos[q];
      a.key = {};
      if (pos == kNone) continue;
      const CTerm& t = a.lit.args[static_cast<std::size_t>(pos)];
      if (t.kind == Term::Kind::kConstant) {
        a.key = {AnteKey::kConst, kNone, t.sym};
      } else if (t.kind == Term::Kind::kCompound) {
        a.key = {AnteKey::kNever, kNone, kNone};
      } else {
        const int hp = head_pos(r, t);
        a.key = hp == kNone ? AnteKey{AnteKey::kFree, kNone, kNone} : AnteKey{AnteKey::kTied, hp, kNone};
      }
    }
  }
}

// The rule tables of the bounds (State::LowerBound) for the predicates interned so far.
// No clash of constants or functors between the two terms (variables match anything).
bool ShallowUnifiable(const CTerm& a, const CTerm& b) {
  if (a.kind == Term::Kind::kVariable || b.kind == Term::Kind::kVariable) return true;
  if (a.kind != b.kind || a.sym != b.sym || a.args.size() != b.args.size()) return false;
  for (std::size_t i = 0; i < a.args.size(); ++i)
    if (!ShallowUnifiable(a.args[i], b.args[i])) return false;
  return true;
}
bool ShallowUnifiable(const CLit& a, const CLit& b) {
  if (a.pred != b.pred || a.args.size() != b.args.size()) return false;
  for (std::size_t i = 0; i < a.args.size(); ++i)
    if (!ShallowUnifiable(a.args[i], b.args[i])) return false;
  return true;
}

void ComputeRuleTables(Compiled& c) {
  auto tables = std::make_shared<RuleTables>();
  RuleTables& t = *tables;
  ComputeKeys(c, t);
  const int p_count = c.PredCount();
  const int d1 = c.max_depth + 1;
  t.words = std::max(1, (p_count + 63) / 64);
  const auto w = static_cast<std::size_t>(t.words);
  t.reach.assign(static_cast<std::size_t>(p_count * d1), std::vector<std::uint64_t>(w, 0));
  t.reach1 = t.reach;
  auto idx = [&](int p, int r) { return static_cast<std::size_t>(p * d1 + r); };
  for (int p = 0; p < p_count; ++p)
    t.reach[idx(p, 0)][static_cast<std::size_t>(p / 64)] |= std::uint64_t{1} << (p % 64);
  for (int r = 1; r < d1; ++r)
    for (int p = 0; p < p_count; ++p) {
      std::vector<std::uint64_t>& set1 = t.reach1[idx(p, r)];
      for (int ri : c.rules_by_pred[static_cast<std::size_t>(p)])
        for (const CAnte& a : c.rules[static_cast<std::size_t>(ri)].body) {
          if (a.lit.pred == kNone) continue;
          const auto& sub = t.reach[idx(a.lit.pred, r - 1)];
          for (std::size_t k = 0; k < w; ++k) set1[k] |= sub[k];
        }
      std::vector<std::uint64_t>& set = t.reach[idx(p, r)];
      for (std::size_t k = 0; k < w; ++k) set[k] = t.reach[idx(p, 0)][k] | set1[k];
    }
  const double inf = std::numeric_limits<double>::infinity();
  const auto pc = static_cast<std::size_t>(p_count);
  t.fixed_min.assign(pc, inf);
  for (const CRule& r : c.rules)
    for (const CAnte& a : r.body)
      if (a.lit.pred != kNone && a.fixed_cost)
        t.fixed_min[static_cast<std::size_t>(a.lit.pred)] =
            std::min(t.fixed_min[static_cast<std::size_t>(a.lit.pred)], *a.fixed_cost);
  t.direct.assign(pc, {});
  for (const CRule& r : c.rules)
    for (const CAnte& a : r.body)
      if (a.lit.pred != kNone && !a.fixed_cost && a.mode == Mode::kAssume)
        t.direct[static_cast<std::size_t>(r.head.pred)].push_back({a.lit.pred, a.weight, a.key});
  for (auto& d : t.direct)
    std::sort(d.begin(), d.end(), [](const Direct& a, const Direct& b) { return a.q < b.q; });
  t.mm.assign(pc * pc * static_cast<std::size_t>(d1), inf);
  t.deep.assign(pc * pc * static_cast<std::size_t>(d1), inf);
  auto row_of = [&](std::vector<double>& table, int q, int r) {
    return table.begin() + static_cast<std::ptrdiff_t>((static_cast<std::size_t>(q * d1 + r)) * pc);
  };
  for (int r = 1; r < d1; ++r)
    for (int q = 0; q < p_count; ++q) {
      auto row = row_of(t.mm, q, r);
      auto deep = row_of(t.deep, q, r);
      std::copy(row_of(t.mm, q, r - 1), row_of(t.mm, q, r - 1) + static_cast<std::ptrdiff_t>(pc),
                row);
      std::copy(row_of(t.deep, q, r - 1),
                row_of(t.deep, q, r - 1) + static_cast<std::ptrdiff_t>(pc), deep);
      for (int ri : c.rules_by_pred[static_cast<std::size_t>(q)])
        for (const CAnte& a : c.rules[static_cast<std::size_t>(ri)].body) {
          const int b = a.lit.pred;
          if (b == kNone || a.fixed_cost || a.mode != Mode::kAssume) continue;
          row[b] = std::min(row[b], a.weight);
          if (r >= 2) {
            auto sub = row_of(t.mm, b, r - 1);
            for (std::size_t p = 0; p < pc; ++p) {
              const double v = a.weight * sub[static_cast<std::ptrdiff_t>(p)];
              row[static_cast<std::ptrdiff_t>(p)] = std::min(row[static_cast<std::ptrdiff_t>(p)], v);
              deep[static_cast<std::ptrdiff_t>(p)] =
                  std::min(deep[static_cast<std::ptrdiff_t>(p)], v);
            }
          }
        }
    }
  for (std::size_t ri = 0; ri < c.rules.size(); ++ri)
    for (const CAnte& a : c.rules[ri].body)
      if (a.lit.pred != kNone && a.fixed_cost && a.mode == Mode::kAssume) {
        t.fixed.push_back({c.rules[ri].head.pred, a.lit.pred, *a.fixed_cost});
        t.fixed_rule.push_back(static_cast<int>(ri));
      }
  if (!t.fixed.empty()) {
    const std::size_t nr = c.rules.size();
    t.rule_words = std::max(1, static_cast<int>((nr + 63) / 64));
    const auto rw = static_cast<std::size_t>(t.rule_words);
    t.rule_reach.assign(nr * static_cast<std::size_t>(d1), std::vector<std::uint64_t>(rw, 0));
    for (std::size_t ri = 0; ri < nr; ++ri)
      t.rule_reach[ri * static_cast<std::size_t>(d1)][ri / 64] |= std::uint64_t{1} << (ri % 64);
    for (int st = 1; st < d1; ++st)
      for (std::size_t ri = 0; ri < nr; ++ri) {
        auto& set = t.rule_reach[ri * static_cast<std::size_t>(d1) + static_cast<std::size_t>(st)];
        set = t.rule_reach[ri * static_cast<std::size_t>(d1) + static_cast<std::size_t>(st - 1)];
        for (const CAnte& a : c.rules[ri].body) {
          if (a.lit.pred == kNone || a.mode != Mode::kAssume) continue;
          for (int r2 : c.rules_by_pred[static_cast<std::size_t>(a.lit.pred)]) {
            if (!ShallowUnifiable(a.lit, c.rules[static_cast<std::size_t>(r2)].head)) continue;
            const auto& sub = t.rule_reach[static_cast<std::size_t>(r2) * static_cast<std::size_t>(d1) +
                                           static_cast<std::size_t>(st - 1)];
            for (std::size_t k = 0; k < rw; ++k) set[k] |= sub[k];
          }
        }
      }
  }
  c.tables = std::move(tables);
}

// What depends on the facts: leaves and the rules whose prove-mode antecedents can hold.
void ComputeFactTables(Compiled& c) {
  const auto pc = static_cast<std::size_t>(c.PredCount());
  c.leaf.assign(pc, 0);
  for (std::size_t p = 0; p < pc; ++p) c.leaf[p] = c.rules_by_pred[p].empty() && c.facts_by_pred[p].empty();
  for (CRule& r : c.rules) {
    r.usable = true;
    for (const CAnte& a : r.body)
      if (a.lit.pred != kNone && a.mode == Mode::kProve &&
          c.facts_by_pred[static_cast<std::size_t>(a.lit.pred)].empty())
        r.usable = false;
  }
}

void AddFact(Compiled& c, Compiler& comp, const Literal& f) {
  std::map<std::string, int> none;
  CLit l = comp.Convert(f, none);
  c.facts_by_pred[static_cast<std::size_t>(l.pred)].push_back(static_cast<int>(c.facts.size()));
  c.facts.push_back(std::move(l));
}

}  // namespace

Result<Compiled> CompileKb(const KnowledgeBase& kb, int max_depth) {
  Compiled c;
  c.max_depth = max_depth;
  Compiler comp(c);
  for (const Rule& r : kb.rules) {
    for (const Literal& h : r.head) c.name_arity.emplace(h.predicate, h.arity());
    for (const Antecedent& a : r.body) c.name_arity.emplace(a.literal.predicate, a.literal.arity());
  }
  for (const Literal& f : kb.facts) c.name_arity.emplace(f.predicate, f.arity());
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
      c.rules_by_pred[static_cast<std::size_t>(cr.head.pred)].push_back(
          static_cast<int>(c.rules.size()));
      c.rules.push_back(std::move(cr));
    }
  }
  for (const Literal& f : kb.facts) AddFact(c, comp, f);
  for (const Exclusion& x : kb.exclusions) {
    std::map<std::string, int> vars;
    Compiled::CExcl cx;
    cx.a = comp.Convert(x.a, vars);
    cx.b = comp.Convert(x.b, vars);
    cx.num_vars = static_cast<int>(vars.size());
    c.exclusions.push_back(std::move(cx));
  }
  c.kb_preds = c.PredCount();
  ComputeRuleTables(c);
  ComputeFactTables(c);
  return c;
}

Result<Compiled> AddProblem(const Compiled& kb, const Problem& problem) {
  Compiled c = kb;
  Compiler comp(c);
  auto check = [&](const Literal& l, const std::string& what) -> Status {
    if (l.IsBuiltin()) {
      if (l.arity() != 2)
        return InvalidData(fmt::format("problem \"{}\": {} {}: built-in takes 2 arguments",
                                       problem.name, what, l.ToString()),
                           problem.where);
      return Status::Ok();
    }
    auto [it, inserted] = c.name_arity.emplace(l.predicate, l.arity());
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

  for (const Literal& f : problem.facts) AddFact(c, comp, f);
  for (const Literal& f : problem.negative_facts) {
    std::map<std::string, int> none;
    c.negative.push_back(comp.Convert(f, none));
  }
  if (c.PredCount() != c.kb_preds) ComputeRuleTables(c);  // tables cover every predicate
  ComputeFactTables(c);
  return c;
}

Result<Compiled> Compile(const KnowledgeBase& kb, const Problem& problem, int max_depth) {
  CURIO_ASSIGN_OR_RETURN(Compiled c, CompileKb(kb, max_depth));
  return AddProblem(c, problem);
}

}  // namespace curio::abduction::internal
