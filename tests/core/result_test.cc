// SPDX-License-Identifier: MIT
#include "curio/core/result.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace curio {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgument("odd");
  return x / 2;
}

Result<int> Quarter(int x) {
  CURIO_ASSIGN_OR_RETURN(int h, Half(x));
  CURIO_ASSIGN_OR_RETURN(int q, Half(h));
  return q;
}

TEST(Result, HoldsValue) {
  Result<int> r = Half(8);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(*r, 4);
  EXPECT_EQ(r.value(), 4);
  EXPECT_TRUE(r.error().ok());
}

TEST(Result, HoldsError) {
  Result<int> r = Half(3);
  ASSERT_FALSE(r.has_value());
  EXPECT_FALSE(static_cast<bool>(r));
  EXPECT_EQ(r.error(), InvalidArgument("odd"));
  EXPECT_EQ(r.value_or(-1), -1);
}

TEST(Result, ValueOfErrorThrowsInternalErrorNamingTheStatus) {
  Result<int> r = Half(3);
  try {
    (void)r.value();
    FAIL();
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("odd"), std::string::npos);
  }
}

TEST(Result, ConstructingFromOkStatusIsABug) {
  EXPECT_THROW(Result<int>{Status::Ok()}, InternalError);
}

TEST(Result, AssignOrReturnPropagatesFirstError) {
  EXPECT_EQ(*Quarter(8), 2);
  EXPECT_EQ(Quarter(6).error(), InvalidArgument("odd"));  // 6 -> 3 fails on the second step.
}

TEST(Result, MoveOnlyValues) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(7);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 7);
}

TEST(Result, ConvertingConstruction) {
  Result<std::string> r = "text";
  EXPECT_EQ(*r, "text");
  Result<std::vector<int>> v = std::vector<int>{1, 2};
  EXPECT_EQ(v->size(), 2u);
}

}  // namespace
}  // namespace curio
