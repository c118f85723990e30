// SPDX-License-Identifier: MIT
// The partial-proof state: terms in a union-find with an undo trail, goals with their fates, and
// the factoring groups (Hobbs et al. 1993 §4; Stickel 1991 §3).
#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <limits>
#include <utility>

#include "engine.h"

namespace curio::abduction::internal {

namespace {
std::size_t U(int i) { return static_cast<std::size_t>(i); }
double Pay(const Goal& root) { return root.explained ? 0.0 : root.gmin; }
}  // namespace

int State::NewCell(Term::Kind kind, int sym, int first, int n) {
  const int id = static_cast<int>(cells_.size());
  cells_.push_back(Cell{kind, sym, first, n});
  uf_.push_back(id);
  return id;
}

int State::Materialise(const CTerm& t, std::vector<int>& vars) {
  if (t.kind == Term::Kind::kVariable) {
    int& v = vars[U(t.var)];
    if (v == kNone) v = NewCell(Term::Kind::kVariable, kNone, 0, 0);
    return v;
  }
  if (t.kind == Term::Kind::kConstant) return NewCell(Term::Kind::kConstant, t.sym, 0, 0);
  std::vector<int> args;
  args.reserve(t.args.size());
  for (const CTerm& a : t.args) args.push_back(Materialise(a, vars));
  const int first = static_cast<int>(cell_args_.size());
  cell_args_.insert(cell_args_.end(), args.begin(), args.end());
  return NewCell(Term::Kind::kCompound, t.sym, first, static_cast<int>(args.size()));
}

void State::Undo(const Mark& m) {
  while (mods_.size() > m.mods) {
    goals_[U(mods_.back().first)] = mods_.back().second;
    mods_.pop_back();
  }
  while (uf_trail_.size() > m.uf_trail) {
    const int c = uf_trail_.back();
    uf_[U(c)] = c;
    uf_trail_.pop_back();
  }
  cells_.resize(m.cells);
  uf_.resize(m.cells);
  cell_args_.resize(m.cell_args);
  lit_args_.resize(m.lit_args);
  goals_.resize(m.goals);
  neq_.resize(m.neq);
  agenda_.resize(m.agenda);
  if (m.agenda > 0) agenda_.back() = m.top;
  g_ = m.g;
}

bool State::Occurs(int var, int t) const {
  t = Find(t);
  if (t == var) return true;
  const Cell& c = cells_[U(t)];
  if (c.kind != Term::Kind::kCompound) return false;
  for (int i = 0; i < c.n; ++i)
    if (Occurs(var, cell_args_[U(c.first + i)])) return true;
  return false;
}

bool State::Unify(int a, int b) {
  a = Find(a);
  b = Find(b);
  if (a == b) return true;
  const Cell& ca = cells_[U(a)];
  const Cell& cb = cells_[U(b)];
  const bool va = ca.kind == Term::Kind::kVariable;
  const bool vb = cb.kind == Term::Kind::kVariable;
  if (va || vb) {
    // Bind the newer variable to the older term so observation variables stay representatives.
    int from = a;
    int to = b;
    if (va && vb) {
      if (a < b) std::swap(from, to);
    } else if (!va) {
      std::swap(from, to);
    }
    if (cells_[U(to)].kind == Term::Kind::kCompound && Occurs(from, to)) return false;
    uf_[U(from)] = to;
    uf_trail_.push_back(from);
    return true;
  }
  if (ca.kind != cb.kind || ca.sym != cb.sym) return false;
  if (ca.kind == Term::Kind::kConstant) return true;  // same constant, two cells
  if (ca.n != cb.n) return false;
  const int fa = ca.first;
  const int fb = cb.first;
  const int n = ca.n;
  for (int i = 0; i < n; ++i)
    if (!Unify(cell_args_[U(fa + i)], cell_args_[U(fb + i)])) return false;
  return true;
}

bool State::Equal(int a, int b) const {
  a = Find(a);
  b = Find(b);
  if (a == b) return true;
  const Cell& ca = cells_[U(a)];
  const Cell& cb = cells_[U(b)];
  if (ca.kind == Term::Kind::kVariable || cb.kind == Term::Kind::kVariable) return false;
  if (ca.kind != cb.kind || ca.sym != cb.sym || ca.n != cb.n) return false;
  for (int i = 0; i < ca.n; ++i)
    if (!Equal(cell_args_[U(ca.first + i)], cell_args_[U(cb.first + i)])) return false;
  return true;
}

bool State::SameLiteral(const Goal& a, const Goal& b) const {
  if (a.pred != b.pred) return false;
  for (int i = 0; i < a.n; ++i)
    if (!Equal(lit_args_[U(a.first + i)], lit_args_[U(b.first + i)])) return false;
  return true;
}

bool State::NeqHolds() const {
  for (const auto& [x, y] : neq_)
    if (Equal(x, y)) return false;
  return true;
}

bool State::Matches(const Goal& g, const CLit& pattern, std::vector<int>& bound) const {
  if (g.pred != pattern.pred) return false;
  for (int i = 0; i < g.n; ++i) {
    const int cell = lit_args_[U(g.first + i)];
    const CTerm& t = pattern.args[U(i)];
    if (t.kind == Term::Kind::kVariable) {
      int& b = bound[U(t.var)];
      if (b == kNone) {
        b = cell;
      } else if (!Equal(b, cell)) {
        return false;
      }
    } else if (!GroundEquals(cell, t)) {
      return false;
    }
  }
  return true;
}

// Equalities only grow along a path of the search, so a violated exclusion stays violated.
bool State::ExclusionsHold() const {
  if (c_.exclusions.empty()) return true;
  std::vector<int> bound;
  const int n = static_cast<int>(goals_.size());
  for (const Compiled::CExcl& x : c_.exclusions)
    for (int i = 0; i < n; ++i) {
      if (goals_[U(i)].pred != x.a.pred) continue;
      for (int j = 0; j < n; ++j) {
        if (j == i || goals_[U(j)].pred != x.b.pred) continue;
        bound.assign(U(x.num_vars), kNone);
        if (Matches(goals_[U(i)], x.a, bound) && Matches(goals_[U(j)], x.b, bound)) return false;
      }
    }
  return true;
}

bool State::UnifyGoalWith(const Goal& g, const CLit& lit, std::vector<int>& vars) {
  for (int i = 0; i < g.n; ++i) {
    const int t = Materialise(lit.args[U(i)], vars);
    if (!Unify(lit_args_[U(g.first + i)], t)) return false;
  }
  return true;
}

bool State::UnifyGoals(const Goal& a, const Goal& b) {
  for (int i = 0; i < a.n; ++i)
    if (!Unify(lit_args_[U(a.first + i)], lit_args_[U(b.first + i)])) return false;
  return true;
}

void State::Modify(int gi) { mods_.emplace_back(gi, goals_[U(gi)]); }

void State::SetPay(int root, double gmin, bool explained, int explainer) {
  Goal& r = goals_[U(root)];
  const double before = Pay(r);
  Modify(root);
  Goal& rr = goals_[U(root)];
  rr.gmin = gmin;
  rr.explained = explained;
  rr.explainer = explainer;
  g_ += Pay(rr) - before;
}

bool State::Init() {
  std::vector<int> vars(c_.obs_var_names.size(), kNone);
  // Observation variables first, so they are the oldest cells.
  for (std::size_t v = 0; v < vars.size(); ++v)
    vars[v] = NewCell(Term::Kind::kVariable, static_cast<int>(v), 0, 0);
  for (std::size_t i = 0; i < c_.obs.size(); ++i) {
    const CLit& o = c_.obs[i];
    std::vector<int> args;
    for (const CTerm& t : o.args) args.push_back(Materialise(t, vars));
    if (o.eq) {
      if (!Unify(args[0], args[1])) return false;
      continue;
    }
    if (o.neq) {
      neq_.emplace_back(args[0], args[1]);
      continue;
    }
    Goal g;
    g.pred = o.pred;
    g.first = static_cast<int>(lit_args_.size());
    g.n = static_cast<int>(args.size());
    lit_args_.insert(lit_args_.end(), args.begin(), args.end());
    g.cost = c_.obs_cost[i];
    goals_.push_back(g);
  }
  // Observations with more rules that fit them are decided first (ties: input order). Measured
  // on the plan-recognition sets: the relation observations, which tie an event to an entity and
  // have the most explanations, fix most of the factoring when decided early; deciding them last
  // left 10-15x more partial proofs under the bound on the hardest variable-entity problems. The
  // order also feeds the dual ascent of ClientsBound (clients in agenda order).
  std::vector<int> order(goals_.size());
  std::vector<int> fits(goals_.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = static_cast<int>(i);
    for (int ri : c_.rules_by_pred[U(goals_[i].pred)])
      fits[i] += HeadFits(goals_[i], c_.rules[U(ri)].head) ? 1 : 0;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return fits[U(a)] > fits[U(b)]; });
  for (auto it = order.rbegin(); it != order.rend(); ++it) agenda_.push_back(*it);
  return NeqHolds() && ExclusionsHold();
}

void State::Choices(const AbductionOptions& o, std::vector<Choice>& out) const {
  out.clear();
  const int cur = next();
  const Goal& g = goals_[U(cur)];
  for (int f : c_.facts_by_pred[U(g.pred)]) out.push_back({ChoiceKind::kFact, f, kNone, 0.0});
  if (g.mode == Mode::kProve) return;
  const bool can_backchain = g.mode == Mode::kAssume && g.depth < o.max_depth;
  const std::vector<int>& rules = c_.rules_by_pred[U(g.pred)];
  for (int i = 0; i < static_cast<int>(goals_.size()); ++i) {
    const Goal& r = goals_[U(i)];
    if (r.pred != g.pred || r.group != i || !Decided(i)) continue;
    const bool assertion_group = r.fate == Fate::kAsserted;
    if (g.mode == Mode::kAssume) {
      if (assertion_group) {
        // An assumption never closes an assertion, an explanation does: joining an open
        // assertion needs a backchain (then the group is explained and the assertion closed),
        // and a closed one is joined like any explained literal.
        if (r.explained) {
          out.push_back({ChoiceKind::kJoin, i, kNone, 0.0});
        } else if (can_backchain) {
          for (int ri : rules) out.push_back({ChoiceKind::kJoinBackchain, i, ri, 0.0});
        }
        continue;
      }
      out.push_back({ChoiceKind::kJoin, i, kNone, 0.0});
      // Joining an assumed literal that is no dearer and no deeper and backchaining on rule R is
      // dominated by that literal backchaining on R and this goal joining it: the same literals
      // and unifications, antecedents no dearer and with as much depth left.
      const bool dominated = r.fate == Fate::kAssumed && r.mode == Mode::kAssume &&
                             r.cost <= g.cost && r.depth <= g.depth;
      if (!r.explained && can_backchain && !dominated)
        for (int ri : rules) out.push_back({ChoiceKind::kJoinBackchain, i, ri, 0.0});
    } else if (assertion_group || r.explained) {  // kAssert
      out.push_back({ChoiceKind::kJoin, i, kNone, 0.0});
    }
  }
  if (can_backchain)
    for (int ri : rules) out.push_back({ChoiceKind::kBackchain, kNone, ri, 0.0});
  out.push_back({g.mode == Mode::kAssert ? ChoiceKind::kAssert : ChoiceKind::kAssume, kNone,
                 kNone, 0.0});
}

bool State::Backchain(int gi, int rule) {
  const CRule& r = c_.rules[U(rule)];
  std::vector<int> vars(U(r.num_vars), kNone);
  {
    const Goal g = goals_[U(gi)];
    if (!UnifyGoalWith(g, r.head, vars)) return false;
  }
  const double cost = goals_[U(gi)].cost;
  const int depth = goals_[U(gi)].depth + 1;
  const int first_child = static_cast<int>(goals_.size());
  for (const CAnte& a : r.body) {
    std::vector<int> args;
    for (const CTerm& t : a.lit.args) args.push_back(Materialise(t, vars));
    if (a.lit.eq) {
      if (!Unify(args[0], args[1])) return false;
      continue;
    }
    if (a.lit.neq) {
      neq_.emplace_back(args[0], args[1]);
      continue;
    }
    Goal ng;
    ng.pred = a.lit.pred;
    ng.first = static_cast<int>(lit_args_.size());
    ng.n = static_cast<int>(args.size());
    lit_args_.insert(lit_args_.end(), args.begin(), args.end());
    // Hobbs et al. 1993 §4: antecedent cost = w_i × (cost of the goal backchained on).
    ng.cost = a.fixed_cost ? *a.fixed_cost
              : a.mode == Mode::kAssert ? assertion_cost_
                                        : a.weight * cost;
    ng.depth = depth;
    ng.mode = a.mode;
    ng.parent = gi;
    goals_.push_back(ng);
  }
  for (int i = static_cast<int>(goals_.size()) - 1; i >= first_child; --i) agenda_.push_back(i);
  return true;
}

// Explanations must be acyclic (Inoue & Inui 2011 forbid unifying a literal with its own
// explanation): with an edge from the group of each backchained literal to the groups of its
// antecedents, joining goal gi (whose parent is in group P) to group G adds the edge P -> G, which
// closes a cycle when P == G or G already reaches P.
bool State::CreatesCycle(int gi, int root) const {
  const int parent = goals_[U(gi)].parent;
  if (parent == kNone) return false;
  const int target = goals_[U(parent)].group;
  if (target == root) return true;
  if (!goals_[U(root)].explained) return false;  // an unexplained group has no antecedents
  std::vector<char> seen(goals_.size(), 0);
  std::vector<int> stack{root};
  seen[U(root)] = 1;
  while (!stack.empty()) {
    const int grp = stack.back();
    stack.pop_back();
    for (int x = 0; x < static_cast<int>(goals_.size()); ++x) {
      const Goal& g = goals_[U(x)];
      if (!Decided(x) || g.parent == kNone || g.group == kNone || goals_[U(g.parent)].group != grp) continue;
      if (g.group == target) return true;
      if (!seen[U(g.group)]) {
        seen[U(g.group)] = 1;
        stack.push_back(g.group);
      }
    }
  }
  return false;
}

bool State::Apply(const AbductionOptions& o, const Choice& ch) {
  const int gi = agenda_.back();
  agenda_.pop_back();
  Modify(gi);
  Goal& g = goals_[U(gi)];
  bool ok = true;
  switch (ch.kind) {
    case ChoiceKind::kFact: {
      g.fate = Fate::kProved;
      g.fact = ch.target;
      g.group = gi;
      g.explained = true;
      g.explainer = gi;
      std::vector<int> none;
      const Goal copy = g;
      ok = UnifyGoalWith(copy, c_.facts[U(ch.target)], none);
      break;
    }
    case ChoiceKind::kJoin:
    case ChoiceKind::kJoinBackchain: {
      if (CreatesCycle(gi, ch.target)) {
        ok = false;
        break;
      }
      g.group = ch.target;
      const Goal copy = g;
      ok = UnifyGoals(copy, goals_[U(ch.target)]);
      if (!ok) break;
      const Goal& root = goals_[U(ch.target)];
      if (ch.kind == ChoiceKind::kJoin) {
        goals_[U(gi)].fate = Fate::kFactored;
        // Factoring: the merged literal costs the minimum of the two (Stickel 1991 §3).
        if (!root.explained) SetPay(ch.target, std::min(root.gmin, copy.cost), false, kNone);
      } else {
        goals_[U(gi)].fate = Fate::kBackchained;
        goals_[U(gi)].rule = ch.rule;
        SetPay(ch.target, root.gmin, true, gi);
        ok = Backchain(gi, ch.rule);
      }
      break;
    }
    case ChoiceKind::kBackchain:
      g.fate = Fate::kBackchained;
      g.rule = ch.rule;
      g.group = gi;
      g.explained = true;
      g.explainer = gi;
      ok = Backchain(gi, ch.rule);
      break;
    case ChoiceKind::kAssume:
    case ChoiceKind::kAssert:
      g.fate = ch.kind == ChoiceKind::kAssume ? Fate::kAssumed : Fate::kAsserted;
      g.group = gi;
      g.explained = false;
      g.gmin = g.cost;
      g_ += g.gmin;
      break;
  }
  (void)o;
  return ok && NeqHolds() && ExclusionsHold();
}

// Admissible bound = (a) + (b) + (c):
//  (a) leaf predicates (no rules, no facts): every literal must end in a group that pays its
//      minimum member cost. Literals with different constants at one argument position can never
//      be factored, so each constant value needs its own group: sum over values of the cheapest
//      literal that could join (same constant or a variable there), capped by the cheapest
//      literal of that predicate a remaining goal could still create (F_p).
//  (b) groups of other predicates pay, unless a remaining goal could still join them.
//  (c) remaining goals of other predicates: open assertions that nothing can join pay their
//      cost; goals that can only be assumed or backchained pay what ClientsBound gives them.
double State::LowerBound(double cutoff) const {
  const int d1 = c_.max_depth + 1;
  const std::size_t w = U(c_.t().words);
  const std::size_t pc = U(c_.PredCount());
  const double inf = std::numeric_limits<double>::infinity();
  scratch_once_.assign(w, 0);
  scratch_count_.assign(pc, 0);
  scratch_fcount_.assign(pc, 0);
  scratch_future_.assign(pc, inf);
  auto bit = [](const std::vector<std::uint64_t>& s, int p) {
    return ((s[U(p / 64)] >> (p % 64)) & 1U) != 0;
  };
  auto count_bits = [](const std::vector<std::uint64_t>& s, std::vector<int>& count) {
    for (std::size_t k = 0; k < s.size(); ++k)
      for (std::uint64_t bits = s[k]; bits != 0; bits &= bits - 1)
        ++count[k * 64 + static_cast<std::size_t>(__builtin_ctzll(bits))];
  };
  const int n = static_cast<int>(goals_.size());
  by_pred_start_.assign(pc + 1, 0);
  for (const Goal& g : goals_) ++by_pred_start_[U(g.pred) + 1];
  for (std::size_t p = 0; p < pc; ++p) by_pred_start_[p + 1] += by_pred_start_[p];
  by_pred_items_.resize(goals_.size());
  {
    std::vector<int>& fill = scratch_leaf_;
    fill.assign(by_pred_start_.begin(), by_pred_start_.end() - 1);
    for (int j = 0; j < n; ++j) by_pred_items_[U(fill[U(goals_[U(j)].pred)]++)] = j;
  }
  scratch_open_min_.assign(pc, inf);
  scratch_open_bc_.assign(pc, 0);
  for (int j : agenda_) {
    const Goal& g = goals_[U(j)];
    const int r = g.mode == Mode::kAssume ? std::max(0, c_.max_depth - g.depth) : 0;
    if (g.mode == Mode::kAssume) {
      scratch_open_min_[U(g.pred)] = std::min(scratch_open_min_[U(g.pred)], g.cost);
      if (r >= 1) scratch_open_bc_[U(g.pred)] = 1;
    }
    const auto& set = c_.t().reach[U(g.pred * d1 + r)];
    for (std::size_t k = 0; k < w; ++k) scratch_once_[k] |= set[k];
    count_bits(set, scratch_count_);
    if (r >= 1) {
      count_bits(c_.t().reach1[U(g.pred * d1 + r)], scratch_fcount_);
      const double* row = c_.t().mm.data() + U(g.pred * d1 + r) * pc;
      for (std::size_t p = 0; p < pc; ++p)
        if (row[p] < inf) scratch_future_[p] = std::min(scratch_future_[p], g.cost * row[p]);
    }
  }
  // Fixed-cost antecedents of rules the open goals can still use: a literal created at fixed
  // cost F, and everything below it, costs at least F times the weights on the way.
  scratch_fixed_.assign(pc, inf);
  if (!c_.t().fixed.empty()) {
    // The rules the open goals can still use: those whose head fits a goal, and below them.
    scratch_rule_set_.assign(U(c_.t().rule_words), 0);
    for (int j : agenda_) {
      const Goal& g = goals_[U(j)];
      const int r = g.mode == Mode::kAssume ? c_.max_depth - g.depth : 0;
      if (r < 1) continue;
      for (int ri : c_.rules_by_pred[U(g.pred)]) {
        if (!HeadFits(g, c_.rules[U(ri)].head)) continue;
        const auto& set = c_.t().rule_reach[U(ri * d1 + r - 1)];
        for (std::size_t k = 0; k < set.size(); ++k) scratch_rule_set_[k] |= set[k];
      }
    }
  }
  for (std::size_t fk = 0; fk < c_.t().fixed.size(); ++fk) {
    const RuleTables::FixedAnte& fa = c_.t().fixed[fk];
    if (!bit(scratch_rule_set_, c_.t().fixed_rule[fk])) continue;
    scratch_fixed_[U(fa.pred)] = std::min(scratch_fixed_[U(fa.pred)], fa.cost);
    if (c_.max_depth >= 2) {
      const double* row = c_.t().mm.data() + U(fa.pred * d1 + c_.max_depth) * pc;
      for (std::size_t q = 0; q < pc; ++q)
        scratch_fixed_[q] = std::min(scratch_fixed_[q], fa.cost * row[q]);
    }
  }
  // Canonical proofs: an assumed group with the same literal as another assumed group, or as an
  // explained one, is dominated by the proof in which its members joined that group (the merged
  // group pays the minimum, or nothing), which the search reaches when the predicate cannot
  // reach itself (no cycle can close). Leaves are checked in (a).
  for (std::size_t p = 0; p < pc; ++p) {
    if (c_.leaf[p] || by_pred_start_[p + 1] - by_pred_start_[p] < 2) continue;
    if (bit(c_.t().reach1[p * U(d1) + U(c_.max_depth)], static_cast<int>(p))) continue;
    scratch_roots_.clear();
    for (int bi = by_pred_start_[p]; bi < by_pred_start_[p + 1]; ++bi) {
      const int i = by_pred_items_[U(bi)];
      const Goal& g = goals_[U(i)];
      // A closed assertion is left out: an earlier assumed group could not have joined it.
      if (g.group != i || !Decided(i) || g.fate == Fate::kAsserted ||
          !(g.explained || g.fate == Fate::kAssumed))
        continue;
      for (int other : scratch_roots_)
        if ((!g.explained || !goals_[U(other)].explained) && SameLiteral(goals_[U(other)], g))
          return inf;
      scratch_roots_.push_back(i);
    }
  }
  double lb = 0.0;
  scratch_group_.assign(w, 0);
  for (int i = 0; i < n; ++i) {
    const Goal& r = goals_[U(i)];
    if (r.group != i || !Decided(i)) continue;
    scratch_group_[U(r.pred / 64)] |= std::uint64_t{1} << (r.pred % 64);
    if (c_.leaf[U(r.pred)] && r.fate != Fate::kAsserted) continue;  // counted in (a)
    if (r.explained) continue;
    if (!bit(scratch_once_, r.pred)) {  // (b)
      lb += r.gmin;
      continue;
    }
    if (r.fate != Fate::kAssumed) continue;
    // (b') An assumed group becomes free only when a member is explained: a later literal of its
    // predicate that joins and backchains (it needs depth left) or is proved (it needs facts).
    // Otherwise later members can only lower it to the cheapest literal of that predicate still
    // to come: an open goal, or one that backchaining or a fixed-cost antecedent creates.
    const int p = r.pred;
    if (!c_.facts_by_pred[U(p)].empty() ||
        (!c_.rules_by_pred[U(p)].empty() && (scratch_open_bc_[U(p)] || Explainable(p))))
      continue;
    lb += std::min({r.gmin, scratch_open_min_[U(p)], scratch_future_[U(p)], scratch_fixed_[U(p)]});
  }
  scratch_clients_.clear();
  for (int j : agenda_) {  // (c)
    const Goal& g = goals_[U(j)];
    if (g.mode == Mode::kProve) continue;
    if (c_.leaf[U(g.pred)] && g.mode == Mode::kAssume) continue;
    const bool facts = !c_.facts_by_pred[U(g.pred)].empty();
    if (g.mode == Mode::kAssume) {
      if (!facts) scratch_clients_.push_back(j);
      continue;
    }
    // kAssert: joins an explained or asserted group, or pays.
    if (facts || bit(scratch_group_, g.pred) || scratch_count_[U(g.pred)] >= 2) continue;
    lb += g.cost;
  }
  lb += ClientsBound(scratch_clients_);
  // (a): literals of leaf predicates, bucketed by predicate.
  scratch_leaf_.clear();
  for (int j = 0; j < n; ++j) {
    const Goal& g = goals_[U(j)];
    if (g.mode == Mode::kAssume && c_.leaf[U(g.pred)]) scratch_leaf_.push_back(j);
  }
  std::sort(scratch_leaf_.begin(), scratch_leaf_.end(), [&](int a, int b) {
    return goals_[U(a)].pred < goals_[U(b)].pred;
  });
  for (std::size_t s = 0; s < scratch_leaf_.size();) {
    const int pred = goals_[U(scratch_leaf_[s])].pred;
    std::size_t e = s;
    while (e < scratch_leaf_.size() && goals_[U(scratch_leaf_[e])].pred == pred) ++e;
    const double future = std::min(scratch_future_[U(pred)], scratch_fixed_[U(pred)]);
    double all_min = future;
    double open_min = future;
    for (std::size_t k = s; k < e; ++k) {
      const Goal& g = goals_[U(scratch_leaf_[k])];
      all_min = std::min(all_min, g.cost);
      if (g.fate == Fate::kOpen) open_min = std::min(open_min, g.cost);
    }
    // Canonical proofs: two assumed groups of one leaf predicate with equal literals are
    // dominated by the proof that joins them (it pays the minimum of the two and, leaves having
    // no antecedents, cannot close a cycle), so the state is cut. Every other assumed group stays
    // apart to the end and pays at least the cheapest literal that could still join it.
    double groups = 0.0;
    bool orphan = false;  // an open literal that can join no current group
    scratch_roots_.clear();
    for (std::size_t k = s; k < e; ++k) {
      const int i = scratch_leaf_[k];
      const Goal& g = goals_[U(i)];
      if (g.fate != Fate::kAssumed || g.group != i) continue;
      for (int other : scratch_roots_)
        if (SameLiteral(goals_[U(other)], g)) return inf;
      scratch_roots_.push_back(i);
      groups += std::min(g.gmin, open_min);
    }
    for (std::size_t k = s; k < e && !orphan; ++k) {
      const Goal& g = goals_[U(scratch_leaf_[k])];
      if (g.fate != Fate::kOpen) continue;
      bool joinable = false;
      for (int root : scratch_roots_) {
        const Goal& rg = goals_[U(root)];
        bool ok = true;
        for (int a = 0; a < g.n && ok; ++a)
          ok = Unifiable(lit_args_[U(g.first + a)], lit_args_[U(rg.first + a)]);
        joinable = joinable || ok;
      }
      orphan = !joinable;
    }
    if (orphan) groups += open_min;
    double best = std::max(all_min, groups);  // at least one group
    const int arity = c_.pred_arity[U(pred)];
    for (int pos = 0; pos < arity; ++pos) {
      scratch_buckets_.clear();
      double var_min = future;
      for (std::size_t k = s; k < e; ++k) {
        const Goal& g = goals_[U(scratch_leaf_[k])];
        const int t = Find(lit_args_[U(g.first + pos)]);
        if (cells_[U(t)].kind == Term::Kind::kConstant)
          scratch_buckets_.emplace_back(cells_[U(t)].sym, g.cost);
        else
          var_min = std::min(var_min, g.cost);
      }
      if (scratch_buckets_.size() < 2) continue;
      std::sort(scratch_buckets_.begin(), scratch_buckets_.end());
      double sum = 0.0;
      for (std::size_t k = 0; k < scratch_buckets_.size();) {
        std::size_t m = k;
        double v = var_min;
        while (m < scratch_buckets_.size() && scratch_buckets_[m].first == scratch_buckets_[k].first)
          v = std::min(v, scratch_buckets_[m++].second);
        sum += v;
        k = m;
      }
      best = std::max(best, sum);
    }
    lb += best;
    s = e;
  }
  return lb >= cutoff ? lb : std::max(lb, SavingsBound());
}

// A second admissible bound, by what the open goals can still save on the decided groups. Every
// final group pays at least a sum of contributions, one per member: a decided unexplained group
// brings gmin and each later member that joins it at least -(gmin - c)+ (c its cost; -gmin when
// it joins and backchains); a group made only of later literals brings +c from its cheapest
// member when unexplained, 0 from every other member (and from all when explained). So each open
// goal contributes at least the min over its fates (assumed: +c; a member of a later group: 0;
// joining a decided group: -(M_q - c)+ with M_q the dearest decided unexplained group of its
// predicate; backchained: the sum over one rule's antecedents, minus M_q when it joins), and a
// goal that could be explained by one of several rules counts only one of them (the bound above
// lets every decided group be lowered at once).
double State::SavingsBound() const {
  const std::size_t pc = U(c_.PredCount());
  const double inf = std::numeric_limits<double>::infinity();
  scratch_save_max_.assign(pc, -inf);
  scratch_save_count_.assign(pc, 0);
  double lb = 0.0;
  for (int i = 0; i < static_cast<int>(goals_.size()); ++i) {
    const Goal& r = goals_[U(i)];
    if (r.group != i || !Decided(i)) continue;
    scratch_save_count_[U(r.pred)] += 2;  // any other literal of r.pred can join it
    if (r.explained) continue;
    lb += r.gmin;
    scratch_save_max_[U(r.pred)] = std::max(scratch_save_max_[U(r.pred)], r.gmin);
  }
  // Pass 1: how many literals of each predicate the open goals could create (whether a literal
  // can be a member of a group it does not found).
  // Counts saturate at 2, so a subtree (q, rest) met a second time only makes every predicate
  // it can produce joinable (marked from the reach table, a superset); it is walked once.
  int budget = kSavingsNodes;
  const int d1 = c_.max_depth + 1;
  scratch_save_seen_.assign(pc * U(d1), 0);
  auto enumerate = [&](auto& self, int q, double c, int rest, Mode mode, const Goal* g) -> bool {
    if (--budget < 0) return false;
    ++scratch_save_count_[U(q)];
    if (mode != Mode::kAssume || rest < 1) return true;
    if (g == nullptr) {
      char& seen = scratch_save_seen_[U(q) * U(d1) + U(rest)];
      if (seen != 0) {
        if (seen == 1) {
          const auto& set = c_.t().reach[U(q * d1 + rest)];
          for (std::size_t k = 0; k < set.size(); ++k)
            for (std::uint64_t bits = set[k]; bits != 0; bits &= bits - 1)
              scratch_save_count_[k * 64 + static_cast<std::size_t>(__builtin_ctzll(bits))] += 2;
          seen = 2;
        }
        return true;
      }
      seen = 1;
    }
    for (int ri : c_.rules_by_pred[U(q)]) {
      const CRule& rule = c_.rules[U(ri)];
      if (!rule.usable || (g != nullptr && !HeadFits(*g, rule.head))) continue;
      for (const CAnte& a : rule.body) {
        if (a.lit.pred == kNone) continue;
        const double ca = a.fixed_cost ? *a.fixed_cost
                          : a.mode == Mode::kAssert ? assertion_cost_ : a.weight * c;
        if (!self(self, a.lit.pred, ca, rest - 1, a.mode, nullptr)) return false;
      }
    }
    return true;
  };
  for (int j : agenda_) {
    const Goal& g = goals_[U(j)];
    if (!enumerate(enumerate, g.pred, g.cost, c_.max_depth - g.depth, g.mode, &g)) return 0.0;
  }
  // Below the open goals a contribution depends only on (q, cost, rest, mode): the last value of
  // each (q, rest) is kept (cyclic rules and shared antecedents meet the same ones again).
  scratch_save_memo_.assign(pc * U(d1), SaveMemo{});
  // Pass 2: the least contribution of each open goal.
  auto contribution = [&](auto& self, int q, double c, int rest, Mode mode,
                          const Goal* g) -> double {
    const bool facts = !c_.facts_by_pred[U(q)].empty();
    if (mode == Mode::kProve) return 0.0;
    SaveMemo* memo =
        g == nullptr && rest >= 0 ? &scratch_save_memo_[U(q) * U(d1) + U(rest)] : nullptr;
    if (memo != nullptr && memo->valid && memo->cost == c && memo->mode == mode) return memo->value;
    const double m = scratch_save_max_[U(q)];
    const bool decided = m > -inf;  // a decided unexplained group of q
    double best = facts ? 0.0 : c;  // proved, or assumed / left open
    if (scratch_save_count_[U(q)] >= 2) best = std::min(best, 0.0);
    if (decided) best = std::min(best, -std::max(0.0, m - c));
    if (mode == Mode::kAssume && rest >= 1) {
      double b = inf;
      for (int ri : c_.rules_by_pred[U(q)]) {
        const CRule& rule = c_.rules[U(ri)];
        if (!rule.usable || (g != nullptr && !HeadFits(*g, rule.head))) continue;
        double sum = 0.0;
        for (const CAnte& a : rule.body) {
          if (a.lit.pred == kNone) continue;
          const double ca = a.fixed_cost ? *a.fixed_cost
                            : a.mode == Mode::kAssert ? assertion_cost_ : a.weight * c;
          sum += self(self, a.lit.pred, ca, rest - 1, a.mode, nullptr);
        }
        b = std::min(b, sum);
      }
      if (b < inf) best = std::min(best, decided ? b - m : b);
    }
    if (memo != nullptr) *memo = SaveMemo{c, best, mode, true};
    return best;
  };
  for (int j : agenda_) {
    const Goal& g = goals_[U(j)];
    lb += contribution(contribution, g.pred, g.cost, c_.max_depth - g.depth, g.mode, &g);
  }
  return lb;
}

bool State::TermFits(int cell, const CTerm& t) const {
  const Cell& c = cells_[U(Find(cell))];
  if (c.kind == Term::Kind::kVariable || t.kind == Term::Kind::kVariable) return true;
  if (c.kind != t.kind || c.sym != t.sym) return false;
  if (c.kind == Term::Kind::kConstant) return true;
  if (c.n != static_cast<int>(t.args.size())) return false;
  for (int i = 0; i < c.n; ++i)
    if (!TermFits(cell_args_[U(c.first + i)], t.args[U(i)])) return false;
  return true;
}

bool State::HeadFits(const Goal& g, const CLit& head) const {
  for (int a = 0; a < g.n; ++a)
    if (!TermFits(lit_args_[U(g.first + a)], head.args[U(a)])) return false;
  return true;
}

bool State::Unifiable(int a, int b) const {
  a = Find(a);
  b = Find(b);
  const Cell& ca = cells_[U(a)];
  const Cell& cb = cells_[U(b)];
  if (ca.kind == Term::Kind::kConstant && cb.kind == Term::Kind::kConstant) return ca.sym == cb.sym;
  return true;
}

// Cheapest cost of a literal that could still be created in class (q, k): k is the constant at
// q's key position, or kNone for the one class of an unkeyed predicate. Members come from
// backchaining the open goals (one step, when the key argument can be k; or two and more steps,
// whatever their arguments) or from antecedents with a fixed cost.
double State::ClassCost(int q, int k) const {
  const int d1 = c_.max_depth + 1;
  const std::size_t pc = U(c_.PredCount());
  double f = scratch_fixed_[U(q)];
  for (int i : agenda_) {
    const Goal& o = goals_[U(i)];
    if (o.mode != Mode::kAssume) continue;
    const int r = c_.max_depth - o.depth;
    if (r < 1) continue;
    const std::vector<Direct>& d = c_.t().direct[U(o.pred)];
    auto it = std::lower_bound(d.begin(), d.end(), q,
                               [](const Direct& e, int v) { return e.q < v; });
    for (; it != d.end() && it->q == q; ++it) {
      bool ok = true;
      switch (it->key.kind) {
        case AnteKey::kUnkeyed:
        case AnteKey::kFree: break;
        case AnteKey::kConst: ok = k == kNone || it->key.sym == k; break;
        case AnteKey::kNever: ok = k == kNone; break;
        case AnteKey::kTied: {
          const Cell& cell = cells_[U(Find(lit_args_[U(o.first + it->key.hp)]))];
          ok = k == kNone || cell.kind == Term::Kind::kVariable ||
               (cell.kind == Term::Kind::kConstant && cell.sym == k);
          break;
        }
      }
      if (ok) f = std::min(f, o.cost * it->w);
    }
    if (r >= 2) f = std::min(f, o.cost * c_.t().deep[U(o.pred * d1 + r) * pc + U(q)]);
  }
  return f;
}

bool State::Explainable(int q) const {
  if (c_.leaf[U(q)]) return false;
  const int d1 = c_.max_depth + 1;
  const std::size_t pc = U(c_.PredCount());
  // mm ignores antecedents with a fixed cost; any goal that may still backchain twice could
  // create one of those above the depth limit.
  const bool fixed = scratch_fixed_[U(q)] < std::numeric_limits<double>::infinity();
  for (int i : agenda_) {
    const Goal& o = goals_[U(i)];
    const int r = c_.max_depth - o.depth;
    if (o.mode == Mode::kAssume && r >= 2 &&
        (fixed || c_.t().mm[U(o.pred * d1 + r) * pc + U(q)] < std::numeric_limits<double>::infinity()))
      return true;
  }
  return false;
}

// Lower bound on what the open goals `clients` (assume mode, predicates with rules and no facts)
// pay through their own fates. Each client either is assumed (pays its cost, unless another
// literal could factor with it: then 0), or backchains on a usable rule, which creates a literal
// in the class of each antecedent; a class without a current literal that could join it pays at
// least ClassCost once, however many clients create literals in it, unless one of its members is
// explained by a rule of its own (then that rule's classes pay). Classes of one predicate are
// disjoint (they differ in the constant at its key position). This is the covering LP
//   min sum_F f_F y_F + sum_G f_G z_G + sum_j a_j z_j
//   s.t. z_j + sum_R x_jR >= 1,  y_F >= sum_{R ∋ F} x_jR,  z_G + sum_R' x_GR' >= y_G,
//        y_F >= sum_{R' ∋ F} x_GR'
// (F: leaf classes, G: classes whose members may be explained, R': the rules of G), whose dual
//   max sum_j v_j  s.t.  v_j <= a_j,  v_j <= sum_{F in R} w_jF + sum_{G in R} w_jG,
//   v_G <= f_G,  v_G <= sum_{F in R'} w_GF,  sum_j w_jG <= v_G,  sum w_.F <= f_F,  w >= 0
// is raised greedily (dual ascent, Erlenkotter 1978): first the classes G as clients of their
// own rules, then the goals with v_G as the capacity of G. Every feasible dual is a lower bound.
double State::ClientsBound(const std::vector<int>& clients) const {
  scratch_classes_.clear();
  scratch_class_ids_.clear();
  scratch_rule_classes_.clear();
  scratch_rules_.clear();
  scratch_dual_.clear();
  scratch_pending_.clear();
  const int d1 = c_.max_depth + 1;
  const auto nsym = static_cast<std::int64_t>(c_.symbols.size()) + 1;
  // Class id of (q, k), kNone when a current literal could be in it (it is counted elsewhere).
  // `nested`: requested by the rule of a class G; only leaf-like classes are kept then.
  auto class_of = [&](int q, int k, bool nested) {
    if (scratch_collapse_[U(q)]) k = kNone;
    const bool explainable = Explainable(q);
    if (nested && explainable) return kNone;
    const std::int64_t key = static_cast<std::int64_t>(q) * nsym + (k + 1);
    auto [it, inserted] = scratch_class_ids_.emplace(key, kNone);
    if (!inserted) return it->second;
    const int pos = c_.t().canon_pos[U(q)];
    for (int bi = by_pred_start_[U(q)]; bi < by_pred_start_[U(q) + 1]; ++bi) {
      if (k == kNone) return kNone;
      const Goal& o = goals_[U(by_pred_items_[U(bi)])];
      const Cell& cell = cells_[U(Find(lit_args_[U(o.first + pos)]))];
      if (cell.kind == Term::Kind::kVariable || (cell.kind == Term::Kind::kConstant && cell.sym == k))
        return kNone;
    }
    it->second = static_cast<int>(scratch_classes_.size());
    scratch_classes_.push_back({q, k, ClassCost(q, k)});
    if (explainable) scratch_pending_.push_back(it->second);
    return it->second;
  };
  // The classes of the antecedents of `rule` used on a literal whose key constant at head position
  // hp is key_of(hp) (kNone: unknown). False when the rule needs no class: it may be free.
  auto add_rule = [&](const CRule& rule, auto key_of, bool nested) {
    DualRule dr{static_cast<int>(scratch_rule_classes_.size()), 0, 0.0};
    for (const CAnte& ante : rule.body) {
      const int q = ante.lit.pred;
      if (q == kNone || ante.mode != Mode::kAssume) continue;  // fixed costs: in ClassCost
      if (!c_.facts_by_pred[U(q)].empty()) continue;
      int k = kNone;
      switch (ante.key.kind) {
        case AnteKey::kUnkeyed: break;
        case AnteKey::kConst: k = ante.key.sym; break;
        case AnteKey::kFree:
        case AnteKey::kNever: continue;
        case AnteKey::kTied:
          k = key_of(ante.key.hp);
          if (k == kNone && !scratch_collapse_[U(q)]) continue;
          break;
      }
      const int cls = class_of(q, k, nested);
      if (cls == kNone) continue;
      bool dup = false;
      for (int x = dr.first; x < dr.first + dr.n && !dup; ++x) dup = scratch_rule_classes_[U(x)] == cls;
      if (dup) continue;
      scratch_rule_classes_.push_back(cls);
      ++dr.n;
    }
    if (dr.n == 0) return false;
    scratch_rules_.push_back(dr);
    return true;
  };
  // A predicate whose key argument is unknown (not a constant) in some rule use has one class for
  // all its literals in this bound, so that its classes stay disjoint.
  scratch_collapse_.assign(U(c_.PredCount()), 0);
  auto mark_unknown = [&](const CRule& rule, auto key_of) {
    for (const CAnte& ante : rule.body)
      if (ante.lit.pred != kNone && ante.key.kind == AnteKey::kTied && key_of(ante.key.hp) == kNone)
        scratch_collapse_[U(ante.lit.pred)] = 1;
  };
  for (int j : clients) {
    const Goal& g = goals_[U(j)];
    if (c_.max_depth - g.depth < 1) continue;
    auto key_of = [&](int hp) {
      const Cell& cell = cells_[U(Find(lit_args_[U(g.first + hp)]))];
      return cell.kind == Term::Kind::kConstant ? cell.sym : kNone;
    };
    for (int ri : c_.rules_by_pred[U(g.pred)]) {
      const CRule& rule = c_.rules[U(ri)];
      mark_unknown(rule, key_of);
      for (const CAnte& ante : rule.body) {
        const int q = ante.lit.pred;
        if (q == kNone || c_.leaf[U(q)]) continue;
        const int pos = c_.t().canon_pos[U(q)];
        const bool known = pos != kNone && ante.key.kind == AnteKey::kTied && key_of(ante.key.hp) != kNone;
        for (int ri2 : c_.rules_by_pred[U(q)])
          mark_unknown(c_.rules[U(ri2)], [&](int hp) { return known && hp == pos ? 0 : kNone; });
      }
    }
  }
  // Clients that could factor only with one another form components (unifiable chains); each
  // component ends in at least one group that pays: the cheapest member's cost when assumed, or
  // the classes of a rule one of its members backchains on. A component with a member that could
  // factor with any other literal (a decided group, a literal a goal could still create, an
  // assertion) may cost nothing.
  const int ncl = static_cast<int>(clients.size());
  scratch_client_of_.assign(goals_.size(), kNone);
  for (int ci = 0; ci < ncl; ++ci) scratch_client_of_[U(clients[U(ci)])] = ci;
  scratch_comp_.resize(U(ncl));
  for (int ci = 0; ci < ncl; ++ci) scratch_comp_[U(ci)] = ci;
  auto comp_root = [&](int x) {
    while (scratch_comp_[U(x)] != x) x = scratch_comp_[U(x)] = scratch_comp_[U(scratch_comp_[U(x)])];
    return x;
  };
  scratch_escape_.assign(U(ncl), 0);
  for (int ci = 0; ci < ncl; ++ci) {
    const int j = clients[U(ci)];
    const Goal& g = goals_[U(j)];
    const int r = std::max(0, c_.max_depth - g.depth);
    const bool own = r >= 1 && ((c_.t().reach1[U(g.pred * d1 + r)][U(g.pred / 64)] >> (g.pred % 64)) & 1U);
    bool escape = scratch_fcount_[U(g.pred)] - (own ? 1 : 0) > 0;
    for (int bi = by_pred_start_[U(g.pred)]; bi < by_pred_start_[U(g.pred) + 1] && !escape; ++bi) {
      const int i = by_pred_items_[U(bi)];
      if (i == j) continue;
      const Goal& o = goals_[U(i)];
      if (o.mode == Mode::kProve) continue;
      bool ok = true;
      for (int a = 0; a < g.n && ok; ++a)
        ok = Unifiable(lit_args_[U(g.first + a)], lit_args_[U(o.first + a)]);
      if (!ok) continue;
      const int other = scratch_client_of_[U(i)];
      if (other == kNone) {
        escape = true;
      } else {
        const int a = comp_root(ci);
        const int b = comp_root(other);
        if (a != b) scratch_comp_[U(std::max(a, b))] = std::min(a, b);
      }
    }
    if (escape) scratch_escape_[U(comp_root(ci))] = 1;
  }
  for (int ci = 0; ci < ncl; ++ci)
    if (scratch_escape_[U(ci)]) scratch_escape_[U(comp_root(ci))] = 1;
  // Singletons first, then the components of two or more (their dual takes what the singletons
  // leave, so the bound never falls below the one without them).
  std::size_t n_single = 0;
  for (int pass = 0; pass < 2; ++pass)
  for (int root = 0; root < ncl; ++root) {
    if (comp_root(root) != root || scratch_escape_[U(root)]) continue;
    int members = 0;
    for (int ci = root; ci < ncl && members < 2; ++ci) members += comp_root(ci) == root ? 1 : 0;
    if ((members >= 2) != (pass == 1)) continue;
    DualClient client{clients[U(root)], std::numeric_limits<double>::infinity(), 0.0,
                      static_cast<int>(scratch_rules_.size()), 0};
    bool free_rule = false;
    for (int ci = root; ci < ncl && !free_rule; ++ci) {
      if (comp_root(ci) != root) continue;
      const int j = clients[U(ci)];
      const Goal& g = goals_[U(j)];
      client.cap = std::min(client.cap, g.cost);
      if (c_.max_depth - g.depth < 1) continue;
      auto key_of = [&](int hp) {
        const Cell& cell = cells_[U(Find(lit_args_[U(g.first + hp)]))];
        return cell.kind == Term::Kind::kConstant ? cell.sym : kNone;
      };
      for (int ri : c_.rules_by_pred[U(g.pred)]) {
        const CRule& rule = c_.rules[U(ri)];
        if (!rule.usable) continue;
        bool head_ok = true;  // head constants against g's
        for (int a = 0; a < g.n && head_ok; ++a) {
          const CTerm& h = rule.head.args[U(a)];
          if (h.kind != Term::Kind::kConstant) continue;
          const Cell& cell = cells_[U(Find(lit_args_[U(g.first + a)]))];
          head_ok = cell.kind == Term::Kind::kVariable ||
                    (cell.kind == Term::Kind::kConstant && cell.sym == h.sym);
        }
        if (!head_ok) continue;
        if (!add_rule(rule, key_of, false)) {
          free_rule = true;
          break;
        }
        ++client.n_rules;
      }
    }
    if (free_rule) {  // a rule whose literals may all be paid by others: no bound
      scratch_rules_.resize(U(client.first_rule));
      continue;
    }
    scratch_dual_.push_back(client);
    if (pass == 0) n_single = scratch_dual_.size();
  }
  const std::size_t n_goal_clients = scratch_dual_.size();
  // The classes whose members may be explained become clients of their own rules.
  for (std::size_t pi = 0; pi < scratch_pending_.size(); ++pi) {
    const int cls = scratch_pending_[pi];
    const int q = scratch_classes_[U(cls)].q;
    const int k = scratch_classes_[U(cls)].k;
    const int pos = c_.t().canon_pos[U(q)];
    DualClient client{~cls, scratch_classes_[U(cls)].slack, 0.0,
                      static_cast<int>(scratch_rules_.size()), 0};
    scratch_classes_[U(cls)].slack = 0.0;  // set to the class's dual value below
    auto key_of = [&](int hp) { return hp == pos ? k : kNone; };
    bool free_rule = false;
    for (int ri : c_.rules_by_pred[U(q)]) {
      const CRule& rule = c_.rules[U(ri)];
      if (!rule.usable) continue;
      if (pos != kNone && k != kNone) {
        const CTerm& h = rule.head.args[U(pos)];
        if (h.kind == Term::Kind::kConstant && h.sym != k) continue;
        if (h.kind == Term::Kind::kCompound) continue;
      }
      if (!add_rule(rule, key_of, true)) {
        free_rule = true;
        break;
      }
      ++client.n_rules;
    }
    if (free_rule) {
      scratch_rules_.resize(U(client.first_rule));
      continue;
    }
    scratch_dual_.push_back(client);
  }
  // Each rule takes from its least shared classes first, so the classes that many clients could
  // use keep their slack for the clients that need them.
  scratch_users_.assign(scratch_classes_.size(), 0);
  for (const DualClient& cl : scratch_dual_) {
    if (cl.n_rules == 0) continue;
    const int first = scratch_rules_[U(cl.first_rule)].first;
    const DualRule& last = scratch_rules_[U(cl.first_rule + cl.n_rules - 1)];
    scratch_tmp_.assign(scratch_rule_classes_.begin() + first,
                        scratch_rule_classes_.begin() + last.first + last.n);
    std::sort(scratch_tmp_.begin(), scratch_tmp_.end());
    scratch_tmp_.erase(std::unique(scratch_tmp_.begin(), scratch_tmp_.end()), scratch_tmp_.end());
    for (int cls : scratch_tmp_) ++scratch_users_[U(cls)];
  }
  for (const DualRule& dr : scratch_rules_)
    std::sort(scratch_rule_classes_.begin() + dr.first, scratch_rule_classes_.begin() + dr.first + dr.n,
              [&](int a, int b) { return scratch_users_[U(a)] < scratch_users_[U(b)]; });
  // Dual ascent over clients [begin, end): a few fair rounds (each client raises by at most a
  // quarter of its cap), then a last round in which every client takes what is left.
  auto ascend = [&](std::size_t begin, std::size_t end, int kRounds) {
    for (int round = 0; round <= kRounds; ++round) {
      for (std::size_t ci = begin; ci < end; ++ci) {
        DualClient& cl = scratch_dual_[ci];
        double want = cl.cap - cl.v;
        if (round < kRounds) want = std::min(want, cl.cap / kRounds);
        if (want <= 0.0) continue;
        const auto rules_begin = scratch_rules_.begin() + cl.first_rule;
        const auto rules_end = rules_begin + cl.n_rules;
        double delta = want;
        for (auto rr = rules_begin; rr != rules_end; ++rr) {
          double avail = rr->cov - cl.v;
          for (int x = rr->first; x < rr->first + rr->n; ++x)
            avail += scratch_classes_[U(scratch_rule_classes_[U(x)])].slack;
          delta = std::min(delta, avail);
        }
        if (delta <= 0.0) continue;
        const double target = cl.v + delta;
        for (auto rr = rules_begin; rr != rules_end; ++rr) {
          for (int x = rr->first; x < rr->first + rr->n && rr->cov < target; ++x) {
            const int cls = scratch_rule_classes_[U(x)];
            double& slack = scratch_classes_[U(cls)].slack;
            const double take = std::min(slack, target - rr->cov);
            if (take <= 0.0) continue;
            slack -= take;
            for (auto r2 = rules_begin; r2 != rules_end; ++r2)
              for (int y = r2->first; y < r2->first + r2->n; ++y)
                if (scratch_rule_classes_[U(y)] == cls) r2->cov += take;
          }
        }
        cl.v = target;
      }
    }
  };
  // Every dual feasible solution is a bound, so the ascent runs with a few fair rounds and with
  // one greedy round (neither dominates: measured on the plan-recognition set) and the larger
  // total is kept.
  scratch_slack0_.resize(scratch_classes_.size());
  for (std::size_t k = 0; k < scratch_classes_.size(); ++k)
    scratch_slack0_[k] = scratch_classes_[k].slack;
  double best = 0.0;
  for (const int rounds : {4, 1}) {
    for (std::size_t k = 0; k < scratch_classes_.size(); ++k)
      scratch_classes_[k].slack = scratch_slack0_[k];
    for (DualRule& dr : scratch_rules_) dr.cov = 0.0;
    for (DualClient& cl : scratch_dual_) cl.v = 0.0;
    ascend(n_goal_clients, scratch_dual_.size(), rounds);
    for (std::size_t ci = n_goal_clients; ci < scratch_dual_.size(); ++ci)
      scratch_classes_[U(~scratch_dual_[ci].goal)].slack = scratch_dual_[ci].v;
    ascend(0, n_single, rounds);
    ascend(n_single, n_goal_clients, rounds);
    double total = 0.0;
    for (std::size_t ci = 0; ci < n_goal_clients; ++ci) total += scratch_dual_[ci].v;
    best = std::max(best, total);
  }
  return best;
}

bool State::GroundEquals(int cell, const CTerm& t) const {
  cell = Find(cell);
  const Cell& c = cells_[U(cell)];
  if (c.kind != t.kind || c.sym != t.sym) return false;
  if (c.kind == Term::Kind::kConstant) return true;
  if (c.kind != Term::Kind::kCompound || c.n != static_cast<int>(t.args.size())) return false;
  for (int i = 0; i < c.n; ++i)
    if (!GroundEquals(cell_args_[U(c.first + i)], t.args[U(i)])) return false;
  return true;
}

bool State::ViolatesNegative() const {
  if (c_.negative.empty()) return false;
  for (const Goal& g : goals_) {
    for (const CLit& neg : c_.negative) {
      if (neg.pred != g.pred) continue;
      bool equal = true;
      for (int i = 0; i < g.n && equal; ++i)
        equal = GroundEquals(lit_args_[U(g.first + i)], neg.args[U(i)]);
      if (equal) return true;
    }
  }
  return false;
}

Term State::Resolve(int c) const {
  c = Find(c);
  const Cell& cell = cells_[U(c)];
  switch (cell.kind) {
    case Term::Kind::kVariable:
      return Term::Var(cell.sym != kNone ? c_.obs_var_names[U(cell.sym)]
                                         : fmt::format("_sk{}", c));
    case Term::Kind::kConstant: return Term::Const(c_.symbols[U(cell.sym)]);
    case Term::Kind::kCompound: {
      std::vector<Term> args;
      for (int i = 0; i < cell.n; ++i) args.push_back(Resolve(cell_args_[U(cell.first + i)]));
      return Term::Fn(c_.symbols[U(cell.sym)], std::move(args));
    }
  }
  return {};
}

Literal State::ResolveGoal(const Goal& g) const {
  Literal l;
  l.predicate = c_.pred_names[U(g.pred)];
  for (int i = 0; i < g.n; ++i) l.args.push_back(Resolve(lit_args_[U(g.first + i)]));
  return l;
}

Proof State::Extract(const AbductionOptions& o) const {
  (void)o;
  Proof p;
  // Recomputed from the groups rather than the running sum, so no rounding residue remains.
  p.cost = 0.0;
  for (std::size_t i = 0; i < goals_.size(); ++i)
    if (goals_[i].group == static_cast<int>(i)) p.cost += Pay(goals_[i]);
  const int n = static_cast<int>(goals_.size());
  for (int i = 0; i < n; ++i) {
    const Goal& g = goals_[U(i)];
    ProofNode node;
    node.literal = ResolveGoal(g);
    node.cost = g.cost;
    node.depth = g.depth;
    node.parent = g.parent;
    node.mode = g.mode;
    switch (g.fate) {
      case Fate::kAssumed:
        if (g.explained) {  // a later member joined this literal and backchained
          node.fate = ProofNode::Fate::kFactored;
          node.merged_into = g.explainer;
        } else {
          node.fate = ProofNode::Fate::kAssumed;
          p.assumed.push_back({node.literal, g.gmin});
        }
        break;
      case Fate::kProved:
        node.fate = ProofNode::Fate::kProved;
        p.proved.push_back(node.literal);
        break;
      case Fate::kBackchained:
        node.fate = ProofNode::Fate::kBackchained;
        node.rule = c_.rules[U(g.rule)].name;
        if (g.group != i) node.merged_into = g.group;
        break;
      case Fate::kFactored:
        node.fate = ProofNode::Fate::kFactored;
        node.merged_into = g.group;
        break;
      case Fate::kAsserted:
        if (g.explained) {  // a later member joined this assertion and backchained: closed
          node.fate = ProofNode::Fate::kFactored;
          node.merged_into = g.explainer;
        } else {
          node.fate = ProofNode::Fate::kAsserted;
          p.open_assertions.push_back({node.literal, g.gmin, i});
        }
        break;
      case Fate::kOpen: break;
    }
    p.nodes.push_back(std::move(node));
  }
  for (std::size_t v = 0; v < c_.obs_var_names.size(); ++v) {
    const int cell = static_cast<int>(v);
    if (Find(cell) != cell)
      p.equalities.emplace_back(Term::Var(c_.obs_var_names[v]), Resolve(cell));
  }
  for (const auto& [x, y] : neq_) p.inequalities.emplace_back(Resolve(x), Resolve(y));
  std::sort(p.assumed.begin(), p.assumed.end(), [](const Assumption& a, const Assumption& b) {
    return a.literal < b.literal;
  });
  return p;
}

bool State::CanonicalKeysValid() const {
  if (!c_.exclusions.empty()) return false;
  const int d1 = c_.max_depth + 1;
  for (int p = 0; p < c_.PredCount(); ++p) {
    const auto& set = c_.t().reach1[U(p * d1 + c_.max_depth)];
    if ((set[U(p / 64)] >> (p % 64)) & 1U) return false;
  }
  return true;
}

namespace {
// Binary key pieces (a key is compared and hashed, never printed).
void KeyInt(std::string& out, int v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
void KeyDouble(std::string& out, double v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
}  // namespace

void State::KeyTerm(int cell, bool name_new, std::string& out) const {
  const int c = Find(cell);
  const Cell& t = cells_[U(c)];
  switch (t.kind) {
    case Term::Kind::kVariable:
      if (t.sym != kNone) {  // observation variables keep their identity
        out += 'v';
        KeyInt(out, t.sym);
      } else if (key_names_[U(c)] != kNone || name_new) {
        if (key_names_[U(c)] == kNone) key_names_[U(c)] = key_next_name_++;
        out += 's';
        KeyInt(out, key_names_[U(c)]);
      } else {
        out += '_';
      }
      return;
    case Term::Kind::kConstant:
      out += 'c';
      KeyInt(out, t.sym);
      return;
    case Term::Kind::kCompound:
      out += 'f';
      KeyInt(out, t.sym);
      KeyInt(out, t.n);
      for (int i = 0; i < t.n; ++i) KeyTerm(cell_args_[U(t.first + i)], name_new, out);
      return;
  }
}

void State::KeyGoal(const Goal& g, bool name_new, std::string& out) const {
  const Goal& root = g.group == kNone ? g : goals_[U(g.group)];
  const Goal& e = root.explained ? goals_[U(root.explainer)] : root;
  // Open: what its choices and bound depend on. Explained groups pay nothing and differ only in
  // the explanation (kept so that k-best explanations stay distinct). Other groups: what they pay
  // and what the dominance test of Choices reads.
  if (g.fate == Fate::kOpen) {
    out += 'o';
    KeyInt(out, static_cast<int>(g.mode));
    KeyDouble(out, g.cost);
    KeyInt(out, g.depth);
  } else if (root.explained) {
    out += 'e';
    KeyInt(out, e.fate == Fate::kProved ? e.fact : kNone);
    KeyInt(out, e.fate == Fate::kProved ? kNone : e.rule);
  } else {
    out += 'a';
    KeyInt(out, static_cast<int>(g.fate));
    KeyDouble(out, g.gmin);
    KeyDouble(out, g.cost);
    KeyInt(out, g.depth);
  }
  KeyInt(out, g.pred);
  for (int i = 0; i < g.n; ++i) KeyTerm(lit_args_[U(g.first + i)], name_new, out);
}

// Skolem terms are named in order of first appearance: the open goals in agenda order, then the
// groups sorted by their text with unnamed Skolem terms blank, then the inequalities. Ties in that
// order can give two isomorphic states different keys (a missed transposition), never the
// reverse: a key spells out every goal, group and inequality.
void State::CanonicalKey(std::string& out) const {
  out.clear();
  key_names_.assign(cells_.size(), kNone);
  key_next_name_ = 0;
  for (auto it = agenda_.rbegin(); it != agenda_.rend(); ++it) KeyGoal(goals_[U(*it)], true, out);
  key_items_.clear();
  for (int i = 0; i < static_cast<int>(goals_.size()); ++i) {
    const Goal& g = goals_[U(i)];
    if (g.group != i || !Decided(i)) continue;
    key_items_.emplace_back(std::string(), i);
    KeyGoal(g, false, key_items_.back().first);
  }
  std::sort(key_items_.begin(), key_items_.end());
  key_parts_.resize(key_items_.size());
  for (std::size_t k = 0; k < key_items_.size(); ++k) {
    key_parts_[k].clear();
    KeyGoal(goals_[U(key_items_[k].second)], true, key_parts_[k]);
  }
  std::sort(key_parts_.begin(), key_parts_.end());
  out += '|';
  for (std::size_t k = 0; k < key_parts_.size(); ++k) {
    // Two explained groups with one literal are one: a literal joining either pays nothing.
    if (k > 0 && key_parts_[k][0] == 'e' && key_parts_[k] == key_parts_[k - 1]) continue;
    out += key_parts_[k];
  }
  key_parts_.clear();
  for (const auto& [x, y] : neq_) {
    std::string a, b;
    KeyTerm(x, true, a);
    KeyTerm(y, true, b);
    if (b < a) std::swap(a, b);
    key_parts_.push_back(a + '=' + b);
  }
  std::sort(key_parts_.begin(), key_parts_.end());
  key_parts_.erase(std::unique(key_parts_.begin(), key_parts_.end()), key_parts_.end());
  out += '|';
  for (const std::string& part : key_parts_) out += part;
}

std::string State::Signature() const {
  std::string s;
  for (const Goal& g : goals_)
    s += fmt::format("{}:{}:{}:{};", static_cast<int>(g.fate), g.group, g.rule, g.fact);
  for (std::size_t c = 0; c < cells_.size(); ++c) s += fmt::format("{},", Find(static_cast<int>(c)));
  return s;
}

}  // namespace curio::abduction::internal
