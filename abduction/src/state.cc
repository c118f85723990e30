// SPDX-License-Identifier: MIT
// The partial-proof state: terms in a union-find with an undo trail, goals with their fates, and
// the factoring groups (Hobbs et al. 1993 §4; Stickel 1991 §3).
#include <fmt/format.h>

#include <algorithm>
#include <limits>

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
  next_ = m.next;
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
  return NeqHolds();
}

void State::Choices(const AbductionOptions& o, std::vector<Choice>& out) const {
  out.clear();
  const Goal& g = goals_[U(next_)];
  for (int f : c_.facts_by_pred[U(g.pred)]) out.push_back({ChoiceKind::kFact, f, kNone, 0.0});
  if (g.mode == Mode::kProve) return;
  const bool can_backchain = g.mode == Mode::kAssume && g.depth < o.max_depth;
  const std::vector<int>& rules = c_.rules_by_pred[U(g.pred)];
  for (int i = 0; i < next_; ++i) {
    const Goal& r = goals_[U(i)];
    if (r.pred != g.pred || r.group != i) continue;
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
    for (int x = 0; x < next_; ++x) {
      const Goal& g = goals_[U(x)];
      if (g.parent == kNone || g.group == kNone || goals_[U(g.parent)].group != grp) continue;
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
  const int gi = next_;
  ++next_;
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

double State::LowerBound() const {
  const int p_count = c_.PredCount();
  const int d1 = c_.max_depth + 1;
  const std::size_t w = U(c_.words);
  std::vector<std::uint64_t> once(w, 0), twice(w, 0);
  auto bit = [](const std::vector<std::uint64_t>& s, int p) {
    return ((s[U(p / 64)] >> (p % 64)) & 1U) != 0;
  };
  const int n = static_cast<int>(goals_.size());
  for (int j = next_; j < n; ++j) {
    const Goal& g = goals_[U(j)];
    const int r = g.mode == Mode::kAssume ? c_.max_depth - g.depth : 0;
    const auto& set = c_.reach[U(g.pred * d1 + std::max(r, 0))];
    for (std::size_t k = 0; k < w; ++k) {
      twice[k] |= once[k] & set[k];
      once[k] |= set[k];
    }
  }
  (void)p_count;
  double lb = g_;
  std::vector<std::uint64_t> has_group(w, 0);
  for (int i = 0; i < next_; ++i) {
    const Goal& r = goals_[U(i)];
    if (r.group != i) continue;
    has_group[U(r.pred / 64)] |= std::uint64_t{1} << (r.pred % 64);
    // A group a later literal may still join can become cheaper, or explained.
    if (!r.explained && bit(once, r.pred)) lb -= r.gmin;
  }
  for (int j = next_; j < n; ++j) {
    const Goal& g = goals_[U(j)];
    if (g.mode == Mode::kProve) continue;
    if (!c_.facts_by_pred[U(g.pred)].empty() || bit(has_group, g.pred) || bit(twice, g.pred))
      continue;
    if (g.mode == Mode::kAssert) {
      lb += g.cost;
      continue;
    }
    const int r = std::max(0, c_.max_depth - g.depth);
    lb += g.cost * c_.lbw[U(g.pred)][U(r)];
  }
  return std::max(lb, 0.0);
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
  p.cost = g_;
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
