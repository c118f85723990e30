// SPDX-License-Identifier: MIT
// The ROS 1 bag importer on bags written here with rosbag::Bag (through rosbag_io.h): frames,
// intrinsics and transcript round-trip exactly and pass Validate; broken bags (truncated, not a
// bag, wrong encoding, missing or ambiguous topics, size mismatches) give located errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "../../session/src/rosbag_io.h"
#include "curio/core/file.h"
#include "curio/session/import.h"
#include "curio/session/recording.h"
#include "curio/session/validate.h"
#include "curio/session/writer.h"
#include "test_util.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 160, kH = 120;
constexpr double kT0 = 1700000000.25;  // header stamp of the first depth image
constexpr double kPeriod = 1.0 / 30.0;
const std::string kDepthTopic = "/camera/depth_registered/image_raw";
const std::string kColorTopic = "/camera/rgb/image_color";
const std::string kInfoTopic = "/camera/rgb/camera_info";
const std::string kSpeechTopic = "/tutor/speech";

std::uint16_t DepthMm(int f, int x, int y) {
  if ((x + y + f) % 17 == 0) return 0;  // holes
  return static_cast<std::uint16_t>(500 + 7 * x + 11 * y + 100 * f);
}
perception3d::Rgb8 Colour(int f, int x, int y) {
  return {static_cast<std::uint8_t>(x + f),
          static_cast<std::uint8_t>(2 * y),
          static_cast<std::uint8_t>((x * y + 31 * f) & 0xff)};
}

rosbag_io::Image DepthMsg(int f, double stamp, int w = kW, int h = kH) {
  rosbag_io::Image m;
  m.stamp = stamp, m.frame_id = "camera_rgb_optical_frame";
  m.width = static_cast<std::uint32_t>(w), m.height = static_cast<std::uint32_t>(h);
  m.encoding = "16UC1";
  m.step = m.width * 2;
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint16_t v = DepthMm(f, x, y);
      std::memcpy(
          &m.data[static_cast<std::size_t>(y) * m.step + 2 * static_cast<std::size_t>(x)], &v, 2);
    }
  return m;
}

/// 32FC1 metres, big-endian, rows padded by 8 bytes.
rosbag_io::Image FloatDepthMsg(int f, double stamp) {
  rosbag_io::Image m;
  m.stamp = stamp, m.width = kW, m.height = kH, m.encoding = "32FC1", m.big_endian = true;
  m.step = kW * 4 + 8;
  m.data.assign(static_cast<std::size_t>(m.step) * kH, 0xEE);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::uint16_t mm = DepthMm(f, x, y);
      const float v =
          mm == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(mm) / 1000.0f;
      std::uint8_t b[4];
      std::memcpy(b, &v, 4);
      std::uint8_t* p =
          &m.data[static_cast<std::size_t>(y) * m.step + 4 * static_cast<std::size_t>(x)];
      for (int i = 0; i < 4; ++i) p[i] = b[3 - i];
    }
  return m;
}

rosbag_io::Image ColorMsg(
    int f, double stamp, const std::string& encoding, int w = kW, int h = kH) {
  rosbag_io::Image m;
  m.stamp = stamp, m.width = static_cast<std::uint32_t>(w),
  m.height = static_cast<std::uint32_t>(h);
  m.encoding = encoding;
  const std::uint32_t bpp = encoding == "rgba8" || encoding == "bgra8" ? 4 : 3;
  m.step = m.width * bpp;
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  const bool bgr = encoding[0] == 'b';
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const perception3d::Rgb8 c = Colour(f, x, y);
      std::uint8_t* p =
          &m.data[static_cast<std::size_t>(y) * m.step + bpp * static_cast<std::size_t>(x)];
      p[0] = bgr ? c.b : c.r, p[1] = c.g, p[2] = bgr ? c.r : c.b;
      if (bpp == 4) p[3] = 255;
    }
  return m;
}

rosbag_io::CameraInfo Info() {
  rosbag_io::CameraInfo i;
  i.width = kW, i.height = kH, i.distortion_model = "plumb_bob", i.d = {0, 0, 0, 0, 0};
  i.k = {131.25, 0, 79.5, 0, 131.5, 59.75, 0, 0, 1};
  return i;
}

/// The standard bag: 4 frames (16UC1 + bgr8 5 ms later, bag times 2 ms after the stamps), a
/// camera info and two speech lines.
std::string WriteStandardBag(const std::string& name) {
  const std::string path = (fs::path(testing::FreshDir(name)) / "session.bag").string();
  rosbag_io::Writer w(path);
  w.WriteCameraInfo(kInfoTopic, kT0, Info());
  for (int f = 0; f < 4; ++f) {
    const double t = kT0 + kPeriod * f;
    w.WriteImage(kDepthTopic, t + 0.002, DepthMsg(f, t));
    w.WriteImage(kColorTopic, t + 0.007, ColorMsg(f, t + 0.005, "bgr8"));
    if (f == 1) w.WriteString(kSpeechTopic, t + 0.010, "This is a red coke can.");
  }
  w.WriteString(kSpeechTopic, kT0 + 0.5, "Wat kleur heeft de mok? ✓");
  w.Close();
  return path;
}

void ExpectFramesExact(const std::string& out, int frames) {
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(static_cast<int>(r->manifest.frames.size()), frames);
  for (int f = 0; f < frames; ++f) {
    EXPECT_NEAR(r->manifest.frames[static_cast<std::size_t>(f)].time, kPeriod * f, 1e-6);
    auto im = LoadFrameImages(*r, f);
    ASSERT_TRUE(im.ok()) << im.error();
    ASSERT_EQ(im->depth.width, kW);
    ASSERT_EQ(im->depth.height, kH);
    int wrong_depth = 0, wrong_colour = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        wrong_depth += im->depth.raw[im->depth.Index(x, y)] != DepthMm(f, x, y);
        wrong_colour += !(im->color.at(x, y) == Colour(f, x, y));
      }
    EXPECT_EQ(wrong_depth, 0) << "frame " << f;
    EXPECT_EQ(wrong_colour, 0) << "frame " << f;
  }
}

TEST(ImportRosbag, StandardBagRoundTripsThroughValidate) {
  const std::string bag = WriteStandardBag("rosbag_std_in");
  EXPECT_EQ(*DetectLayout(bag), ImportLayout::kRosbag);
  const std::string out = testing::FreshDir("rosbag_std_out");
  auto s = Import(bag, out);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->layout, "rosbag");
  EXPECT_EQ(s->frames, 4);
  EXPECT_EQ(s->utterances, 2);
  EXPECT_EQ(s->skipped, 0);
  EXPECT_TRUE(s->warnings.empty()) << s->warnings[0];
  const ValidationReport v = Validate(out);
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.problems[0].ToString());
  EXPECT_EQ(v.frames, 4);
  EXPECT_EQ(v.images_checked, 8);
  ExpectFramesExact(out, 4);
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok());
  const Intrinsics& k = r->manifest.sensor.intrinsics;
  EXPECT_DOUBLE_EQ(k.fx, 131.25);
  EXPECT_DOUBLE_EQ(k.fy, 131.5);
  EXPECT_DOUBLE_EQ(k.cx, 79.5);
  EXPECT_DOUBLE_EQ(k.cy, 59.75);
  EXPECT_EQ(k.width, kW);
  EXPECT_EQ(k.height, kH);
  EXPECT_DOUBLE_EQ(r->manifest.sensor.depth_scale, 0.001);
  EXPECT_EQ(r->manifest.source["importer"], "rosbag");
  // Transcript: bag time from the first frame's depth message (bag time kT0 + 0.002).
  ASSERT_EQ(r->transcript.size(), 2u);
  EXPECT_EQ(r->transcript[0].speaker, "tutor");
  EXPECT_EQ(r->transcript[0].text, "This is a red coke can.");
  EXPECT_NEAR(r->transcript[0].time, kPeriod + 0.010 - 0.002, 1e-6);
  EXPECT_EQ(r->transcript[1].text, "Wat kleur heeft de mok? ✓");
  EXPECT_NEAR(r->transcript[1].time, 0.5 - 0.002, 1e-6);
  // max_frames and the layout named explicitly.
  ImportOptions o;
  o.layout = ImportLayout::kRosbag;
  o.max_frames = 2;
  o.overwrite = true;
  auto s2 = Import(bag, out, o);
  ASSERT_TRUE(s2.ok()) << s2.error();
  EXPECT_EQ(s2->frames, 2);
  EXPECT_TRUE(Validate(out).ok());
}

TEST(ImportRosbag, FloatDepthRgbaAndTopicsFoundByType) {
  const std::string path = (fs::path(testing::FreshDir("rosbag_float_in")) / "f.bag").string();
  {
    rosbag_io::Writer w(path);
    for (int f = 0; f < 3; ++f) {
      const double t = kT0 + kPeriod * f;
      w.WriteImage("/kinect/rgb", t, ColorMsg(f, t - 0.004, "rgba8"));
      w.WriteImage("/kinect/depth", t, FloatDepthMsg(f, t));
    }
    // A depth image whose colour partner is too far away: skipped with a located warning.
    w.WriteImage("/kinect/depth", kT0 + 1.0, FloatDepthMsg(3, kT0 + 1.0));
    w.WriteString("/talk", kT0 + 0.1, "Hello.");
    w.Close();
  }
  const std::string out = testing::FreshDir("rosbag_float_out");
  auto s = Import(path, out);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->frames, 3);
  EXPECT_EQ(s->skipped, 1);
  EXPECT_EQ(s->utterances, 1);
  std::vector<std::string> w;
  for (const Status& x : s->warnings) w.push_back(x.ToString());
  ASSERT_EQ(w.size(), 5u);  // NaN depth is "no reading", not a dropped pixel
  EXPECT_EQ(w[0],
            "f.bag: depth image topic \"" + kDepthTopic +
                "\" is not in the bag; using /kinect/depth, its only depth image topic");
  EXPECT_EQ(w[1],
            "f.bag: colour image topic \"" + kColorTopic +
                "\" is not in the bag; using /kinect/rgb, its only colour image topic");
  EXPECT_EQ(w[2],
            "f.bag: no camera info topic (sensor_msgs/CameraInfo \"" + kInfoTopic +
                "\" is not in the bag)");
  EXPECT_EQ(w[3],
            "f.bag: speech topic \"" + kSpeechTopic +
                "\" is not in the bag; using /talk, its only speech topic");
  EXPECT_EQ(w[4],
            fmt::format("f.bag: field \"/kinect/depth message 3\": no unused colour image "
                        "(/kinect/rgb) within 0.02 s of depth stamp {:.6f}",
                        kT0 + 1.0));
  EXPECT_TRUE(Validate(out).ok());
  ExpectFramesExact(out, 3);
  auto r = ReadRecording(out);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->manifest.sensor.intrinsics.fx, 525.0 / 4.0);  // default, scaled to 160 px
  EXPECT_DOUBLE_EQ(r->manifest.sensor.intrinsics.cx, 79.5);
}

Status ImportError(const std::string& bag, ImportOptions o = {}) {
  o.overwrite = true;
  auto s = Import(bag, testing::FreshDir("rosbag_err_out"), o);
  if (s.ok()) return Internal("import succeeded");
  return s.error();
}

TEST(ImportRosbag, TruncatedOrForeignFilesAreRefusedWithTheirName) {
  const std::string bag = WriteStandardBag("rosbag_trunc_in");
  auto bytes = ReadFile(bag);
  ASSERT_TRUE(bytes.ok());
  for (double keep : {0.0005, 0.3, 0.6, 0.99}) {
    const std::string cut = (fs::path(bag).parent_path() / "cut.bag").string();
    ASSERT_TRUE(
        WriteFileAtomically(
            cut,
            bytes->substr(0, static_cast<std::size_t>(keep * static_cast<double>(bytes->size()))))
            .ok());
    const Status e = ImportError(cut);
    EXPECT_EQ(e.code(), StatusCode::kInvalidData) << keep << ": " << e;
    EXPECT_EQ(e.ToString().rfind("cut.bag: ", 0), 0u) << e;
    EXPECT_NE(e.ToString().find("not a readable ROS 1 bag"), std::string::npos) << e;
  }
  const std::string text = (fs::path(bag).parent_path() / "notes.bag").string();
  ASSERT_TRUE(WriteFileAtomically(text, "shopping list: milk, eggs\n").ok());
  const Status e = ImportError(text);
  EXPECT_EQ(e.code(), StatusCode::kInvalidData);
  EXPECT_NE(e.ToString().find("notes.bag: "), std::string::npos) << e;
  EXPECT_EQ(ImportError((fs::path(bag).parent_path() / "absent.bag").string()).code(),
            StatusCode::kNotFound);
}

TEST(ImportRosbag, WrongEncodingIsLocated) {
  const std::string path = (fs::path(testing::FreshDir("rosbag_enc_in")) / "e.bag").string();
  {
    rosbag_io::Writer w(path);
    rosbag_io::Image mono = ColorMsg(0, kT0, "rgb8");
    mono.encoding = "mono8";  // the data length no longer matters: the encoding is refused first
    w.WriteImage(kDepthTopic, kT0, DepthMsg(0, kT0));
    w.WriteImage(kDepthTopic, kT0 + kPeriod, mono);
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.Close();
  }
  const Status e = ImportError(path);
  EXPECT_EQ(e.code(), StatusCode::kUnsupported);
  EXPECT_EQ(e.ToString(),
            "e.bag: field \"" + kDepthTopic +
                " message 1\": encoding \"mono8\" is not a supported depth image "
                "encoding (16UC1 in mm, 32FC1 in metres)");
}

TEST(ImportRosbag, MissingAndAmbiguousTopics) {
  const fs::path dir = testing::FreshDir("rosbag_topics_in");
  const std::string only_colour = (dir / "c.bag").string();
  {
    rosbag_io::Writer w(only_colour);
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.WriteString(kSpeechTopic, kT0, "hi");
    w.Close();
  }
  Status e = ImportError(only_colour);
  EXPECT_EQ(e.code(), StatusCode::kNotFound);
  EXPECT_NE(e.ToString().find("no depth image topic: \"" + kDepthTopic + "\" is not in the bag"),
            std::string::npos)
      << e;
  EXPECT_NE(e.ToString().find("topics: " + kColorTopic + " (sensor_msgs/Image rgb8), " +
                              kSpeechTopic + " (std_msgs/String)"),
            std::string::npos)
      << e;
  const std::string two_depths = (dir / "d.bag").string();
  {
    rosbag_io::Writer w(two_depths);
    w.WriteImage("/left/depth", kT0, DepthMsg(0, kT0));
    w.WriteImage("/right/depth", kT0, DepthMsg(0, kT0));
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.Close();
  }
  e = ImportError(two_depths);
  EXPECT_EQ(e.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(e.ToString().find("2 topics could be it (/left/depth, /right/depth); choose one with "
                              "--depth-topic"),
            std::string::npos)
      << e;
  ImportOptions o;
  o.depth_topic = "/right/depth";
  auto s = Import(two_depths, testing::FreshDir("rosbag_topics_out"), o);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->frames, 1);
  // A named topic of the wrong type.
  o.depth_topic = kColorTopic;
  o.color_topic = "/left/depth";
  e = ImportError(two_depths, o);
  EXPECT_EQ(e.code(), StatusCode::kUnsupported);
  EXPECT_NE(e.ToString().find("field \"" + kColorTopic + " message 0\": encoding \"rgb8\""),
            std::string::npos)
      << e;
}

TEST(ImportRosbag, SizeMismatchesAreLocated) {
  const fs::path dir = testing::FreshDir("rosbag_size_in");
  const std::string short_data = (dir / "s.bag").string();
  {
    rosbag_io::Writer w(short_data);
    rosbag_io::Image d = DepthMsg(0, kT0);
    d.data.resize(d.data.size() - 10);
    w.WriteImage(kDepthTopic, kT0, d);
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.Close();
  }
  Status e = ImportError(short_data);
  EXPECT_EQ(e.code(), StatusCode::kInvalidData);
  EXPECT_EQ(e.ToString(),
            "s.bag: field \"" + kDepthTopic +
                " message 0\": data has 38390 bytes; step 320 x height 120 needs 38400");
  const std::string unregistered = (dir / "u.bag").string();
  {
    rosbag_io::Writer w(unregistered);
    w.WriteImage(kDepthTopic, kT0, DepthMsg(0, kT0));
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8", 80, 60));
    w.Close();
  }
  e = ImportError(unregistered);
  EXPECT_EQ(e.code(), StatusCode::kInvalidData);
  EXPECT_NE(e.ToString().find("depth image 160x120 does not match its colour image 80x60"),
            std::string::npos)
      << e;
  const std::string bad_info = (dir / "i.bag").string();
  {
    rosbag_io::Writer w(bad_info);
    rosbag_io::CameraInfo info = Info();
    info.width = 640, info.height = 480;
    w.WriteCameraInfo(kInfoTopic, kT0, info);
    w.WriteImage(kDepthTopic, kT0, DepthMsg(0, kT0));
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.Close();
  }
  e = ImportError(bad_info);
  EXPECT_EQ(e.ToString(),
            "i.bag: field \"" + kInfoTopic +
                " message 0\": camera info is for 640x480 images but the images of " + kDepthTopic +
                " are 160x120");
  const std::string resized = (dir / "r.bag").string();
  {
    rosbag_io::Writer w(resized);
    w.WriteImage(kDepthTopic, kT0, DepthMsg(0, kT0));
    w.WriteImage(kDepthTopic, kT0 + kPeriod, DepthMsg(1, kT0 + kPeriod, 80, 60));
    w.WriteImage(kColorTopic, kT0, ColorMsg(0, kT0, "rgb8"));
    w.Close();
  }
  e = ImportError(resized);
  EXPECT_EQ(e.ToString(),
            "r.bag: field \"" + kDepthTopic +
                " message 1\": size 80x60 differs from the topic's first message's "
                "160x120");
}

}  // namespace
}  // namespace curio::session
