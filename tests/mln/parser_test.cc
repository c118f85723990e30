// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "curio/mln/model.h"

namespace curio::mln {
namespace {

TEST(MlnParser, ParsesDeclarationsAndFormulas) {
  Mln m;
  ASSERT_TRUE(m.Parse("obj = {A, B}\nP(obj)\nQ(obj, obj!)\n1.5 P(x) => Q(x,y)\nP(A).\n", "t.mln").ok());
  ASSERT_EQ(m.predicates().size(), 2u);
  EXPECT_EQ(m.predicates()[1].block_arg, 1);
  ASSERT_EQ(m.formulas().size(), 2u);
  EXPECT_DOUBLE_EQ(m.formulas()[0].weight, 1.5);
  EXPECT_TRUE(m.formulas()[1].hard);
  EXPECT_EQ(m.formulas()[0].text, "P(x) => Q(x,y)");
}

}  // namespace
}  // namespace curio::mln
