// SPDX-License-Identifier: MIT
// Continual abduction: verifying and falsifying the assertions of partial proofs (Janíček 2012;
// Brenner & Nebel 2009 continual planning; notes §5.4).
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "curio/abduction/abduce.h"

namespace curio::abduction {
namespace {

using Bindings = std::map<std::string, Term>;

Term Apply(const Term& t, const Bindings& b) {
  if (t.kind == Term::Kind::kVariable) {
    auto it = b.find(t.name);
    return it == b.end() ? t : Apply(it->second, b);
  }
  Term out = t;
  for (Term& a : out.args) a = Apply(a, b);
  return out;
}

Literal Apply(const Literal& l, const Bindings& b) {
  Literal out = l;
  for (Term& a : out.args) a = Apply(a, b);
  return out;
}

// One-way matching: binds the variables of `pattern` so that it equals `instance`.
bool Match(const Term& pattern, const Term& instance, Bindings& b) {
  if (pattern.kind == Term::Kind::kVariable) {
    auto it = b.find(pattern.name);
    if (it != b.end()) return it->second == instance;
    b.emplace(pattern.name, instance);
    return true;
  }
  if (pattern.kind != instance.kind || pattern.name != instance.name ||
      pattern.args.size() != instance.args.size())
    return false;
  for (std::size_t i = 0; i < pattern.args.size(); ++i)
    if (!Match(pattern.args[i], instance.args[i], b)) return false;
  return true;
}

bool Match(const Literal& pattern, const Literal& instance, Bindings& b) {
  if (pattern.predicate != instance.predicate || pattern.args.size() != instance.args.size())
    return false;
  for (std::size_t i = 0; i < pattern.args.size(); ++i)
    if (!Match(pattern.args[i], instance.args[i], b)) return false;
  return true;
}

// Applies `b` to every literal of `p`; false when an inequality becomes violated.
bool ApplyToProof(Proof& p, const Bindings& b) {
  for (ProofNode& n : p.nodes) n.literal = Apply(n.literal, b);
  for (Assumption& a : p.assumed) a.literal = Apply(a.literal, b);
  for (OpenAssertion& a : p.open_assertions) a.literal = Apply(a.literal, b);
  for (Literal& l : p.proved) l = Apply(l, b);
  for (auto& [x, v] : p.equalities) v = Apply(v, b);
  for (const auto& [name, value] : b) p.equalities.emplace_back(Term::Var(name), value);
  for (auto& [x, y] : p.inequalities) {
    x = Apply(x, b);
    y = Apply(y, b);
    if (x == y) return false;
  }
  return true;
}

bool Mentions(const Proof& p, const Literal& ground) {
  for (const ProofNode& n : p.nodes)
    if (n.literal == ground) return true;
  return false;
}

void SortProofs(std::vector<Proof>& v) {
  std::stable_sort(v.begin(), v.end(), [](const Proof& a, const Proof& b) {
    return a.cost < b.cost;
  });
}

}  // namespace

ContinualAbducer::ContinualAbducer(AbductionOptions options, KnowledgeBase kb, Problem problem)
    : options_(std::move(options)), kb_(std::move(kb)), problem_(std::move(problem)) {}

Status ContinualAbducer::Start() { return Reabduce(); }

Status ContinualAbducer::Reabduce() {
  CURIO_ASSIGN_OR_RETURN(AbductionResult r, Abduce(options_, kb_, problem_));
  proofs_ = std::move(r.proofs);
  summary_ = r.summary;
  ++reabductions_;
  return Status::Ok();
}

const Proof* ContinualAbducer::Best() const { return proofs_.empty() ? nullptr : &proofs_[0]; }

std::vector<OpenAssertion> ContinualAbducer::Gaps() const {
  return proofs_.empty() ? std::vector<OpenAssertion>{} : proofs_[0].open_assertions;
}

Status ContinualAbducer::Verify(const Literal& instance) {
  bool any = false;
  std::vector<Proof> kept;
  for (Proof& p : proofs_) {
    bool keep = true;
    for (std::size_t i = 0; i < p.open_assertions.size();) {
      Bindings b;
      if (!Match(p.open_assertions[i].literal, instance, b)) {
        ++i;
        continue;
      }
      any = true;
      // The hole closes: its cost is refunded and the node is now proved by the new fact.
      const OpenAssertion closed = p.open_assertions[i];
      p.open_assertions.erase(p.open_assertions.begin() + static_cast<std::ptrdiff_t>(i));
      p.cost -= closed.cost;
      if (closed.node >= 0 && closed.node < static_cast<int>(p.nodes.size()))
        p.nodes[static_cast<std::size_t>(closed.node)].fate = ProofNode::Fate::kProved;
      p.proved.push_back(instance);
      if (!ApplyToProof(p, b)) {
        keep = false;
        break;
      }
      i = 0;  // bindings may have made another assertion match
    }
    for (const Literal& neg : problem_.negative_facts)
      if (keep && Mentions(p, neg)) keep = false;
    if (keep) kept.push_back(std::move(p));
  }
  if (!any)
    return InvalidArgument(fmt::format("verify {}: no stored proof has an open assertion that "
                                       "unifies with it",
                                       instance.ToString()));
  proofs_ = std::move(kept);
  SortProofs(proofs_);
  if (instance.IsGround()) problem_.facts.push_back(instance);
  if (proofs_.empty()) return Reabduce();
  return Status::Ok();
}

Status ContinualAbducer::Falsify(const Literal& literal) {
  std::vector<Proof> kept;
  for (Proof& p : proofs_) {
    bool drop = false;
    if (literal.IsGround()) {
      drop = Mentions(p, literal);
    } else {
      for (const OpenAssertion& a : p.open_assertions) {
        Bindings b;
        if (Match(literal, a.literal, b)) drop = true;
      }
    }
    if (!drop) kept.push_back(std::move(p));
  }
  proofs_ = std::move(kept);
  if (literal.IsGround()) {
    negative_.push_back(literal);
    problem_.negative_facts.push_back(literal);
  }
  if (proofs_.empty()) return Reabduce();
  return Status::Ok();
}

Status ContinualAbducer::Resolve(AssertionSolver& solver) {
  std::set<std::string> unknown;
  for (int round = 0; round < 10'000; ++round) {
    const Proof* best = Best();
    if (best == nullptr) return Status::Ok();
    bool changed = false;
    for (const OpenAssertion& a : std::vector<OpenAssertion>(best->open_assertions)) {
      const std::string key = a.literal.ToString();
      if (unknown.count(key) != 0) continue;
      const AssertionOutcome out = solver.Check(a.literal);
      for (const Literal& f : out.facts)
        if (f.IsGround() && !f.IsBuiltin()) problem_.facts.push_back(f);
      if (out.verdict == AssertionOutcome::Verdict::kVerified) {
        CURIO_RETURN_IF_ERROR(Verify(out.instance ? *out.instance : a.literal));
        changed = true;
        break;
      }
      if (out.verdict == AssertionOutcome::Verdict::kFalsified) {
        CURIO_RETURN_IF_ERROR(Falsify(a.literal));
        changed = true;
        break;
      }
      unknown.insert(key);
    }
    if (!changed) return Status::Ok();
  }
  return Internal("ContinualAbducer::Resolve did not settle in 10000 rounds");
}

}  // namespace curio::abduction
