// SPDX-License-Identifier: MIT
// Importers on the real fixtures (../shared/fixtures/rgbd): the TUM pair, the PCL ImageGrabber
// TIFF frame and the grabber PCD sequence round-trip through Validate.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "curio/core/file.h"
#include "curio/perception3d/io.h"
#include "curio/session/import.h"
#include "curio/session/recording.h"
#include "curio/session/validate.h"
#include "curio/session/writer.h"
#include "test_util.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

const std::string kRgbd = std::string(CURIO_FIXTURES_DIR) + "/rgbd";
const std::string kStamp = "20121214T142255.814212";

#define REQUIRE_FIXTURES()                                                           \
  if (!fs::exists(kRgbd)) GTEST_SKIP() << "fixtures absent: " << kRgbd

void Link(const std::string& target, const fs::path& link) {
  fs::create_directories(link.parent_path());
  fs::create_symlink(target, link);
}

TEST(Import, GrabberTimestamp) {
  auto t = ParseGrabberTimestamp("20121214T142255.814212");
  ASSERT_TRUE(t.ok());
  auto t2 = ParseGrabberTimestamp("20121214T142256.068683");
  EXPECT_NEAR(*t2 - *t, 0.254471, 1e-6);
  // 2012-12-14 is day 15688 since 1970-01-01.
  EXPECT_NEAR(*t, 15688.0 * 86400 + 14 * 3600 + 22 * 60 + 55.814212, 1e-6);
  EXPECT_EQ(ParseGrabberTimestamp("2012121X142255").error().message(),
            "timestamp \"2012121X142255\": expected YYYYMMDDTHHMMSS.ffffff");
}

TEST(Import, TumPairRoundTrips) {
  REQUIRE_FIXTURES();
  const fs::path in = testing::FreshDir("tum_in");
  Link(kRgbd + "/open3d_TUM_color.png", in / "rgb/1305031102.175304.png");
  Link(kRgbd + "/open3d_TUM_depth.png", in / "depth/1305031102.160407.png");
  ASSERT_TRUE(WriteFileAtomically((in / "rgb.txt").string(),
                                  "# color images\n# file: 'x.bag'\n# timestamp filename\n"
                                  "1305031102.175304 rgb/1305031102.175304.png\n").ok());
  ASSERT_TRUE(WriteFileAtomically((in / "depth.txt").string(),
                                  "# depth maps\n1305031102.160407 depth/1305031102.160407.png\n"
                                  "oops depth/x.png\n1305031109.5 depth/far.png\n").ok());
  EXPECT_EQ(*DetectLayout(in.string()), ImportLayout::kTum);
  const std::string out = testing::FreshDir("tum_out");
  auto s = Import(in.string(), out);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->layout, "tum");
  EXPECT_EQ(s->frames, 1);
  ASSERT_EQ(s->warnings.size(), 2u);
  EXPECT_EQ(s->warnings[0].ToString(),
            "depth.txt:3: field \"timestamp\": timestamp \"oops\" is not a number");
  EXPECT_EQ(s->warnings[1].ToString(),
            "depth.txt: no unused colour image within 0.02 s of depth time 1305031109.5");
  const ValidationReport v = Validate(out);
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.problems[0].ToString());
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->manifest.sensor.depth_scale, 1.0 / 5000.0);
  EXPECT_DOUBLE_EQ(r->manifest.sensor.intrinsics.cx, 319.5);
  auto images = LoadFrameImages(*r, 0);
  ASSERT_TRUE(images.ok());
  auto original = perception3d::ReadDepthImage(kRgbd + "/open3d_TUM_depth.png", 1.0 / 5000.0);
  ASSERT_TRUE(original.ok());
  EXPECT_EQ(images->depth.raw, original->raw);  // lossless
  EXPECT_EQ(images->depth.raw[images->depth.Index(320, 240)], 10920);  // 2.18 m (PROVENANCE.md)
}

TEST(Import, GrabberTiffFrameRoundTripsAndMatchesThePcd) {
  REQUIRE_FIXTURES();
  const fs::path in = testing::FreshDir("grabber_in");
  const std::string base = kRgbd + "/pcl_grabber_frame_" + kStamp;
  Link(base + "_rgb.tiff", in / ("tiff/frame_" + kStamp + "_rgb.tiff"));
  Link(base + "_depth.tiff", in / ("tiff/frame_" + kStamp + "_depth.tiff"));
  Link(base + "_intrinsics.xml", in / ("pclzf/frame_" + kStamp + ".xml"));
  EXPECT_EQ(*DetectLayout(in.string()), ImportLayout::kImageGrabber);
  const std::string out = testing::FreshDir("grabber_out");
  auto s = Import(in.string(), out);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->frames, 1);
  const ValidationReport v = Validate(out);
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.problems[0].ToString());
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->manifest.sensor.intrinsics.cx, 320.0);
  auto cloud = LoadFrameCloud(*r, 0);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  auto pcd = perception3d::ReadPcd(base + ".pcd");
  ASSERT_TRUE(pcd.ok());
  ASSERT_EQ(cloud->size(), pcd->size());
  std::size_t valid = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < pcd->size(); ++i) {
    ASSERT_EQ(cloud->IsValid(i), pcd->IsValid(i)) << i;
    if (!pcd->IsValid(i)) continue;
    ++valid;
    worst = std::max(worst, static_cast<double>((cloud->points[i] - pcd->points[i]).norm()));
  }
  EXPECT_EQ(valid, 271575u);
  EXPECT_LT(worst, 1e-5);
}

TEST(Import, PcdSequenceRoundTrips) {
  REQUIRE_FIXTURES();
  const fs::path in = testing::FreshDir("pcdseq_in");
  for (const char* st : {"20121214T142255.814212", "20121214T142256.068683",
                         "20121214T142256.332395"})
    Link(kRgbd + "/pcl_grabber_frame_" + st + ".pcd", in / ("frame_" + std::string(st) + ".pcd"));
  // An unorganized cloud in the folder is skipped with a warning naming it.
  Link(kRgbd + "/pcl_milk_color.pcd", in / "zz_model.pcd");
  const std::string out = testing::FreshDir("pcdseq_out");
  auto s = Import(in.string(), out);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->layout, "pcd");
  EXPECT_EQ(s->frames, 3);
  ASSERT_EQ(s->warnings.size(), 1u);
  EXPECT_EQ(s->warnings[0].location().file, "zz_model.pcd");
  const ValidationReport v = Validate(out);
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.problems[0].ToString());
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->manifest.frames[1].time, 0.254471, 1e-6);
  EXPECT_NEAR(r->manifest.frames[2].time, 0.518183, 1e-6);
  // The fitted intrinsics recover the grabber's fx = fy = 525, cx = 320, cy = 240.
  EXPECT_NEAR(r->manifest.sensor.intrinsics.fx, 525.0, 0.05);
  EXPECT_NEAR(r->manifest.sensor.intrinsics.cx, 320.0, 0.05);
  EXPECT_NEAR(r->manifest.sensor.intrinsics.cy, 240.0, 0.05);
}

TEST(Import, BadInputsAreReported) {
  EXPECT_EQ(DetectLayout(std::string(CURIO_TEST_OUTPUT_DIR) + "/none").error().code(),
            StatusCode::kNotFound);
  const std::string empty = testing::FreshDir("import_empty");
  EXPECT_EQ(DetectLayout(empty).error().code(), StatusCode::kInvalidArgument);
  ImportOptions o;
  o.max_dt = 0;
  EXPECT_EQ(Import(empty, empty + "_out", o).error().message(),
            "ImportOptions::max_dt = 0; must be > 0");
  // A TUM folder whose image is truncated: a clear error naming the file, nothing written.
  const fs::path in = testing::FreshDir("tum_trunc");
  ASSERT_TRUE(WriteFileAtomically((in / "rgb.txt").string(), "1.0 c.png\n").ok());
  ASSERT_TRUE(WriteFileAtomically((in / "depth.txt").string(), "1.0 d.png\n").ok());
  ASSERT_TRUE(WriteFileAtomically((in / "d.png").string(), "\x89PNG\r\n").ok());
  const std::string out = testing::FreshDir("tum_trunc_out");
  auto s = Import(in.string(), out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(s.error().ToString().find("d.png"), std::string::npos) << s.error();
  EXPECT_FALSE(fs::exists(fs::path(out) / "manifest.json"));
}

}  // namespace
}  // namespace curio::session
