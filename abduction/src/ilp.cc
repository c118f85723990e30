// SPDX-License-Identifier: MIT
// The ILP back-end (Inoue & Inui 2011; the formulation Henry and Phillip solve with lp_solve or
// Gurobi), here with GLPK: the potential proof graph to the depth limit, binary variables for
// literal inclusion (h), payment (r), backchaining (x), proof from a fact (p), unification of two
// literals (u) and equality of two terms (s); transitivity of s and acyclic explanations are added
// lazily as path and cycle cuts (cutting-plane inference, Inoue & Inui 2012).
#include "curio/abduction/ilp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <utility>

#include "curio/core/timer.h"
#include "engine.h"

#ifdef CURIO_HAVE_GLPK
#include <glpk.h>
#endif

namespace curio::abduction {

bool IlpAvailable() {
#ifdef CURIO_HAVE_GLPK
  return true;
#else
  return false;
#endif
}

Status IlpOptions::Validate() const {
  if (max_depth < 0 || max_depth > 64)
    return InvalidArgument(fmt::format("IlpOptions::max_depth = {}; must be in [0, 64]", max_depth));
  if (!(time_limit_s >= 0.0) || !std::isfinite(time_limit_s))
    return InvalidArgument(fmt::format("IlpOptions::time_limit_s = {}; must be >= 0", time_limit_s));
  if (max_rounds < 1)
    return InvalidArgument(fmt::format("IlpOptions::max_rounds = {}; must be >= 1", max_rounds));
  if (max_literals < 1)
    return InvalidArgument(
        fmt::format("IlpOptions::max_literals = {}; must be >= 1", max_literals));
  if (!(assertion_cost >= 0.0) || !std::isfinite(assertion_cost))
    return InvalidArgument(
        fmt::format("IlpOptions::assertion_cost = {}; must be >= 0", assertion_cost));
  return Status::Ok();
}

namespace internal {
namespace {

std::size_t U(int i) { return static_cast<std::size_t>(i); }

// A linear constraint lo <= sum coef * column <= hi (columns 0-based here).
struct Row {
  std::vector<std::pair<int, double>> terms;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};

struct Column {
  double lo = 0.0, hi = 1.0, obj = 0.0;
  bool integer = true;
};

struct Node {
  int pred = kNone;
  std::vector<int> args;  // term ids
  double cost = 0.0;
  int depth = 0;
  Mode mode = Mode::kAssume;
};

struct Explanation {  // a backchain (rule >= 0) or a proof from a fact (fact >= 0)
  int node = kNone;
  int rule = kNone;
  int fact = kNone;
  std::vector<int> antecedents;  // node ids
  std::vector<std::pair<int, int>> eq, neq;
};

class Model {
 public:
  Model(const Compiled& c, const IlpOptions& o) : c_(c), o_(o) {}

  Status Build() {
    CURIO_RETURN_IF_ERROR(CheckSupported());
    std::vector<int> obs_terms(c_.obs_var_names.size());
    for (std::size_t v = 0; v < obs_terms.size(); ++v)
      obs_terms[v] = NewTerm(kNone, c_.obs_var_names[v]);
    for (std::size_t i = 0; i < c_.obs.size(); ++i) {
      const CLit& l = c_.obs[i];
      std::vector<int> args;
      for (const CTerm& t : l.args) args.push_back(TermOf(t, obs_terms));
      if (l.eq) {
        obs_eq_.emplace_back(args[0], args[1]);
      } else if (l.neq) {
        obs_neq_.emplace_back(args[0], args[1]);
      } else {
        nodes_.push_back({l.pred, args, c_.obs_cost[i], 0, Mode::kAssume});
      }
    }
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      if (static_cast<std::int64_t>(nodes_.size()) > o_.max_literals)
        return ResourceExhausted(fmt::format("ILP: the potential proof graph has more than {} "
                                             "literals (IlpOptions::max_literals)",
                                             o_.max_literals));
      Expand(static_cast<int>(n));
    }
    Formulate();
    return Status::Ok();
  }

  std::vector<Column> cols;
  std::vector<Row> rows;
  std::size_t literal_count() const { return nodes_.size(); }
  int backchain_count() const {
    return static_cast<int>(std::count_if(expl_.begin(), expl_.end(),
                                          [](const Explanation& e) { return e.rule != kNone; }));
  }

  // Path cuts for the transitivity of term equality: for every s column whose two terms the
  // solution's s = 1 edges connect but which is 0, and for every two distinct constants so
  // connected, sum_{path} s - s_xy <= |path| - 1 (resp. sum_{path} s <= |path| - 1).
  int AddTransitivityCuts(const std::vector<double>& x) {
    const int nt = static_cast<int>(term_const_.size());
    std::vector<std::vector<std::pair<int, int>>> adj(U(nt));  // (neighbour, column)
    for (const auto& [pair, col] : s_cols_)
      if (x[U(col)] > 0.5) {
        adj[U(pair.first)].emplace_back(pair.second, col);
        adj[U(pair.second)].emplace_back(pair.first, col);
      }
    auto path = [&](int from, int to) {
      std::vector<int> via(U(nt), -2), col_in(U(nt), kNone);
      std::queue<int> q;
      q.push(from);
      via[U(from)] = -1;
      while (!q.empty()) {
        const int t = q.front();
        q.pop();
        if (t == to) break;
        for (const auto& [nb, col] : adj[U(t)])
          if (via[U(nb)] == -2) {
            via[U(nb)] = t;
            col_in[U(nb)] = col;
            q.push(nb);
          }
      }
      std::vector<int> cols_on_path;
      if (via[U(to)] == -2) return cols_on_path;
      for (int t = to; t != from; t = via[U(t)]) cols_on_path.push_back(col_in[U(t)]);
      return cols_on_path;
    };
    int added = 0;
    for (const auto& [pair, col] : s_cols_) {
      if (x[U(col)] > 0.5) continue;
      const std::vector<int> p = path(pair.first, pair.second);
      if (p.empty()) continue;
      Row r;
      for (int pc : p) r.terms.emplace_back(pc, 1.0);
      r.terms.emplace_back(col, -1.0);
      r.hi = static_cast<double>(p.size()) - 1.0;
      rows.push_back(std::move(r));
      ++added;
    }
    std::vector<int> consts;
    for (int t = 0; t < nt; ++t)
      if (term_const_[U(t)] != kNone) consts.push_back(t);
    for (std::size_t a = 0; a < consts.size(); ++a)
      for (std::size_t b = a + 1; b < consts.size(); ++b) {
        const std::vector<int> p = path(consts[a], consts[b]);
        if (p.empty()) continue;
        Row r;
        for (int pc : p) r.terms.emplace_back(pc, 1.0);
        r.hi = static_cast<double>(p.size()) - 1.0;
        rows.push_back(std::move(r));
        ++added;
      }
    return added;
  }

  // The literals that pay in solution x, their terms replaced by a representative of their
  // equality class (a constant when there is one, else the first term).
  std::vector<Literal> Assumed(const std::vector<double>& x) const {
    const int nt = static_cast<int>(term_const_.size());
    std::vector<int> rep(U(nt));
    std::iota(rep.begin(), rep.end(), 0);
    auto find = [&](int t) {
      while (rep[U(t)] != t) t = rep[U(t)] = rep[U(rep[U(t)])];
      return t;
    };
    for (const auto& [pair, col] : s_cols_)
      if (x[U(col)] > 0.5) {
        int a = find(pair.first);
        int b = find(pair.second);
        if (a == b) continue;
        if (term_const_[U(a)] != kNone) std::swap(a, b);  // keep a constant as representative
        if (term_const_[U(a)] == kNone && term_const_[U(b)] == kNone && b > a) std::swap(a, b);
        rep[U(a)] = b;
      }
    std::vector<Literal> out;
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      if (x[U(r_col_[n])] < 0.5) continue;
      Literal l;
      l.predicate = c_.pred_names[U(nodes_[n].pred)];
      for (int t : nodes_[n].args) {
        const int r = find(t);
        l.args.push_back(term_const_[U(r)] != kNone ? Term::Const(c_.symbols[U(term_const_[U(r)])])
                                                    : Term::Var(term_name_[U(r)]));
      }
      out.push_back(std::move(l));
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  Status CheckSupported() const {
    if (!c_.negative.empty())
      return Unsupported("ILP back-end: negative facts are not supported");
    auto compound = [](const CLit& l) {
      return std::any_of(l.args.begin(), l.args.end(),
                         [](const CTerm& t) { return t.kind == Term::Kind::kCompound; });
    };
    for (const CLit& l : c_.obs)
      if (compound(l)) return Unsupported("ILP back-end: compound terms are not supported");
    for (const CLit& l : c_.facts)
      if (compound(l)) return Unsupported("ILP back-end: compound terms are not supported");
    for (const Compiled::CExcl& x : c_.exclusions)
      if (compound(x.a) || compound(x.b))
        return Unsupported("ILP back-end: compound terms are not supported");
    for (const CRule& r : c_.rules) {
      if (compound(r.head))
        return Unsupported(fmt::format("ILP back-end: rule \"{}\": compound terms are not "
                                       "supported",
                                       r.name));
      for (const CAnte& a : r.body) {
        if (compound(a.lit))
          return Unsupported(fmt::format("ILP back-end: rule \"{}\": compound terms are not "
                                         "supported",
                                         r.name));
      }
    }
    return Status::Ok();
  }

  int NewTerm(int sym, std::string name) {
    term_const_.push_back(sym);
    term_name_.push_back(std::move(name));
    return static_cast<int>(term_const_.size()) - 1;
  }
  int ConstTerm(int sym) {
    auto [it, inserted] = const_terms_.emplace(sym, kNone);
    if (inserted) it->second = NewTerm(sym, c_.symbols[U(sym)]);
    return it->second;
  }
  // A compiled term (no compounds: CheckSupported) under `vars` (rule or observation variables;
  // unbound ones become fresh Skolem terms).
  int TermOf(const CTerm& t, std::vector<int>& vars) {
    if (t.kind == Term::Kind::kConstant) return ConstTerm(t.sym);
    int& v = vars[U(t.var)];
    if (v == kNone) v = NewTerm(kNone, fmt::format("_sk{}", term_const_.size()));
    return v;
  }
  bool DistinctConstants(int a, int b) const {
    return a != b && term_const_[U(a)] != kNone && term_const_[U(b)] != kNone;
  }
  // Adds the condition "term a = term b" to `eq`; false when it can never hold.
  bool Require(int a, int b, std::vector<std::pair<int, int>>& eq) const {
    if (a == b) return true;
    if (DistinctConstants(a, b)) return false;
    eq.emplace_back(a, b);
    return true;
  }

  void Expand(int n) {
    const Node node = nodes_[U(n)];
    for (int f : c_.facts_by_pred[U(node.pred)]) {
      Explanation e;
      e.node = n;
      e.fact = f;
      bool ok = true;
      for (std::size_t k = 0; k < node.args.size() && ok; ++k)
        ok = Require(node.args[k], ConstTerm(c_.facts[U(f)].args[k].sym), e.eq);
      if (ok) expl_.push_back(std::move(e));
    }
    if (node.mode != Mode::kAssume || node.depth >= o_.max_depth) return;
    for (int ri : c_.rules_by_pred[U(node.pred)]) {
      const CRule& rule = c_.rules[U(ri)];
      Explanation e;
      e.node = n;
      e.rule = ri;
      std::vector<int> vars(U(rule.num_vars), kNone);
      bool ok = true;
      for (std::size_t k = 0; k < node.args.size() && ok; ++k) {
        const CTerm& h = rule.head.args[k];
        if (h.kind == Term::Kind::kVariable && vars[U(h.var)] == kNone) {
          vars[U(h.var)] = node.args[k];
        } else {
          ok = Require(node.args[k], TermOf(h, vars), e.eq);
        }
      }
      std::vector<Node> antecedents;
      for (std::size_t k = 0; k < rule.body.size() && ok; ++k) {
        const CAnte& a = rule.body[k];
        std::vector<int> args;
        for (const CTerm& t : a.lit.args) args.push_back(TermOf(t, vars));
        if (a.lit.eq) {
          ok = Require(args[0], args[1], e.eq);
        } else if (a.lit.neq) {
          ok = args[0] != args[1];
          if (ok && !DistinctConstants(args[0], args[1])) e.neq.emplace_back(args[0], args[1]);
        } else {
          // The search's costs: fixed, else the hole cost of an assertion, else w * cost.
          antecedents.push_back({a.lit.pred, std::move(args),
                                 a.fixed_cost                ? *a.fixed_cost
                                 : a.mode == Mode::kAssert ? o_.assertion_cost
                                                             : a.weight * node.cost,
                                 node.depth + 1, a.mode});
        }
      }
      if (!ok) continue;
      for (Node& a : antecedents) {
        e.antecedents.push_back(static_cast<int>(nodes_.size()));
        nodes_.push_back(std::move(a));
      }
      expl_.push_back(std::move(e));
    }
  }

  int AddCol(Column c) {
    cols.push_back(c);
    return static_cast<int>(cols.size()) - 1;
  }
  // The column of s_ab (term equality), created on first use.
  int S(int a, int b) {
    if (a > b) std::swap(a, b);
    auto [it, inserted] = s_cols_.emplace(std::make_pair(a, b), kNone);
    if (inserted) it->second = AddCol({0.0, DistinctConstants(a, b) ? 0.0 : 1.0, 0.0, true});
    return it->second;
  }
  void AddRow(std::vector<std::pair<int, double>> terms, double lo, double hi) {
    rows.push_back({std::move(terms), lo, hi});
  }

  // Literal pairs that could be unified: same predicate, no two distinct constants in one place.
  bool Unifiable(const Node& a, const Node& b) const {
    if (a.pred != b.pred) return false;
    for (std::size_t k = 0; k < a.args.size(); ++k)
      if (DistinctConstants(a.args[k], b.args[k])) return false;
    return true;
  }

  // Binds pattern `p` to node `n`; appends the equalities it needs. False on a clash.
  bool Match(const Node& n, const CLit& p, std::vector<int>& bound,
             std::vector<std::pair<int, int>>& eq) {
    if (n.pred != p.pred) return false;
    for (std::size_t k = 0; k < n.args.size(); ++k) {
      const CTerm& t = p.args[k];
      if (t.kind == Term::Kind::kVariable && bound[U(t.var)] == kNone) {
        bound[U(t.var)] = n.args[k];
        continue;
      }
      const int want = t.kind == Term::Kind::kVariable ? bound[U(t.var)] : ConstTerm(t.sym);
      if (!Require(n.args[k], want, eq)) return false;
    }
    return true;
  }

 public:
  // Explanations must be acyclic (docs/abduction.md; a literal may not be factored with a group
  // its own explanation depends on). Checked lazily: the factoring groups of solution x are the
  // components of its u = 1 pairs; a cycle of backchain edges between groups gives the cut
  // sum x_b + sum u <= count - 1 over the backchains and unifications that close it.
  int AddCycleCuts(const std::vector<double>& x) {
    const int nn = static_cast<int>(nodes_.size());
    std::vector<std::vector<std::pair<int, int>>> same(U(nn));  // (node, u column)
    for (const UCol& u : u_cols_)
      if (x[U(u.col)] > 0.5) {
        same[U(u.i)].emplace_back(u.j, u.col);
        same[U(u.j)].emplace_back(u.i, u.col);
      }
    std::vector<int> comp(U(nn), kNone);
    for (int n = 0; n < nn; ++n) {
      if (comp[U(n)] != kNone) continue;
      std::vector<int> stack{n};
      comp[U(n)] = n;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (const auto& [w, col] : same[U(v)])
          if (comp[U(w)] == kNone) {
            comp[U(w)] = n;
            stack.push_back(w);
          }
      }
    }
    // The u columns on a path between two nodes of one group.
    auto u_path = [&](int from, int to) {
      std::vector<int> via(U(nn), -2), col_in(U(nn), kNone), cols_on_path;
      std::queue<int> q;
      q.push(from);
      via[U(from)] = -1;
      while (!q.empty() && via[U(to)] == -2) {
        const int v = q.front();
        q.pop();
        for (const auto& [w, col] : same[U(v)])
          if (via[U(w)] == -2) {
            via[U(w)] = v;
            col_in[U(w)] = col;
            q.push(w);
          }
      }
      for (int v = to; v != from; v = via[U(v)]) cols_on_path.push_back(col_in[U(v)]);
      return cols_on_path;
    };
    // Group graph edges: (parent group -> antecedent group) for each active backchain.
    struct Edge {
      int parent, antecedent, col;
    };
    std::vector<std::vector<Edge>> out(U(nn));
    for (std::size_t e = 0; e < expl_.size(); ++e)
      if (x[U(expl_col_[e])] > 0.5)
        for (int a : expl_[e].antecedents)
          out[U(comp[U(expl_[e].node)])].push_back({expl_[e].node, a, expl_col_[e]});
    std::vector<int> state(U(nn), 0);
    std::vector<Edge> path;  // edges of the current DFS path
    std::vector<std::pair<int, std::size_t>> stack;
    int added = 0;
    for (int g0 = 0; g0 < nn && added == 0; ++g0) {
      if (comp[U(g0)] != g0 || state[U(g0)] != 0) continue;
      stack.emplace_back(g0, 0);
      state[U(g0)] = 1;
      while (!stack.empty() && added == 0) {
        auto& [g, k] = stack.back();
        if (k < out[U(g)].size()) {
          const Edge ed = out[U(g)][k++];
          const int h = comp[U(ed.antecedent)];
          if (state[U(h)] == 0) {
            state[U(h)] = 1;
            path.push_back(ed);
            stack.emplace_back(h, 0);
          } else if (state[U(h)] == 1) {  // a cycle: the path from h to g, then ed
            std::size_t first = 0;
            while (first < path.size() && comp[U(path[first].parent)] != h) ++first;
            std::vector<Edge> cyc(path.begin() + static_cast<std::ptrdiff_t>(first), path.end());
            cyc.push_back(ed);
            Row r;
            for (std::size_t c = 0; c < cyc.size(); ++c) {
              r.terms.emplace_back(cyc[c].col, 1.0);
              const int next_parent = cyc[(c + 1) % cyc.size()].parent;
              for (int col : u_path(cyc[c].antecedent, next_parent)) r.terms.emplace_back(col, 1.0);
            }
            r.hi = static_cast<double>(r.terms.size()) - 1.0;
            rows.push_back(std::move(r));
            ++added;
          }
        } else {
          state[U(g)] = 2;
          stack.pop_back();
          if (!path.empty()) path.pop_back();
        }
      }
      stack.clear();
      path.clear();
    }
    return added;
  }

 private:
  void Formulate() {
    const int nn = static_cast<int>(nodes_.size());
    h_col_.resize(U(nn));
    r_col_.resize(U(nn));
    for (int n = 0; n < nn; ++n) {
      const bool obs = nodes_[U(n)].depth == 0;
      h_col_[U(n)] = AddCol({obs ? 1.0 : 0.0, 1.0, 0.0, true});
      r_col_[U(n)] = AddCol({0.0, 1.0, nodes_[U(n)].cost, false});
    }
    std::vector<std::vector<int>> expl_of(U(nn));
    for (std::size_t e = 0; e < expl_.size(); ++e) {
      const Explanation& ex = expl_[e];
      const int x = AddCol({});
      expl_col_.push_back(x);
      expl_of[U(ex.node)].push_back(x);
      AddRow({{x, 1.0}, {h_col_[U(ex.node)], -1.0}}, -kInfinity, 0.0);  // x <= h
      for (const auto& [a, b] : ex.eq) AddRow({{S(a, b), 1.0}, {x, -1.0}}, 0.0, kInfinity);
      for (const auto& [a, b] : ex.neq) AddRow({{S(a, b), 1.0}, {x, 1.0}}, -kInfinity, 1.0);
      for (int a : ex.antecedents) {
        AddRow({{h_col_[U(a)], 1.0}, {x, -1.0}}, 0.0, 0.0);  // h_a = x
      }
    }
    for (const auto& [a, b] : obs_eq_) {
      const int s = S(a, b);
      cols[U(s)].lo = 1.0;
      if (cols[U(s)].hi < 1.0) infeasible_ = true;
    }
    for (const auto& [a, b] : obs_neq_) {
      if (a == b) infeasible_ = true;
      else cols[U(S(a, b))].hi = 0.0;
    }
    // e_n: the explanations of n; at most one; prove-mode literals need one.
    auto explained = [&](int n, double sign, std::vector<std::pair<int, double>>& terms) {
      for (int x : expl_of[U(n)]) terms.emplace_back(x, sign);
    };
    for (int n = 0; n < nn; ++n) {
      std::vector<std::pair<int, double>> t;
      explained(n, 1.0, t);
      if (t.size() > 1) AddRow(t, -kInfinity, 1.0);
      if (nodes_[U(n)].mode == Mode::kProve) {
        std::vector<std::pair<int, double>> need{{h_col_[U(n)], 1.0}};
        explained(n, -1.0, need);
        AddRow(need, -kInfinity, 0.0);
      }
    }
    // Unification of literal pairs and the payments: order by cost, then index; a literal pays
    // unless explained, unified with an earlier one in that order, or unified with an explained
    // later one.
    std::vector<int> order(U(nn));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return nodes_[U(a)].cost < nodes_[U(b)].cost;
    });
    std::vector<int> rank(U(nn));
    for (int k = 0; k < nn; ++k) rank[U(order[U(k)])] = k;
    std::vector<std::vector<std::pair<int, double>>> pay(U(nn));
    for (int n = 0; n < nn; ++n) {
      pay[U(n)] = {{r_col_[U(n)], 1.0}, {h_col_[U(n)], -1.0}};
      explained(n, 1.0, pay[U(n)]);
    }
    for (int i = 0; i < nn; ++i)
      for (int j = i + 1; j < nn; ++j) {
        if (!Unifiable(nodes_[U(i)], nodes_[U(j)])) continue;
        const int u = AddCol({});
        AddRow({{u, 1.0}, {h_col_[U(i)], -1.0}}, -kInfinity, 0.0);
        AddRow({{u, 1.0}, {h_col_[U(j)], -1.0}}, -kInfinity, 0.0);
        for (std::size_t k = 0; k < nodes_[U(i)].args.size(); ++k) {
          const int a = nodes_[U(i)].args[k];
          const int b = nodes_[U(j)].args[k];
          if (a != b) AddRow({{u, 1.0}, {S(a, b), -1.0}}, -kInfinity, 0.0);
        }
        // An assertion joins only an explained or asserted group, an assumption never joins an
        // assertion: a mixed pair unifies only when one of the two is explained.
        if ((nodes_[U(i)].mode == Mode::kAssert) != (nodes_[U(j)].mode == Mode::kAssert)) {
          std::vector<std::pair<int, double>> t{{u, 1.0}};
          explained(i, -1.0, t);
          explained(j, -1.0, t);
          AddRow(std::move(t), -kInfinity, 0.0);
        }
        u_cols_.push_back({i, j, u});
        const int first = rank[U(i)] < rank[U(j)] ? i : j;
        const int second = first == i ? j : i;
        pay[U(second)].emplace_back(u, 1.0);
        // w <= u, w <= e_second: `first` is relieved by an explained `second`.
        const int w = AddCol({0.0, 1.0, 0.0, false});
        AddRow({{w, 1.0}, {u, -1.0}}, -kInfinity, 0.0);
        std::vector<std::pair<int, double>> we{{w, 1.0}};
        explained(second, -1.0, we);
        AddRow(we, -kInfinity, 0.0);
        pay[U(first)].emplace_back(w, 1.0);
      }
    for (int n = 0; n < nn; ++n) AddRow(std::move(pay[U(n)]), 0.0, kInfinity);
    // xor: h_i + h_j + sum of the s the match needs <= 1 + K.
    for (const Compiled::CExcl& x : c_.exclusions)
      for (int i = 0; i < nn; ++i)
        for (int j = 0; j < nn; ++j) {
          if (i == j) continue;
          std::vector<int> bound(U(x.num_vars), kNone);
          std::vector<std::pair<int, int>> eq;
          if (!Match(nodes_[U(i)], x.a, bound, eq) || !Match(nodes_[U(j)], x.b, bound, eq))
            continue;
          std::vector<std::pair<int, double>> t{{h_col_[U(i)], 1.0}, {h_col_[U(j)], 1.0}};
          for (const auto& [a, b] : eq) t.emplace_back(S(a, b), 1.0);
          AddRow(std::move(t), -kInfinity, 1.0 + static_cast<double>(eq.size()));
        }
  }

 public:
  bool infeasible() const { return infeasible_; }

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const Compiled& c_;
  const IlpOptions& o_;
  std::vector<int> term_const_;  // constant symbol, or kNone for variables
  std::vector<std::string> term_name_;
  std::map<int, int> const_terms_;
  std::vector<Node> nodes_;
  std::vector<Explanation> expl_;
  std::vector<std::pair<int, int>> obs_eq_, obs_neq_;
  std::vector<int> h_col_, r_col_, expl_col_;
  struct UCol {
    int i, j, col;
  };
  std::vector<UCol> u_cols_;
  std::map<std::pair<int, int>, int> s_cols_;
  bool infeasible_ = false;
};

#ifdef CURIO_HAVE_GLPK
// Adds the rows of the model that are not yet in the GLPK problem.
struct Lazy {
  Model* model;
  glp_prob* lp;
  std::size_t rows_in_lp;
  int cuts;

  void Flush() {
    if (model->rows.size() <= rows_in_lp) return;
    const int first = glp_add_rows(lp, static_cast<int>(model->rows.size() - rows_in_lp));
    std::vector<int> ind;
    std::vector<double> val;
    for (std::size_t k = rows_in_lp; k < model->rows.size(); ++k) {
      const Row& r = model->rows[k];
      const int i = first + static_cast<int>(k - rows_in_lp);
      const bool lo = std::isfinite(r.lo);
      const bool hi = std::isfinite(r.hi);
      glp_set_row_bnds(lp, i, lo && hi ? (r.lo == r.hi ? GLP_FX : GLP_DB) : lo ? GLP_LO : GLP_UP,
                       lo ? r.lo : 0.0, hi ? r.hi : 0.0);
      ind.assign(1, 0);
      val.assign(1, 0.0);
      for (const auto& [col, coef] : r.terms) {
        ind.push_back(col + 1);
        val.push_back(coef);
      }
      glp_set_mat_row(lp, i, static_cast<int>(r.terms.size()), ind.data(), val.data());
    }
    rows_in_lp = model->rows.size();
  }
};
#endif

}  // namespace
}  // namespace internal

Result<IlpResult> SolveIlp(const IlpOptions& options, const KnowledgeBase& kb,
                           const Problem& problem) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  CURIO_RETURN_IF_ERROR(kb.Validate());
#ifndef CURIO_HAVE_GLPK
  (void)problem;
  return Unsupported("the ILP back-end needs GLPK: curio was built without it (install "
                     "libglpk-dev and reconfigure with -DCURIO_ABDUCTION_GLPK=ON)");
#else
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(internal::Compiled compiled,
                         internal::Compile(kb, problem, options.max_depth));
  internal::Model model(compiled, options);
  CURIO_RETURN_IF_ERROR(model.Build());
  IlpResult out;
  out.literals = static_cast<int>(model.literal_count());
  out.backchains = model.backchain_count();
  if (model.infeasible()) {
    out.cost = std::numeric_limits<double>::infinity();
    out.optimal = true;
    out.seconds = timer.ElapsedSeconds();
    return out;
  }
  glp_term_out(GLP_OFF);
  std::vector<double> x;
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  const int ncols = static_cast<int>(model.cols.size());
  glp_add_cols(lp, ncols);
  for (int j = 0; j < ncols; ++j) {
    const internal::Column& c = model.cols[static_cast<std::size_t>(j)];
    glp_set_col_bnds(lp, j + 1, c.lo == c.hi ? GLP_FX : GLP_DB, c.lo, c.hi);
    glp_set_col_kind(lp, j + 1, c.integer ? GLP_IV : GLP_CV);
    glp_set_obj_coef(lp, j + 1, c.obj);
  }
  internal::Lazy lazy{&model, lp, 0, 0};
  Status status = Status::Ok();
  for (int round = 0; round < options.max_rounds; ++round) {
    lazy.Flush();
    // Each round solves from scratch with the cuts found so far (GLPK's presolve does not keep
    // the problem's columns in a callback, and solving without it was measured slower).
    glp_iocp parm;
    glp_init_iocp(&parm);
    parm.presolve = GLP_ON;
    parm.msg_lev = GLP_MSG_OFF;
    if (options.time_limit_s > 0.0) {
      const double left = options.time_limit_s - timer.ElapsedSeconds();
      parm.tm_lim = std::max(1, static_cast<int>(left * 1000.0));
    }
    const int ret = glp_intopt(lp, &parm);
    ++out.rounds;
    const int st = glp_mip_status(lp);
    if (st == GLP_NOFEAS) {
      out.cost = std::numeric_limits<double>::infinity();
      out.optimal = true;
      break;
    }
    if (st != GLP_OPT && st != GLP_FEAS) {
      status = ret == GLP_ETMLIM ? DeadlineExceeded("ILP: GLPK found no solution within the time "
                                                    "limit")
                                 : Internal(fmt::format("ILP: GLPK returned {}", ret));
      break;
    }
    x.resize(static_cast<std::size_t>(ncols));
    for (int j = 0; j < ncols; ++j) x[static_cast<std::size_t>(j)] = glp_mip_col_val(lp, j + 1);
    out.cost = glp_mip_obj_val(lp);
    out.optimal = st == GLP_OPT;
    int cuts = model.AddTransitivityCuts(x);
    if (cuts == 0) cuts = model.AddCycleCuts(x);
    lazy.cuts += cuts;
    if (cuts == 0) {
      out.assumed = model.Assumed(x);
      break;
    }
    if (round + 1 == options.max_rounds) out.optimal = false;
  }
  out.cuts = lazy.cuts;
  out.constraints = static_cast<int>(lazy.rows_in_lp);
  out.variables = ncols;
  glp_delete_prob(lp);
  CURIO_RETURN_IF_ERROR(status);
  out.seconds = timer.ElapsedSeconds();
  return out;
#endif
}

}  // namespace curio::abduction
