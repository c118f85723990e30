// SPDX-License-Identifier: MIT
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"
#include "curio/abduction/synthetic.h"
#include "curio/core/rng.h"

namespace curio::abduction::testing {

inline Document Parse(const std::string& text, Syntax syntax = Syntax::kNative) {
  Result<Document> d = ParseDocument(text, "test.abd", syntax);
  EXPECT_TRUE(d.ok()) << d.error();
  return d.ok() ? *d : Document{};
}

inline AbductionResult Solve(const Document& d, int depth = 3, int k = 1) {
  AbductionOptions o;
  o.max_depth = depth;
  o.k_best = k;
  Result<AbductionResult> r = Abduce(o, d.kb, d.problems.at(0));
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? *r : AbductionResult{};
}

inline std::string Assumed(const Proof& p) {
  std::string s;
  for (const Assumption& a : p.assumed) s += a.literal.ToString() + "=" + std::to_string(a.cost) + " ";
  return s;
}

// A random small KB in the native format: rules over p/1, q/2, r/1, s/2, t/1 with assume, prove,
// assert (unless `asserts` is false) and fixed-cost antecedents, sometimes a fact and an xor.
// `acyclic`: every rule's body predicates come after its head's in that list, there is no xor,
// and observation arguments are constants with probability `obs_const` (the partial-proof keys
// of the search are used exactly on such KBs).
inline std::string RandomKb(Rng& rng, int n_rules, int n_obs, bool asserts = true,
                            bool acyclic = false, double obs_const = 0.6) {
  const char* preds[] = {"p", "q", "r", "s", "t"};
  const int arity[] = {1, 2, 1, 2, 1};
  const char* vars[] = {"X", "Y", "Z"};
  const char* consts[] = {"a", "b"};
  auto lit = [&](int p, bool obs) {
    std::string s = std::string(preds[p]) + "(";
    for (int i = 0; i < arity[p]; ++i) {
      if (i) s += ", ";
      const bool use_const = obs ? rng.Uniform() < obs_const : rng.Uniform() < 0.15;
      s += use_const ? consts[rng.UniformInt(0, 1)] : vars[rng.UniformInt(0, 2)];
    }
    return s + ")";
  };
  std::string kb;
  for (int r = 0; r < n_rules; ++r) {
    const int n_body = static_cast<int>(rng.UniformInt(1, 2));
    const int head = acyclic ? static_cast<int>(rng.UniformInt(0, 3)) : -1;
    kb += "r" + std::to_string(r) + ": ";
    for (int b = 0; b < n_body; ++b) {
      const double mode = rng.Uniform();
      kb += b ? ", " : "";
      if (mode < 0.08 && asserts) kb += "!";  // assert
      kb += lit(static_cast<int>(acyclic ? rng.UniformInt(std::int64_t{head} + 1, 4)
                                         : rng.UniformInt(0, 4)),
                false);
      if (mode >= 0.08 && mode < 0.14) {
        kb += "?";  // prove
      } else if (mode >= 0.14 && mode < 0.26) {
        kb += ":" + std::to_string(static_cast<int>(rng.UniformInt(1, 4)));  // fixed cost
      } else if (rng.Uniform() < 0.5) {
        kb += "^" + std::to_string(0.2 + 0.1 * static_cast<double>(rng.UniformInt(0, 8)));
      }
    }
    kb += " -> " + lit(acyclic ? head : static_cast<int>(rng.UniformInt(0, 4)), false) + ".\n";
  }
  if (rng.Uniform() < 0.3) kb += "fact q(a, b).\n";
  if (!acyclic && rng.Uniform() < 0.25)
    kb += "xor " + lit(static_cast<int>(rng.UniformInt(0, 4)), false) + ", " +
          lit(static_cast<int>(rng.UniformInt(0, 4)), false) + ".\n";
  for (int o = 0; o < n_obs; ++o)
    kb += "obs " + lit(static_cast<int>(rng.UniformInt(0, 4)), true) + " : " +
          std::to_string(static_cast<int>(rng.UniformInt(2, 12))) + ".\n";
  return kb;
}

// A small plan-recognition KB with the benchmark's structure (2 top plans, 1 sub-plan).
inline PlanKbOptions SmallPlanKb(std::uint64_t seed, int min_obs, int max_obs, bool variables) {
  PlanKbOptions po;
  po.top_plans = 2;
  po.sub_plans = 1;
  po.action_types = 3;
  po.relation_types = 2;
  po.object_types = 2;
  po.min_observations = min_obs;
  po.max_observations = max_obs;
  po.variable_entities = variables;
  po.seed = seed;
  return po;
}

}  // namespace curio::abduction::testing
