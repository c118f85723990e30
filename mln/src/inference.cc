// SPDX-License-Identifier: MIT
// Inference per connected component (docs/mln.md §Inference).
//  * Exact: Gray-code enumeration of the free atoms, O(degree) per world.
//  * MC-SAT (Poon & Domingos 2006, Alg. 1): slice sampling; each step selects M = hard clauses +
//    each satisfied clause with w > 0 (resp. unsatisfied with w < 0, negated) with probability
//    1 - exp(-|w|). The selection coin of a clause is drawn lazily, the first time a move would
//    violate it (it depends only on the clause's state at the start of the step, which is still
//    its state then). SampleSAT (Wei et al. 2004) starts from the previous sample, which satisfies
//    M by construction, so its WalkSAT phase is only needed to find the first state satisfying
//    the hard clauses; the walk inside the solution set uses zero-temperature annealing moves
//    (random atom flip, pair flip or block swap, kept iff no clause of M breaks). Those moves are
//    symmetric and stay in SAT(M), so they leave the uniform distribution on SAT(M) invariant and
//    the chain has the MLN distribution as its stationary law (no SampleSAT bias). Each step is
//    followed by `gibbs_sweeps` block-Gibbs sweeps (also invariant), which break MC-SAT's long
//    stays in states whose strong clauses keep being selected.
//  * Gibbs: single-site conditionals, and one categorical draw per exactly-one block.
//  * MaxWalkSAT (Kautz et al. 1997) for MAP, block-aware.
#include "curio/mln/inference.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "problem.h"

namespace curio::mln {

using internal::Problem;
using internal::State;

Status InferenceOptions::Validate() const {
  if (exact_max_atoms < 0 || exact_max_atoms > 30)
    return InvalidArgument(fmt::format("InferenceOptions::exact_max_atoms = {}; must be in [0, 30]", exact_max_atoms));
  if (samples < 1) return InvalidArgument(fmt::format("InferenceOptions::samples = {}; must be >= 1", samples));
  if (burn_in < 0) return InvalidArgument(fmt::format("InferenceOptions::burn_in = {}; must be >= 0", burn_in));
  if (static_cast<long long>(burn_in) + samples >= (1LL << 30))
    return InvalidArgument(fmt::format("InferenceOptions::burn_in + samples = {}; must be < 2^30",
                                       static_cast<long long>(burn_in) + samples));
  if (chains < 1 || chains > 256)
    return InvalidArgument(fmt::format("InferenceOptions::chains = {}; must be in [1, 256]", chains));
  if (!(walk_sweeps >= 0.0) || walk_sweeps > 1000.0)
    return InvalidArgument(fmt::format("InferenceOptions::walk_sweeps = {}; must be in [0, 1000]", walk_sweeps));
  if (gibbs_sweeps < 0 || gibbs_sweeps > 100)
    return InvalidArgument(fmt::format("InferenceOptions::gibbs_sweeps = {}; must be in [0, 100]", gibbs_sweeps));
  if (walk_steps < 0) return InvalidArgument(fmt::format("InferenceOptions::walk_steps = {}; must be >= 0", walk_steps));
  if (walk_steps == 0 && walk_sweeps == 0.0)
    return InvalidArgument("InferenceOptions::walk_steps = 0 and walk_sweeps = 0; the sampler would never move");
  if (!(walksat_noise >= 0.0 && walksat_noise <= 1.0))
    return InvalidArgument(fmt::format("InferenceOptions::walksat_noise = {}; must be in [0, 1]", walksat_noise));
  if (!(map_noise >= 0.0 && map_noise <= 1.0))
    return InvalidArgument(fmt::format("InferenceOptions::map_noise = {}; must be in [0, 1]", map_noise));
  if (max_walksat_flips < 1) return InvalidArgument("InferenceOptions::max_walksat_flips must be >= 1");
  if (walksat_tries < 1) return InvalidArgument("InferenceOptions::walksat_tries must be >= 1");
  if (map_tries < 1) return InvalidArgument("InferenceOptions::map_tries must be >= 1");
  if (map_flips < 0) return InvalidArgument("InferenceOptions::map_flips must be >= 0");
  return Status::Ok();
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- exact enumeration ------------------------------------------------------------------
struct ExactOut {
  std::vector<double> p;          // per local atom
  std::vector<double> clause_p;   // per local clause (optional)
  std::vector<std::int8_t> best;  // MAP world
  double log_z = 0.0;
  double best_logw = -std::numeric_limits<double>::infinity();
};

Result<ExactOut> Exact(const Problem& p, bool want_clauses) {
  const int n = p.n;
  ExactOut out;
  State s;
  s.Init(p, std::vector<std::int8_t>(static_cast<std::size_t>(n), 0));
  int hard_bad = 0;
  long double logw = 0.0L;
  for (int c = 0; c < p.num_clauses(); ++c) {
    const bool sat = s.ntrue[static_cast<std::size_t>(c)] > 0;
    if (p.hard[static_cast<std::size_t>(c)]) hard_bad += sat ? 0 : 1;
    else if (sat) logw += p.weight[static_cast<std::size_t>(c)];
  }
  std::vector<int> bcount(p.blocks.size(), 0);
  int blocks_bad = static_cast<int>(p.blocks.size());  // all-zero world: every block has 0 true
  std::vector<long double> sum(static_cast<std::size_t>(n), 0.0L), csum;
  if (want_clauses) csum.assign(static_cast<std::size_t>(p.num_clauses()), 0.0L);
  long double z = 0.0L, shift = 0.0L;
  bool any = false;
  auto visit = [&]() {
    if (hard_bad != 0 || blocks_bad != 0) return;
    if (!any || logw > shift) {
      const long double scale = any ? std::exp(shift - logw) : 1.0L;
      z *= scale;
      for (auto& v : sum) v *= scale;
      for (auto& v : csum) v *= scale;
      shift = logw;
      any = true;
    }
    const long double w = std::exp(logw - shift);
    z += w;
    for (int a = 0; a < n; ++a) if (s.x[static_cast<std::size_t>(a)]) sum[static_cast<std::size_t>(a)] += w;
    for (std::size_t c = 0; c < csum.size(); ++c) if (s.ntrue[c] > 0) csum[c] += w;
    if (static_cast<double>(logw) > out.best_logw) {
      out.best_logw = static_cast<double>(logw);
      out.best = s.x;
    }
  };
  visit();
  const std::uint64_t worlds = 1ULL << n;
  for (std::uint64_t g = 1; g < worlds; ++g) {
    const int a = __builtin_ctzll(g);
    const int b = p.atom_block[static_cast<std::size_t>(a)];
    if (b >= 0) {
      int& cnt = bcount[static_cast<std::size_t>(b)];
      const bool was_ok = cnt == 1;
      cnt += s.x[static_cast<std::size_t>(a)] ? -1 : 1;
      const bool ok = cnt == 1;
      blocks_bad += (was_ok && !ok) ? 1 : (!was_ok && ok) ? -1 : 0;
    }
    s.Flip(p, a, [&](int c, int old) {
      // called before the count changes; the direction is known from which list we are in
      (void)old;
      (void)c;
    });
    // Recompute contributions of the touched clauses: before/after from counts.
    for (int sign = 0; sign < 2; ++sign) {
      const int l = 2 * a + sign;
      const bool lit_now_true = (s.x[static_cast<std::size_t>(a)] == 1) != (sign == 1);
      for (int k = p.ostart[static_cast<std::size_t>(l)]; k < p.ostart[static_cast<std::size_t>(l) + 1]; ++k) {
        const int c = p.occ[static_cast<std::size_t>(k)];
        const int now = s.ntrue[static_cast<std::size_t>(c)];
        const int before = lit_now_true ? now - 1 : now + 1;
        const bool sat_before = before > 0, sat_now = now > 0;
        if (sat_before == sat_now) continue;
        if (p.hard[static_cast<std::size_t>(c)]) hard_bad += sat_now ? -1 : 1;
        else logw += (sat_now ? 1.0L : -1.0L) * p.weight[static_cast<std::size_t>(c)];
      }
    }
    visit();
  }
  if (!any || z <= 0.0L)
    return FailedPrecondition(fmt::format("hard constraints are unsatisfiable: no world of a "
                                          "{}-atom component satisfies them", n));
  out.log_z = static_cast<double>(shift + std::log(z));
  out.p.resize(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) out.p[static_cast<std::size_t>(a)] = static_cast<double>(sum[static_cast<std::size_t>(a)] / z);
  out.clause_p.resize(csum.size());
  for (std::size_t c = 0; c < csum.size(); ++c) out.clause_p[c] = static_cast<double>(csum[c] / z);
  return out;
}

// ---- samplers -----------------------------------------------------------------------------
struct ChainOut {
  std::vector<double> count;          // true count (or summed conditional) per local atom
  std::vector<double> clause_count;   // satisfied count per clause (optional)
  std::vector<std::uint8_t> trace;    // samples x n (optional)
  std::vector<std::int8_t> final_state;
};

// xoshiro256** (Blackman & Vigna), seeded from a curio::Rng stream. The samplers draw a few
// numbers per move; curio::Rng::Next is out of line, this one inlines into the loops.
class FastRng {
 public:
  explicit FastRng(Rng& source) {
    for (auto& v : s_) v = source.Next();
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  std::uint32_t Next32() { return static_cast<std::uint32_t>(Next() >> 32); }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  bool Coin() { return (Next() >> 63) != 0; }
  /// Uniform in [0, n), unbiased (Lemire 2019). n > 0.
  std::uint32_t Below(std::uint32_t n) {
    std::uint64_t m = static_cast<std::uint64_t>(Next32()) * n;
    auto low = static_cast<std::uint32_t>(m);
    if (low < n) {
      const std::uint32_t t = static_cast<std::uint32_t>(-n) % n;
      while (low < t) {
        m = static_cast<std::uint64_t>(Next32()) * n;
        low = static_cast<std::uint32_t>(m);
      }
    }
    return static_cast<std::uint32_t>(m >> 32);
  }
  std::size_t Categorical(const std::vector<double>& p) {  // p sums to 1
    double u = Uniform();
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      if (u < p[i]) return i;
      u -= p[i];
    }
    return p.size() - 1;
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

// The sampler's clause state, 16 bytes per clause: true-literal count, the MC-SAT membership of
// the current step (stamp = 2 * step + in_m), weight. The kinds and selection thresholds, read
// only when a clause is about to change, live in separate arrays.
struct Cell {
  std::int32_t ntrue = 0;
  std::int32_t stamp = -1;
  double weight = 0.0;
};
constexpr std::uint8_t kPositive = 0, kNegative = 1, kHard = 2, kZero = 3;

// One occurrence of a literal in a clause. For clauses of one or two literals `other` is the other
// literal (a unit clause gets the literal of a constant-false sentinel atom): such a clause
// changes its truth exactly when `other` is false, so a flip reads one byte of the assignment
// instead of the clause's count. Longer clauses (`other` = -1) keep a true-literal count.
struct Occ {
  std::uint32_t clause_kind;  // clause id | kind << 30
  std::int32_t other;
  int clause() const { return static_cast<int>(clause_kind & 0x3fffffffu); }
  std::uint8_t kind() const { return static_cast<std::uint8_t>(clause_kind >> 30); }
};

// MC-SAT, Gibbs and the Rao-Blackwellised estimates over one component.
//
// MC-SAT's clause selection is drawn lazily and exactly: a clause is "good" when satisfied with
// w > 0 (unsatisfied with w < 0); M holds the hard clauses and each clause good at the start of
// the step with probability 1 - e^{-|w|}. A clause's coin is only needed the first time a move
// would make it bad, and it is drawn then (the coins are independent of the walk, so revealing
// them lazily does not change their law); a clause that turns good without a coin was bad at the
// start of the step and is marked "not in M". `broken_` counts the clauses of M the current state
// violates: single flips are checked before they are made (stopping at the first clause of M that
// would break), pair moves and block swaps are made and undone if broken_ > 0.
class Sampler {
 public:
  Sampler(const Problem& p, const InferenceOptions& o, Rng rng) : p_(p), o_(o), seed_rng_(rng), rng_(seed_rng_) {
    const int nc = p.num_clauses();
    // Clauses renumbered by their smallest atom, and occurrence lists in that order, so that the
    // clauses of one atom lie close together and a flip walks memory mostly forwards.
    std::vector<int> key(static_cast<std::size_t>(nc)), count(static_cast<std::size_t>(p.n) + 1, 0);
    for (int c = 0; c < nc; ++c) {
      int lo = p.n;
      for (int j = p.cstart[static_cast<std::size_t>(c)]; j < p.cstart[static_cast<std::size_t>(c) + 1]; ++j)
        lo = std::min(lo, p.lits[static_cast<std::size_t>(j)] >> 1);
      key[static_cast<std::size_t>(c)] = lo;
      ++count[static_cast<std::size_t>(lo) + 1];
    }
    for (std::size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
    order_.resize(static_cast<std::size_t>(nc));
    pos_.resize(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c) {
      const int at = count[static_cast<std::size_t>(key[static_cast<std::size_t>(c)])]++;
      order_[static_cast<std::size_t>(at)] = c;
      pos_[static_cast<std::size_t>(c)] = at;
    }
    cells_.resize(static_cast<std::size_t>(nc));
    kind_.resize(static_cast<std::size_t>(nc));
    keep_.resize(static_cast<std::size_t>(nc));
    short_.resize(static_cast<std::size_t>(nc));
    cstart_.assign(1, 0);
    for (int i = 0; i < nc; ++i) {
      const auto c = static_cast<std::size_t>(order_[static_cast<std::size_t>(i)]);
      const double w = p.weight[c];
      cells_[static_cast<std::size_t>(i)].weight = p.hard[c] ? 0.0 : w;
      kind_[static_cast<std::size_t>(i)] = p.hard[c] ? kHard : w > 0 ? kPositive : w < 0 ? kNegative : kZero;
      const double q = 1.0 - std::exp(-std::fabs(w));
      keep_[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(std::min(4294967295.0, std::floor(q * 4294967296.0)));
      lits_.insert(lits_.end(), p.lits.begin() + p.cstart[c], p.lits.begin() + p.cstart[c + 1]);
      cstart_.push_back(static_cast<int>(lits_.size()));
      const int len = p.cstart[c + 1] - p.cstart[c];
      short_[static_cast<std::size_t>(i)] = len == 1 || (len == 2 && (p.lits[static_cast<std::size_t>(p.cstart[c])] >> 1) != (p.lits[static_cast<std::size_t>(p.cstart[c]) + 1] >> 1));
    }
    const int sentinel_false = 2 * p.n;  // positive literal of atom n, which stays 0
    ostart_v_.assign(static_cast<std::size_t>(2 * p.n + 1), 0);
    for (int l : lits_) ++ostart_v_[static_cast<std::size_t>(l) + 1];
    for (std::size_t i = 1; i < ostart_v_.size(); ++i) ostart_v_[i] += ostart_v_[i - 1];
    occ_v_.resize(lits_.size());
    std::vector<int> fill(ostart_v_.begin(), ostart_v_.end() - 1);
    for (int i = 0; i < nc; ++i) {
      const int b = cstart_[static_cast<std::size_t>(i)], e = cstart_[static_cast<std::size_t>(i) + 1];
      for (int j = b; j < e; ++j) {
        const int l = lits_[static_cast<std::size_t>(j)];
        int other = -1;
        if (short_[static_cast<std::size_t>(i)]) other = e - b == 1 ? sentinel_false : lits_[static_cast<std::size_t>(j == b ? b + 1 : b)];
        occ_v_[static_cast<std::size_t>(fill[static_cast<std::size_t>(l)]++)] =
            Occ{static_cast<std::uint32_t>(i) | static_cast<std::uint32_t>(kind_[static_cast<std::size_t>(i)]) << 30, other};
      }
    }
    // Within a literal's list: unit clauses first, then the other short ones by decreasing |w|,
    // then the long ones, so that a rejected move finds the clause of M that blocks it early.
    for (int l = 0; l < 2 * p.n; ++l)
      std::stable_sort(occ_v_.begin() + ostart_v_[static_cast<std::size_t>(l)], occ_v_.begin() + ostart_v_[static_cast<std::size_t>(l) + 1],
                       [&](const Occ& x, const Occ& y) {
                         auto rank = [&](const Occ& oc) {
                           const double w = oc.kind() == kHard ? std::numeric_limits<double>::infinity()
                                                               : std::fabs(cells_[static_cast<std::size_t>(oc.clause())].weight);
                           return std::pair<int, double>(oc.other == sentinel_false ? 0 : oc.other >= 0 ? 1 : 2, -w);
                         };
                         return rank(x) < rank(y);
                       });
    ostart_ = ostart_v_.data();
    occ_ = occ_v_.data();
    atom_block_ = p.atom_block.data();
    // Neighbours (atoms sharing a clause, outside blocks) for the pair moves.
    nstart_.assign(static_cast<std::size_t>(p.n) + 1, 0);
    std::vector<int> mark(static_cast<std::size_t>(p.n), -1);
    for (int a = 0; a < p.n; ++a) {
      nstart_[static_cast<std::size_t>(a)] = static_cast<int>(nbr_.size());
      if (p.atom_block[static_cast<std::size_t>(a)] >= 0) continue;
      mark[static_cast<std::size_t>(a)] = a;
      for (int k = ostart_[2 * a]; k < ostart_[2 * a + 2]; ++k) {
        const int c = occ_[k].clause();
        for (int j = cstart_[static_cast<std::size_t>(c)]; j < cstart_[static_cast<std::size_t>(c) + 1]; ++j) {
          const int b = lits_[static_cast<std::size_t>(j)] >> 1;
          if (mark[static_cast<std::size_t>(b)] == a || p.atom_block[static_cast<std::size_t>(b)] >= 0) continue;
          mark[static_cast<std::size_t>(b)] = a;
          nbr_.push_back(b);
        }
      }
    }
    nstart_[static_cast<std::size_t>(p.n)] = static_cast<int>(nbr_.size());
  }

  Status Start(const std::vector<std::int8_t>* warm) {
    State s;
    for (int t = 0; t < o_.walksat_tries; ++t) {
      if (warm && t == 0) s.Init(p_, *warm);
      else s.Init(p_, internal::RandomAssignment(p_, seed_rng_));
      if (internal::SatisfyHard(p_, s, seed_rng_, o_.max_walksat_flips, o_.walksat_noise)) {
        x_ = s.x;
        x_.push_back(0);  // the sentinel atom
        block_true_ = s.block_true;
        for (std::size_t c = 0; c < cells_.size(); ++c) cells_[static_cast<std::size_t>(pos_[c])].ntrue = s.ntrue[c];
        return Status::Ok();
      }
    }
    return FailedPrecondition(fmt::format(
        "hard constraints look unsatisfiable: WalkSAT found no state satisfying them in {} tries of "
        "{} flips ({}-atom component)", o_.walksat_tries, o_.max_walksat_flips, p_.n));
  }

  // One MC-SAT step: `walk_steps + walk_sweeps * n` zero-temperature moves inside SAT(M).
  void McSatStep() {
    ++step_;
    broken_ = 0;  // the state satisfies the hard clauses, and M holds no other clause yet
    const long moves = static_cast<long>(o_.walk_steps) + static_cast<long>(o_.walk_sweeps * p_.n);
    const auto n = static_cast<std::uint32_t>(p_.n);
    for (long m = 0; m < moves; ++m) {
      const int a = static_cast<int>(rng_.Below(n));
      const int b = atom_block_[a];
      if (b < 0) {
        const int deg = nstart_[static_cast<std::size_t>(a) + 1] - nstart_[static_cast<std::size_t>(a)];
        if (deg == 0 || rng_.Coin()) {
          if (FlipKeepsM(a, -1)) Flip<true>(a);
          continue;
        }
        // Pair move: flip a and a random neighbour together. P({a,b}) = (1/n)(1/deg a + 1/deg b)
        // is symmetric, so the move keeps the uniform distribution on SAT(M) invariant; it lets
        // the walk cross pairwise constraints (a v b, !a v !b) that single flips cannot. A clause
        // of M that one of the two breaks without containing the other rejects the move early.
        const int nb = nbr_[static_cast<std::size_t>(nstart_[static_cast<std::size_t>(a)]) + rng_.Below(static_cast<std::uint32_t>(deg))];
        if (!FlipKeepsM(a, nb) || !FlipKeepsM(nb, a)) continue;
        Flip<true>(a);
        Flip<true>(nb);
        if (broken_ > 0) {
          Flip<true>(nb);
          Flip<true>(a);
        }
        continue;
      }
      // Block swap t -> 0, c -> 1 with a symmetric proposal.
      const auto& mem = p_.blocks[static_cast<std::size_t>(b)];
      const int t = block_true_[static_cast<std::size_t>(b)];
      int c = a;
      if (a == t) {
        c = mem[rng_.Below(static_cast<std::uint32_t>(mem.size() - 1))];
        if (c == t) c = mem.back();
      }
      Flip<true>(t);
      Flip<true>(c);
      if (broken_ > 0) {
        Flip<true>(c);
        Flip<true>(t);
      }
    }
  }

  // One sweep of single-site conditionals (atoms outside blocks) and one categorical draw per
  // block. With `acc`, adds P(x_a = 1 | rest) at the moment of each update: the state then is
  // distributed as the target, so the sums are Rao-Blackwellised estimates (Gelfand & Smith 1990).
  void GibbsSweep(std::vector<double>* acc) {
    for (int a = 0; a < p_.n; ++a) {
      if (atom_block_[a] >= 0) continue;
      bool violates = false;
      const double delta = FlipDelta(a, violates);
      const int cur = x_[static_cast<std::size_t>(a)];
      const double pf = violates ? 0.0 : 1.0 / (1.0 + std::exp(-delta));  // P(flipped value)
      if (acc) (*acc)[static_cast<std::size_t>(a)] += cur ? 1.0 - pf : pf;
      if (pf > 0.0 && rng_.Uniform() < pf) Flip<false>(a);
    }
    for (std::size_t b = 0; b < p_.blocks.size(); ++b) {
      BlockConditional(b);
      const auto& mem = p_.blocks[b];
      if (acc) for (std::size_t i = 0; i < mem.size(); ++i) (*acc)[static_cast<std::size_t>(mem[i])] += probs_[i];
      const int t = block_true_[b];
      const int pick = mem[rng_.Categorical(probs_)];
      if (pick != t) {
        Flip<false>(t);
        Flip<false>(pick);
      }
    }
  }

  // Adds P(x_a = 1 | rest) for every atom without changing the state.
  void AccumulateConditionals(std::vector<double>& acc) {
    for (int a = 0; a < p_.n; ++a) {
      if (atom_block_[a] >= 0) continue;
      bool violates = false;
      const double delta = FlipDelta(a, violates);
      const int cur = x_[static_cast<std::size_t>(a)];
      const double pf = violates ? 0.0 : 1.0 / (1.0 + std::exp(-delta));
      acc[static_cast<std::size_t>(a)] += cur ? 1.0 - pf : pf;
    }
    for (std::size_t b = 0; b < p_.blocks.size(); ++b) {
      BlockConditional(b);
      const auto& mem = p_.blocks[b];
      for (std::size_t i = 0; i < mem.size(); ++i) acc[static_cast<std::size_t>(mem[i])] += probs_[i];
    }
  }

  /// The assignment of the component's atoms.
  std::vector<std::int8_t> Assignment() const { return {x_.begin(), x_.end() - 1}; }
  const std::int8_t* x() const { return x_.data(); }
  /// Whether problem clause c is satisfied.
  bool Satisfied(std::size_t c) const { return ClauseSat(pos_[c]); }

 private:
  bool LitTrue(int l) const { return (x_[static_cast<std::size_t>(l >> 1)] ^ (l & 1)) != 0; }
  bool ClauseSat(int c) const {
    if (!short_[static_cast<std::size_t>(c)]) return cells_[static_cast<std::size_t>(c)].ntrue > 0;
    for (int k = cstart_[static_cast<std::size_t>(c)]; k < cstart_[static_cast<std::size_t>(c) + 1]; ++k)
      if (LitTrue(lits_[static_cast<std::size_t>(k)])) return true;
    return false;
  }
  // Whether the clause of occurrence o is satisfied by its other literals only (so it changes
  // when this literal does). Short clauses: the other literal is false; long: the count says.
  bool OthersFalse(const Occ& o, bool lit_true) const {
    if (o.other >= 0) return !LitTrue(o.other);
    return cells_[static_cast<std::size_t>(o.clause())].ntrue == (lit_true ? 1 : 0);
  }

  // Flips atom a. With kTrack, keeps broken_ and the lazy MC-SAT selection up to date.
  template <bool kTrack>
  void Flip(int a) {
    const int true_lit = 2 * a + (x_[static_cast<std::size_t>(a)] ? 0 : 1);
    for (const Occ* k = occ_ + ostart_[true_lit], *e = occ_ + ostart_[true_lit + 1]; k != e; ++k) {
      if (k->other >= 0) {
        if (kTrack && !LitTrue(k->other)) BecameUnsatisfied(*k);
      } else if (--cells_[static_cast<std::size_t>(k->clause())].ntrue == 0 && kTrack) {
        BecameUnsatisfied(*k);
      }
    }
    const int false_lit = true_lit ^ 1;
    for (const Occ* k = occ_ + ostart_[false_lit], *e = occ_ + ostart_[false_lit + 1]; k != e; ++k) {
      if (k->other >= 0) {
        if (kTrack && !LitTrue(k->other)) BecameSatisfied(*k);
      } else if (cells_[static_cast<std::size_t>(k->clause())].ntrue++ == 0 && kTrack) {
        BecameSatisfied(*k);
      }
    }
    x_[static_cast<std::size_t>(a)] ^= 1;
    const int b = atom_block_[a];
    if (b >= 0 && x_[static_cast<std::size_t>(a)]) block_true_[static_cast<std::size_t>(b)] = a;
  }
  void BecameUnsatisfied(const Occ& o) {
    switch (o.kind()) {
      case kHard: ++broken_; break;
      case kPositive: GoodToBad(o.clause()); break;
      case kNegative: BadToGood(o.clause()); break;
      default: break;
    }
  }
  void BecameSatisfied(const Occ& o) {
    switch (o.kind()) {
      case kHard: --broken_; break;
      case kPositive: BadToGood(o.clause()); break;
      case kNegative: GoodToBad(o.clause()); break;
      default: break;
    }
  }
  // Whether flipping a keeps every clause of M that does not contain atom `other` (-1: none)
  // satisfied. Stops at the first clause of M that would break; draws the coins of the good
  // clauses it would make bad.
  bool FlipKeepsM(int a, int other) {
    const int true_lit = 2 * a + (x_[static_cast<std::size_t>(a)] ? 0 : 1);
    for (const Occ* k = occ_ + ostart_[true_lit], *e = occ_ + ostart_[true_lit + 1]; k != e; ++k) {
      const std::uint8_t kind = k->kind();
      if (kind == kNegative || kind == kZero || !OthersFalse(*k, true)) continue;
      if ((kind == kHard || InM(k->clause())) && (other < 0 || !ClauseHasAtom(*k, other))) return false;
    }
    const int false_lit = true_lit ^ 1;
    for (const Occ* k = occ_ + ostart_[false_lit], *e = occ_ + ostart_[false_lit + 1]; k != e; ++k) {
      if (k->kind() != kNegative || !OthersFalse(*k, false)) continue;
      if (InM(k->clause()) && (other < 0 || !ClauseHasAtom(*k, other))) return false;
    }
    return true;
  }
  // Membership of a clause that is good now and has not turned good during this step (so it was
  // good at the start of the step); draws its coin if needed. stamp = 2 * step + in_m.
  bool InM(int c) {
    std::int32_t& stamp = cells_[static_cast<std::size_t>(c)].stamp;
    if ((stamp >> 1) != step_) stamp = 2 * step_ + (rng_.Next32() < keep_[static_cast<std::size_t>(c)] ? 1 : 0);
    return (stamp & 1) != 0;
  }
  void GoodToBad(int c) { broken_ += InM(c) ? 1 : 0; }
  void BadToGood(int c) {
    std::int32_t& stamp = cells_[static_cast<std::size_t>(c)].stamp;
    if ((stamp >> 1) != step_) stamp = 2 * step_;  // bad at the start of the step: not in M
    else broken_ -= stamp & 1;
  }

  // logw(x with a flipped) - logw(x); sets `violates` if the flip breaks a hard clause.
  double FlipDelta(int a, bool& violates) const {
    double delta = 0.0;
    const int true_lit = 2 * a + (x_[static_cast<std::size_t>(a)] ? 0 : 1);
    for (const Occ* k = occ_ + ostart_[true_lit], *e = occ_ + ostart_[true_lit + 1]; k != e; ++k) {
      if (!OthersFalse(*k, true)) continue;
      if (k->kind() == kHard) violates = true;
      delta -= cells_[static_cast<std::size_t>(k->clause())].weight;
    }
    const int false_lit = true_lit ^ 1;
    for (const Occ* k = occ_ + ostart_[false_lit], *e = occ_ + ostart_[false_lit + 1]; k != e; ++k)
      if (OthersFalse(*k, false)) delta += cells_[static_cast<std::size_t>(k->clause())].weight;
    return delta;
  }

  // probs_[i] = P(member i is the true one | rest of the state).
  void BlockConditional(std::size_t b) {
    const auto& mem = p_.blocks[b];
    const int t = block_true_[b];
    logw_.assign(mem.size(), 0.0);
    for (std::size_t i = 0; i < mem.size(); ++i) {
      if (mem[i] == t) continue;
      const double base = SoftScoreAround(t, mem[i]);
      Flip<false>(t);
      Flip<false>(mem[i]);
      const bool ok = HardOkAround(t, mem[i]);
      const double after = SoftScoreAround(t, mem[i]);
      Flip<false>(mem[i]);
      Flip<false>(t);
      logw_[i] = ok ? after - base : -std::numeric_limits<double>::infinity();
    }
    double mx = -std::numeric_limits<double>::infinity();
    for (double v : logw_) mx = std::max(mx, v);
    probs_.resize(mem.size());
    double z = 0.0;
    for (std::size_t i = 0; i < mem.size(); ++i) z += (probs_[i] = std::exp(logw_[i] - mx));
    for (double& v : probs_) v /= z;
  }
  // Sum of weights of satisfied soft clauses touching a or b (each clause once).
  double SoftScoreAround(int a, int b) const {
    double sum = 0.0;
    for (int atom : {a, b})
      for (int k = ostart_[2 * atom]; k < ostart_[2 * atom + 2]; ++k) {
        const Occ& o = occ_[k];
        if (atom == b && ClauseHasAtom(o, a)) continue;  // counted with a
        if (ClauseSat(o.clause())) sum += cells_[static_cast<std::size_t>(o.clause())].weight;
      }
    return sum;
  }
  bool HardOkAround(int a, int b) const {
    for (int atom : {a, b})
      for (int k = ostart_[2 * atom]; k < ostart_[2 * atom + 2]; ++k) {
        if (occ_[k].kind() == kHard && !ClauseSat(occ_[k].clause())) return false;
      }
    return true;
  }
  bool ClauseHasAtom(const Occ& o, int a) const {
    if (o.other >= 0) return (o.other >> 1) == a;
    for (int k = cstart_[static_cast<std::size_t>(o.clause())]; k < cstart_[static_cast<std::size_t>(o.clause()) + 1]; ++k)
      if ((lits_[static_cast<std::size_t>(k)] >> 1) == a) return true;
    return false;
  }

  const Problem& p_;
  const InferenceOptions& o_;
  Rng seed_rng_;  // initial states and WalkSAT
  FastRng rng_;   // the chain
  std::vector<std::int8_t> x_;  // n atoms + the constant-false sentinel
  std::vector<int> block_true_;
  std::vector<Cell> cells_;          // sampler clause order
  std::vector<std::uint8_t> kind_;
  std::vector<std::uint32_t> keep_;  // P(selected) = keep / 2^32 = 1 - exp(-|w|)
  std::vector<char> short_;          // at most two literals of distinct atoms (no count kept)
  std::vector<int> order_, pos_;     // sampler clause -> problem clause, and back
  std::vector<int> cstart_, lits_, ostart_v_;
  std::vector<Occ> occ_v_;
  const int* ostart_ = nullptr;
  const Occ* occ_ = nullptr;
  const int* atom_block_ = nullptr;
  std::int32_t step_ = 0;
  int broken_ = 0;
  std::vector<double> logw_, probs_;
  std::vector<int> nstart_, nbr_;
};

Result<ChainOut> RunChain(const Problem& p, const InferenceOptions& o, Method method, Rng rng,
                          const std::vector<std::int8_t>* warm, bool keep_trace, bool want_clauses) {
  Sampler sampler(p, o, rng);
  CURIO_RETURN_IF_ERROR(sampler.Start(warm));
  ChainOut out;
  out.count.assign(static_cast<std::size_t>(p.n), 0.0);
  if (want_clauses) out.clause_count.assign(static_cast<std::size_t>(p.num_clauses()), 0.0);
  if (keep_trace) out.trace.reserve(static_cast<std::size_t>(o.samples) * static_cast<std::size_t>(p.n));
  // Gibbs runs its sweeps; MC-SAT interleaves `gibbs_sweeps` sweeps after each step. The first
  // sweep of a recorded iteration yields the Rao-Blackwellised estimates.
  const int sweeps = method == Method::kGibbs ? 1 : o.gibbs_sweeps;
  for (int it = 0; it < o.burn_in + o.samples; ++it) {
    const bool record = it >= o.burn_in;
    if (method != Method::kGibbs) sampler.McSatStep();
    for (int k = 0; k < sweeps; ++k) sampler.GibbsSweep(record && k == 0 && o.rao_blackwell ? &out.count : nullptr);
    if (!record) continue;
    const std::int8_t* x = sampler.x();
    if (o.rao_blackwell) {
      if (sweeps == 0) sampler.AccumulateConditionals(out.count);
    } else {
      for (int a = 0; a < p.n; ++a) out.count[static_cast<std::size_t>(a)] += x[static_cast<std::size_t>(a)];
    }
    if (keep_trace) out.trace.insert(out.trace.end(), x, x + p.n);
    for (std::size_t c = 0; c < out.clause_count.size(); ++c) out.clause_count[c] += sampler.Satisfied(c) ? 1.0 : 0.0;
  }
  out.final_state = sampler.Assignment();
  return out;
}

}  // namespace

double SplitRhat(const std::vector<std::vector<double>>& chains) {
  // Split each chain in halves (Gelman et al., BDA3 §11.4).
  std::vector<std::vector<double>> parts;
  for (const auto& c : chains) {
    const std::size_t h = c.size() / 2;
    if (h < 2) return kNaN;
    parts.emplace_back(c.begin(), c.begin() + static_cast<long>(h));
    parts.emplace_back(c.begin() + static_cast<long>(h), c.begin() + static_cast<long>(2 * h));
  }
  const double m = static_cast<double>(parts.size());
  const double n = static_cast<double>(parts[0].size());
  std::vector<double> mean(parts.size()), var(parts.size());
  double grand = 0.0;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    double s = 0.0;
    for (double v : parts[j]) s += v;
    mean[j] = s / n;
    grand += mean[j];
    double ss = 0.0;
    for (double v : parts[j]) ss += (v - mean[j]) * (v - mean[j]);
    var[j] = ss / (n - 1.0);
  }
  grand /= m;
  double b = 0.0, w = 0.0;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    b += (mean[j] - grand) * (mean[j] - grand);
    w += var[j];
  }
  b *= n / (m - 1.0);
  w /= m;
  if (w <= 0.0) return b > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  const double var_plus = (n - 1.0) / n * w + b / n;
  return std::sqrt(var_plus / w);
}

double EffectiveSampleSize(const std::vector<std::vector<double>>& chains) {
  // Multi-chain autocorrelation with Geyer's initial positive sequence (BDA3 §11.5).
  const std::size_t m = chains.size();
  const std::size_t n = chains[0].size();
  if (n < 4) return kNaN;
  std::vector<double> mean(m), var(m);
  double grand = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    double s = 0.0;
    for (double v : chains[j]) s += v;
    mean[j] = s / static_cast<double>(n);
    grand += mean[j];
    double ss = 0.0;
    for (double v : chains[j]) ss += (v - mean[j]) * (v - mean[j]);
    var[j] = ss / static_cast<double>(n - 1);
  }
  grand /= static_cast<double>(m);
  double w = 0.0, b = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    w += var[j];
    b += (mean[j] - grand) * (mean[j] - grand);
  }
  w /= static_cast<double>(m);
  b = m > 1 ? b * static_cast<double>(n) / static_cast<double>(m - 1) : 0.0;
  const double var_plus = (static_cast<double>(n) - 1.0) / static_cast<double>(n) * w + b / static_cast<double>(n);
  if (var_plus <= 0.0) return kNaN;
  auto rho = [&](std::size_t t) {
    double acov = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      double s = 0.0;
      for (std::size_t i = 0; i + t < n; ++i) s += (chains[j][i] - mean[j]) * (chains[j][i + t] - mean[j]);
      acov += s / static_cast<double>(n);
    }
    acov /= static_cast<double>(m);
    return 1.0 - (w - acov) / var_plus;
  };
  double sum = 0.0;
  double prev_pair = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t + 1 < n; t += 2) {
    double pair = rho(t) + rho(t + 1);
    if (pair < 0.0) break;
    pair = std::min(pair, prev_pair);  // initial monotone sequence
    prev_pair = pair;
    sum += pair;
  }
  const double tau = -1.0 + 2.0 * sum;
  return static_cast<double>(m * n) / std::max(tau, 1.0 / std::log10(static_cast<double>(m * n) + 10.0));
}

Result<Marginals> Infer(const GroundNetwork& net, const InferenceOptions& options, WarmState* warm) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Timer timer;
  Marginals out;
  std::vector<std::int8_t> values = net.atom_value;
  int fixed = 0, live = 0;
  std::vector<int> absorbed;
  CURIO_ASSIGN_OR_RETURN(std::vector<Problem> comps, internal::Decompose(net, values, &fixed, &live, &absorbed));
  out.summary.fixed_by_propagation = fixed;
  out.summary.live_clauses = live;
  out.summary.components = static_cast<int>(comps.size());
  out.probability.assign(static_cast<std::size_t>(net.num_atoms()), 0.0);
  for (int a = 0; a < net.num_atoms(); ++a)
    if (values[static_cast<std::size_t>(a)] >= 0) out.probability[static_cast<std::size_t>(a)] = values[static_cast<std::size_t>(a)];
  if (options.keep_clause_probabilities) {
    out.clause_probability.assign(static_cast<std::size_t>(net.num_clauses()), 0.0);
    for (int c = 0; c < net.num_clauses(); ++c) {  // decided clauses
      bool sat = false;
      for (int k = net.clause_start[static_cast<std::size_t>(c)]; k < net.clause_start[static_cast<std::size_t>(c) + 1]; ++k) {
        const int l = net.lits[static_cast<std::size_t>(k)];
        const int v = values[static_cast<std::size_t>(LitAtom(l))];
        if (v >= 0 && (v == 1) != LitNegated(l)) sat = true;
      }
      out.clause_probability[static_cast<std::size_t>(c)] = sat ? 1.0 : 0.0;
    }
    for (int c : absorbed) out.clause_probability[static_cast<std::size_t>(c)] = 1.0;  // implied by blocks
  }
  {
    std::vector<char> in_comp(static_cast<std::size_t>(net.num_clauses()), 0);
    for (const Problem& p : comps) for (int c : p.clause_global) in_comp[static_cast<std::size_t>(c)] = 1;
    for (int c = 0; c < net.num_clauses(); ++c) {
      if (in_comp[static_cast<std::size_t>(c)] || net.hard[static_cast<std::size_t>(c)]) continue;
      bool sat = false;
      for (int k = net.clause_start[static_cast<std::size_t>(c)]; k < net.clause_start[static_cast<std::size_t>(c) + 1]; ++k) {
        const int l = net.lits[static_cast<std::size_t>(k)];
        const int v = values[static_cast<std::size_t>(LitAtom(l))];
        if (v >= 0 && (v == 1) != LitNegated(l)) sat = true;
      }
      if (sat) out.log_partition += net.weight[static_cast<std::size_t>(c)];
    }
  }
  const int chains = options.chains;
  if (warm && warm->chain_state.size() != static_cast<std::size_t>(chains)) warm->chain_state.assign(static_cast<std::size_t>(chains), {});
  Rng root(options.seed);
  double max_rhat = 1.0, min_ess = std::numeric_limits<double>::infinity();
  long total_steps = 0;
  double sample_seconds = 0.0;
  bool used_exact = false, used_mcsat = false, used_gibbs = false;
  for (std::size_t ci = 0; ci < comps.size(); ++ci) {
    const Problem& p = comps[ci];
    out.summary.free_atoms += p.n;
    out.summary.largest_component_atoms = std::max(out.summary.largest_component_atoms, p.n);
    const bool exact = options.method == Method::kExact ||
                       (options.method == Method::kAuto && p.n <= options.exact_max_atoms);
    if (exact) {
      if (p.n > 30)
        return ResourceExhausted(fmt::format("exact inference on a component of {} free atoms (limit "
                                             "30); use --method mcsat", p.n));
      CURIO_ASSIGN_OR_RETURN(ExactOut e, Exact(p, options.keep_clause_probabilities));
      for (int a = 0; a < p.n; ++a) out.probability[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] = e.p[static_cast<std::size_t>(a)];
      for (std::size_t c = 0; c < e.clause_p.size(); ++c) out.clause_probability[static_cast<std::size_t>(p.clause_global[c])] = e.clause_p[c];
      out.log_partition += e.log_z;
      ++out.summary.exact_components;
      used_exact = true;
      continue;
    }
    out.log_partition = kNaN;
    const Method m = options.method == Method::kGibbs ? Method::kGibbs : Method::kMcSat;
    (m == Method::kGibbs ? used_gibbs : used_mcsat) = true;
    ++out.summary.sampled_components;
    const bool keep_trace = static_cast<double>(p.n) * options.samples <= 2.0e7;
    std::vector<ChainOut> runs;
    Timer st;
    for (int k = 0; k < chains; ++k) {
      std::vector<std::int8_t> warm_local;
      const std::vector<std::int8_t>* wp = nullptr;
      if (warm && !warm->chain_state[static_cast<std::size_t>(k)].empty()) {
        const auto& g = warm->chain_state[static_cast<std::size_t>(k)];
        if (g.size() == static_cast<std::size_t>(net.num_atoms())) {
          warm_local.resize(static_cast<std::size_t>(p.n));
          for (int a = 0; a < p.n; ++a) warm_local[static_cast<std::size_t>(a)] = g[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] > 0 ? 1 : 0;
          // repair blocks: exactly one true member
          for (const auto& b : p.blocks) {
            int first = -1;
            for (int a : b) if (warm_local[static_cast<std::size_t>(a)]) { if (first < 0) first = a; else warm_local[static_cast<std::size_t>(a)] = 0; }
            if (first < 0) warm_local[static_cast<std::size_t>(b[0])] = 1;
          }
          wp = &warm_local;
        }
      }
      CURIO_ASSIGN_OR_RETURN(ChainOut r, RunChain(p, options, m, root.Stream(ci * 1000003ULL + static_cast<std::uint64_t>(k)), wp,
                                                  keep_trace && chains >= 1, options.keep_clause_probabilities));
      runs.push_back(std::move(r));
      if (options.progress &&
          !options.progress(static_cast<long>(ci) * chains + k + 1, static_cast<long>(comps.size()) * chains, "sampling"))
        return Cancelled("inference cancelled");
    }
    sample_seconds += st.ElapsedSeconds();
    total_steps += static_cast<long>(options.burn_in + options.samples) * chains;
    const double total = static_cast<double>(options.samples) * chains;
    for (int a = 0; a < p.n; ++a) {
      double sum = 0.0;
      for (const ChainOut& r : runs) sum += r.count[static_cast<std::size_t>(a)];
      out.probability[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] = sum / total;
    }
    if (options.keep_clause_probabilities)
      for (int c = 0; c < p.num_clauses(); ++c) {
        double sum = 0.0;
        for (const ChainOut& r : runs) sum += r.clause_count[static_cast<std::size_t>(c)];
        out.clause_probability[static_cast<std::size_t>(p.clause_global[static_cast<std::size_t>(c)])] = sum / total;
      }
    if (warm)
      for (int k = 0; k < chains; ++k) {
        auto& g = warm->chain_state[static_cast<std::size_t>(k)];
        if (g.size() != static_cast<std::size_t>(net.num_atoms())) g.assign(static_cast<std::size_t>(net.num_atoms()), -1);
        for (int a = 0; a < p.n; ++a) g[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] = runs[static_cast<std::size_t>(k)].final_state[static_cast<std::size_t>(a)];
      }
    if (keep_trace) {
      std::vector<std::vector<double>> tr(static_cast<std::size_t>(chains));
      for (int a = 0; a < p.n; ++a) {
        if (!net.atom_is_query[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])]) continue;
        bool varies = false;
        for (int k = 0; k < chains; ++k) {
          auto& t = tr[static_cast<std::size_t>(k)];
          t.resize(static_cast<std::size_t>(options.samples));
          const auto& trace = runs[static_cast<std::size_t>(k)].trace;
          for (int i = 0; i < options.samples; ++i) {
            t[static_cast<std::size_t>(i)] = trace[static_cast<std::size_t>(i) * static_cast<std::size_t>(p.n) + static_cast<std::size_t>(a)];
            varies = varies || t[static_cast<std::size_t>(i)] != t[0];
          }
        }
        if (!varies) continue;
        const double ess = EffectiveSampleSize(tr);
        if (std::isfinite(ess)) min_ess = std::min(min_ess, ess);
        if (chains >= 2) {
          const double r = SplitRhat(tr);
          if (std::isfinite(r)) max_rhat = std::max(max_rhat, r);
        }
      }
    }
  }
  std::string method;
  if (used_exact) method = "exact";
  if (used_mcsat) method += method.empty() ? "mcsat" : "+mcsat";
  if (used_gibbs) method += method.empty() ? "gibbs" : "+gibbs";
  out.summary.method = method.empty() ? "none" : method;
  out.summary.max_rhat = max_rhat;
  out.summary.min_ess = std::isfinite(min_ess) ? min_ess : 0.0;
  out.summary.seconds = timer.ElapsedSeconds();
  out.summary.seconds_per_sample = total_steps > 0 ? sample_seconds / static_cast<double>(total_steps) : 0.0;
  return out;
}

Status SampleWorlds(const GroundNetwork& net, const InferenceOptions& options,
                    const std::function<void(const std::vector<std::int8_t>&)>& visit) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  std::vector<std::int8_t> values = net.atom_value;
  CURIO_ASSIGN_OR_RETURN(std::vector<Problem> comps, internal::Decompose(net, values, nullptr, nullptr));
  double bytes = 0.0;
  for (const Problem& p : comps) bytes += static_cast<double>(p.n) * options.samples * options.chains;
  if (bytes > 1.0e9)
    return ResourceExhausted(fmt::format("SampleWorlds would keep {:.3g} sampled values (limit 1e9); "
                                         "use fewer samples or chains", bytes));
  const Method m = options.method == Method::kGibbs ? Method::kGibbs : Method::kMcSat;
  Rng root(options.seed);
  std::vector<std::vector<ChainOut>> runs(comps.size());
  for (std::size_t ci = 0; ci < comps.size(); ++ci)
    for (int k = 0; k < options.chains; ++k) {
      CURIO_ASSIGN_OR_RETURN(ChainOut r, RunChain(comps[ci], options, m, root.Stream(ci * 1000003ULL + static_cast<std::uint64_t>(k)),
                                                  nullptr, true, false));
      runs[ci].push_back(std::move(r));
    }
  for (std::int8_t& v : values) v = v > 0 ? 1 : 0;  // unknown atoms outside every component: false
  for (int k = 0; k < options.chains; ++k)
    for (int s = 0; s < options.samples; ++s) {
      for (std::size_t ci = 0; ci < comps.size(); ++ci) {
        const Problem& p = comps[ci];
        const std::uint8_t* row = runs[ci][static_cast<std::size_t>(k)].trace.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(p.n);
        for (int a = 0; a < p.n; ++a) values[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] = static_cast<std::int8_t>(row[a]);
      }
      visit(values);
    }
  return Status::Ok();
}

// ---- MAP ----------------------------------------------------------------------------------
namespace {
// MaxWalkSAT with block-aware moves; cost = sum of violated soft weights (|w|) + hard_w * #hard.
std::vector<std::int8_t> MaxWalkSat(const Problem& p, const InferenceOptions& o, Rng& rng, double& best_cost) {
  double soft_total = 0.0;
  for (int c = 0; c < p.num_clauses(); ++c) if (!p.hard[static_cast<std::size_t>(c)]) soft_total += std::fabs(p.weight[static_cast<std::size_t>(c)]);
  const double hard_w = soft_total + 1.0;
  auto cost_of = [&](int c, int nt) -> double {
    if (p.hard[static_cast<std::size_t>(c)]) return nt == 0 ? hard_w : 0.0;
    const double w = p.weight[static_cast<std::size_t>(c)];
    if (w > 0) return nt == 0 ? w : 0.0;
    return nt > 0 ? -w : 0.0;
  };
  std::vector<std::int8_t> best;
  best_cost = std::numeric_limits<double>::infinity();
  for (int t = 0; t < o.map_tries; ++t) {
    State s;
    s.Init(p, internal::RandomAssignment(p, rng));
    std::vector<int> bad, pos(static_cast<std::size_t>(p.num_clauses()), -1);
    double cost = 0.0;
    auto refresh = [&](int c) {
      const bool is_bad = cost_of(c, s.ntrue[static_cast<std::size_t>(c)]) > 0.0;
      int& ps = pos[static_cast<std::size_t>(c)];
      if (is_bad && ps < 0) { ps = static_cast<int>(bad.size()); bad.push_back(c); }
      else if (!is_bad && ps >= 0) {
        const int last = bad.back();
        bad[static_cast<std::size_t>(ps)] = last;
        pos[static_cast<std::size_t>(last)] = ps;
        bad.pop_back();
        ps = -1;
      }
    };
    for (int c = 0; c < p.num_clauses(); ++c) { cost += cost_of(c, s.ntrue[static_cast<std::size_t>(c)]); refresh(c); }
    auto flip = [&](int a) {
      s.Flip(p, a, [&](int c, int old) {
        (void)old;
        cost -= cost_of(c, s.ntrue[static_cast<std::size_t>(c)]);
      });
      for (int sign = 0; sign < 2; ++sign) {
        const int l = 2 * a + sign;
        for (int k = p.ostart[static_cast<std::size_t>(l)]; k < p.ostart[static_cast<std::size_t>(l) + 1]; ++k) {
          const int c = p.occ[static_cast<std::size_t>(k)];
          cost += cost_of(c, s.ntrue[static_cast<std::size_t>(c)]);
          refresh(c);
        }
      }
    };
    auto move_of = [&](int a, int m[2]) {
      const int b = p.atom_block[static_cast<std::size_t>(a)];
      if (b < 0) { m[0] = a; m[1] = -1; return; }
      const int tr = s.block_true[static_cast<std::size_t>(b)];
      if (a != tr) { m[0] = tr; m[1] = a; return; }
      const auto& mem = p.blocks[static_cast<std::size_t>(b)];
      int c = mem[rng.UniformInt(mem.size() - 1)];
      if (c == tr) c = mem.back();
      m[0] = tr; m[1] = c;
    };
    auto apply = [&](const int m[2]) { flip(m[0]); if (m[1] >= 0) flip(m[1]); };
    auto undo = [&](const int m[2]) { if (m[1] >= 0) flip(m[1]); flip(m[0]); };
    if (cost < best_cost) { best_cost = cost; best = s.x; }
    for (int f = 0; f < o.map_flips && !bad.empty(); ++f) {
      const int c = bad[rng.UniformInt(bad.size())];
      const int b = p.cstart[static_cast<std::size_t>(c)], e = p.cstart[static_cast<std::size_t>(c) + 1];
      int chosen[2] = {-1, -1};
      if (rng.Bernoulli(o.map_noise)) {
        move_of(p.lits[static_cast<std::size_t>(b + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(e - b))))] >> 1, chosen);
      } else {
        double bc = std::numeric_limits<double>::infinity();
        for (int k = b; k < e; ++k) {
          int m[2];
          move_of(p.lits[static_cast<std::size_t>(k)] >> 1, m);
          apply(m);
          const double cc = cost;
          undo(m);
          if (cc < bc) { bc = cc; chosen[0] = m[0]; chosen[1] = m[1]; }
        }
      }
      if (chosen[0] < 0) continue;
      apply(chosen);
      if (cost < best_cost - 1e-12) { best_cost = cost; best = s.x; }
    }
  }
  return best;
}
}  // namespace

Result<MapResult> Map(const GroundNetwork& net, const InferenceOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Timer timer;
  MapResult out;
  std::vector<std::int8_t> values = net.atom_value;
  int fixed = 0, live = 0;
  CURIO_ASSIGN_OR_RETURN(std::vector<Problem> comps, internal::Decompose(net, values, &fixed, &live));
  out.summary.fixed_by_propagation = fixed;
  out.summary.live_clauses = live;
  out.summary.components = static_cast<int>(comps.size());
  out.value = values;
  Rng root(options.seed);
  for (std::size_t ci = 0; ci < comps.size(); ++ci) {
    const Problem& p = comps[ci];
    out.summary.free_atoms += p.n;
    out.summary.largest_component_atoms = std::max(out.summary.largest_component_atoms, p.n);
    std::vector<std::int8_t> x;
    if ((options.method == Method::kAuto && p.n <= options.exact_max_atoms) || options.method == Method::kExact) {
      if (p.n > 30) return ResourceExhausted(fmt::format("exact MAP on a component of {} free atoms (limit 30)", p.n));
      CURIO_ASSIGN_OR_RETURN(ExactOut e, Exact(p, false));
      x = e.best;
      ++out.summary.exact_components;
    } else {
      Rng rng = root.Stream(ci);
      double c = 0.0;
      x = MaxWalkSat(p, options, rng, c);
      ++out.summary.sampled_components;
    }
    for (int a = 0; a < p.n; ++a) out.value[static_cast<std::size_t>(p.global[static_cast<std::size_t>(a)])] = x[static_cast<std::size_t>(a)];
  }
  // Cost over the whole network.
  for (int c = 0; c < net.num_clauses(); ++c) {
    bool sat = false;
    for (int k = net.clause_start[static_cast<std::size_t>(c)]; k < net.clause_start[static_cast<std::size_t>(c) + 1]; ++k) {
      const int l = net.lits[static_cast<std::size_t>(k)];
      if ((out.value[static_cast<std::size_t>(LitAtom(l))] == 1) != LitNegated(l)) sat = true;
    }
    if (net.hard[static_cast<std::size_t>(c)]) { if (!sat) out.hard_satisfied = false; continue; }
    const double w = net.weight[static_cast<std::size_t>(c)];
    if (w > 0 && !sat) out.cost += w;
    if (w < 0 && sat) out.cost -= w;
  }
  for (const auto& b : net.blocks) {
    int n = 0;
    for (int a : b) n += out.value[static_cast<std::size_t>(a)] == 1 ? 1 : 0;
    if (n != 1) out.hard_satisfied = false;
  }
  out.summary.method = out.summary.sampled_components > 0 ? (out.summary.exact_components > 0 ? "exact+maxwalksat" : "maxwalksat") : "exact";
  out.summary.seconds = timer.ElapsedSeconds();
  return out;
}

}  // namespace curio::mln
