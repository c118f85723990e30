// SPDX-License-Identifier: MIT
// The partial-proof state: terms in a union-find with an undo trail, goals with their fates, and
// the factoring groups (Hobbs et al. 1993 §4; Stickel 1991 §3).
#include <fmt/format.h>

#include <algorithm>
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

bool State::NeqHolds() const {
  for (const auto& [x, y] : neq_)
    if (Equal(x, y)) return false;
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
  for (int i = static_cast<int>(goals_.size()) - 1; i >= 0; --i) agenda_.push_back(i);
  return NeqHolds();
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
      if (assertion_group) continue;
      out.push_back({ChoiceKind::kJoin, i, kNone, 0.0});
      if (!r.explained && can_backchain)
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
  return ok && NeqHolds();
}

// Admissible bound = (a) + (b) + (c):
//  (a) leaf predicates (no rules, no facts): every literal must end in a group that pays its
//      minimum member cost. Literals with different constants at one argument position can never
//      be factored, so each constant value needs its own group: sum over values of the cheapest
//      literal that could join (same constant or a variable there), capped by the cheapest
//      literal of that predicate a remaining goal could still create (F_p).
//  (b) groups of other predicates pay, unless a remaining goal could still join them.
//  (c) remaining goals of other predicates that nothing can factor with pay at least
//      cost × lbw (the cheapest unshared explanation).
double State::LowerBound() const {
  const int d1 = c_.max_depth + 1;
  const std::size_t w = U(c_.words);
  const std::size_t pc = U(c_.PredCount());
  const double inf = std::numeric_limits<double>::infinity();
  scratch_once_.assign(w, 0);
  scratch_twice_.assign(w, 0);
  scratch_future_.assign(pc, inf);
  auto bit = [](const std::vector<std::uint64_t>& s, int p) {
    return ((s[U(p / 64)] >> (p % 64)) & 1U) != 0;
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
  for (int j : agenda_) {
    const Goal& g = goals_[U(j)];
    const int r = g.mode == Mode::kAssume ? std::max(0, c_.max_depth - g.depth) : 0;
    const auto& set = c_.reach[U(g.pred * d1 + r)];
    for (std::size_t k = 0; k < w; ++k) {
      scratch_twice_[k] |= scratch_once_[k] & set[k];
      scratch_once_[k] |= set[k];
    }
    if (r >= 1) {
      const double* row = c_.mm.data() + U(g.pred * d1 + r) * pc;
      for (std::size_t p = 0; p < pc; ++p)
        if (row[p] < inf) scratch_future_[p] = std::min(scratch_future_[p], g.cost * row[p]);
    }
  }
  double lb = 0.0;
  scratch_group_.assign(w, 0);
  for (int i = 0; i < n; ++i) {
    const Goal& r = goals_[U(i)];
    if (r.group != i || !Decided(i)) continue;
    scratch_group_[U(r.pred / 64)] |= std::uint64_t{1} << (r.pred % 64);
    if (c_.leaf[U(r.pred)] && r.fate != Fate::kAsserted) continue;  // counted in (a)
    if (!r.explained && !bit(scratch_once_, r.pred)) lb += r.gmin;     // (b)
  }
  for (int j : agenda_) {  // (c)
    const Goal& g = goals_[U(j)];
    if (g.mode == Mode::kProve) continue;
    if (c_.leaf[U(g.pred)] && g.mode == Mode::kAssume) continue;
    if (g.mode == Mode::kAssume && c_.facts_by_pred[U(g.pred)].empty()) {
      lb += ShareBound(j, scratch_twice_);
      continue;
    }
    if (!c_.facts_by_pred[U(g.pred)].empty() || bit(scratch_group_, g.pred) ||
        bit(scratch_twice_, g.pred))
      continue;
    if (g.mode == Mode::kAssert) {
      lb += g.cost;
      continue;
    }
    const int r = std::max(0, c_.max_depth - g.depth);
    lb += g.cost * c_.lbw[U(g.pred)][U(r)];
  }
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
    const double future = std::min(scratch_future_[U(pred)], c_.fixed_min[U(pred)]);
    double all_min = future;
    for (std::size_t k = s; k < e; ++k) all_min = std::min(all_min, goals_[U(scratch_leaf_[k])].cost);
    double best = all_min;  // at least one group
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
  return lb;
}

bool State::Unifiable(int a, int b) const {
  a = Find(a);
  b = Find(b);
  const Cell& ca = cells_[U(a)];
  const Cell& cb = cells_[U(b)];
  if (ca.kind == Term::Kind::kConstant && cb.kind == Term::Kind::kConstant) return ca.sym == cb.sym;
  return true;
}

// Class-share bound for an open goal g of a predicate with rules (no facts). Its fate is one of:
//  - assume: pays g.cost, unless another literal could factor with it (then 0);
//  - join an earlier group: 0;
//  - backchain on rule R: each antecedent of a leaf predicate whose argument `pos` is bound to a
//    constant k of g lands in the class (pred, pos, k). A class with no current literal that
//    could join it will pay at least the cheapest cost any producer could give it; the m goals
//    that could produce it share that payment, so each is charged 1/m of it (sum <= the pay).
// The bound is the minimum over the fates (Hobbs et al. 1993 cost semantics; admissible).
double State::ShareBound(int j, const std::vector<std::uint64_t>& twice) const {
  const Goal& g = goals_[U(j)];
  const int d1 = c_.max_depth + 1;
  const std::size_t pc = U(c_.PredCount());
  auto bit = [](const std::vector<std::uint64_t>& s, int p) {
    return ((s[U(p / 64)] >> (p % 64)) & 1U) != 0;
  };
  // assume / join
  bool sharable = bit(twice, g.pred);
  for (int bi = by_pred_start_[U(g.pred)]; bi < by_pred_start_[U(g.pred) + 1] && !sharable; ++bi) {
    const int i = by_pred_items_[U(bi)];
    if (i == j) continue;
    const Goal& o = goals_[U(i)];
    if (o.mode == Mode::kProve) continue;
    bool ok = true;
    for (int a = 0; a < g.n && ok; ++a)
      ok = Unifiable(lit_args_[U(g.first + a)], lit_args_[U(o.first + a)]);
    sharable = ok;
  }
  double best = sharable ? 0.0 : g.cost;
  if (best == 0.0 || g.depth >= c_.max_depth) return best;
  for (int ri : c_.rules_by_pred[U(g.pred)]) {
    const CRule& rule = c_.rules[U(ri)];
    // The head must be unifiable with g (constants of the head against g's).
    bool head_ok = true;
    for (int a = 0; a < g.n && head_ok; ++a) {
      const CTerm& h = rule.head.args[U(a)];
      if (h.kind != Term::Kind::kConstant) continue;
      const int t = Find(lit_args_[U(g.first + a)]);
      head_ok = cells_[U(t)].kind != Term::Kind::kConstant || cells_[U(t)].sym == h.sym;
    }
    if (!head_ok) continue;
    double sum = 0.0;
    for (std::size_t b = 0; b < rule.body.size(); ++b) {
      const CAnte& ante = rule.body[b];
      const int q = ante.lit.pred;
      if (q == kNone || !c_.leaf[U(q)] || ante.mode != Mode::kAssume || ante.fixed_cost) continue;
      // The class is (q, pos, k) when the antecedent's argument pos is bound to g's constant k,
      // otherwise every literal of q (one group at least).
      const auto [pos, hp] = rule.body_key[b];
      int k = kNone;
      if (pos != kNone) {
        const int kc = Find(lit_args_[U(g.first + hp)]);
        if (cells_[U(kc)].kind == Term::Kind::kConstant) k = cells_[U(kc)].sym;
      }
      // A current literal of q that could be in the class: then the class is counted in (a).
      bool current = false;
      for (int bi = by_pred_start_[U(q)]; bi < by_pred_start_[U(q) + 1] && !current; ++bi) {
        const Goal& o = goals_[U(by_pred_items_[U(bi)])];
        if (k == kNone) {
          current = true;
          break;
        }
        const Cell& cell = cells_[U(Find(lit_args_[U(o.first + pos)]))];
        current = cell.kind != Term::Kind::kConstant || cell.sym == k;
      }
      if (current) continue;
      // Producers: open goals that can reach q (and, for a keyed class, mention k or a variable).
      int m = 0;
      double cheapest = std::numeric_limits<double>::infinity();
      for (int i : agenda_) {
        const Goal& o = goals_[U(i)];
        if (o.mode != Mode::kAssume) continue;
        const int r = std::max(0, c_.max_depth - o.depth);
        if (r < 1) continue;
        const double mult = c_.mm[U(o.pred * d1 + r) * pc + U(q)];
        if (!(mult < std::numeric_limits<double>::infinity())) continue;
        bool mentions = k == kNone;
        for (int a = 0; a < o.n && !mentions; ++a) {
          const Cell& cell = cells_[U(Find(lit_args_[U(o.first + a)]))];
          mentions = cell.kind != Term::Kind::kConstant || cell.sym == k;
        }
        if (!mentions) continue;
        ++m;
        cheapest = std::min(cheapest, o.cost * mult);
      }
      if (m > 0) sum += cheapest / m;
    }
    best = std::min(best, sum);
    if (best == 0.0) break;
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
        node.fate = ProofNode::Fate::kAsserted;
        p.open_assertions.push_back({node.literal, g.gmin, i});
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

std::string State::Signature() const {
  std::string s;
  for (const Goal& g : goals_)
    s += fmt::format("{}:{}:{}:{};", static_cast<int>(g.fate), g.group, g.rule, g.fact);
  for (std::size_t c = 0; c < cells_.size(); ++c) s += fmt::format("{},", Find(static_cast<int>(c)));
  return s;
}

}  // namespace curio::abduction::internal
