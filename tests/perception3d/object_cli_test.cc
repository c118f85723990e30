// SPDX-License-Identifier: MIT
// `curio types learn|recognise|status|study` end to end through the real binary: the milk carton
// learned from PCL's segmented cloud and found on one SOI of the clutter scene, the JSON fields,
// and one test per kind of bad input with its exit code (64 usage, 65 bad data, 66 missing input).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/io.h"
#include "curio/testing/cli_binary.h"

namespace curio::perception3d {
namespace {

namespace fs = std::filesystem;
using curio::testing::CliRun;
using curio::testing::ExpectFailure;
using curio::testing::ShellQuote;

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/rgbd";

// The test case's own output folder (cases run in parallel processes).
std::string CaseDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = std::string(CURIO_TEST_OUTPUT_DIR) + "/" + info->name();
  fs::create_directories(dir);
  return dir;
}

CliRun Curio(const std::string& args) {
  return curio::testing::RunBinary(CURIO_BINARY, args, CURIO_TEST_OUTPUT_DIR);
}

#define SKIP_WITHOUT_FIXTURES() \
  if (!fs::exists(kFixtures + "/pcl_milk_color.pcd")) GTEST_SKIP() << "fixtures absent: " << kFixtures

TEST(TypesCli, LearnRecogniseStatusOnTheMilkCarton) {
  SKIP_WITHOUT_FIXTURES();
  const std::string model = CaseDir() + "/milk.cobj";
  CliRun learn = Curio("types learn --json --label 'milk carton' -o " + ShellQuote(model) + " " +
                       ShellQuote(kFixtures + "/pcl_milk_color.pcd"));
  ASSERT_EQ(learn.code, 0) << learn.err;
  json::OrderedJson l = json::OrderedJson::parse(learn.out);
  EXPECT_EQ(l["results"]["label"], "milk carton");
  EXPECT_GT(l["results"]["views"][0]["sift"].get<int>(), 50);
  EXPECT_GT(l["results"]["views"][0]["shot"].get<int>(), 100);

  CliRun rec = Curio("types recognise --json --sois -m " + ShellQuote(model) + " " +
                     ShellQuote(kFixtures + "/pcl_milk_cartoon_all_small_clorox.pcd"));
  ASSERT_EQ(rec.code, 0) << rec.err;
  json::OrderedJson r = json::OrderedJson::parse(rec.out);
  const auto& dets = r["results"]["scenes"][0]["detections"];
  int found = 0;
  for (const auto& d : dets) {
    if (!d["found"].get<bool>()) continue;
    ++found;
    EXPECT_GT(d["inlier_ratio"].get<double>(), 0.3);
    EXPECT_LT(d["residual_m"].get<double>(), 0.005);
    EXPECT_TRUE(d["region"]["soi"].is_number());
  }
  EXPECT_EQ(found, 1) << rec.out;
  EXPECT_GT(dets.size(), 1u);

  CliRun status = Curio("types status --json " + ShellQuote(model));
  ASSERT_EQ(status.code, 0) << status.err;
  json::OrderedJson s = json::OrderedJson::parse(status.out);
  const double c = s["results"]["models"][0]["completeness"].get<double>();
  EXPECT_GT(c, 0.0);
  EXPECT_LT(c, 0.5);  // one view of an object
  EXPECT_GT(s["results"]["models"][0]["gaps_total"].get<int>(), 0);
}

TEST(TypesCli, MissingModelExits66) {
  const std::string model = CaseDir() + "/absent.cobj";
  ExpectFailure(Curio("types status " + ShellQuote(model)), 66, {model});
}

TEST(TypesCli, CorruptModelExits65) {
  const std::string model = CaseDir() + "/garbage.cobj";
  ASSERT_TRUE(WriteFileAtomically(model, "this is not an object model at all").ok());
  ExpectFailure(Curio("types status " + ShellQuote(model)), 65, {model, "not a curio object model"});
}

TEST(TypesCli, TruncatedModelExits65) {
  SKIP_WITHOUT_FIXTURES();
  const std::string dir = CaseDir();
  const std::string model = dir + "/milk.cobj";
  ASSERT_EQ(Curio("types learn --label milk -o " + ShellQuote(model) + " " +
                  ShellQuote(kFixtures + "/pcl_milk_color.pcd")).code, 0);
  const std::string bytes = *ReadFile(model);
  const std::string cut = dir + "/cut.cobj";
  ASSERT_TRUE(WriteFileAtomically(cut, bytes.substr(0, bytes.size() * 2 / 3)).ok());
  ExpectFailure(Curio("types recognise -m " + ShellQuote(cut) + " " +
                      ShellQuote(kFixtures + "/pcl_milk_color.pcd")),
                65, {cut, "truncated model file"});
}

TEST(TypesCli, ViewWithoutFeaturesExits65) {
  // A plain grey 4 x 4 patch: nothing for SIFT or SHOT.
  const std::string dir = CaseDir();
  OrganizedCloud patch(16, 1, true);
  for (int i = 0; i < 16; ++i) {
    patch.points[static_cast<std::size_t>(i)] = Eigen::Vector3f(0.002f * static_cast<float>(i % 4),
                                                                0.002f * static_cast<float>(i / 4), 0.8f);
    patch.colors[static_cast<std::size_t>(i)] = Rgb8{120, 120, 120};
  }
  const std::string pcd = dir + "/patch.pcd";
  ASSERT_TRUE(WritePcd(pcd, patch).ok());
  ExpectFailure(Curio("types learn --label patch -o " + ShellQuote(dir + "/patch.cobj") + " " + ShellQuote(pcd)),
                65, {pcd, "too few features"});
  EXPECT_FALSE(fs::exists(dir + "/patch.cobj"));
}

TEST(TypesCli, BadOptionsExit64) {
  ExpectFailure(Curio("types study --views 0"), 64, {"max_views = 0"});
  ExpectFailure(Curio("types learn --label x -o y.cobj --min-inliers 1 nothing.pcd"), 64,
                {"min_inliers = 1"});
  ExpectFailure(Curio("types study --objects teapot --views 1"), 64, {"teapot"});
}

TEST(TypesCli, StudyWritesCsvAndPlots) {
  const std::string dir = CaseDir();
  CliRun r = Curio("types study --json --objects 'milk box' --views 2 --test-views 2 --out-dir " +
                   ShellQuote(dir));
  ASSERT_EQ(r.code, 0) << r.err;
  json::OrderedJson j = json::OrderedJson::parse(r.out);
  EXPECT_EQ(j["results"]["accuracy"].size(), 2u);
  EXPECT_EQ(j["results"]["steps"].size(), 2u);
  for (const char* f : {"types-study.csv", "types-accuracy.csv", "types-accuracy.svg",
                        "types-completeness.svg", "types-gain.svg"}) {
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  }
  EXPECT_EQ(ReadFile(dir + "/types-study.csv")->substr(0, 19), "object,views,azimut");
}

}  // namespace
}  // namespace curio::perception3d
