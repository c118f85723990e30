// SPDX-License-Identifier: MIT
// Golden tests of `curio kde fit|eval|introspect|fewshot` through the CLI framework: exit codes,
// the fields of the one JSON document, located errors for the bad-input corpus of tests/data/kde.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/json.h"
#include "curio/core/rng.h"
#include "curio/testing/cli_main.h"

namespace curio::cli {
void Register_kde(CLI::App& app, CommandRegistry& registry);
namespace {

using Outcome = curio::testing::MainRun;

Outcome Curio(std::vector<std::string> args) {
  return curio::testing::RunCurioMain(Register_kde, std::move(args));
}

json::Json Doc(const Outcome& r) {
  Result<json::Json> doc = json::Parse(r.out);
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().ToString()) << "\n" << r.out;
  return doc.ok() ? *doc : json::Json::object();
}

std::string Out(const std::string& name) { return std::string(CURIO_TEST_OUTPUT_DIR) + "/" + name; }
std::string Corpus(const std::string& name) {
  return std::string(CURIO_TEST_DATA_DIR) + "/kde/" + name;
}

// Two well separated colour-like classes in 3-D, headered CSV with named labels (seeded).
std::string WriteTwoClassCsv(const std::string& name, int per_class, int dim = 3) {
  Rng rng(17);
  std::string text;
  for (int f = 0; f < dim; ++f) text += fmt::format("f{},", f);
  text += "colour\n";
  for (int i = 0; i < per_class; ++i) {
    for (const auto& [label, centre] :
         {std::pair<const char*, double>{"red", -2.0}, {"green", 2.0}}) {
      for (int f = 0; f < dim; ++f) text += fmt::format("{:.6f},", centre + 0.7 * rng.Normal());
      text += std::string(label) + "\n";
    }
  }
  const std::string path = Out(name);
  std::ofstream(path) << text;
  return path;
}

class kde_Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = WriteTwoClassCsv("two_class.csv", 40);
    model_ = Out("two_class.model");
    std::filesystem::remove(model_);
  }
  std::string data_, model_;
};

TEST_F(kde_Cli, FitPrintsAccuracyComponentsTimingAndGaps) {
  const Outcome r = Curio({"kde", "fit", data_, "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("80 samples, 3 features, 2 classes (csv format)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("streamed 40 training samples (seed 3), tested on 40"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("accuracy 1.0000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("knowledge gaps (weakest value model first):"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("us (thread CPU)"), std::string::npos) << r.out;
}

TEST_F(kde_Cli, FitJsonHasTheDocumentedFieldsAndWritesAModel) {
  const Outcome r = Curio({"--json", "kde", "fit", data_, "--model", model_});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json doc = Doc(r);
  EXPECT_EQ(doc["command"], "kde fit");
  EXPECT_EQ(doc["status"]["exit_code"], 0);
  EXPECT_EQ(doc["seed"], 0);
  ASSERT_EQ(doc["inputs"].size(), 1u);
  EXPECT_EQ(doc["options"]["bandwidth_method"], "diagonal");
  EXPECT_EQ(doc["options"]["compression_threshold"], 0.01);
  EXPECT_EQ(doc["options"]["discrimination_threshold"], 0.002);
  EXPECT_EQ(doc["options"]["component_budget"], 5);
  const json::Json& res = doc["results"];
  EXPECT_EQ(res["data"]["format"], "csv");
  EXPECT_EQ(res["data"]["features"], 3);
  EXPECT_EQ(res["data"]["classes"], json::Json::array({"red", "green"}));
  EXPECT_EQ(res["train_size"], 40);
  EXPECT_EQ(res["test_size"], 40);
  EXPECT_DOUBLE_EQ(res["accuracy"].get<double>(), 1.0);
  EXPECT_GE(res["accuracy_with_unknown"].get<double>(), 0.9);
  EXPECT_LE(res["unknown_rate"].get<double>(), 0.1);
  for (const char* k : {"median", "mean", "max", "median_wall"})
    EXPECT_GT(res["update_us"][k].get<double>(), 0.0) << k;
  ASSERT_EQ(res["models"].size(), 2u);
  for (const json::Json& m : res["models"]) {
    EXPECT_DOUBLE_EQ(m["samples"].get<double>(), 20.0);
    EXPECT_GE(m["components"].get<int>(), 1);
    EXPECT_GT(m["bandwidth_trace"].get<double>(), 0.0);
  }
  ASSERT_EQ(res["knowledge_gaps"].size(), 2u);
  EXPECT_GE(res["knowledge_gaps"][0]["gain"].get<double>(),
            res["knowledge_gaps"][1]["gain"].get<double>());
  EXPECT_EQ(res["model"], model_);
  EXPECT_TRUE(std::filesystem::exists(model_));
}

TEST_F(kde_Cli, FitIsDeterministicForOneSeed) {
  const Outcome a = Curio({"--json", "kde", "fit", data_, "--seed", "5"});
  const Outcome b = Curio({"--json", "kde", "fit", data_, "--seed", "5"});
  ASSERT_EQ(a.code, 0) << a.err;
  json::Json da = Doc(a), db = Doc(b);
  // Timings differ from run to run; everything else must not.
  da["results"].erase("update_us");
  db["results"].erase("update_us");
  EXPECT_EQ(da["results"], db["results"]);
}

TEST_F(kde_Cli, EvalAndIntrospectReadTheSavedModel) {
  ASSERT_EQ(Curio({"kde", "fit", data_, "--model", model_}).code, 0);
  const Outcome e = Curio({"--json", "kde", "eval", model_, data_});
  ASSERT_EQ(e.code, 0) << e.err;
  const json::Json ed = Doc(e);
  EXPECT_EQ(ed["command"], "kde eval");
  EXPECT_EQ(ed["inputs"].size(), 2u);
  EXPECT_EQ(ed["results"]["samples"], 80);
  EXPECT_GE(ed["results"]["accuracy"].get<double>(), 0.95);
  EXPECT_LE(ed["results"]["unknown_rate"].get<double>(), 0.05);
  EXPECT_EQ(ed["results"]["labels_not_in_model"], 0);

  const Outcome i = Curio({"--json", "kde", "introspect", model_});
  ASSERT_EQ(i.code, 0) << i.err;
  const json::Json id = Doc(i);
  EXPECT_EQ(id["command"], "kde introspect");
  ASSERT_EQ(id["results"]["models"].size(), 2u);
  EXPECT_EQ(id["results"]["models"][0]["value"], "red");
  EXPECT_EQ(id["results"]["selected_features"], json::Json::array({0, 1, 2}));
  ASSERT_EQ(id["results"]["knowledge_gaps"].size(), 2u);
  for (const json::Json& g : id["results"]["knowledge_gaps"]) {
    EXPECT_GE(g["gain"].get<double>(), 0.0);
    EXPECT_LE(g["gain"].get<double>(), 1.0);
  }
  const Outcome human = Curio({"kde", "introspect", model_});
  EXPECT_NE(human.out.find("concept set \"class\", 3 features, 2 values"), std::string::npos)
      << human.out;
}

TEST_F(kde_Cli, EvalCountsLabelsTheModelDoesNotKnow) {
  ASSERT_EQ(Curio({"kde", "fit", data_, "--model", model_}).code, 0);
  const std::string other = Out("other_labels.csv");
  std::ofstream(other) << "f0,f1,f2,colour\n-2,-2,-2,red\n2,2,2,blue\n";
  const Outcome e = Curio({"--json", "kde", "eval", model_, other});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(Doc(e)["results"]["labels_not_in_model"], 1);
}

TEST_F(kde_Cli, FewshotWritesTheCurveAsCsv) {
  const std::string csv = Out("fewshot.csv");
  std::filesystem::remove(csv);
  const Outcome r =
      Curio({"--json", "kde", "fewshot", data_, "--seeds", "2", "--shots", "1", "3", "--out", csv});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json doc = Doc(r);
  ASSERT_EQ(doc["results"]["curve"].size(), 2u);
  EXPECT_EQ(doc["results"]["curve"][0]["shots_per_class"], 1);
  EXPECT_EQ(doc["results"]["curve"][1]["shots_per_class"], 3);
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "shots_per_class,seed,accuracy,accuracy_with_unknown,unknown_rate");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 4);  // 2 shot counts x 2 seeds
}

// Bad input: malformed rows and NaN features (65, file:line:field), a missing file (66), a model
// whose dimension differs from the data (65), corrupt or truncated model files (65), usage (64).
struct BadCase {
  std::string file;
  std::string message;
  friend void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }
};

class kde_CliBadData : public ::testing::TestWithParam<BadCase> {};

TEST_P(kde_CliBadData, FitExits65WithTheLocatedMessage) {
  const std::string path = Corpus(GetParam().file);
  const Outcome r = Curio({"--json", "kde", "fit", path});
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_NE(r.err.find(path + ":" + GetParam().message), std::string::npos) << r.err;
  const json::Json doc = Doc(r);
  EXPECT_EQ(doc["status"]["exit_code"], 65);
  EXPECT_EQ(doc["status"]["code"], "invalid data");
  EXPECT_EQ(doc["status"]["file"], path);
}

INSTANTIATE_TEST_SUITE_P(
    Corpus,
    kde_CliBadData,
    ::testing::Values(
        BadCase{"uci_short_row.csv", "3: expected 3 fields (2 features and a class), got 2"},
        BadCase{"uci_nan.csv", "2: field \"feature 1\": expected a finite number, got \"nan\""},
        BadCase{"uci_text.csv", "2: field \"feature 1\": expected a finite number, got \"x7\""},
        BadCase{"csv_extra_field.csv", "3: expected 3 fields"},
        BadCase{"csv_empty_field.csv", "3: field \"sat\""}));

TEST(kde_CliErrors, MissingDataFileExits66) {
  const Outcome r = Curio({"kde", "fit", Out("does_not_exist.csv")});
  EXPECT_EQ(r.code, 66) << r.err;
  EXPECT_NE(r.err.find("does_not_exist.csv"), std::string::npos) << r.err;
}

TEST(kde_CliErrors, UsageErrorsExit64) {
  EXPECT_EQ(Curio({"kde", "fit"}).code, 64);
  EXPECT_EQ(Curio({"kde"}).code, 64);
  const std::string data = WriteTwoClassCsv("usage.csv", 5);
  const Outcome r = Curio({"kde", "fit", data, "--forgetting", "1.5"});
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("OnlineKdeOptions::forgetting = 1.5; must be in (0, 1]"), std::string::npos)
      << r.err;
  EXPECT_EQ(Curio({"kde", "fit", data, "--bandwidth", "wide"}).code, 64);
  EXPECT_EQ(Curio({"kde", "fit", data, "--pilot", "silverman"}).code, 64);
}

TEST(kde_CliOptions, PilotReachesTheLearnerAndTheModel) {
  const std::string data = WriteTwoClassCsv("pilot.csv", 20);
  for (const std::string pilot : {"normal-reference", "two-stage"}) {
    const std::string model = Out("pilot-" + pilot + ".model");
    const Outcome r = Curio({"--json", "kde", "fit", data, "--pilot", pilot, "--model", model});
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string stored = pilot == "two-stage" ? "two_stage" : "normal_reference";
    EXPECT_EQ(Doc(r)["options"]["bandwidth_pilot"], pilot) << r.out;
    const Result<std::string> text = ReadFile(model);
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("\"bandwidth_pilot\": \"" + stored + "\""), std::string::npos);
  }
}

TEST(kde_CliErrors, ModelAndDataDimensionMismatchExits65) {
  const std::string two = WriteTwoClassCsv("dim2.csv", 10, 2);
  const std::string three = WriteTwoClassCsv("dim3.csv", 10, 3);
  const std::string model = Out("dim2.model");
  ASSERT_EQ(Curio({"kde", "fit", two, "--model", model}).code, 0);
  const Outcome r = Curio({"--json", "kde", "eval", model, three});
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_NE(
      r.err.find("dimension mismatch: the model " + model + " has 2 features, the data has 3"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(Doc(r)["status"]["file"], three);
}

TEST(kde_CliErrors, CorruptAndTruncatedModelsExit65AndAreNotOverwritten) {
  const std::string data = WriteTwoClassCsv("corrupt.csv", 10);
  const std::string model = Out("corrupt.model");
  ASSERT_EQ(Curio({"kde", "fit", data, "--model", model}).code, 0);
  std::string content;
  {
    std::ifstream in(model);
    std::stringstream ss;
    ss << in.rdbuf();
    content = ss.str();
  }
  const std::string truncated = Out("truncated.model");
  std::ofstream(truncated) << content.substr(0, content.size() / 2);
  Outcome r = Curio({"kde", "introspect", truncated});
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find(truncated + ":1: corrupt or truncated model file: content hash"),
            std::string::npos)
      << r.err;
  const std::string foreign = Out("foreign.model");
  std::ofstream(foreign) << "{\"format\": \"something else\"}\n";
  r = Curio({"kde", "eval", foreign, data});
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("not a curio kde model file"), std::string::npos) << r.err;
  // The refused files are inputs: they are left exactly as they were.
  std::ifstream back(truncated);
  std::stringstream ss;
  ss << back.rdbuf();
  EXPECT_EQ(ss.str(), content.substr(0, content.size() / 2));
}

TEST(kde_CliUci, IrisFixtureWithinTheBenchmarkRange) {
  const std::string iris = std::string(CURIO_FIXTURES_DIR) + "/uci/iris.csv";
  if (!std::filesystem::exists(iris)) GTEST_SKIP() << "fixtures absent: " << iris;
  const Outcome r = Curio({"--json", "kde", "fit", iris, "--seed", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json doc = Doc(r);
  EXPECT_EQ(doc["results"]["data"]["format"], "uci");
  EXPECT_EQ(doc["results"]["train_size"], 75);
  EXPECT_EQ(doc["results"]["test_size"], 75);
  EXPECT_GE(doc["results"]["accuracy"].get<double>(), 0.93);  // 5-seed mean 0.973 (docs/kde.md)
}

}  // namespace
}  // namespace curio::cli
