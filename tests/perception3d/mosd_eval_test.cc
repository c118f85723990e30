// SPDX-License-Identifier: MIT
// Segmentation accuracy on the nine labelled mOSD scenes (Richtsfeld et al., IROS 2012), scored
// against ground-truth labels. The threshold is the acceptance figure.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "curio/perception3d/debug_image.h"
#include "curio/perception3d/evaluation.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/pipeline.h"

namespace curio::perception3d {
namespace {

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/rgbd";

AttentionOptions OptionsFromEnv() {
  AttentionOptions o;
  // Development hooks for exploring parameters without rebuilding (unset in CI).
  if (const char* v = std::getenv("P3D_SPLIT_ANGLE")) o.split.normal_angle_deg = std::atof(v);
  if (const char* v = std::getenv("P3D_SPLIT_COLOUR")) o.split.colour_distance = std::atof(v);
  if (const char* v = std::getenv("P3D_MERGE_COLOUR")) o.split.merge_colour_distance = std::atof(v);
  if (const char* v = std::getenv("P3D_MIN_PART")) o.split.min_part_area_m2 = std::atof(v);
  if (const char* v = std::getenv("P3D_PATCH_MIN")) o.split.patch_min_points = std::atoi(v);
  if (const char* v = std::getenv("P3D_NO_SPLIT")) o.split_sois = std::atoi(v) == 0;
  if (const char* v = std::getenv("P3D_NO_REFINE")) o.refine_masks = std::atoi(v) == 0;
  return o;
}

TEST(perception3dMosd, NineScenesMatchAtLeastFiftyObjects) {
  if (!std::filesystem::exists(kFixtures)) GTEST_SKIP() << "fixtures absent: " << kFixtures;
  const AttentionOptions options = OptionsFromEnv();
  int objects = 0, matched = 0;
  double min_table = 1;
  for (const char* scene : {"learn33", "test0", "test16", "test24", "test31", "test45", "test50",
                            "test55", "test63"}) {
    const std::string path = kFixtures + "/mosd_" + scene + ".pcd";
    auto cloud = ReadPcd(path);
    ASSERT_TRUE(cloud.ok()) << cloud.error();
    auto r = Attend(options, *cloud);
    ASSERT_TRUE(r.ok()) << scene << ": " << r.error();
    if (const char* dir = std::getenv("P3D_DEBUG_DIR")) {
      ASSERT_TRUE(WritePng(std::string(dir) + "/" + scene + ".png", RenderDebugImage(*cloud, *r)).ok());
    }
    std::vector<std::vector<int>> segs;
    for (const auto& s : r->sois) segs.push_back(s.pixels);
    auto sc = ScoreSegmentation(*cloud, segs, r->table_mask);
    ASSERT_TRUE(sc.ok()) << sc.error();
    objects += sc->objects;
    matched += sc->matched;
    min_table = std::min(min_table, sc->table_iou);
    std::cout << scene << ": " << sc->matched << "/" << sc->objects << " matched, over "
              << sc->over_segmented << ", under " << sc->under_segmented << ", segments "
              << sc->segments << ", table IoU " << sc->table_iou << "  ious:";
    for (const auto& ob : sc->per_object) std::cout << " " << static_cast<int>(100 * ob.best_iou);
    std::cout << "\n";
  }
  std::cout << "total " << matched << "/" << objects << ", min table IoU " << min_table << "\n";
  EXPECT_EQ(objects, 58);
  EXPECT_GE(matched, 50);
  EXPECT_GE(min_table, 0.95);
}

}  // namespace
}  // namespace curio::perception3d
