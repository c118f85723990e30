// SPDX-License-Identifier: MIT
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "curio/abduction/abduce.h"
#include "curio/abduction/format.h"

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

}  // namespace curio::abduction::testing
