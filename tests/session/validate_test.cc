// SPDX-License-Identifier: MIT
// The corpus of broken recordings: each problem is reported with file, line and field, and all
// problems of a recording are reported, not only the first.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "curio/core/file.h"
#include "curio/session/validate.h"
#include "test_util.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

std::string Corpus(const std::string& name) {
  return std::string(CURIO_TEST_DATA_DIR) + "/session/broken/" + name;
}

/// A copy of the tiny good recording, optionally with one file replaced by a corpus file.
std::string Case(const std::string& name, const std::string& target = "",
                 const std::string& corpus = "") {
  const std::string dir = testing::FreshDir("validate_" + name);
  EXPECT_TRUE(testing::WriteTinyRecording(dir).ok());
  if (!target.empty()) fs::copy_file(Corpus(corpus), fs::path(dir) / target,
                                     fs::copy_options::overwrite_existing);
  return dir;
}

std::vector<std::string> Messages(const ValidationReport& r) {
  std::vector<std::string> out;
  for (const auto& s : r.problems) out.push_back(s.ToString());
  return out;
}

TEST(Validate, GoodRecordingHasNoProblems) {
  const ValidationReport r = Validate(Case("good"));
  EXPECT_TRUE(r.ok()) << ::testing::PrintToString(Messages(r));
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.images_checked, 6);
  EXPECT_EQ(r.utterances, 3);
  EXPECT_TRUE(r.has_truth);
  EXPECT_NE(r.Summary().find("3 frames (6 image files decoded), 3 utterances, truth: yes; 0 problems"),
            std::string::npos);
}

TEST(Validate, MissingFolderAndManifest) {
  const ValidationReport r = Validate(std::string(CURIO_TEST_OUTPUT_DIR) + "/does_not_exist");
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].code(), StatusCode::kNotFound);
  const std::string dir = Case("no_manifest");
  fs::remove(fs::path(dir) / "manifest.json");
  const ValidationReport r2 = Validate(dir);
  ASSERT_EQ(r2.problems.size(), 1u);
  EXPECT_EQ(r2.problems[0].code(), StatusCode::kNotFound);
  EXPECT_EQ(r2.problems[0].location().file, "manifest.json");
}

TEST(Validate, MissingFrameFiles) {
  const std::string dir = Case("missing_frames");
  fs::remove(fs::path(dir) / "frames/000001_color.png");
  fs::remove(fs::path(dir) / "frames/000002_depth.png");
  const ValidationReport r = Validate(dir);
  EXPECT_EQ(Messages(r),
            (std::vector<std::string>{
                "manifest.json:29: field \"frames[1].color\": missing frame file "
                "frames/000001_color.png",
                "manifest.json:34: field \"frames[2].depth\": missing frame file "
                "frames/000002_depth.png"}));
  EXPECT_EQ(r.problems[0].code(), StatusCode::kNotFound);
}

TEST(Validate, TimestampsOutOfOrder) {
  const ValidationReport r = Validate(Case("order", "manifest.json", "manifest_out_of_order.json"));
  EXPECT_EQ(Messages(r), (std::vector<std::string>{
                             "manifest.json:14: field \"frames[2].time\": timestamp 0.25 is not "
                             "after the previous frame's 0.5"}));
}

TEST(Validate, CameraPosesMustBeRigidTransforms) {
  const ValidationReport r = Validate(Case("pose", "manifest.json", "manifest_bad_pose.json"));
  EXPECT_EQ(Messages(r),
            (std::vector<std::string>{
                "manifest.json:13: field \"frames[0].pose\": expected 16 numbers (a row-major 4x4 "
                "transform), got 15",
                "manifest.json:15: field \"frames[1].pose\": the rotation part is not orthonormal "
                "(within 1e-3)",
                "manifest.json:17: field \"frames[2].pose\": element 3 is not a finite number"}));
}

TEST(Validate, ManifestFieldsAllReported) {
  const ValidationReport r = Validate(Case("fields", "manifest.json", "manifest_bad_fields.json"));
  EXPECT_EQ(Messages(r),
            (std::vector<std::string>{
                "manifest.json:3: field \"version\": unsupported version 2; this build reads "
                "version 1",
                "manifest.json:5: field \"sensor.depth_scale\": expected number, got string",
                "manifest.json:6: field \"sensor.intrinsics.cy\": missing required field",
                "manifest.json:6: field \"sensor.intrinsics.height\": must be in [1, 16384], got 0",
                "manifest.json:9: field \"frames[0].color\": a frame needs both \"depth\" and "
                "\"color\" images",
                "manifest.json:10: field \"frames[1].index\": expected 1 (frames are listed in "
                "order), got 5",
                "manifest.json:11: field \"frames[2].time\": missing required field",
                "manifest.json:10: field \"frames[1].cloud\": path \"../outside.pcd\" must be "
                "relative and inside the recording",
                // height 0 is reported, and the images are still checked against it
                "frames/000002_depth.png: depth image is 8x6, the intrinsics say 8x0",
                "manifest.json:11: field \"frames[2].color\": missing frame file "
                "frames/000009_color.png"}));
}

TEST(Validate, ManifestNotJson) {
  const ValidationReport r = Validate(Case("notjson", "manifest.json", "manifest_not_json.json"));
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].code(), StatusCode::kInvalidData);
  EXPECT_EQ(r.problems[0].location().file, "manifest.json");
  EXPECT_EQ(r.problems[0].location().line, 3);
}

TEST(Validate, TruncatedImages) {
  const std::string dir = Case("truncated");
  for (const char* f : {"frames/000000_depth.png", "frames/000002_color.png"}) {
    const fs::path p = fs::path(dir) / f;
    fs::resize_file(p, fs::file_size(p) / 2);
  }
  const ValidationReport r = Validate(dir);
  ASSERT_EQ(r.problems.size(), 2u) << ::testing::PrintToString(Messages(r));
  EXPECT_EQ(r.problems[0].code(), StatusCode::kInvalidData);
  EXPECT_EQ(r.problems[0].location().file, "frames/000000_depth.png");
  EXPECT_EQ(r.problems[1].location().file, "frames/000002_color.png");
  // An empty file and a file that is not an image at all.
  ASSERT_TRUE(WriteFileAtomically((fs::path(dir) / "frames/000000_depth.png").string(), "").ok());
  ASSERT_TRUE(WriteFileAtomically((fs::path(dir) / "frames/000001_depth.png").string(), "hello").ok());
  const ValidationReport r2 = Validate(dir);
  ASSERT_EQ(r2.problems.size(), 3u) << ::testing::PrintToString(Messages(r2));
  EXPECT_EQ(r2.problems[1].location().file, "frames/000001_depth.png");
}

TEST(Validate, WrongImageKinds) {
  const std::string dir = Case("kinds");
  // A colour PNG where the depth should be, and a depth PNG as colour (wrong bit depth).
  fs::copy_file(fs::path(dir) / "frames/000000_color.png", fs::path(dir) / "frames/000000_depth.png",
                fs::copy_options::overwrite_existing);
  const ValidationReport r = Validate(dir);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].location().file, "frames/000000_depth.png");
}

TEST(Validate, TranscriptLines) {
  const ValidationReport r =
      Validate(Case("transcript", "transcript.jsonl", "transcript_bad.jsonl"));
  const auto m = Messages(r);
  ASSERT_EQ(m.size(), 7u) << ::testing::PrintToString(m);
  EXPECT_EQ(r.problems[0].location().file, "transcript.jsonl");
  EXPECT_EQ(r.problems[0].location().line, 2);  // not JSON
  EXPECT_EQ(m[1], "transcript.jsonl:3: field \"time\": time 0.1 is before the previous line's 0.2");
  EXPECT_EQ(m[2], "transcript.jsonl:5: field \"text\": expected string, got number");
  EXPECT_EQ(m[3],
            "transcript.jsonl:5: field \"speaker\": expected \"tutor\" or \"robot\", got \"narrator\"");
  EXPECT_EQ(m[4], "transcript.jsonl:6: expected object, got array");
  EXPECT_EQ(m[5], "transcript.jsonl:7: field \"parsed\": expected object, got string");
  EXPECT_EQ(r.problems[6].location().line, 8);  // unterminated string
  EXPECT_EQ(r.problems[6].location().file, "transcript.jsonl");
}

TEST(Validate, TruthNamingUnknownObjects) {
  const ValidationReport r = Validate(Case("truth", "truth.json", "truth_unknown.json"));
  EXPECT_EQ(Messages(r),
            (std::vector<std::string>{
                "truth.json:5: field \"objects[1].shape\": expected \"compact\" or \"elongated\", "
                "got \"round\"",
                "truth.json:6: field \"objects[2].id\": duplicate object id \"o1\"",
                "truth.json:10: field \"events[0].object\": unknown object \"o7\" (not in "
                "\"objects\")",
                "truth.json:10: field \"events[0].place\": unknown place \"p4\" (not in \"places\")",
                "truth.json:11: field \"events[1].action\": expected \"put\" or \"remove\", got "
                "\"throw\"",
                "truth.json:15: field \"frames[0].objects[0].object\": unknown object \"o9\" (not "
                "in \"objects\")",
                "truth.json:21: field \"utterances[0].referent\": unknown object \"o5\" (not in "
                "\"objects\")",
                "truth.json:25: field \"expected_actions[0].object\": unknown object \"o3\" (not in "
                "\"objects\")",
                "truth.json:26: field \"expected_actions[1].action\": unknown robot action \"wave\" "
                "(paper Table 3)",
                "truth.json:16: field \"frames[0].objects[1].box\": box [4, 1, 12, 3] leaves the 8x6 "
                "image",
                "truth.json:16: field \"frames[0].objects[1].mask_rle\": mask_rle: run 0 [40, +20) "
                "leaves the 48-pixel image",
                "truth.json:18: field \"frames[1].frame\": frame 7 is not in the manifest (3 frames)",
                "truth.json:22: field \"utterances[1].line\": line 9 is past the end of "
                "transcript.jsonl (3 lines)"}));
}

}  // namespace
}  // namespace curio::session
