// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <filesystem>

#include "curio/mln/engine.h"

namespace curio::mln {
namespace {

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/mln";

#define SKIP_WITHOUT_FIXTURES()                                                     \
  if (!std::filesystem::exists(kFixtures + "/own")) GTEST_SKIP() << "fixtures absent: " << kFixtures

TEST(MlnBinding, ExactMatchesReference) {
  SKIP_WITHOUT_FIXTURES();
  EngineOptions eo;
  eo.query_predicates = {"RefersTo"};
  auto e = Engine::FromFiles(kFixtures + "/own/binding.mln", kFixtures + "/own/binding.db", eo);
  ASSERT_TRUE(e.ok()) << e.status();
  InferenceOptions o;
  o.method = Method::kExact;
  auto p1 = e->Probability("RefersTo(O1)", o);
  ASSERT_TRUE(p1.ok()) << p1.status();
  EXPECT_NEAR(*p1, 0.859, 5e-4);
  EXPECT_NEAR(*e->Probability("RefersTo(O2)", o), 0.071, 5e-4);
  EXPECT_NEAR(*e->Probability("RefersTo(O3)", o), 0.071, 5e-4);
}

}  // namespace
}  // namespace curio::mln
