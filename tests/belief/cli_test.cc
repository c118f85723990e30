// SPDX-License-Identifier: MIT
// `curio bind` and `curio beliefs export` end to end through the real binary: exit codes (0, 64
// usage, 65 invalid data, 66 missing input), the located message on stderr, and the fields of the
// --json document (results.bindings[*]: binder, inference, outcome, referent,
// ambiguous_candidates, candidates[*].object/probability/score; results.nodes/edges/graph).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "curio/belief/fusion.h"
#include "curio/belief/store.h"
#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/testing/cli_binary.h"

namespace curio::belief {
namespace {

const std::string kData = std::string(CURIO_TEST_DATA_DIR) + "/belief";
const std::string kOut = std::string(CURIO_TEST_OUTPUT_DIR) + "/belief_cli";

using testing::CliRun;
using testing::ExpectFailure;
using testing::Slurp;

// Runs `curio <args>` (arguments quoted with Q), capturing stdout and stderr.
CliRun Curio(const std::string& args) { return testing::RunBinary(CURIO_BINARY, args, kOut); }

std::string Q(const std::string& s) { return testing::ShellQuote(s); }

json::Json Document(const CliRun& r) {
  json::Json j = json::Json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out;
  return j;
}

TEST(belief_cli, BindAllBindersJsonDocument) {
  const CliRun r = Curio("--json bind " + Q(kData + "/scene.json") + " --expression " +
                           Q(kData + "/expression.json") + " --binder all");
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json j = Document(r);
  EXPECT_EQ(j["command"], "bind");
  EXPECT_EQ(j["status"]["exit_code"], 0);
  const json::Json& b = j["results"]["bindings"];
  ASSERT_EQ(b.size(), 3u);
  const char* names[] = {"mln", "fuzzy", "naive"};
  const char* inference[] = {"exact", "closed-form", "closed-form"};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(b[k]["binder"], names[k]);
    EXPECT_EQ(b[k]["inference"], inference[k]) << names[k];
    // The blue elongated object of the scene is the bottle (blue 0.85, elongated 0.8).
    EXPECT_EQ(b[k]["outcome"], "resolved") << names[k];
    EXPECT_EQ(b[k]["referent"], "bottle") << names[k];
    EXPECT_TRUE(b[k]["ambiguous_candidates"].empty());
    ASSERT_EQ(b[k]["candidates"].size(), 3u);
    EXPECT_EQ(b[k]["candidates"][0]["object"], "bottle");
    double total = 0.0;
    for (const auto& c : b[k]["candidates"]) {
      ASSERT_TRUE(c.contains("score"));
      total += c["probability"].get<double>();
    }
    EXPECT_NEAR(total, 1.0, 1e-9) << names[k];
  }
  // Exactly one JSON document on stdout.
  EXPECT_EQ(j["inputs"].size(), 2u);
}

TEST(belief_cli, BindInlineReferenceTextAndMcSat) {
  const CliRun r = Curio("bind " + Q(kData + "/scene.json") +
                           " --ref colour=blue,shape=elongated --inference mc-sat --samples 2000");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 objects; expression: colour=blue,shape=elongated"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("mln (mc-sat): resolved -> bottle"), std::string::npos) << r.out;
  // Pure MC-SAT (no Gibbs sweeps) with longer SampleSAT walks reaches the same referent.
  const CliRun pure = Curio("bind " + Q(kData + "/scene.json") +
                            " --ref colour=blue,shape=elongated --inference mc-sat --samples 2000"
                            " --gibbs-sweeps 0 --walk-sweeps 3");
  ASSERT_EQ(pure.code, 0) << pure.err;
  EXPECT_NE(pure.out.find("mln (mc-sat): resolved -> bottle"), std::string::npos) << pure.out;
}

TEST(belief_cli, BindEmptySceneIsNoReferent) {
  const CliRun r = Curio("--json bind " + Q(kData + "/scene_empty.json") + " --ref colour=red");
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json j = Document(r);
  EXPECT_EQ(j["results"]["bindings"][0]["outcome"], "no-referent");
  EXPECT_EQ(j["results"]["bindings"][0]["referent"], "");
  EXPECT_TRUE(j["results"]["bindings"][0]["candidates"].empty());
}

TEST(belief_cli, BindMissingSceneExits66) {
  const std::string path = kData + "/no_such_scene.json";
  ExpectFailure(Curio("bind " + Q(path) + " --ref colour=red"), 66, {path});
}

TEST(belief_cli, BindMalformedSceneExits65) {
  const std::string path = kData + "/bad/scene_malformed.json";
  ExpectFailure(Curio("bind " + Q(path) + " --ref colour=red"), 65, {path});
}

TEST(belief_cli, BindUnknownValueInExpressionExits65) {
  const std::string path = kData + "/bad/expression_unknown_value.json";
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --expression " + Q(path)), 65,
                {path});
}

TEST(belief_cli, BindUsageErrorsExit64) {
  // Neither or both of --expression and --ref.
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json")), 64,
                {"give exactly one of --expression FILE and --ref"});
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --ref colour=red --expression " +
                      Q(kData + "/expression.json")),
                64, {"give exactly one of"});
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --ref colour=red --samples 0"), 64,
                {"samples"});
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --ref colour=red --gibbs-sweeps -1"),
                64, {"gibbs_sweeps"});
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --ref colour=red --binder best"),
                64, {"--binder"});
}

TEST(belief_cli, BindBadWeightsExits65) {
  std::filesystem::create_directories(kOut);
  const std::string path = kOut + "/weights_bad.json";
  ASSERT_TRUE(WriteFileAtomically(path, R"({"agree": 1, "pairs": [{"feature": "colour"}]})").ok());
  ExpectFailure(Curio("bind " + Q(kData + "/scene.json") + " --ref colour=red --weights " + Q(path)),
                65, {path, "pairs[0]"});
}

// A small snapshot: one private percept of the worked example through the store.
std::string WriteSnapshot() {
  std::filesystem::create_directories(kOut);
  auto input = json::ReadFile(kData + "/worked_example/input.json");
  CURIO_CHECK(input.ok()) << input.status();
  StoreOptions options;
  options.mapping =
      SymbolMappingFromJson((*input)["mapping"], {"input.json", 0, 0, "mapping"}).value();
  BeliefStore store(options);
  for (const auto& p : (*input)["percepts"])
    CURIO_CHECK(store.Add(BeliefFromJson(p, {"input.json", 0, 0, "percepts"}).value()).ok());
  const std::string path = kOut + "/snapshot.json";
  CURIO_CHECK(WriteFileAtomically(path, store.Snapshot().dump(2)).ok());
  return path;
}

TEST(belief_cli, BeliefsExportJsonAndDot) {
  const std::string snap = WriteSnapshot();
  const CliRun r = Curio("--json beliefs export " + Q(snap));
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json j = Document(r);
  const json::Json& res = j["results"];
  ASSERT_TRUE(res.contains("graph")) << r.out;
  EXPECT_GE(res["nodes"].get<int>(), 3);  // private, assumed, merged at least.
  EXPECT_EQ(res["graph"]["nodes"].size(), res["nodes"].get<std::size_t>());
  EXPECT_EQ(res["graph"]["edges"].size(), res["edges"].get<std::size_t>());
  const std::string dot = kOut + "/snapshot.dot";
  const CliRun d = Curio("beliefs export " + Q(snap) + " --format dot -o " + Q(dot));
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("wrote " + dot), std::string::npos) << d.out;
  EXPECT_EQ(Slurp(dot).rfind("digraph", 0), 0u);
}

TEST(belief_cli, BeliefsExportErrors) {
  ExpectFailure(Curio("beliefs export " + Q(kData + "/no_such_snapshot.json")), 66,
                {"no_such_snapshot.json"});
  const std::string future = kData + "/bad/snapshot_future_version.json";
  ExpectFailure(Curio("beliefs export " + Q(future)), 65, {future, "schema_version"});
  const std::string dangling = kData + "/bad/snapshot_dangling_link.json";
  ExpectFailure(Curio("beliefs export " + Q(dangling)), 65, {dangling});
  ExpectFailure(Curio("beliefs export " + Q(WriteSnapshot()) + " --format svg"), 64,
                {"--format svg needs --output FILE"});
}

}  // namespace
}  // namespace curio::belief
