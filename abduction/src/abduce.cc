// SPDX-License-Identifier: MIT
// Depth-first branch and bound over partial proofs (Stickel 1991's goal-by-goal procedure with a
// cost bound). Goals are resolved in creation order (observations, then antecedents breadth
// first); for the next goal the choices are: prove from a fact; join (factor with) an earlier
// literal of the same predicate; join and backchain; backchain on a rule; assume / leave as an
// assertion. A group of factored literals pays the minimum cost of its members, or 0 when one of
// them is proved or backchained. Children are visited cheapest bound first; a subtree is cut when
// its admissible bound reaches the k-th best cost found.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <unordered_set>

#include "curio/abduction/abduce.h"
#include "engine.h"

namespace curio::abduction {

std::string_view FateName(ProofNode::Fate fate) {
  switch (fate) {
    case ProofNode::Fate::kAssumed: return "assumed";
    case ProofNode::Fate::kProved: return "proved";
    case ProofNode::Fate::kBackchained: return "backchained";
    case ProofNode::Fate::kFactored: return "factored";
    case ProofNode::Fate::kAsserted: return "asserted";
  }
  return "?";
}

std::string_view TerminationName(Termination t) {
  switch (t) {
    case Termination::kOptimal: return "optimal";
    case Termination::kTimeLimit: return "time_limit";
    case Termination::kNodeLimit: return "node_limit";
    case Termination::kCancelled: return "cancelled";
    case Termination::kMemoryLimit: return "memory_limit";
    case Termination::kNoProof: return "no_proof";
  }
  return "?";
}

Status AbductionOptions::Validate() const {
  if (max_depth < 0 || max_depth > 64)
    return InvalidArgument(
        fmt::format("AbductionOptions::max_depth = {}; must be in [0, 64]", max_depth));
  if (k_best < 1)
    return InvalidArgument(fmt::format("AbductionOptions::k_best = {}; must be >= 1", k_best));
  if (!(time_limit_s >= 0.0) || !std::isfinite(time_limit_s))
    return InvalidArgument(
        fmt::format("AbductionOptions::time_limit_s = {}; must be >= 0", time_limit_s));
  if (max_nodes < 1)
    return InvalidArgument(fmt::format("AbductionOptions::max_nodes = {}; must be >= 1", max_nodes));
  if (max_goals < 1)
    return InvalidArgument(fmt::format("AbductionOptions::max_goals = {}; must be >= 1", max_goals));
  if (!(assertion_cost >= 0.0) || !std::isfinite(assertion_cost))
    return InvalidArgument(
        fmt::format("AbductionOptions::assertion_cost = {}; must be >= 0", assertion_cost));
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon))
    return InvalidArgument(fmt::format("AbductionOptions::epsilon = {}; must be >= 0", epsilon));
  return Status::Ok();
}

namespace internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class Searcher {
 public:
  Searcher(const AbductionOptions& o, const Compiled& c, bool exhaustive, std::int64_t max_proofs)
      : o_(o), c_(c), state_(c, o.assertion_cost), exhaustive_(exhaustive),
        max_proofs_(max_proofs),
        deadline_(Deadline::After(o.time_limit_s)),
        use_keys_(!exhaustive && state_.CanonicalKeysValid()) {}

  void Run() {
    if (!state_.Init()) {
      summary_.message = "no proof: the observations' equalities and inequalities are inconsistent";
      return;
    }
    if (exhaustive_) {
      Recurse(0.0);
      return;
    }
    // Two passes: first only the partial proofs whose bound does not exceed the root's (when the
    // bound is tight this finds and proves the optimum without looking further; IDA*, Korf 1985,
    // with one threshold), then plain depth-first branch and bound. More thresholds were measured
    // to cost more than they save (the first incumbent is good once the bound is).
    const double root = state_.LowerBound();
    summary_.root_lower_bound = root;
    proven_lb_ = root;
    threshold_ = root;
    next_threshold_ = kInf;
    // The threshold pass gets a node budget: on a plateau of equal bounds it would otherwise
    // enumerate every partial proof at the root bound before looking at a dearer one.
    pass_budget_ = summary_.nodes_expanded + kThresholdPassNodes;
    Recurse(root);
    pass_budget_ = -1;
    seen_.clear();  // the threshold pass's subtrees were searched only to its threshold
    seen_bytes_ = 0;
    if (stopped()) return;
    const bool enough = static_cast<int>(proofs_.size()) >= o_.k_best;
    if (abandoned_) {
      abandoned_ = false;
    } else {
      if ((enough && proofs_.back().cost <= root + o_.epsilon) || next_threshold_ == kInf) return;
      proven_lb_ = next_threshold_;
    }
    threshold_ = kInf;
    Recurse(root);
  }

  std::vector<Proof>& proofs() { return proofs_; }
  Summary& summary() { return summary_; }
  bool stopped() const { return stop_ != Termination::kOptimal; }
  Termination stop_reason() const { return stop_; }
  double frontier_lb() const { return std::max(frontier_lb_, proven_lb_); }
  bool overflow() const { return overflow_; }

 private:
  double Bound() const {
    if (exhaustive_ || static_cast<int>(proofs_.size()) < o_.k_best) return kInf;
    return proofs_.back().cost;
  }

  bool CheckLimits() {
    if (stop_ != Termination::kOptimal) return true;
    if (summary_.nodes_expanded >= o_.max_nodes) {
      stop_ = Termination::kNodeLimit;
    } else if (static_cast<std::int64_t>(state_.goals().size()) > o_.max_goals) {
      stop_ = Termination::kMemoryLimit;
    } else if ((summary_.nodes_expanded & 15) == 0) {
      if (deadline_.Expired()) stop_ = Termination::kTimeLimit;
      if (o_.progress && !o_.progress(summary_.nodes_expanded, o_.max_nodes, "abduce")) stop_ = Termination::kCancelled;
    }
    return stop_ != Termination::kOptimal;
  }

  void Record() {
    if (state_.ViolatesNegative()) return;
    Proof p = state_.Extract(o_);
    if (exhaustive_) {
      if (static_cast<std::int64_t>(proofs_.size()) >= max_proofs_) {
        overflow_ = true;
        stop_ = Termination::kNodeLimit;
        return;
      }
      proofs_.push_back(std::move(p));
      return;
    }
    std::string sig = ProofKey(p);
    if (keys_.count(sig) != 0) return;
    auto pos = std::upper_bound(proofs_.begin(), proofs_.end(), p.cost,
                                [](double c, const Proof& q) { return c < q.cost; });
    const auto at = static_cast<std::size_t>(pos - proofs_.begin());
    if (static_cast<int>(at) >= o_.k_best) return;
    keys_.insert(sig);
    proofs_.insert(pos, std::move(p));
    if (static_cast<int>(proofs_.size()) > o_.k_best) {
      keys_.erase(ProofKey(proofs_.back()));
      proofs_.pop_back();
    }
  }

  // Two proofs that assume and assert the same literals with the same explanations are one
  // explanation for k-best purposes.
  static std::string ProofKey(const Proof& p) {
    std::vector<std::string> parts;
    for (const ProofNode& n : p.nodes) {
      switch (n.fate) {
        case ProofNode::Fate::kAssumed: parts.push_back("A " + n.literal.ToString()); break;
        case ProofNode::Fate::kAsserted: parts.push_back("S " + n.literal.ToString()); break;
        case ProofNode::Fate::kBackchained:
          parts.push_back("B " + n.literal.ToString() + " " + n.rule);
          break;
        case ProofNode::Fate::kProved: parts.push_back("P " + n.literal.ToString()); break;
        case ProofNode::Fate::kFactored: break;
      }
    }
    std::sort(parts.begin(), parts.end());
    parts.erase(std::unique(parts.begin(), parts.end()), parts.end());
    std::string key = fmt::format("{:.9g}|", p.cost);
    for (const std::string& s : parts) key += s + "\n";
    return key;
  }

  // `parent_f`: the parent's bound, which holds for every completion of the children too
  // (pathmax).
  void Recurse(double parent_f) {
    ++summary_.nodes_expanded;
    summary_.goal_literals_max =
        std::max(summary_.goal_literals_max, static_cast<int>(state_.goals().size()));
    if (state_.Complete()) {
      Record();
      return;
    }
    if (!use_keys_) {
      Expand(parent_f);
      return;
    }
    // Transposition table (Reinefeld & Marsland 1994, for depth-first search): different decision
    // sequences reach the same partial proof up to a renaming of Skolem terms (a literal factored
    // with an explained literal, or backchained on the same rule with every antecedent factored
    // with that literal's; the same groups formed in another order). A state whose subtree was
    // searched to the end has had every completion below the current bound recorded then: the
    // bound only falls, so searching it again cannot find anything.
    std::string key;
    state_.CanonicalKey(key);
    if (seen_.count(key) != 0) {
      ++summary_.nodes_transposed;
      return;
    }
    Expand(parent_f);
    if (stopped() || abandoned_ || seen_bytes_ > kSeenBytes) return;
    seen_bytes_ += key.size() + 64;
    seen_.insert(std::move(key));
  }

  void Expand(double parent_f) {    std::vector<Choice> choices;
    state_.Choices(o_, choices);
    const State::Mark mark = state_.Save();
    // Evaluate every child's bound, then visit them cheapest first.
    std::vector<Choice> live;
    live.reserve(choices.size());
    for (Choice& ch : choices) {
      ++summary_.nodes_generated;
      if (state_.Apply(o_, ch)) {
        ch.f = exhaustive_ ? 0.0 : std::max(parent_f, state_.LowerBound(Bound() - o_.epsilon));
        live.push_back(ch);
      }
      state_.Undo(mark);
    }
    if (!exhaustive_)
      std::stable_sort(live.begin(), live.end(),
                       [](const Choice& a, const Choice& b) { return a.f < b.f; });
    for (std::size_t i = 0; i < live.size(); ++i) {
      const Choice& ch = live[i];
      if (CheckLimits()) {
        for (std::size_t j = i; j < live.size(); ++j) frontier_lb_ = std::min(frontier_lb_, live[j].f);
        return;
      }
      if (!exhaustive_ && ch.f >= Bound() - o_.epsilon) {
        summary_.nodes_pruned += static_cast<std::int64_t>(live.size() - i);
        return;  // sorted: every later child is cut too
      }
      if (pass_budget_ >= 0 && summary_.nodes_expanded >= pass_budget_) {
        abandoned_ = true;
        return;
      }
      if (ch.f > threshold_ + o_.epsilon) {
        next_threshold_ = std::min(next_threshold_, ch.f);
        summary_.nodes_pruned += static_cast<std::int64_t>(live.size() - i);
        return;
      }
      const bool applied = state_.Apply(o_, ch);
      if (applied) Recurse(ch.f);
      state_.Undo(mark);
      if (abandoned_) return;
      if (stopped()) {
        frontier_lb_ = std::min(frontier_lb_, ch.f);
        for (std::size_t j = i + 1; j < live.size(); ++j)
          frontier_lb_ = std::min(frontier_lb_, live[j].f);
        return;
      }
    }
  }

  const AbductionOptions& o_;
  const Compiled& c_;
  State state_;
  bool exhaustive_;
  std::int64_t max_proofs_;
  Deadline deadline_;
  std::vector<Proof> proofs_;
  std::set<std::string> keys_;
  Summary summary_;
  Termination stop_ = Termination::kOptimal;
  double frontier_lb_ = kInf;
  double proven_lb_ = 0.0;      // every proof costs at least this (completed IDA* iterations)
  static constexpr std::int64_t kThresholdPassNodes = 4096;
  std::int64_t pass_budget_ = -1;  // node count at which the threshold pass gives up (-1: none)
  bool abandoned_ = false;        // the threshold pass ran out of its budget
  double threshold_ = kInf;     // current IDA* threshold
  double next_threshold_ = kInf;  // least bound cut by the threshold in this iteration
  bool overflow_ = false;
  // Keys of the states whose subtrees were searched to the end in this pass (bounded memory).
  bool use_keys_ = false;
  std::unordered_set<std::string> seen_;
  std::size_t seen_bytes_ = 0;
  static constexpr std::size_t kSeenBytes = std::size_t{64} << 20;
};

}  // namespace
}  // namespace internal

namespace {

Result<AbductionResult> Search(const AbductionOptions& options, const internal::Compiled& compiled,
                               const Timer& timer) {
  internal::Searcher s(options, compiled, /*exhaustive=*/false, 0);
  s.Run();
  AbductionResult out;
  out.proofs = std::move(s.proofs());
  Summary& sum = out.summary;
  sum = s.summary();
  sum.seconds = timer.ElapsedSeconds();
  sum.usable = !out.proofs.empty();
  if (!s.stopped()) {
    sum.termination = out.proofs.empty() ? Termination::kNoProof : Termination::kOptimal;
    sum.proven_optimal = !out.proofs.empty();
    sum.lower_bound = out.proofs.empty() ? 0.0 : out.proofs.front().cost;
    if (out.proofs.empty() && sum.message.empty())
      sum.message = "no proof: every candidate violates a constraint (prove-mode literal without "
                    "a fact, inequality, or negative fact)";
  } else {
    sum.termination = s.stop_reason();
    sum.proven_optimal = false;
    const double best = out.proofs.empty() ? std::numeric_limits<double>::infinity()
                                           : out.proofs.front().cost;
    sum.lower_bound = std::min(best, s.frontier_lb());
    if (!std::isfinite(sum.lower_bound)) sum.lower_bound = 0.0;
    sum.message = fmt::format("stopped by {} after {} nodes; best so far {}",
                              TerminationName(sum.termination), sum.nodes_expanded,
                              out.proofs.empty() ? std::string("none")
                                                 : fmt::format("{:.6g}", best));
  }
  return out;
}

}  // namespace

Result<CompiledKb> CompiledKb::Compile(KnowledgeBase kb, int max_depth) {
  AbductionOptions o;
  o.max_depth = max_depth;
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(kb.Validate());
  CompiledKb out;
  CURIO_ASSIGN_OR_RETURN(internal::Compiled c, internal::CompileKb(kb, max_depth));
  out.compiled_ = std::make_shared<const internal::Compiled>(std::move(c));
  out.kb_ = std::make_shared<const KnowledgeBase>(std::move(kb));
  out.max_depth_ = max_depth;
  return out;
}

Result<AbductionResult> Abduce(const AbductionOptions& options, const CompiledKb& kb,
                               const Problem& problem) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  if (kb.compiled_ == nullptr) return InvalidArgument("Abduce: the CompiledKb is empty");
  Timer timer;
  if (options.max_depth != kb.max_depth()) {
    CURIO_ASSIGN_OR_RETURN(internal::Compiled compiled,
                           internal::Compile(kb.kb(), problem, options.max_depth));
    return Search(options, compiled, timer);
  }
  CURIO_ASSIGN_OR_RETURN(internal::Compiled compiled, internal::AddProblem(*kb.compiled_, problem));
  return Search(options, compiled, timer);
}

Result<AbductionResult> Abduce(const AbductionOptions& options, const KnowledgeBase& kb,
                               const Problem& problem) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  CURIO_RETURN_IF_ERROR(kb.Validate());
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(internal::Compiled compiled,
                         internal::Compile(kb, problem, options.max_depth));
  return Search(options, compiled, timer);
}

Result<std::vector<Proof>> EnumerateAllProofs(const AbductionOptions& options,
                                              const KnowledgeBase& kb, const Problem& problem,
                                              std::int64_t max_proofs) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  CURIO_RETURN_IF_ERROR(kb.Validate());
  AbductionOptions o = options;
  o.time_limit_s = 0.0;
  o.max_nodes = std::numeric_limits<std::int64_t>::max();
  CURIO_ASSIGN_OR_RETURN(internal::Compiled compiled, internal::Compile(kb, problem, o.max_depth));
  internal::Searcher s(o, compiled, /*exhaustive=*/true, max_proofs);
  s.Run();
  if (s.overflow())
    return ResourceExhausted(fmt::format("more than {} proofs", max_proofs));
  std::vector<Proof> proofs = std::move(s.proofs());
  std::stable_sort(proofs.begin(), proofs.end(),
                   [](const Proof& a, const Proof& b) { return a.cost < b.cost; });
  return proofs;
}

}  // namespace curio::abduction
