// SPDX-License-Identifier: MIT
#include "curio/abduction/synthetic.h"

#include <fmt/format.h>

#include <algorithm>

#include "curio/core/rng.h"

namespace curio::abduction {
namespace {

struct Role {
  int relation;     // relation linking a step to the filler
  int object_type;  // type of the filler
};

struct Plan {
  std::vector<int> steps;   // action types
  std::vector<Role> roles;  // role fillers
  std::vector<int> step_role;  // for each step, the role its relation talks about
  int parent = -1;          // top plan this sub-plan is a step of
};

Literal Lit(std::string pred, std::vector<Term> args) { return {std::move(pred), std::move(args)}; }
Antecedent Ante(Literal l, double w) { return {std::move(l), Mode::kAssume, w, std::nullopt}; }

int Pick(Rng& rng, int n) { return static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(n))); }

}  // namespace

Status PlanKbOptions::Validate() const {
  auto need = [](bool ok, const char* field, int v, const char* rule) -> Status {
    if (ok) return Status::Ok();
    return InvalidArgument(fmt::format("PlanKbOptions::{} = {}; must be {}", field, v, rule));
  };
  CURIO_RETURN_IF_ERROR(need(top_plans >= 1, "top_plans", top_plans, ">= 1"));
  CURIO_RETURN_IF_ERROR(need(sub_plans >= 0, "sub_plans", sub_plans, ">= 0"));
  CURIO_RETURN_IF_ERROR(need(action_types >= 1, "action_types", action_types, ">= 1"));
  CURIO_RETURN_IF_ERROR(need(relation_types >= 1, "relation_types", relation_types, ">= 1"));
  CURIO_RETURN_IF_ERROR(need(object_types >= 1, "object_types", object_types, ">= 1"));
  CURIO_RETURN_IF_ERROR(need(min_observations >= 1, "min_observations", min_observations, ">= 1"));
  CURIO_RETURN_IF_ERROR(need(max_observations >= min_observations, "max_observations",
                             max_observations, ">= min_observations"));
  return Status::Ok();
}

Result<PlanRecognitionSet> GeneratePlanRecognition(const PlanKbOptions& o, int problems) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  if (problems < 0) return InvalidArgument(fmt::format("problems = {}; must be >= 0", problems));
  Rng rng(o.seed);
  const int n_plans = o.top_plans + o.sub_plans;
  std::vector<Plan> plans(static_cast<std::size_t>(n_plans));
  for (int p = 0; p < n_plans; ++p) {
    Plan& plan = plans[static_cast<std::size_t>(p)];
    const int n_roles = 2 + Pick(rng, 2);
    for (int r = 0; r < n_roles; ++r)
      plan.roles.push_back({Pick(rng, o.relation_types), Pick(rng, o.object_types)});
    const int n_steps = 3 + Pick(rng, 2);
    for (int s = 0; s < n_steps; ++s) {
      plan.steps.push_back(Pick(rng, o.action_types));
      plan.step_role.push_back(Pick(rng, n_roles));
    }
    if (p >= o.top_plans) plan.parent = Pick(rng, o.top_plans);
  }
  auto plan_pred = [](int p) { return fmt::format("plan{}", p); };
  auto step_pred = [](int p, int s) { return fmt::format("step{}_{}", p, s); };
  auto role_pred = [](int p, int r) { return fmt::format("role{}_{}", p, r); };
  auto act_pred = [](int a) { return fmt::format("act{}", a); };
  auto rel_pred = [](int r) { return fmt::format("rel{}", r); };
  auto type_pred = [](int t) { return fmt::format("type{}", t); };
  const Term s = Term::Var("S");
  const Term e = Term::Var("E");
  const Term x = Term::Var("X");
  const Term t = Term::Var("T");

  PlanRecognitionSet out;
  KnowledgeBase& kb = out.kb;
  auto add_rule = [&](std::string name, std::vector<Antecedent> body, Literal head) {
    Rule r;
    r.name = std::move(name);
    r.body = std::move(body);
    r.head = {std::move(head)};
    kb.rules.push_back(std::move(r));
  };
  for (int p = 0; p < n_plans; ++p) {
    const Plan& plan = plans[static_cast<std::size_t>(p)];
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
      const int si = static_cast<int>(k);
      // A step is explained by its plan (Ng & Mooney: (inst ?e going) <- (shopping ?s) ...).
      add_rule(fmt::format("p{}_step{}", p, si),
               {Ante(Lit(plan_pred(p), {s}), 0.6), Ante(Lit(step_pred(p, si), {s, e}), 0.6)},
               Lit(act_pred(plan.steps[k]), {e}));
      // The relation between the step and the filler of its role.
      const int role = plan.step_role[k];
      add_rule(fmt::format("p{}_step{}_rel", p, si),
               {Ante(Lit(plan_pred(p), {s}), 0.4), Ante(Lit(step_pred(p, si), {s, e}), 0.4),
                Ante(Lit(role_pred(p, role), {s, x}), 0.4)},
               Lit(rel_pred(plan.roles[static_cast<std::size_t>(role)].relation), {e, x}));
    }
    for (std::size_t r = 0; r < plan.roles.size(); ++r) {
      const int ri = static_cast<int>(r);
      add_rule(fmt::format("p{}_role{}_type", p, ri),
               {Ante(Lit(plan_pred(p), {s}), 0.6), Ante(Lit(role_pred(p, ri), {s, x}), 0.6)},
               Lit(type_pred(plan.roles[r].object_type), {x}));
    }
    if (plan.parent >= 0)
      add_rule(fmt::format("p{}_sub_of_p{}", p, plan.parent),
               {Ante(Lit(plan_pred(plan.parent), {t}), 0.6),
                Ante(Lit(fmt::format("sub{}_{}", plan.parent, p), {t, s}), 0.6)},
               Lit(plan_pred(p), {s}));
  }

  for (int k = 0; k < problems; ++k) {
    Problem prob;
    prob.name = fmt::format("story{}", k + 1);
    int next_e = 1;
    int next_x = 1;
    auto entity = [&](const char* prefix, int& counter) {
      const std::string name = fmt::format("{}{}", prefix, counter++);
      return o.variable_entities ? Term::Var(name) : Term::Const(name);
    };
    const int target = o.min_observations +
                       Pick(rng, o.max_observations - o.min_observations + 1);
    // One top plan and, when it has any, one of its sub-plans.
    std::vector<int> chosen{Pick(rng, o.top_plans)};
    std::vector<int> subs;
    for (int p = o.top_plans; p < n_plans; ++p)
      if (plans[static_cast<std::size_t>(p)].parent == chosen[0]) subs.push_back(p);
    if (!subs.empty()) chosen.push_back(subs[static_cast<std::size_t>(Pick(rng, static_cast<int>(subs.size())))]);
    std::vector<Observation> obs;
    auto tell = [&](int p) {
      const Plan& plan = plans[static_cast<std::size_t>(p)];
      std::vector<Term> fillers;
      for (std::size_t r = 0; r < plan.roles.size(); ++r) fillers.push_back(entity("x", next_x));
      std::vector<bool> typed(plan.roles.size(), false);
      for (std::size_t st = 0; st < plan.steps.size(); ++st) {
        const Term ev = entity("e", next_e);
        obs.push_back({Lit(act_pred(plan.steps[st]), {ev}), 10.0});
        const auto role = static_cast<std::size_t>(plan.step_role[st]);
        obs.push_back({Lit(rel_pred(plan.roles[role].relation), {ev, fillers[role]}), 10.0});
        if (!typed[role]) {
          obs.push_back({Lit(type_pred(plan.roles[role].object_type), {fillers[role]}), 10.0});
          typed[role] = true;
        }
      }
    };
    for (int p : chosen) tell(p);
    // Short stories continue with another plan until they have enough observations.
    while (static_cast<int>(obs.size()) < target) tell(Pick(rng, n_plans));
    // Keep `target` observations, in story order.
    while (static_cast<int>(obs.size()) > target)
      obs.erase(obs.begin() + static_cast<std::ptrdiff_t>(Pick(rng, static_cast<int>(obs.size()))));
    prob.observations = std::move(obs);
    out.problems.push_back(std::move(prob));
  }
  return out;
}

}  // namespace curio::abduction
