// SPDX-License-Identifier: MIT
// Reading scenes, expressions and snapshots: round trips and the corpus of broken inputs in
// tests/data/belief/bad/, each with its exact message.
#include <gtest/gtest.h>

#include "curio/belief/scene_io.h"
#include "curio/belief/store.h"

namespace curio::belief {
namespace {

const std::string kData = std::string(CURIO_TEST_DATA_DIR) + "/belief";

Result<Scene> LoadScene(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::ReadFile(path));
  return SceneFromJson(j, path);
}

Result<ReferringExpression> LoadExpression(const std::string& path, const Scene& scene) {
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::ReadFile(path));
  return ExpressionFromJson(j, scene, path);
}

TEST(belief_scene_io, SceneAndExpressionRoundTrip) {
  auto scene = LoadScene(kData + "/scene.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->objects.size(), 3u);
  auto again = SceneFromJson(json::Json::parse(ToJson(*scene).dump()), "again");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(ToJson(*again).dump(), ToJson(*scene).dump());
  auto e = LoadExpression(kData + "/expression.json", *scene);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->constraints,
            (std::vector<Constraint>{{"colour", "blue"}, {"shape", "elongated"}}));
  auto inline_e = ExpressionFromText("colour=blue, shape=elongated", *scene);
  ASSERT_TRUE(inline_e.ok()) << inline_e.status();
  EXPECT_EQ(inline_e->constraints, e->constraints);
}

TEST(belief_scene_io, InlineExpressionErrors) {
  auto scene = LoadScene(kData + "/scene.json");
  ASSERT_TRUE(scene.ok());
  auto r = ExpressionFromText("colour", *scene);
  EXPECT_EQ(r.status().ToString(), "--ref \"colour\": expected feature=value[,feature=value...]");
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  auto v = ExpressionFromText("colour=teal", *scene);
  EXPECT_EQ(v.status().ToString(),
            "--ref: field \"constraints[0].value\": unknown value \"teal\" of feature "
            "\"colour\"; known: red, green, blue");
}

struct BadCase {
  const char* file;
  const char* message;  // after "<path>"
};

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, FailsWithALocatedMessage) {
  const std::string path = kData + "/bad/" + GetParam().file;
  auto r = LoadScene(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidData);
  EXPECT_EQ(r.status().ToString(), path + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    belief_scene_io, BadScene,
    ::testing::Values(
        BadCase{"scene_malformed.json",
                ":4:54: invalid JSON: syntax error while parsing object key - unexpected '}'; "
                "expected string literal"},
        BadCase{"scene_unknown_feature.json",
                ": field \"objects[1].posteriors.size\": unknown feature \"size\"; the scene "
                "declares: colour"},
        BadCase{"scene_unknown_value.json",
                ": field \"objects[0].posteriors.colour.purple\": unknown value \"purple\" of "
                "feature \"colour\"; known: red, blue"},
        BadCase{"scene_bad_probability.json",
                ": field \"objects[0].posteriors.colour\": probabilities sum to 1.3; must be <= 1"},
        BadCase{"scene_not_a_number.json",
                ": field \"objects[0].posteriors.colour.red\": expected number, got string"},
        BadCase{"scene_missing_objects.json", ": field \"objects\": missing required field"},
        BadCase{"scene_duplicate_id.json",
                ": field \"objects[1].id\": duplicate object id \"a\""},
        BadCase{"scene_wrong_schema.json",
                ": field \"schema\": schema \"curio.beliefs\" is not \"curio.scene\""}));

class BadExpression : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadExpression, FailsWithALocatedMessage) {
  auto scene = LoadScene(kData + "/scene.json");
  ASSERT_TRUE(scene.ok());
  const std::string path = kData + "/bad/" + GetParam().file;
  auto r = LoadExpression(path, *scene);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidData);
  EXPECT_EQ(r.status().ToString(), path + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    belief_scene_io, BadExpression,
    ::testing::Values(
        BadCase{"expression_unknown_feature.json",
                ": field \"constraints[0].feature\": unknown feature \"size\"; the scene "
                "declares: colour, shape"},
        BadCase{"expression_unknown_value.json",
                ": field \"constraints[0].value\": unknown value \"purple\" of feature "
                "\"colour\"; known: red, green, blue"},
        BadCase{"expression_no_constraints.json",
                ": field \"constraints\": a referring expression needs at least one constraint"},
        BadCase{"expression_malformed.json",
                ":1:68: invalid JSON: syntax error while parsing object - unexpected string "
                "literal; expected '}'"},
        BadCase{"expression_missing_value.json", ": field \"constraints[0].value\": missing required field"}));

class BadSnapshot : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSnapshot, FailsWithALocatedMessage) {
  const std::string path = kData + "/bad/" + GetParam().file;
  auto j = json::ReadFile(path);
  ASSERT_TRUE(j.ok()) << j.status();
  auto r = BeliefStore::FromSnapshot(*j, path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(), path + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    belief_scene_io, BadSnapshot,
    ::testing::Values(
        BadCase{"snapshot_bad_category.json",
                ": field \"beliefs[0].category\": unknown category \"believed\"; expected "
                "private, assumed, attributed, verified or merged"},
        BadCase{"snapshot_dangling_link.json",
                ": field \"beliefs\": belief \"b1\" links to unknown belief \"b9\""},
        BadCase{"snapshot_future_version.json",
                ": field \"schema_version\": schema_version 7 is not supported (this build "
                "reads 1)"}));

}  // namespace
}  // namespace curio::belief
