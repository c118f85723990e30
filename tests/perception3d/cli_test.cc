// SPDX-License-Identifier: MIT
// `curio attend` end to end through the real binary: one test per kind of bad input (exit 65 for
// invalid data, 66 for a missing input, 64 for a usage error, each naming the file and the
// problem on stderr), and a tracked sequence of the PCL grabber frames with persistent ids and
// per-SOI features in the JSON document.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "curio/core/json.h"
#include "curio/perception3d/features.h"
#include "curio/perception3d/io.h"
#include "curio/testing/cli_binary.h"

namespace curio::perception3d {
namespace {

const std::string kData = std::string(CURIO_TEST_DATA_DIR) + "/perception3d";
const std::string kOut = CURIO_TEST_OUTPUT_DIR;
const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/rgbd";

#define SKIP_WITHOUT_FIXTURES()                                                     \
  if (!std::filesystem::exists(kFixtures)) GTEST_SKIP() << "fixtures absent: " << kFixtures

using testing::CliRun;
using testing::ExpectFailure;
using testing::Slurp;

// Runs `curio <args>` (arguments quoted with Q), capturing stdout and stderr.
CliRun Curio(const std::string& args) { return testing::RunBinary(CURIO_BINARY, args, kOut); }

std::string Q(const std::string& s) { return testing::ShellQuote(s); }

TEST(perception3dCli, MissingPcdExits66) {
  const std::string path = kData + "/no_such.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 66, {path, "no such file"});
}

TEST(perception3dCli, TruncatedPcdExits65) {
  const std::string path = kData + "/truncated.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path, "truncated PCD data"});
}

TEST(perception3dCli, CorruptPcdHeaderExits65) {
  const std::string path = kData + "/corrupt.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path, "not a valid PCD file"});
}

TEST(perception3dCli, MissingFieldExits65) {
  const std::string path = kData + "/missing_field_z.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path, "missing field \"z\""});
}

TEST(perception3dCli, UnorganizedCloudExits65) {
  const std::string path = kData + "/unorganized.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path, "cloud is not organized"});
}

TEST(perception3dCli, EmptyCloudExits65) {
  const std::string path = kData + "/empty.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path});
}

TEST(perception3dCli, AllNanCloudExits65) {
  const std::string path = kData + "/all_nan.pcd";
  ExpectFailure(Curio("attend " + Q(path)), 65, {path, "no valid points"});
}

TEST(perception3dCli, DepthAndColourOfDifferentSizesExit65) {
  DepthImage depth(8, 6, 0.001);
  depth.raw.assign(depth.raw.size(), 1000);
  const ColorImage colour(9, 6, Rgb8{1, 2, 3});
  const std::string d = kOut + "/size_depth.png", c = kOut + "/size_colour.png", k = kOut + "/size_k.json";
  ASSERT_TRUE(WritePng(d, depth).ok());
  ASSERT_TRUE(WritePng(c, colour).ok());
  IntrinsicsFile kf;
  kf.intrinsics = CameraIntrinsics{10, 10, 4, 3, 8, 6};
  ASSERT_TRUE(WriteIntrinsicsJson(k, kf).ok());
  ExpectFailure(Curio("attend --depth " + Q(d) + " --color " + Q(c) + " --intrinsics " + Q(k)), 65,
                {c, "is 9x6 but depth image", "is 8x6"});
}

TEST(perception3dCli, MissingIntrinsicsFileExits66) {
  DepthImage depth(8, 6, 0.001);
  const std::string d = kOut + "/k_depth.png", k = kOut + "/no_such_intrinsics.json";
  ASSERT_TRUE(WritePng(d, depth).ok());
  ExpectFailure(Curio("attend --depth " + Q(d) + " --intrinsics " + Q(k)), 66, {k});
}

TEST(perception3dCli, DepthWithoutIntrinsicsExits66) {
  DepthImage depth(8, 6, 0.001);
  const std::string d = kOut + "/nok_depth.png";
  ASSERT_TRUE(WritePng(d, depth).ok());
  ExpectFailure(Curio("attend --depth " + Q(d)), 66, {d, "no camera intrinsics"});
}

TEST(perception3dCli, BadIntrinsicsExits65) {
  DepthImage depth(8, 6, 0.001);
  const std::string d = kOut + "/bk_depth.png", k = kData + "/intrinsics_missing_fy.json";
  ASSERT_TRUE(WritePng(d, depth).ok());
  ExpectFailure(Curio("attend --depth " + Q(d) + " --intrinsics " + Q(k)), 65, {k, "\"fy\""});
}

TEST(perception3dCli, FolderWithoutPcdFilesExits65) {
  const std::string dir = kOut + "/empty_folder";
  std::filesystem::create_directories(dir);
  ExpectFailure(Curio("attend " + Q(dir)), 65, {dir, "no .pcd files"});
}

TEST(perception3dCli, NoInputIsUsageError) { ExpectFailure(Curio("attend"), 64, {"attend"}); }

TEST(perception3dCli, OfficeWithoutTableExits65) {
  SKIP_WITHOUT_FIXTURES();
  const std::string path = kFixtures + "/pcl_office1.pcd";
  ExpectFailure(Curio("attend --no-refine " + Q(path)), 65, {path, "no supporting plane"});
}

// The three PCL grabber frames as a sequence (a folder of PCD files, name order): the large SOIs
// (laptop, box) keep their track ids and are stable by the third frame; every SOI carries the
// named feature vector.
TEST(perception3dCli, GrabberSequenceKeepsTrackIdsAndHasFeatures) {
  SKIP_WITHOUT_FIXTURES();
  const std::string dir = kOut + "/grabber_sequence";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* stamp : {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    const std::string name = std::string("pcl_grabber_frame_") + stamp + ".pcd";
    std::filesystem::create_symlink(kFixtures + "/" + name, dir + "/" + name);
  }
  const CliRun r = Curio("--json attend --no-refine " + Q(dir));
  ASSERT_EQ(r.code, 0) << r.err;
  auto doc = json::Parse(r.out);
  ASSERT_TRUE(doc.ok()) << doc.error();
  const auto& frames = (*doc)["results"]["frames"];
  ASSERT_EQ(frames.size(), 3U);
  std::vector<std::vector<int>> large(3);
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(frames[f]["frame"].get<int>(), static_cast<int>(f));
    for (const auto& s : frames[f]["sois"]) {
      ASSERT_TRUE(s.contains("features"));
      const auto& vec = s["features"]["vector"];
      ASSERT_EQ(vec.size(), FeatureNames().size());
      for (const auto& name : FeatureNames()) EXPECT_TRUE(vec.contains(name)) << name;
      if (s["pixels"].get<int>() >= 5000) large[f].push_back(s["id"].get<int>());
    }
    std::sort(large[f].begin(), large[f].end());
  }
  ASSERT_GE(large[0].size(), 2U);
  EXPECT_EQ(large[1], large[0]);
  EXPECT_EQ(large[2], large[0]);
  std::vector<int> stable;
  for (const auto& id : (*doc)["results"]["stable_ids"]) stable.push_back(id.get<int>());
  for (int id : large[0]) EXPECT_NE(std::find(stable.begin(), stable.end(), id), stable.end()) << id;
  for (const auto& s : frames[2]["sois"])
    if (s["pixels"].get<int>() >= 5000) {
      EXPECT_EQ(s["track_state"], "stable");
    }
}

// A frame without a table inside a sequence is a skipped record: a located warning, exit 1, and
// the other frames are still processed.
TEST(perception3dCli, SequenceFrameWithoutTableIsSkippedWithExit1) {
  SKIP_WITHOUT_FIXTURES();
  const std::string office = kFixtures + "/pcl_office1.pcd";
  const std::string frame = kFixtures + "/pcl_grabber_frame_20121214T142255.814212.pcd";
  const CliRun r = Curio("--json attend --no-refine --no-features " + Q(frame) + " " + Q(office));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(office), std::string::npos) << r.err;
  auto doc = json::Parse(r.out);
  ASSERT_TRUE(doc.ok()) << doc.error();
  const auto& frames = (*doc)["results"]["frames"];
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_FALSE(frames[0]["sois"].empty());
  EXPECT_TRUE(frames[1]["support"].is_null());
  EXPECT_EQ((*doc)["results"]["frames_without_support"].get<int>(), 1);
}

}  // namespace
}  // namespace curio::perception3d
