// SPDX-License-Identifier: MIT
#include "curio/mln/engine.h"

#include <cmath>
#include <fmt/format.h>

#include "curio/core/file.h"

namespace curio::mln {

Status EngineOptions::Validate() const { return grounding.Validate(); }

Result<Engine> Engine::FromText(std::string_view mln_text, std::string_view db_text,
                                const EngineOptions& options) {
  Mln mln;
  CURIO_RETURN_IF_ERROR(mln.Parse(mln_text, "<mln>"));
  Database db;
  if (!db_text.empty()) CURIO_RETURN_IF_ERROR(db.Parse(mln, db_text, "<db>"));
  return FromModel(std::move(mln), std::move(db), options);
}

Result<Engine> Engine::FromFiles(const std::string& mln_path, const std::string& db_path,
                                 const EngineOptions& options) {
  Mln mln;
  CURIO_RETURN_IF_ERROR(mln.ParseFile(mln_path));
  Database db;
  if (!db_path.empty()) CURIO_RETURN_IF_ERROR(db.ParseFile(mln, db_path));
  return FromModel(std::move(mln), std::move(db), options);
}

Result<Engine> Engine::FromModel(Mln mln, Database db, const EngineOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Engine e;
  e.mln_ = std::make_unique<Mln>(std::move(mln));
  e.db_ = std::move(db);
  e.options_ = options;
  e.resolved_ = options.grounding;
  auto resolve = [&](const std::vector<std::string>& names, std::vector<int>& ids, const char* what) -> Status {
    for (const std::string& n : names) {
      const int p = e.mln_->FindPredicate(n);
      if (p < 0) return InvalidArgument(fmt::format("EngineOptions::{}: unknown predicate '{}'", what, n));
      ids.push_back(p);
    }
    return Status::Ok();
  };
  CURIO_RETURN_IF_ERROR(resolve(options.query_predicates, e.resolved_.query_predicates, "query_predicates"));
  CURIO_RETURN_IF_ERROR(resolve(options.dynamic_predicates, e.resolved_.dynamic_predicates, "dynamic_predicates"));
  if (e.resolved_.query_predicates.empty()) {
    // Default: every predicate without evidence that is not closed-world or dynamic.
    std::vector<char> has(e.mln_->predicates().size(), 0);
    for (const GroundLiteral& g : e.db_.atoms) has[static_cast<std::size_t>(g.predicate)] = 1;
    for (std::size_t p = 0; p < has.size(); ++p) {
      bool dyn = false;
      for (int d : e.resolved_.dynamic_predicates) dyn = dyn || d == static_cast<int>(p);
      if (!has[p] && !dyn && !e.mln_->predicates()[p].closed_world) e.resolved_.query_predicates.push_back(static_cast<int>(p));
    }
  }
  return e;
}

Status Engine::EnsureGrounded() {
  if (!dirty_ && net_) return Status::Ok();
  CURIO_ASSIGN_OR_RETURN(GroundNetwork net, Ground(*mln_, db_, resolved_));
  net_ = std::make_unique<GroundNetwork>(std::move(net));
  ++groundings_;
  warm_ = {};
  prior_clause_.clear();
  for (const auto& [atom, p] : priors_) {
    CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseGroundAtom(*mln_, atom, false));
    const int a = net_->AddAtom(g.predicate, g.args, -1);
    prior_clause_.push_back(net_->AddUnitClause(a, false, std::log(p / (1.0 - p))));
  }
  dirty_ = false;
  last_probability_.clear();
  return Status::Ok();
}

Status Engine::AddConstant(std::string_view type, std::string_view constant) {
  const int t = mln_->FindType(type);
  if (t < 0) return InvalidArgument(fmt::format("unknown type '{}'", type));
  const int before = mln_->FindConstant(constant);
  CURIO_ASSIGN_OR_RETURN(int c, mln_->AddConstant(t, constant, {}, /*allow_extending_declared=*/true));
  if (before < 0 || !net_ || static_cast<std::uint64_t>(c) >= net_->radix) dirty_ = true;
  else dirty_ = true;  // a new member of a type changes the groundings
  return Status::Ok();
}

Status Engine::SetValue(std::string_view atom, int value) {
  CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseGroundAtom(*mln_, atom, false));
  if (!g.value) return InvalidArgument(fmt::format("atom '{}' must be given without '!'", atom));
  bool found = false;
  for (std::size_t i = 0; i < db_.atoms.size(); ++i) {
    GroundLiteral& e = db_.atoms[i];
    if (e.predicate != g.predicate || e.args != g.args) continue;
    found = true;
    if (value < 0) {
      db_.atoms.erase(db_.atoms.begin() + static_cast<long>(i));
    } else {
      e.value = value == 1;
    }
    break;
  }
  if (!found && value >= 0) {
    g.value = value == 1;
    db_.atoms.push_back(g);
  }
  last_probability_.clear();
  if (dirty_ || !net_) return Status::Ok();
  bool dynamic = false;
  for (int d : resolved_.dynamic_predicates) dynamic = dynamic || d == g.predicate;
  const int a = net_->FindAtom(g.predicate, g.args);
  if (dynamic || (a >= 0 && net_->atom_is_query[static_cast<std::size_t>(a)])) {
    if (a >= 0) {
      int v = value;
      if (v < 0 && dynamic && net_->predicate_closed_default[static_cast<std::size_t>(g.predicate)]) v = 0;
      net_->atom_value[static_cast<std::size_t>(a)] = static_cast<std::int8_t>(v);
    }
    return Status::Ok();  // no regrounding needed
  }
  dirty_ = true;  // evidence on a pruned predicate: reground at the next query
  return Status::Ok();
}

Status Engine::SetEvidence(std::string_view atom, bool value) { return SetValue(atom, value ? 1 : 0); }
Status Engine::ClearEvidence(std::string_view atom) { return SetValue(atom, -1); }

Status Engine::SetPrior(std::string_view atom, double p) {
  if (!(p > 0.0 && p < 1.0)) return InvalidArgument(fmt::format("SetPrior: p = {}; must be in (0, 1)", p));
  CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseGroundAtom(*mln_, atom, false));
  const std::string key = mln_->AtomString(g.predicate, g.args);
  last_probability_.clear();
  for (std::size_t i = 0; i < priors_.size(); ++i) {
    if (priors_[i].first != key) continue;
    priors_[i].second = p;
    if (!dirty_ && net_) net_->weight[static_cast<std::size_t>(prior_clause_[i])] = std::log(p / (1.0 - p));
    return Status::Ok();
  }
  priors_.emplace_back(key, p);
  if (!dirty_ && net_) {
    const int a = net_->AddAtom(g.predicate, g.args, -1);
    prior_clause_.push_back(net_->AddUnitClause(a, false, std::log(p / (1.0 - p))));
  }
  return Status::Ok();
}

Result<std::vector<AtomProbability>> Engine::Query(const InferenceOptions& options) {
  CURIO_RETURN_IF_ERROR(EnsureGrounded());
  CURIO_ASSIGN_OR_RETURN(Marginals m, Infer(*net_, options, &warm_));
  last_summary_ = m.summary;
  last_probability_ = m.probability;
  std::vector<AtomProbability> out;
  for (int a = 0; a < net_->num_atoms(); ++a) {
    if (!net_->atom_is_query[static_cast<std::size_t>(a)]) continue;
    out.push_back({mln_->AtomString(net_->atom_predicate[static_cast<std::size_t>(a)], net_->atom_args[static_cast<std::size_t>(a)]),
                   m.probability[static_cast<std::size_t>(a)]});
  }
  return out;
}

Result<double> Engine::Probability(std::string_view atom, const InferenceOptions& options) {
  CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseGroundAtom(*mln_, atom, false));
  if (last_probability_.empty() || dirty_) {
    CURIO_ASSIGN_OR_RETURN(auto r, Query(options));
    (void)r;
  }
  const int a = net_->FindAtom(g.predicate, g.args);
  if (a < 0) {
    // Not in the network: decided by evidence / closed world, or unconstrained (0.5).
    for (const GroundLiteral& e : db_.atoms)
      if (e.predicate == g.predicate && e.args == g.args) return e.value ? 1.0 : 0.0;
    return NotFound(fmt::format("atom '{}' is not in the ground network (it occurs in no ground clause)", atom));
  }
  return last_probability_[static_cast<std::size_t>(a)];
}

Result<MapResult> Engine::MapState(const InferenceOptions& options) {
  CURIO_RETURN_IF_ERROR(EnsureGrounded());
  return Map(*net_, options);
}

}  // namespace curio::mln
