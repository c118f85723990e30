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
  // A UTF-8 character is never cut: "é" is 2 bytes, "€" 3.
  EXPECT_EQ(Printable("ab\xc3\xa9", 3), "ab...");
  EXPECT_EQ(Printable("ab\xc3\xa9", 4), "ab\xc3\xa9");
  EXPECT_EQ(Printable("a\xe2\x82\xac\xe2\x82\xac", 6), "a\xe2\x82\xac...");
  // Not UTF-8 at all: every high byte is escaped, one at a time.
  EXPECT_EQ(Printable("a\xc3", 40), "a\\xc3");
  EXPECT_EQ(ToLower("AbC"), "abc");
}

}  // namespace
}  // namespace curio::text
