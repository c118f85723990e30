// SPDX-License-Identifier: MIT
#include "curio/core/text.h"

#include <gtest/gtest.h>

namespace curio::text {
namespace {

TEST(Text, TrimAndSplit) {
  EXPECT_EQ(Trim("  a b \t\n"), "a b");
  EXPECT_EQ(Trim("   "), "");
  auto parts = Split("a,,b", ',');
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[1], "");
  EXPECT_EQ(parts[2], "b");
}

TEST(Text, StrictNumbers) {
  EXPECT_EQ(ParseDouble(" 1.5 "), 1.5);
  EXPECT_EQ(ParseDouble("+2"), 2.0);
  EXPECT_EQ(ParseDouble("-1e-3"), -1e-3);
  EXPECT_FALSE(ParseDouble("1.5x"));
  EXPECT_FALSE(ParseDouble(""));
  EXPECT_FALSE(ParseDouble("nan"));
  EXPECT_FALSE(ParseDouble("inf"));
  EXPECT_EQ(ParseInt("42"), 42);
  EXPECT_FALSE(ParseInt("4.2"));
  EXPECT_FALSE(ParseInt("99999999999999999999999"));
}

TEST(Text, PrintableEscapesAndCuts) {
  EXPECT_EQ(Printable("a\x01"
                      "b"),
            "a\\x01b");
  EXPECT_EQ(Printable(std::string(50, 'x'), 10), std::string(10, 'x') + "...");
  EXPECT_EQ(ToLower("AbC"), "abc");
}

}  // namespace
}  // namespace curio::text
