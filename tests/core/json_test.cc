// SPDX-License-Identifier: MIT
#include "curio/core/json.h"
#include "curio/core/json_text.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace curio::json {
namespace {

TEST(Json, ParseErrorHasLineAndColumn) {
  auto r = Parse("{\n  \"a\": 1,\n  \"b\": tru\n}", "scene.json");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(r.error().location().file, "scene.json");
  EXPECT_EQ(r.error().location().line, 3);
  EXPECT_GT(r.error().location().column, 0);
  EXPECT_EQ(r.error().ToString().rfind("scene.json:3:", 0), 0u) << r.error();
}

TEST(Json, NestingDeeperThanTheLimitIsRefusedWhereItStarts) {
  // 512 levels parse; the 513th bracket is refused at its line and column without building the
  // DOM (a 100 MB "[[[[" would cost gigabytes).
  const std::string ok = std::string(512, '[') + std::string(512, ']');
  EXPECT_TRUE(Parse(ok).ok());
  const std::string deep = "{\"a\":\n" + std::string(600, '[') + std::string(600, ']') + "}";
  auto r = Parse(deep, "deep.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(r.error().location().line, 2);
  EXPECT_EQ(r.error().location().column, 512);  // the object is level 1, so the 512th '['
  EXPECT_NE(r.error().ToString().find("deeper than 512 levels"), std::string::npos) << r.error();
  // Brackets inside strings (escaped quotes included) do not nest.
  const std::string in_string = "[\"\\\"" + std::string(1000, '[') + "\"]";
  EXPECT_TRUE(Parse(in_string).ok()) << Parse(in_string).error();
  // Garbage before the nesting limit is the parser's to report, at its first bad byte.
  auto garbage = Parse("[[x" + std::string(600, '['), "garbage.json");
  ASSERT_FALSE(garbage.ok());
  EXPECT_EQ(garbage.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(garbage.error().location().column, 3) << garbage.error();
}

TEST(Json, GarbageInTheMessageIsEscaped) {
  auto r = Parse(std::string("[1, \xff\x01\x7f]"), "garbage.json");
  ASSERT_FALSE(r.ok());
  const std::string text = r.error().ToString();
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    EXPECT_TRUE(u >= 0x20 && u < 0x7f) << "unprintable byte " << static_cast<int>(u) << " in "
                                       << text;
  }
  EXPECT_NE(text.find("\\xff"), std::string::npos) << text;
}

TEST(Json, TypedAccessNamesFieldPath) {
  Json j = Parse(R"({"objects": [{"colour": 3}]})").value();
  Location where{"scene.json", 12, 0, "objects[0]"};
  auto r = GetString(j["objects"][0], "colour", where);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().ToString(),
            "scene.json:12: field \"objects[0].colour\": expected string, got number");
  auto missing = GetNumber(j["objects"][0], "size", where);
  EXPECT_EQ(missing.error().ToString(),
            "scene.json:12: field \"objects[0].size\": missing required field");
  EXPECT_EQ(*GetNumber(j["objects"][0], "colour", where), 3.0);
  EXPECT_EQ(*GetInteger(j["objects"][0], "colour", where), 3);
}

TEST(Json, IntegerRejectsFraction) {
  Json j = Parse(R"({"n": 2.5})").value();
  EXPECT_EQ(GetInteger(j, "n", {}).error().message(), "expected integer, got fraction");
}

TEST(Json, ForEachLineReportsTheBadLine) {
  std::string text = "{\"t\": 1}\n\n{\"t\": 2}\nnot json\n{\"t\": 4}\n";
  std::vector<int> lines;
  Status s = ForEachLine(text, "transcript.jsonl", [&](const Json&, int line) {
    lines.push_back(line);
    return Status::Ok();
  });
  EXPECT_EQ(lines, (std::vector<int>{1, 3}));
  EXPECT_EQ(s.location().file, "transcript.jsonl");
  EXPECT_EQ(s.location().line, 4);
}

TEST(Json, ForEachLineLimitsLineLength) {
  std::string text = "{\"t\": \"" + std::string(100, 'x') + "\"}\n";
  Status s = ForEachLine(
      text, "t.jsonl", [](const Json&, int) { return Status::Ok(); }, 50);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(s.location().line, 1);
}

TEST(Json, CallbackErrorStopsIteration) {
  int calls = 0;
  Status s = ForEachLine("{}\n{}\n{}\n", "f", [&](const Json&, int line) {
    ++calls;
    return line == 2 ? InvalidData("stop", {"f", line, 0, ""}) : Status::Ok();
  });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(s.message(), "stop");
}

TEST(Json, IsUtf8FollowsRfc3629) {
  EXPECT_TRUE(IsUtf8(""));
  EXPECT_TRUE(IsUtf8("plain ascii"));
  EXPECT_TRUE(IsUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8d\x8e"));  // é € 🍎
  EXPECT_TRUE(IsUtf8("\xf4\x8f\xbf\xbf"));                            // U+10FFFF
  EXPECT_FALSE(IsUtf8("caf\xe9"));                                     // Latin-1
  EXPECT_FALSE(IsUtf8("\xc3"));                                        // truncated
  EXPECT_FALSE(IsUtf8("\xc0\xaf"));                                    // overlong '/'
  EXPECT_FALSE(IsUtf8("\xe0\x80\xaf"));                                // overlong, 3 bytes
  EXPECT_FALSE(IsUtf8("\xed\xa0\x80"));                                // surrogate U+D800
  EXPECT_FALSE(IsUtf8("\xf4\x90\x80\x80"));                            // above U+10FFFF
  EXPECT_FALSE(IsUtf8("\x80"));                                        // lone continuation
}

TEST(Json, DumpReplacesBytesThatAreNotUtf8) {
  const Json j = {{"name", std::string("r\xe7" "d")}};
  EXPECT_THROW((void)j.dump(), Json::type_error);
  EXPECT_EQ(Dump(j), "{\"name\":\"r\xef\xbf\xbd" "d\"}");
  const OrderedJson o = {{"b", 1}, {"a", std::string("\xff")}};
  EXPECT_EQ(Dump(o, 1), "{\n \"b\": 1,\n \"a\": \"\xef\xbf\xbd\"\n}");
  EXPECT_TRUE(IsUtf8(Dump(j)));
}

TEST(Json, FieldJoin) {
  EXPECT_EQ(Field("", "a"), "a");
  EXPECT_EQ(Field("a", "b"), "a.b");
  EXPECT_EQ(Field("a", "[3]"), "a[3]");
}

}  // namespace
}  // namespace curio::json
