// SPDX-License-Identifier: MIT
#include "problem.h"

#include <algorithm>
#include <fmt/format.h>
#include <numeric>
#include <unordered_map>

namespace curio::mln::internal {

void Problem::BuildOccurrences() {
  ostart.assign(static_cast<std::size_t>(2 * n + 1), 0);
  for (int l : lits) ++ostart[static_cast<std::size_t>(l) + 1];
  for (std::size_t i = 1; i < ostart.size(); ++i) ostart[i] += ostart[i - 1];
  occ.assign(lits.size(), 0);
  std::vector<int> fill(ostart.begin(), ostart.end() - 1);
  for (int c = 0; c < num_clauses(); ++c)
    for (int k = cstart[static_cast<std::size_t>(c)]; k < cstart[static_cast<std::size_t>(c) + 1]; ++k)
      occ[static_cast<std::size_t>(fill[static_cast<std::size_t>(lits[static_cast<std::size_t>(k)])]++)] = c;
  atom_block.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t b = 0; b < blocks.size(); ++b)
    for (int a : blocks[b]) atom_block[static_cast<std::size_t>(a)] = static_cast<int>(b);
}

namespace {
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[static_cast<std::size_t>(a)] = b;
  }
};
}  // namespace

Result<std::vector<Problem>> Decompose(const GroundNetwork& net, std::vector<std::int8_t>& values,
                                       int* fixed_by_propagation, int* live_clauses,
                                       std::vector<int>* absorbed_clauses) {
  const int na = net.num_atoms();
  const int nc = net.num_clauses();
  auto cb = [&](int c) { return net.clause_start[static_cast<std::size_t>(c)]; };
  auto ce = [&](int c) { return net.clause_start[static_cast<std::size_t>(c) + 1]; };
  auto lit_value = [&](int l) {  // 1 true, 0 false, -1 unknown
    const int v = values[static_cast<std::size_t>(LitAtom(l))];
    if (v < 0) return -1;
    return (v == 1) != LitNegated(l) ? 1 : 0;
  };
  // ---- unit propagation over hard clauses and blocks ----
  std::vector<std::vector<int>> atom_items(static_cast<std::size_t>(na));
  std::vector<int> work;
  for (int c = 0; c < nc; ++c) {
    if (!net.hard[static_cast<std::size_t>(c)]) continue;
    for (int k = cb(c); k < ce(c); ++k) atom_items[static_cast<std::size_t>(LitAtom(net.lits[static_cast<std::size_t>(k)]))].push_back(c);
    work.push_back(c);
  }
  for (std::size_t b = 0; b < net.blocks.size(); ++b) {
    for (int a : net.blocks[b]) atom_items[static_cast<std::size_t>(a)].push_back(-1 - static_cast<int>(b));
    work.push_back(-1 - static_cast<int>(b));
  }
  int fixed = 0;
  auto set = [&](int a, int v) {
    values[static_cast<std::size_t>(a)] = static_cast<std::int8_t>(v);
    ++fixed;
    for (int item : atom_items[static_cast<std::size_t>(a)]) work.push_back(item);
  };
  while (!work.empty()) {
    const int item = work.back();
    work.pop_back();
    if (item >= 0) {
      int n_unknown = 0, last = -1;
      bool sat = false;
      for (int k = cb(item); k < ce(item) && !sat; ++k) {
        const int l = net.lits[static_cast<std::size_t>(k)];
        const int v = lit_value(l);
        if (v == 1) sat = true;
        else if (v < 0) { ++n_unknown; last = l; }
      }
      if (sat) continue;
      if (n_unknown == 0)
        return FailedPrecondition(fmt::format("hard constraints are unsatisfiable: ground clause {} "
                                              "cannot be satisfied given the evidence", item));
      if (n_unknown == 1) set(LitAtom(last), LitNegated(last) ? 0 : 1);
    } else {
      const auto& block = net.blocks[static_cast<std::size_t>(-1 - item)];
      int n_true = 0, n_unknown = 0, last = -1;
      for (int a : block) {
        const int v = values[static_cast<std::size_t>(a)];
        if (v == 1) ++n_true;
        else if (v < 0) { ++n_unknown; last = a; }
      }
      if (n_true > 1)
        return FailedPrecondition(fmt::format("hard constraints are unsatisfiable: block {} has {} true atoms",
                                              -1 - item, n_true));
      if (n_true == 1) {
        for (int a : block) if (values[static_cast<std::size_t>(a)] < 0) set(a, 0);
      } else if (n_unknown == 0) {
        return FailedPrecondition(fmt::format("hard constraints are unsatisfiable: block {} has no "
                                              "atom that can be true", -1 - item));
      } else if (n_unknown == 1) {
        set(last, 1);
      }
    }
  }
  if (fixed_by_propagation) *fixed_by_propagation = fixed;
  // ---- exactly-one sets written as clauses ----
  // A hard clause a1 v ... v ak of free positive literals whose atoms are pairwise excluded by
  // hard clauses !ai v !aj is the block {a1..ak} (EXIST x P(x) with P(x) ^ P(y) => x = y, the
  // binding_hard form): the samplers then swap and draw the block as one variable instead of
  // needing pair moves. The absorbed clauses are implied by the block.
  std::vector<char> absorbed(static_cast<std::size_t>(nc), 0);
  std::vector<std::vector<int>> blocks = net.blocks;
  {
    std::vector<char> in_block(static_cast<std::size_t>(na), 0);
    for (const auto& b : net.blocks) for (int a : b) in_block[static_cast<std::size_t>(a)] = 1;
    auto free_lits = [&](int c, std::vector<int>& out) {  // false if satisfied
      out.clear();
      for (int k = cb(c); k < ce(c); ++k) {
        const int l = net.lits[static_cast<std::size_t>(k)];
        const int v = lit_value(l);
        if (v == 1) return false;
        if (v < 0) out.push_back(l);
      }
      return true;
    };
    std::unordered_map<std::uint64_t, int> exclusion;  // atom pair -> hard clause !a v !b
    std::vector<int> alo, fl;
    for (int c = 0; c < nc; ++c) {
      if (!net.hard[static_cast<std::size_t>(c)] || !free_lits(c, fl) || fl.size() < 2) continue;
      const bool all_neg = std::all_of(fl.begin(), fl.end(), [](int l) { return LitNegated(l); });
      const bool all_pos = std::none_of(fl.begin(), fl.end(), [](int l) { return LitNegated(l); });
      if (all_neg && fl.size() == 2 && LitAtom(fl[0]) != LitAtom(fl[1])) {
        const auto lo = static_cast<std::uint64_t>(std::min(LitAtom(fl[0]), LitAtom(fl[1])));
        const auto hi = static_cast<std::uint64_t>(std::max(LitAtom(fl[0]), LitAtom(fl[1])));
        exclusion.emplace(lo << 32 | hi, c);
      } else if (all_pos) {
        alo.push_back(c);
      }
    }
    std::vector<int> pair_clauses;
    for (int c : alo) {
      free_lits(c, fl);
      std::vector<int> atoms;
      for (int l : fl) atoms.push_back(LitAtom(l));
      std::sort(atoms.begin(), atoms.end());
      bool ok = std::adjacent_find(atoms.begin(), atoms.end()) == atoms.end();
      for (int a : atoms) ok = ok && !in_block[static_cast<std::size_t>(a)];
      pair_clauses.clear();
      for (std::size_t i = 0; ok && i < atoms.size(); ++i)
        for (std::size_t j = i + 1; ok && j < atoms.size(); ++j) {
          auto it = exclusion.find(static_cast<std::uint64_t>(atoms[i]) << 32 | static_cast<std::uint64_t>(atoms[j]));
          if (it == exclusion.end()) ok = false;
          else pair_clauses.push_back(it->second);
        }
      if (!ok) continue;
      absorbed[static_cast<std::size_t>(c)] = 1;
      for (int pc : pair_clauses) absorbed[static_cast<std::size_t>(pc)] = 1;
      for (int a : atoms) in_block[static_cast<std::size_t>(a)] = 1;
      blocks.push_back(std::move(atoms));
    }
  }
  if (absorbed_clauses) {
    absorbed_clauses->clear();
    for (int c = 0; c < nc; ++c) if (absorbed[static_cast<std::size_t>(c)]) absorbed_clauses->push_back(c);
  }
  // ---- live clauses and components ----
  UnionFind uf(na);
  std::vector<int> live;
  for (int c = 0; c < nc; ++c) {
    if (absorbed[static_cast<std::size_t>(c)]) continue;
    bool sat = false;
    int first = -1, n_free = 0;
    for (int k = cb(c); k < ce(c) && !sat; ++k) {
      const int l = net.lits[static_cast<std::size_t>(k)];
      const int v = lit_value(l);
      if (v == 1) sat = true;
      else if (v < 0) {
        ++n_free;
        if (first < 0) first = LitAtom(l);
        else uf.Union(first, LitAtom(l));
      }
    }
    if (sat || n_free == 0) continue;
    live.push_back(c);
  }
  std::vector<int> live_blocks;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    int first = -1, n_free = 0;
    for (int a : blocks[b]) {
      if (values[static_cast<std::size_t>(a)] >= 0) continue;
      ++n_free;
      if (first < 0) first = a;
      else uf.Union(first, a);
    }
    if (n_free >= 2) live_blocks.push_back(static_cast<int>(b));
  }
  if (live_clauses) *live_clauses = static_cast<int>(live.size());
  std::vector<int> comp_of_root(static_cast<std::size_t>(na), -1), local(static_cast<std::size_t>(na), -1);
  std::vector<Problem> comps;
  std::vector<int> atom_comp(static_cast<std::size_t>(na), -1);
  for (int a = 0; a < na; ++a) {
    if (values[static_cast<std::size_t>(a)] >= 0) continue;
    const int r = uf.Find(a);
    int& ci = comp_of_root[static_cast<std::size_t>(r)];
    if (ci < 0) {
      ci = static_cast<int>(comps.size());
      comps.emplace_back();
    }
    Problem& p = comps[static_cast<std::size_t>(ci)];
    local[static_cast<std::size_t>(a)] = p.n++;
    p.global.push_back(a);
    atom_comp[static_cast<std::size_t>(a)] = ci;
  }
  for (int c : live) {
    int comp = -1;
    for (int k = cb(c); k < ce(c); ++k) {
      const int l = net.lits[static_cast<std::size_t>(k)];
      if (lit_value(l) >= 0) continue;  // false literal (true ones were excluded)
      comp = atom_comp[static_cast<std::size_t>(LitAtom(l))];
      Problem& p = comps[static_cast<std::size_t>(comp)];
      p.lits.push_back(2 * local[static_cast<std::size_t>(LitAtom(l))] + (LitNegated(l) ? 1 : 0));
    }
    Problem& p = comps[static_cast<std::size_t>(comp)];
    p.cstart.push_back(static_cast<int>(p.lits.size()));
    p.weight.push_back(net.weight[static_cast<std::size_t>(c)]);
    p.hard.push_back(net.hard[static_cast<std::size_t>(c)]);
    p.clause_global.push_back(c);
  }
  for (int b : live_blocks) {
    std::vector<int> members;
    int comp = -1;
    for (int a : blocks[static_cast<std::size_t>(b)]) {
      if (values[static_cast<std::size_t>(a)] >= 0) continue;
      comp = atom_comp[static_cast<std::size_t>(a)];
      members.push_back(local[static_cast<std::size_t>(a)]);
    }
    comps[static_cast<std::size_t>(comp)].blocks.push_back(std::move(members));
  }
  for (Problem& p : comps) p.BuildOccurrences();
  return comps;
}

void State::Init(const Problem& p, const std::vector<std::int8_t>& assignment) {
  x = assignment;
  ntrue.assign(static_cast<std::size_t>(p.num_clauses()), 0);
  for (int c = 0; c < p.num_clauses(); ++c)
    for (int k = p.cstart[static_cast<std::size_t>(c)]; k < p.cstart[static_cast<std::size_t>(c) + 1]; ++k) {
      const int l = p.lits[static_cast<std::size_t>(k)];
      if ((x[static_cast<std::size_t>(l >> 1)] == 1) != ((l & 1) != 0)) ++ntrue[static_cast<std::size_t>(c)];
    }
  block_true.assign(p.blocks.size(), -1);
  for (std::size_t b = 0; b < p.blocks.size(); ++b)
    for (int a : p.blocks[b])
      if (x[static_cast<std::size_t>(a)]) block_true[b] = a;
}

std::vector<std::int8_t> RandomAssignment(const Problem& p, Rng& rng) {
  std::vector<std::int8_t> x(static_cast<std::size_t>(p.n), 0);
  for (int a = 0; a < p.n; ++a)
    if (p.atom_block[static_cast<std::size_t>(a)] < 0) x[static_cast<std::size_t>(a)] = rng.Bernoulli(0.5) ? 1 : 0;
  for (const auto& b : p.blocks) x[static_cast<std::size_t>(b[rng.UniformInt(b.size())])] = 1;
  return x;
}

bool SatisfyHard(const Problem& p, State& s, Rng& rng, int max_flips, double noise) {
  // Unsatisfied hard clauses with O(1) removal (position index).
  std::vector<int> unsat, pos(static_cast<std::size_t>(p.num_clauses()), -1);
  auto add = [&](int c) { pos[static_cast<std::size_t>(c)] = static_cast<int>(unsat.size()); unsat.push_back(c); };
  auto remove = [&](int c) {
    const int i = pos[static_cast<std::size_t>(c)];
    const int last = unsat.back();
    unsat[static_cast<std::size_t>(i)] = last;
    pos[static_cast<std::size_t>(last)] = i;
    unsat.pop_back();
    pos[static_cast<std::size_t>(c)] = -1;
  };
  for (int c = 0; c < p.num_clauses(); ++c)
    if (p.hard[static_cast<std::size_t>(c)] && s.ntrue[static_cast<std::size_t>(c)] == 0) add(c);
  auto track = [&](int c, int old) {
    if (!p.hard[static_cast<std::size_t>(c)]) return;
    // `old` is the count before this literal's change; the new count is old -1 or old +1.
    (void)old;
  };
  auto do_flip = [&](int a) {
    s.Flip(p, a, track);
    // refresh membership of the touched clauses
    for (int sign = 0; sign < 2; ++sign) {
      const int l = 2 * a + sign;
      for (int k = p.ostart[static_cast<std::size_t>(l)]; k < p.ostart[static_cast<std::size_t>(l) + 1]; ++k) {
        const int c = p.occ[static_cast<std::size_t>(k)];
        if (!p.hard[static_cast<std::size_t>(c)]) continue;
        const bool is_unsat = s.ntrue[static_cast<std::size_t>(c)] == 0;
        if (is_unsat && pos[static_cast<std::size_t>(c)] < 0) add(c);
        if (!is_unsat && pos[static_cast<std::size_t>(c)] >= 0) remove(c);
      }
    }
  };
  // A move: flip atom a; inside a block, the pair (new true, old true) is flipped together.
  auto move_atoms = [&](int a, int partner_hint, int out[2]) {
    const int b = p.atom_block[static_cast<std::size_t>(a)];
    if (b < 0) { out[0] = a; out[1] = -1; return; }
    const int t = s.block_true[static_cast<std::size_t>(b)];
    if (a != t) { out[0] = t; out[1] = a; return; }
    const auto& mem = p.blocks[static_cast<std::size_t>(b)];
    int c = partner_hint >= 0 ? partner_hint : mem[rng.UniformInt(mem.size())];
    if (c == t) c = mem[(static_cast<std::size_t>(std::find(mem.begin(), mem.end(), t) - mem.begin()) + 1) % mem.size()];
    out[0] = t; out[1] = c;
  };
  auto apply = [&](const int m[2]) { do_flip(m[0]); if (m[1] >= 0) do_flip(m[1]); };
  auto undo = [&](const int m[2]) { if (m[1] >= 0) do_flip(m[1]); do_flip(m[0]); };
  for (int flip = 0; flip < max_flips && !unsat.empty(); ++flip) {
    const int c = unsat[rng.UniformInt(unsat.size())];
    const int b = p.cstart[static_cast<std::size_t>(c)];
    const int e = p.cstart[static_cast<std::size_t>(c) + 1];
    int chosen[2] = {-1, -1};
    if (rng.Bernoulli(noise)) {
      move_atoms(p.lits[static_cast<std::size_t>(b + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(e - b))))] >> 1, -1, chosen);
    } else {
      std::size_t best = static_cast<std::size_t>(-1);
      for (int k = b; k < e; ++k) {
        int m[2];
        move_atoms(p.lits[static_cast<std::size_t>(k)] >> 1, -1, m);
        apply(m);
        const std::size_t cost = unsat.size();
        undo(m);
        if (cost < best || (cost == best && rng.Bernoulli(0.5))) {
          best = cost;
          chosen[0] = m[0];
          chosen[1] = m[1];
        }
      }
    }
    apply(chosen);
  }
  return unsat.empty();
}

}  // namespace curio::mln::internal
