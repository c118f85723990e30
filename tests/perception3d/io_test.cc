// SPDX-License-Identifier: MIT
#include "curio/perception3d/io.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "curio/core/file.h"

namespace curio::perception3d {
namespace {

const std::string kData = std::string(CURIO_TEST_DATA_DIR) + "/perception3d";
const std::string kOut = CURIO_TEST_OUTPUT_DIR;
const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/rgbd";

std::string Data(const std::string& name) { return kData + "/" + name; }

#define SKIP_WITHOUT_FIXTURES()                                                     \
  if (!std::filesystem::exists(kFixtures)) GTEST_SKIP() << "fixtures absent: " << kFixtures

TEST(perception3dReadPcd, ReadsOrganizedXyzRgbaLabel) {
  auto cloud = ReadPcd(Data("organized_xyzrgbl.pcd"));
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_EQ(cloud->width, 2);
  EXPECT_EQ(cloud->height, 2);
  ASSERT_TRUE(cloud->has_color());
  ASSERT_TRUE(cloud->has_labels());
  EXPECT_EQ(cloud->colors[0], (Rgb8{255, 0, 0}));
  EXPECT_EQ(cloud->colors[1], (Rgb8{0, 255, 0}));
  EXPECT_EQ(cloud->colors[2], (Rgb8{0, 0, 255}));
  EXPECT_EQ(cloud->labels[3], 21U);
  EXPECT_FALSE(cloud->IsValid(2));
  EXPECT_FLOAT_EQ(cloud->points[3].z(), 1.01f);
  EXPECT_EQ(cloud->CountValid(), 3U);
}

TEST(perception3dReadPcd, DecodesFloatPackedRgb) {
  auto cloud = ReadPcd(Data("organized_float_rgb.pcd"));
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_EQ(cloud->colors[0], (Rgb8{255, 0, 0}));
  EXPECT_EQ(cloud->colors[3], (Rgb8{0, 0, 0}));
}

TEST(perception3dReadPcd, MissingFileIsNotFound) {
  auto cloud = ReadPcd(Data("no_such.pcd"));
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kNotFound);
  EXPECT_EQ(cloud.error().ToString(), Data("no_such.pcd") + ": no such file");
}

TEST(perception3dReadPcd, TruncatedBinaryDataIsInvalidData) {
  auto cloud = ReadPcd(Data("truncated.pcd"));
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(),
            Data("truncated.pcd") + ": truncated PCD data: the header declares 16 points (256 bytes of "
                                    "binary data at least), the file holds 100 bytes after the header");
}

TEST(perception3dReadPcd, CorruptHeaderIsInvalidData) {
  auto cloud = ReadPcd(Data("corrupt.pcd"));
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(),
            Data("corrupt.pcd") + ": not a valid PCD file (no FIELDS in the header)");
}

TEST(perception3dReadPcd, MissingFieldNamesTheField) {
  auto cloud = ReadPcd(Data("missing_field_z.pcd"));
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(), Data("missing_field_z.pcd") +
                                          ": field \"z\": missing field \"z\" (fields: x y rgb)");
}

TEST(perception3dReadPcd, EmptyCloudIsInvalidData) {
  auto cloud = ReadPcd(Data("empty.pcd"));
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(cloud.error().ToString().find(Data("empty.pcd")), std::string::npos)
      << cloud.error();
}

TEST(perception3dRequireOrganized, RejectsUnorganizedCloud) {
  auto cloud = ReadPcd(Data("unorganized.pcd"));
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  Status s = RequireOrganized(*cloud, "unorganized.pcd");
  EXPECT_EQ(s.code(), StatusCode::kInvalidData);
  EXPECT_EQ(s.ToString(),
            "unorganized.pcd: cloud is not organized (width x height = 3 x 1); an organized "
            "(image-grid) cloud from a depth sensor is required");
}

TEST(perception3dRequireOrganized, RejectsAllNanCloud) {
  auto cloud = ReadPcd(Data("all_nan.pcd"));
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  Status s = RequireOrganized(*cloud, "all_nan.pcd");
  EXPECT_EQ(s.code(), StatusCode::kInvalidData);
  EXPECT_EQ(s.ToString(), "all_nan.pcd: cloud has no valid points (all 4 are NaN)");
}

TEST(perception3dWritePcd, RoundTripsThroughPclReader) {
  OrganizedCloud c(3, 2, true);
  c.labels.assign(6, 0);
  c.points[1] = {0.5f, -0.25f, 1.5f};
  c.colors[1] = {10, 20, 30};
  c.labels[1] = 42;
  const std::string path = kOut + "/roundtrip.pcd";
  ASSERT_TRUE(WritePcd(path, c).ok());
  auto back = ReadPcd(path);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->width, 3);
  EXPECT_EQ(back->height, 2);
  EXPECT_EQ(back->points[1], c.points[1]);
  EXPECT_EQ(back->colors[1], c.colors[1]);
  EXPECT_EQ(back->labels[1], 42U);
  EXPECT_FALSE(back->IsValid(0));
}

TEST(perception3dPng, ColorAndDepthRoundTrip) {
  ColorImage color(4, 3);
  color.at(2, 1) = {1, 2, 3};
  DepthImage depth(4, 3, 0.0002);
  depth.raw[5] = 65535;
  depth.raw[6] = 1234;
  ASSERT_TRUE(WritePng(kOut + "/c.png", color).ok());
  ASSERT_TRUE(WritePng(kOut + "/d.png", depth).ok());
  auto c2 = ReadColorImage(kOut + "/c.png");
  auto d2 = ReadDepthImage(kOut + "/d.png", 0.0002);
  ASSERT_TRUE(c2.ok()) << c2.error();
  ASSERT_TRUE(d2.ok()) << d2.error();
  EXPECT_EQ(*c2, color);
  EXPECT_EQ(*d2, depth);
  EXPECT_FALSE(std::filesystem::exists(kOut + "/c.png.tmp"));
}

TEST(perception3dPng, ColourImageReadAsDepthIsInvalidData) {
  ColorImage color(4, 3);
  ASSERT_TRUE(WritePng(kOut + "/c8.png", color).ok());
  auto d = ReadDepthImage(kOut + "/c8.png", 0.001);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().ToString(),
            kOut + "/c8.png: depth image must be 16-bit unsigned with 1 channel, got 8-bit "
                   "unsigned with 3 channel(s)");
}

TEST(perception3dPng, CorruptImageIsInvalidData) {
  auto c = ReadColorImage(Data("corrupt.pcd"));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(c.error().ToString(),
            Data("corrupt.pcd") +
                ": cannot decode image (not a PNG/TIFF/JPEG file, or corrupt)");
}

TEST(perception3dBackProject, DepthAndColourOfDifferentSizesIsInvalidData) {
  DepthImage depth(4, 3);
  ColorImage color(5, 3);
  auto cloud = BackProject(depth, CameraIntrinsics{}, &color, "d.png");
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(), "d.png: depth image is 4x3 but the colour image is 5x3");
}

TEST(perception3dBackProject, PinholeModelAndHolesKept) {
  DepthImage depth(4, 3, 0.001);
  depth.raw[depth.Index(3, 2)] = 2000;
  CameraIntrinsics k{100, 200, 1, 1, 4, 3};
  auto cloud = BackProject(depth, k);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_EQ(cloud->CountValid(), 1U);
  const Eigen::Vector3f p = cloud->points[cloud->Index(3, 2)];
  EXPECT_FLOAT_EQ(p.z(), 2.0f);
  EXPECT_FLOAT_EQ(p.x(), (3 - 1) * 2.0f / 100);
  EXPECT_FLOAT_EQ(p.y(), (2 - 1) * 2.0f / 200);
}

TEST(perception3dLoadRgbd, DepthWithoutIntrinsicsIsNotFound) {
  RgbdSource src;
  src.depth = "d.png";
  auto cloud = LoadRgbd(src);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kNotFound);
  EXPECT_EQ(cloud.error().ToString(),
            "d.png: no camera intrinsics given for this depth image (JSON or PCL ImageGrabber XML)");
}

TEST(perception3dReadIntrinsics, MissingJsonFieldNamed) {
  auto k = ReadIntrinsics(Data("intrinsics_missing_fy.json"));
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(k.error().ToString().find("\"fy\""), std::string::npos) << k.error();
  EXPECT_NE(k.error().ToString().find("intrinsics_missing_fy.json"), std::string::npos);
}

TEST(perception3dReadIntrinsics, ShortMatrix) {
  auto k = ReadIntrinsics(Data("intrinsics_short_matrix.json"));
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().ToString(), Data("intrinsics_short_matrix.json") +
                                      ": field \"intrinsic_matrix\": expected an array of 9 "
                                      "numbers (column-major 3x3)");
}

TEST(perception3dReadIntrinsics, BadXmlNumberHasLine) {
  auto k = ReadIntrinsics(Data("intrinsics_bad_number.xml"));
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().ToString(), Data("intrinsics_bad_number.xml") +
                                      ":4: field \"depth.focal_length_y\": expected a number, "
                                      "got \"abc\"");
}

TEST(perception3dReadIntrinsics, MissingFileIsNotFound) {
  auto k = ReadIntrinsics(Data("nope.xml"));
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().code(), StatusCode::kNotFound);
}

TEST(perception3dReadIntrinsics, JsonRoundTrip) {
  IntrinsicsFile f;
  f.intrinsics = {500, 501, 300.5, 200.5, 640, 480};
  f.depth_metres_per_unit = 0.0002;
  ASSERT_TRUE(WriteIntrinsicsJson(kOut + "/k.json", f).ok());
  auto back = ReadIntrinsics(kOut + "/k.json");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->intrinsics, f.intrinsics);
  EXPECT_EQ(back->depth_metres_per_unit, f.depth_metres_per_unit);
}

// Real fixtures.

TEST(perception3dFixtures, Open3dJsonAndPclXmlIntrinsics) {
  SKIP_WITHOUT_FIXTURES();
  auto j = ReadIntrinsics(kFixtures + "/open3d_camera_primesense.json");
  ASSERT_TRUE(j.ok()) << j.error();
  EXPECT_EQ(j->intrinsics, (CameraIntrinsics{525, 525, 319.5, 239.5, 640, 480}));
  auto x = ReadIntrinsics(kFixtures + "/pcl_grabber_frame_20121214T142255.814212_intrinsics.xml");
  ASSERT_TRUE(x.ok()) << x.error();
  EXPECT_EQ(x->intrinsics, (CameraIntrinsics{525, 525, 320, 240, 0, 0}));
  EXPECT_EQ(x->depth_metres_per_unit, 0.001);
}

TEST(perception3dFixtures, MosdCloudIsOrganizedWithLabels) {
  SKIP_WITHOUT_FIXTURES();
  auto cloud = ReadPcd(kFixtures + "/mosd_test0.pcd");
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_EQ(cloud->width, 640);
  EXPECT_EQ(cloud->height, 480);
  EXPECT_TRUE(cloud->has_labels());
  EXPECT_EQ(cloud->CountValid(), 189198U);
}

TEST(perception3dFixtures, OfficeFloatPackedRgb) {
  SKIP_WITHOUT_FIXTURES();
  auto cloud = ReadPcd(kFixtures + "/pcl_office1.pcd");
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_TRUE(cloud->has_color());
  EXPECT_EQ(cloud->CountValid(), 254456U);
}

TEST(perception3dFixtures, TumDepthPngBackProjects) {
  SKIP_WITHOUT_FIXTURES();
  RgbdSource src;
  src.depth = kFixtures + "/open3d_TUM_depth.png";
  src.color = kFixtures + "/open3d_TUM_color.png";
  src.intrinsics = kFixtures + "/open3d_camera_primesense.json";
  src.depth_metres_per_unit = 1.0 / 5000.0;
  auto cloud = LoadRgbd(src);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  // Centre pixel raw 10920 -> 2.184 m (PROVENANCE.md).
  EXPECT_NEAR(cloud->points[cloud->Index(320, 240)].z(), 2.184f, 1e-5);
}

TEST(perception3dFixtures, GrabberTiffBackProjectsExactlyOntoPcd) {
  SKIP_WITHOUT_FIXTURES();
  const std::string stem = kFixtures + "/pcl_grabber_frame_20121214T142255.814212";
  RgbdSource src;
  src.depth = stem + "_depth.tiff";
  src.color = stem + "_rgb.tiff";
  src.intrinsics = stem + "_intrinsics.xml";
  auto cloud = LoadRgbd(src);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  auto pcd = ReadPcd(stem + ".pcd");
  ASSERT_TRUE(pcd.ok()) << pcd.error();
  ASSERT_EQ(cloud->size(), pcd->size());
  std::size_t mismatched = 0, valid = 0, colour_mismatch = 0;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const bool a = cloud->IsValid(i), b = pcd->IsValid(i);
    if (a != b) { ++mismatched; continue; }
    if (!a) continue;
    ++valid;
    if (cloud->points[i] != pcd->points[i]) ++mismatched;
    if (!(cloud->colors[i] == pcd->colors[i])) ++colour_mismatch;
  }
  EXPECT_EQ(valid, 271575U);
  EXPECT_EQ(mismatched, 0U);
  EXPECT_EQ(colour_mismatch, 0U);
}

// Resource bounds: absurd declared sizes and huge garbage files are refused from their headers,
// in bounded memory. Inputs are generated per case (a sparse file stands for 100 MB of garbage).
std::string CaseDir(const std::string& name) {
  const std::string dir = kOut + "/bounds_" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

void WriteBytes(const std::string& path, const std::string& bytes, std::uintmax_t total_size = 0) {
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  if (total_size > bytes.size()) std::filesystem::resize_file(path, total_size);  // sparse.
}

long PeakRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

std::string PcdHeader(const std::string& width, const std::string& height, const std::string& data) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + width +
         "\nHEIGHT " + height + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA " + data + "\n";
}

TEST(perception3dBounds, PcdDeclaringAMillionByAMillionPointsIsRefused) {
  const std::string path = CaseDir("huge_grid") + "/huge.pcd";
  WriteBytes(path, PcdHeader("1000000", "1000000", "binary") + std::string(64, '\0'));
  const long before = PeakRssKb();
  auto cloud = ReadPcd(path);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(cloud.error().ToString(),
            path + ": field \"WIDTH\": header declares 1000000 x 1000000 points (1000000000000 in all); "
                   "at most 16777216 points are read");
  EXPECT_LT(PeakRssKb() - before, 32 * 1024);
}

TEST(perception3dBounds, PcdDeclaringMoreBinaryDataThanTheFileHoldsIsRefused) {
  const std::string path = CaseDir("short_binary") + "/short.pcd";
  const std::string header = PcdHeader("4000", "4000", "binary");
  WriteBytes(path, header + std::string(120, '\0'));
  const long before = PeakRssKb();
  auto cloud = ReadPcd(path);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(),
            path + ": truncated PCD data: the header declares 16000000 points (192000000 bytes of binary "
                   "data at least), the file holds 120 bytes after the header");
  EXPECT_LT(PeakRssKb() - before, 32 * 1024);  // not the 192 MB the header asks for.
}

TEST(perception3dBounds, PcdDeclaringMoreAsciiPointsThanTheFileCanHoldIsRefused) {
  const std::string path = CaseDir("short_ascii") + "/short.pcd";
  WriteBytes(path, PcdHeader("4000", "4000", "ascii") + "0 0 1\n");
  auto cloud = ReadPcd(path);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(),
            path + ": truncated PCD data: the header declares 16000000 points (96000000 bytes of ascii "
                   "data at least), the file holds 6 bytes after the header");
}

TEST(perception3dBounds, HundredMegabyteGarbagePcdIsRefusedFromItsHead) {
  const std::string path = CaseDir("garbage_pcd") + "/garbage.pcd";
  WriteBytes(path, "\x7f\x45garbage that is no PCD header", std::uintmax_t{100} << 20);
  const long before = PeakRssKb();
  auto cloud = ReadPcd(path);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(cloud.error().ToString(), path + ": not a valid PCD file (no DATA line in the first 65536 bytes)");
  EXPECT_LT(PeakRssKb() - before, 32 * 1024);
}

TEST(perception3dBounds, PngDeclaringHugeImageIsRefused) {
  const std::string path = CaseDir("huge_png") + "/huge.png";
  // Signature and an IHDR chunk of 100000 x 100000 16-bit grey pixels, then nothing.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  png += std::string("\x00\x01\x86\xa0\x00\x01\x86\xa0\x10\x00\x00\x00\x00", 13);
  png += std::string(4, '\0');  // CRC (not checked before the size).
  WriteBytes(path, png);
  auto d = ReadDepthImage(path, 0.001);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(d.error().ToString(),
            path + ": image header declares 100000 x 100000 pixels; at most 16777216 pixels are read");
}

TEST(perception3dBounds, TiffDeclaringHugeImageIsRefused) {
  const std::string path = CaseDir("huge_tiff") + "/huge.tiff";
  // Little-endian TIFF, IFD at 8 with two entries: ImageWidth and ImageLength (LONG) = 10^6.
  std::string tiff("II*\0\x08\0\0\0", 8);
  tiff += std::string("\x02\0", 2);
  tiff += std::string("\x00\x01\x04\x00\x01\x00\x00\x00\x40\x42\x0f\x00", 12);
  tiff += std::string("\x01\x01\x04\x00\x01\x00\x00\x00\x40\x42\x0f\x00", 12);
  tiff += std::string(4, '\0');
  WriteBytes(path, tiff);
  auto d = ReadDepthImage(path, 0.001);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(d.error().ToString(),
            path + ": image header declares 1000000 x 1000000 pixels; at most 16777216 pixels are read");
}

TEST(perception3dBounds, HundredMegabyteGarbageImageIsRefusedFromItsHead) {
  const std::string path = CaseDir("garbage_png") + "/garbage.png";
  WriteBytes(path, "not an image at all", std::uintmax_t{100} << 20);
  const long before = PeakRssKb();
  auto c = ReadColorImage(path);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(c.error().ToString(), path + ": cannot decode image (not a PNG/TIFF/JPEG file, or corrupt)");
  EXPECT_LT(PeakRssKb() - before, 32 * 1024);  // the file is not read whole.
}

}  // namespace
}  // namespace curio::perception3d
