// SPDX-License-Identifier: MIT
// Plane fitting, SOIs, splitting, tracking, features and the colour-only pipeline: oracle tests on
// rendered scenes (exact geometry), plus the real fixtures when present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "curio/perception3d/colour_segmentation.h"
#include "curio/perception3d/features.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/pipeline.h"
#include "curio/perception3d/tracking.h"
#include "curio/core/rng.h"
#include "hull.h"

namespace curio::perception3d {
namespace {

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/rgbd";
#define SKIP_WITHOUT_FIXTURES()                                                     \
  if (!std::filesystem::exists(kFixtures)) GTEST_SKIP() << "fixtures absent: " << kFixtures

struct Box {
  Eigen::Vector3f lo, hi;
  Rgb8 colour;
};

// Renders a table (plane y = table_y, camera y down, so the table is below the camera) seen by a
// pinhole camera, with axis-aligned boxes standing on it; exact ray casting, no noise.
OrganizedCloud Render(const std::vector<Box>& boxes, float table_y = 0.5f, int w = 320, int h = 240,
                      float f = 262.5f, float pitch_deg = 35) {
  OrganizedCloud c(w, h, true);
  const float cp = std::cos(pitch_deg * std::numbers::pi_v<float> / 180);
  const float sp = std::sin(pitch_deg * std::numbers::pi_v<float> / 180);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      // Camera pitched down: world ray = R * camera ray; we render in the world frame and store
      // camera-frame points.
      const Eigen::Vector3f rc((static_cast<float>(u) - static_cast<float>(w) / 2) / f,
                               (static_cast<float>(v) - static_cast<float>(h) / 2) / f, 1.0f);
      const Eigen::Vector3f r(rc.x(), cp * rc.y() + sp * rc.z(), -sp * rc.y() + cp * rc.z());
      float best = 1e9f;
      Rgb8 col{200, 180, 150};
      if (r.y() > 1e-6f) best = table_y / r.y();
      const Eigen::Vector3f hit_table = r * best;
      if (best < 1e9f && (std::abs(hit_table.x()) > 0.6f || hit_table.z() > 1.6f)) best = 1e9f;
      for (const Box& b : boxes) {
        float t0 = 0, t1 = 1e9f;
        bool hit = true;
        for (int k = 0; k < 3 && hit; ++k) {
          if (std::abs(r[k]) < 1e-9f) {
            if (0 < b.lo[k] || 0 > b.hi[k]) hit = false;
            continue;
          }
          float a = b.lo[k] / r[k], bb = b.hi[k] / r[k];
          if (a > bb) std::swap(a, bb);
          t0 = std::max(t0, a);
          t1 = std::min(t1, bb);
          if (t0 > t1) hit = false;
        }
        if (hit && t0 < best) {
          best = t0;
          col = b.colour;
        }
      }
      if (best >= 1e9f) continue;
      const Eigen::Vector3f pw = r * best;
      // Back to the camera frame (inverse rotation).
      const Eigen::Vector3f pc(pw.x(), cp * pw.y() - sp * pw.z(), sp * pw.y() + cp * pw.z());
      c.points[c.Index(u, v)] = pc;
      c.colors[c.Index(u, v)] = col;
    }
  return c;
}

// Plane + SOIs only. Noise-free renders have perfectly sharp creases whose blended normals form
// thin patches the local convexity votes (which need real faces 3 px either side) do not bridge,
// so splitting is tested separately.
AttentionOptions GeometryOnly() {
  AttentionOptions o;
  o.refine_masks = false;
  o.split_sois = false;
  return o;
}

std::vector<Box> TwoBoxes() {
  return {{{-0.25f, 0.40f, 0.75f}, {-0.10f, 0.5f, 0.85f}, {220, 30, 30}},
          {{0.05f, 0.35f, 0.80f}, {0.15f, 0.5f, 0.90f}, {30, 40, 220}}};
}

TEST(perception3dPlane, LeastSquaresIsExactOnPlanarPoints) {
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Vector3f n = Eigen::Vector3f(0.1f, -0.8f, -0.3f).normalized();
  for (int i = 0; i < 20; ++i) {
    const float fi = static_cast<float>(i);
    Eigen::Vector3f p(0.1f * fi, 0.05f * static_cast<float>(i % 7), 1.0f + 0.03f * static_cast<float>(i % 5));
    p -= n * (n.dot(p) + 0.6f);  // project onto n.p + 0.6 = 0.
    pts.push_back(p);
  }
  auto pl = FitPlaneLeastSquares(pts);
  ASSERT_TRUE(pl);
  EXPECT_NEAR(std::abs(pl->normal.dot(n)), 1.0f, 1e-5f);
  EXPECT_NEAR(pl->d, 0.6f, 1e-4f);
  EXPECT_GT(pl->d, 0);
}

TEST(perception3dPlane, RansacFindsTheRenderedTableExactly) {
  const OrganizedCloud c = Render(TwoBoxes());
  auto r = FitPlanes(PlaneFitOptions{}, c);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_NE(r->support(), nullptr) << r->summary.why_no_support;
  // Truth: world up (0,-1,0) seen from a camera pitched 35 deg down; d = table_y = 0.5.
  const float a = 35 * std::numbers::pi_v<float> / 180;
  const Eigen::Vector3f truth(0, -std::cos(a), -std::sin(a));
  EXPECT_GT(r->support()->normal.dot(truth), std::cos(0.1f * std::numbers::pi_v<float> / 180));
  EXPECT_NEAR(r->support()->d, 0.5f, 1e-3f);
  // Box-foot pixels inside the inlier band add sub-millimetre residuals.
  EXPECT_LT(r->support()->rms_residual_m, 1e-3);
}

TEST(perception3dPlane, SameSeedSameResult) {
  const OrganizedCloud c = Render(TwoBoxes());
  PlaneFitOptions o;
  o.seed = 7;
  auto a = FitPlanes(o, c), b = FitPlanes(o, c);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->support()->normal, b->support()->normal);
  EXPECT_EQ(a->support()->d, b->support()->d);
  EXPECT_EQ(a->summary.hypotheses, b->summary.hypotheses);
}

TEST(perception3dPlane, ParticleSwarmAgreesWithRansac) {
  const OrganizedCloud c = Render(TwoBoxes());
  PlaneFitOptions o;
  o.method = PlaneFitMethod::kPso;
  auto pso = FitPlanes(o, c);
  auto ransac = FitPlanes(PlaneFitOptions{}, c);
  ASSERT_TRUE(pso.ok() && ransac.ok());
  ASSERT_NE(pso->support(), nullptr);
  EXPECT_GT(pso->support()->normal.dot(ransac->support()->normal), std::cos(0.2f * std::numbers::pi_v<float> / 180));
  EXPECT_NEAR(pso->support()->d, ransac->support()->d, 2e-3f);
}

TEST(perception3dPlane, InvalidOptionsNameTheField) {
  PlaneFitOptions o;
  o.max_planes = 0;
  EXPECT_EQ(o.Validate().ToString(), "PlaneFitOptions::max_planes = 0; must be in [1, 64]");
}

// The full-resolution pass labels each pixel with the first plane claiming it; with one plane the
// labels equal the band test of PlaneInlierMask and the counts match.
TEST(perception3dPlane, LabelsAreTheFullResolutionInliers) {
  const OrganizedCloud c = Render(TwoBoxes());
  PlaneFitOptions o;
  auto r = FitPlanes(o, c);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->planes.size(), 1U);  // stops at the support.
  ASSERT_EQ(r->labels.size(), c.size());
  const std::vector<std::uint8_t> mask = PlaneInlierMask(o, r->planes[0], c);
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(r->labels[i] == 0, mask[i] == 1) << i;
    n += mask[i];
  }
  EXPECT_EQ(r->planes[0].inliers, n);
  EXPECT_EQ(r->summary.valid_points, c.CountValid());
  // Without the early stop, further planes (the box faces are too small) are not found either.
  o.stop_at_support = false;
  auto all = FitPlanes(o, c);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->support()->normal, r->support()->normal);
}

// The strip-table hull test answers exactly as InsideHull for grown, exact and shrunk hulls.
TEST(perception3dHull, StripTesterEqualsInsideHull) {
  Rng rng(3);
  for (int poly = 0; poly < 20; ++poly) {
    std::vector<Eigen::Vector2f> pts;
    const int n = 3 + static_cast<int>(rng.UniformInt(60));
    for (int i = 0; i < n; ++i)
      pts.emplace_back(static_cast<float>(rng.Uniform() * 1.2 - 0.6), static_cast<float>(rng.Uniform() * 0.8));
    const std::vector<Eigen::Vector2f> hull = internal::ConvexHull(pts);
    for (float margin : {-0.3f, -0.05f, 0.0f, 0.02f, 0.1f}) {
      const internal::HullTester tester(hull, margin);
      int inside = 0;
      for (int q = 0; q < 5000; ++q) {
        const Eigen::Vector2f p(static_cast<float>(rng.Uniform() * 1.6 - 0.8),
                                static_cast<float>(rng.Uniform() * 1.2 - 0.2));
        const bool truth = InsideHull(hull, p, margin);
        inside += truth ? 1 : 0;
        ASSERT_EQ(tester.Inside(p), truth) << "polygon " << poly << " margin " << margin << " at "
                                           << p.transpose();
      }
      if (margin >= 0) {
        EXPECT_GT(inside, 0);
      }
    }
  }
  const Eigen::Vector2f nan(std::numeric_limits<float>::quiet_NaN(), 0.0f);
  EXPECT_FALSE(internal::HullTester({{0, 0}, {1, 0}, {0, 1}}, 0.0f).Inside(nan));
  EXPECT_FALSE(internal::HullTester({{0, 0}, {1, 0}}, 0.5f).Inside({0.5f, 0.0f}));  // < 3 points.
}

TEST(perception3dAttention, TwoSeparateBoxesGiveTwoSoisWithTheirPixels) {
  const OrganizedCloud c = Render(TwoBoxes());
  AttentionOptions o = GeometryOnly();
  auto r = Attend(o, c);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->sois.size(), 2U);
  // Every SOI pixel is a box pixel of one colour; most box pixels are found (edges are eroded
  // by the flying-pixel test).
  for (const Soi& s : r->sois) {
    const Rgb8 first = c.colors[static_cast<std::size_t>(s.pixels[0])];
    std::size_t truth = 0;
    for (const Rgb8& col : c.colors) truth += col == first ? 1U : 0U;
    for (int i : s.pixels) EXPECT_EQ(c.colors[static_cast<std::size_t>(i)], first);
    EXPECT_GT(static_cast<double>(s.pixels.size()), 0.8 * static_cast<double>(truth));
    // Heights: 10 and 15 cm.
    EXPECT_NEAR(s.box.size.z(), first.r > 100 ? 0.10f : 0.15f, 0.01f);
  }
}

TEST(perception3dAttention, TouchingBoxesOfDifferentColourAreSplit) {
  // A tall box standing against a low box: geometry merges them, the concave join splits them.
  const std::vector<Box> boxes = {{{-0.15f, 0.40f, 0.80f}, {0.0f, 0.5f, 0.95f}, {220, 30, 30}},
                                  {{0.0f, 0.30f, 0.80f}, {0.12f, 0.5f, 0.95f}, {30, 200, 40}}};
  const OrganizedCloud c = Render(boxes);
  AttentionOptions o;
  o.refine_masks = false;
  o.split_sois = false;
  auto merged = Attend(o, c);
  ASSERT_TRUE(merged.ok()) << merged.error();
  EXPECT_EQ(merged->sois.size(), 1U);
  o.split_sois = true;
  auto split = Attend(o, c);
  ASSERT_TRUE(split.ok()) << split.error();
  EXPECT_EQ(split->sois.size(), 2U);
}

TEST(perception3dAttention, WallOnlyHasNoSupportingPlane) {
  OrganizedCloud c(160, 120, false);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) c.points[c.Index(u, v)] = {static_cast<float>(u - 80) / 130.0f * 1.5f,
                                                 static_cast<float>(v - 60) / 130.0f * 1.5f, 1.5f};
  auto r = Attend(AttentionOptions{}, c);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(r.error().message().rfind("no supporting plane", 0), 0U) << r.error();
}

TEST(perception3dAttention, EmptyAndAllNanCloudsAreInvalidData) {
  OrganizedCloud empty;
  auto a = Attend(AttentionOptions{}, empty);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().code(), StatusCode::kInvalidData);
  OrganizedCloud nan(8, 8, false);
  auto b = Attend(AttentionOptions{}, nan);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().ToString(), "cloud: cloud has no valid points (all 64 are NaN)");
}

TEST(perception3dTracking, IdsPersistAndBecomeStable) {
  const OrganizedCloud c = Render(TwoBoxes());
  AttentionOptions o = GeometryOnly();
  auto r = Attend(o, c);
  ASSERT_TRUE(r.ok());
  SoiTracker tracker;
  std::vector<int> first;
  for (int frame = 0; frame < 3; ++frame) {
    std::vector<Soi> sois = r->sois;
    for (auto& s : sois) s.centroid += Eigen::Vector3f(0.005f * static_cast<float>(frame), 0, 0);  // small drift.
    if (frame == 1) std::swap(sois[0], sois[1]);                              // order is irrelevant.
    auto ids = tracker.Update(c, sois);
    ASSERT_TRUE(ids.ok());
    if (frame == 0) first = *ids;
    if (frame == 1) {
      EXPECT_EQ((std::vector<int>{(*ids)[1], (*ids)[0]}), first);
    }
    if (frame == 2) {
      EXPECT_EQ(*ids, first);
    }
  }
  EXPECT_EQ(tracker.StableIds().size(), 2U);
}

TEST(perception3dTracking, DifferentColourDoesNotMatch) {
  const OrganizedCloud c = Render(TwoBoxes());
  OrganizedCloud recoloured = c;
  for (auto& col : recoloured.colors)
    if (col == Rgb8{220, 30, 30}) col = Rgb8{30, 200, 40};
  AttentionOptions o = GeometryOnly();
  auto r = Attend(o, c);
  ASSERT_TRUE(r.ok());
  SoiTracker tracker;
  auto a = tracker.Update(c, r->sois);
  auto b = tracker.Update(recoloured, r->sois);
  ASSERT_TRUE(a.ok() && b.ok());
  int same = 0;
  for (std::size_t k = 0; k < a->size(); ++k) same += (*a)[k] == (*b)[k] ? 1 : 0;
  EXPECT_EQ(same, 1);  // the blue box keeps its id, the recoloured one gets a new id.
}

TEST(perception3dFeatures, CircularMedianWrapsAround) {
  EXPECT_NEAR(CircularMedianDeg({350, 355, 5, 10, 0}), 0.5, 1.0);
  EXPECT_NEAR(CircularMedianDeg({90, 100, 110}), 100.5, 1.0);
}

TEST(perception3dFeatures, RedBoxHasRedHueAndNamedVector) {
  const OrganizedCloud c = Render(TwoBoxes());
  AttentionOptions o = GeometryOnly();
  auto r = Attend(o, c);
  ASSERT_TRUE(r.ok());
  for (const Soi& s : r->sois) {
    auto f = ComputeFeatures(c, s, *r->planes.support());
    ASSERT_TRUE(f.ok()) << f.error();
    const bool red = c.colors[static_cast<std::size_t>(s.pixels[0])].r > 100;
    EXPECT_TRUE(f->hue_valid);
    // Red (220,30,30): hue 0; blue (30,40,220): hue 236.8.
    EXPECT_NEAR(f->hue_deg, red ? 0.5 : 236.5, 1.0);
    EXPECT_NEAR(f->height_m, red ? 0.10 : 0.15, 0.01);
    const Eigen::VectorXd v = FeatureVector(*f);
    EXPECT_EQ(static_cast<std::size_t>(v.size()), FeatureNames().size());
    EXPECT_EQ(FeatureNames().back(), "height_m");
    EXPECT_DOUBLE_EQ(v[v.size() - 1], f->height_m);
    EXPECT_NEAR(v.segment(4, kHueBins + 3).sum(), 1.0, 1e-9);
  }
}

TEST(perception3dColour, TwoRedSquaresAndABlueOne) {
  ColorImage img(100, 80, Rgb8{240, 240, 240});
  auto fill = [&](int x0, int y0, int s, Rgb8 c) {
    for (int y = y0; y < y0 + s; ++y)
      for (int x = x0; x < x0 + s; ++x) img.at(x, y) = c;
  };
  fill(10, 10, 20, {200, 20, 20});
  fill(60, 40, 20, {210, 30, 25});
  fill(40, 5, 20, {20, 30, 200});
  fill(80, 5, 3, {200, 20, 20});  // noise: removed by the opening / size filter.
  for (ColourClassifier mode : {ColourClassifier::kThreshold, ColourClassifier::kNearestNeighbour}) {
    ColourSegmentationOptions o;
    o.classifier = mode;
    o.classes = {{"red", {200, 20, 20}, false}, {"blue", {20, 30, 200}, false},
                 {"table", {240, 240, 240}, true}};
    auto blobs = SegmentByColour(o, img);
    ASSERT_TRUE(blobs.ok()) << blobs.error();
    ASSERT_EQ(blobs->size(), 3U);
    EXPECT_EQ((*blobs)[0].class_index, 0);
    EXPECT_EQ((*blobs)[2].class_index, 1);
    // The elliptic opening rounds the square's 4 corners (2 px each side): 400 - 4 * 2 pixels.
    EXPECT_EQ((*blobs)[2].pixels.size(), 392U);
    EXPECT_NEAR((*blobs)[2].centroid_px.x(), 49.5, 1e-9);  // symmetric, so still exact.
    EXPECT_NEAR((*blobs)[2].centroid_px.y(), 14.5, 1e-9);
  }
}

TEST(perception3dColour, NoObjectClassIsInvalidArgument) {
  ColourSegmentationOptions o;
  o.classes = {{"table", {240, 240, 240}, true}};
  EXPECT_EQ(o.Validate().ToString(),
            "ColourSegmentationOptions::classes holds no object class; must be >= 1");
}

// Real fixtures.

TEST(perception3dFixtures, GrabberFramesKeepTheirSoiIds) {
  SKIP_WITHOUT_FIXTURES();
  SoiTracker tracker;
  std::vector<int> previous;
  for (const char* stamp : {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    auto cloud = ReadPcd(kFixtures + "/pcl_grabber_frame_" + stamp + ".pcd");
    ASSERT_TRUE(cloud.ok()) << cloud.error();
    AttentionOptions o;
    o.refine_masks = false;
    auto r = Attend(o, *cloud);
    ASSERT_TRUE(r.ok()) << stamp << ": " << r.error();
    ASSERT_GE(r->sois.size(), 1U);
    auto ids = tracker.Update(*cloud, r->sois);
    ASSERT_TRUE(ids.ok());
    // The proto-objects: the laptop and the box (large SOIs); far fragments may flicker.
    std::vector<int> large;
    for (std::size_t k = 0; k < r->sois.size(); ++k)
      if (r->sois[k].pixels.size() >= 5000) large.push_back((*ids)[k]);
    std::sort(large.begin(), large.end());
    EXPECT_GE(large.size(), 2U) << stamp;
    if (!previous.empty()) {
      EXPECT_EQ(large, previous) << stamp;
    }
    previous = large;
  }
  for (int id : previous) {
    const auto stable = tracker.StableIds();
    EXPECT_NE(std::find(stable.begin(), stable.end(), id), stable.end()) << id;
  }
}

TEST(perception3dFixtures, OfficeHasNoSupportingPlane) {
  SKIP_WITHOUT_FIXTURES();
  auto cloud = ReadPcd(kFixtures + "/pcl_office1.pcd");
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  auto r = Attend(AttentionOptions{}, *cloud);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(r.error().message().rfind("no supporting plane", 0), 0U) << r.error();
}

}  // namespace
}  // namespace curio::perception3d
