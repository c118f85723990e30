// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <filesystem>

#include "../../session/src/json_lines.h"
#include "curio/core/file.h"
#include "curio/session/recording.h"
#include "curio/session/world.h"
#include "curio/session/writer.h"
#include "test_util.h"

namespace curio::session {
namespace {

TEST(Recording, WriteReadRoundTrip) {
  const std::string dir = testing::FreshDir("roundtrip");
  ASSERT_TRUE(testing::WriteTinyRecording(dir).ok());
  auto r = ReadRecording(dir);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->manifest.version, kFormatVersion);
  EXPECT_EQ(r->manifest.sensor.intrinsics, (Intrinsics{5.0, 5.0, 3.5, 2.5, 8, 6}));
  ASSERT_EQ(r->manifest.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(r->manifest.frames[2].time, 1.0);
  EXPECT_EQ(r->manifest.frames[1].depth, "frames/000001_depth.png");
  ASSERT_EQ(r->transcript.size(), 3u);
  EXPECT_EQ(r->transcript[0].text, "This is a red object.");
  EXPECT_EQ(r->transcript[0].parsed["act"], "tellThis");
  EXPECT_TRUE(r->transcript[1].parsed.is_null());
  ASSERT_TRUE(r->truth.has_value());
  EXPECT_EQ(r->truth->objects[1].type, "mug");
  EXPECT_EQ(r->truth->frames[0].objects[0].mask_rle, (std::vector<std::uint32_t>{9, 2, 17, 2}));
  EXPECT_EQ(r->truth->utterances[1].referent, "o2");

  auto images = LoadFrameImages(*r, 2);
  ASSERT_TRUE(images.ok()) << images.error();
  EXPECT_EQ(images->color.at(0, 0), (perception3d::Rgb8{80, 100, 200}));
  EXPECT_EQ(images->depth.raw[5], 800 + 5 + 2);
  auto cloud = LoadFrameCloud(*r, 0);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  // Pinhole back-projection of pixel (7, 5): x = (7 - 3.5) z / 5.
  const auto& p = cloud->points[cloud->Index(7, 5)];
  EXPECT_NEAR(p.z(), 0.847, 1e-6);
  EXPECT_NEAR(p.x(), 3.5 * 0.847 / 5.0, 1e-6);
  EXPECT_EQ(LoadFrameImages(*r, 3).error().code(), StatusCode::kNotFound);

  const agent::RgbdFrame af = ToAgentFrame(*images, r->manifest.sensor.intrinsics, 2);
  EXPECT_EQ(af.rgb.size(), 8u * 6u * 3u);
  EXPECT_FLOAT_EQ(af.depth[5], 0.807f);
}

TEST(Recording, CameraPoseRoundTrip) {
  const std::string dir = testing::FreshDir("pose");
  SensorInfo sensor;
  sensor.intrinsics = {5.0, 5.0, 3.5, 2.5, 8, 6};
  auto w = RecordingWriter::Create(dir, sensor);
  ASSERT_TRUE(w.ok()) << w.error();
  perception3d::ColorImage color(8, 6);
  perception3d::DepthImage depth(8, 6, 0.001);
  Camera cam;
  cam.view = {0.3, 0.6};
  ASSERT_TRUE(w->AddFrame(0.0, color, depth, cam.Pose()).ok());
  ASSERT_TRUE(w->AddFrame(0.5, color, depth).ok());
  ASSERT_TRUE(w->Finish().ok());
  auto r = ReadRecording(dir);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_TRUE(r->manifest.frames[0].pose.has_value());
  EXPECT_FALSE(r->manifest.frames[1].pose.has_value());
  // The pose maps the optical axis to the camera's forward direction and its centre to the mount.
  const auto& m = *r->manifest.frames[0].pose;
  Eigen::Vector3d right, down, forward;
  cam.Axes(&right, &down, &forward);
  EXPECT_NEAR(m[2], forward.x(), 1e-9);
  EXPECT_NEAR(m[6], forward.y(), 1e-9);
  EXPECT_NEAR(m[10], forward.z(), 1e-9);
  EXPECT_NEAR(m[11], cam.position.z(), 1e-9);
  EXPECT_EQ(m[15], 1.0);
}

TEST(Recording, WriterRefusesExistingRecordingAndBadFrames) {
  const std::string dir = testing::FreshDir("refuse");
  ASSERT_TRUE(testing::WriteTinyRecording(dir).ok());
  SensorInfo s;
  auto w = RecordingWriter::Create(dir, s);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code(), StatusCode::kInvalidArgument);

  const std::string dir2 = testing::FreshDir("badframes");
  s.intrinsics = {5, 5, 3.5, 2.5, 8, 6};
  auto w2 = RecordingWriter::Create(dir2, s);
  ASSERT_TRUE(w2.ok());
  perception3d::ColorImage c(8, 6);
  perception3d::DepthImage d(8, 6, 0.001);
  ASSERT_TRUE(w2->AddFrame(1.0, c, d).ok());
  EXPECT_EQ(w2->AddFrame(1.0, c, d).message(), "frame time 1 is not after the previous frame's 1");
  perception3d::ColorImage big(9, 6);
  EXPECT_EQ(w2->AddFrame(2.0, big, d).message(),
            "frame 1: colour 9x6 and depth 8x6 must both be 8x6 (the intrinsics)");
  perception3d::DepthImage tum(8, 6, 0.0002);
  EXPECT_EQ(w2->AddFrame(2.0, c, tum).message(),
            "frame 1: depth scale 0.0002 differs from the sensor's 0.001");
  s.depth_scale = 0.0;
  EXPECT_EQ(RecordingWriter::Create(dir2 + "x", s).error().message(),
            "SensorInfo::depth_scale = 0; must be > 0 (metres per unit)");
}

TEST(Recording, SameContentGivesSameBytes) {
  const std::string a = testing::FreshDir("bytes_a"), b = testing::FreshDir("bytes_b");
  ASSERT_TRUE(testing::WriteTinyRecording(a).ok());
  ASSERT_TRUE(testing::WriteTinyRecording(b).ok());
  for (const char* f : {"manifest.json", "transcript.jsonl", "truth.json",
                        "frames/000001_color.png", "frames/000002_depth.png"}) {
    EXPECT_EQ(*HashFile(a + "/" + f), *HashFile(b + "/" + f)) << f;
  }
}

TEST(Recording, MaskRle) {
  std::vector<std::uint8_t> mask = {0, 1, 1, 0, 0, 1, 0, 1};
  const auto rle = EncodeMaskRle(mask);
  EXPECT_EQ(rle, (std::vector<std::uint32_t>{1, 2, 5, 1, 7, 1}));
  auto back = DecodeMaskRle(rle, mask.size());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, mask);
  EXPECT_EQ(DecodeMaskRle({1, 2, 2, 1}, 8).error().message(),
            "mask_rle: run 1 starts at 2, before the end of the previous run (3)");
  EXPECT_EQ(DecodeMaskRle({6, 3}, 8).error().message(),
            "mask_rle: run 0 [6, +3) leaves the 8-pixel image");
  EXPECT_EQ(DecodeMaskRle({6}, 8).error().message(), "mask_rle: expected (start, length) pairs");
}

TEST(Recording, JsonLineIndexFindsFields) {
  const std::string text =
      "{\n  \"a\": 1,\n  \"frames\": [\n    {\"time\": 0},\n    {\n      \"time\": \"x\"\n    }\n  ],\n"
      "  \"s\": \"q\\\"uote\"\n}\n";
  internal::JsonLineIndex index(text);
  EXPECT_EQ(index.LineOf("a"), 2);
  EXPECT_EQ(index.LineOf("frames"), 3);
  EXPECT_EQ(index.LineOf("frames[0].time"), 4);
  EXPECT_EQ(index.LineOf("frames[1]"), 5);
  EXPECT_EQ(index.LineOf("frames[1].time"), 6);
  EXPECT_EQ(index.LineOf("frames[1].depth"), 5);  // falls back to the enclosing object
  EXPECT_EQ(index.LineOf("s"), 9);
  EXPECT_EQ(index.LineOf("nothing"), 0);
}

TEST(Recording, ReadersReportFirstLocatedError) {
  const std::string dir = testing::FreshDir("reader_errors");
  ASSERT_TRUE(WriteFileAtomically(dir + "/manifest.json",
                                  "{\n \"format\": \"curio-recording\",\n \"version\": 1,\n"
                                  " \"sensor\": {\"depth_scale\": 0.001,\n  \"intrinsics\": "
                                  "{\"width\": 8, \"height\": 6, \"fx\": -1, \"fy\": 5, \"cx\": 3, "
                                  "\"cy\": 2}},\n \"frames\": []\n}\n")
                  .ok());
  auto m = ReadManifest(dir);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().ToString(),
            "manifest.json:5: field \"sensor.intrinsics.fx\": must be > 0, got -1");
  EXPECT_EQ(ReadManifest(dir + "/none").error().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace curio::session
