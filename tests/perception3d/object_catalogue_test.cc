// SPDX-License-Identifier: MIT
// The simulated-catalogue study of object types (issue 11) on a small setting: textured catalogue
// objects learned view by view. Checks the qualitative claims: completeness never falls and
// saturates, bundle adjustment lowers the reprojection error, more views recognise more test
// views, and the default rendering is untouched by the texture hook.
#include "curio/session/type_study.h"

#include <gtest/gtest.h>

#include <iostream>

#include "curio/session/world.h"

namespace curio::session {
namespace {

TEST(ObjectCatalogueStudy, CompletenessRisesBundleAdjustmentHelpsAndAccuracyGrows) {
  TypeStudyOptions o;
  o.objects = {"milk box", "coffee box"};
  // The 45° ring and the first two 22.5° views: a 45° turn of these boxes may not be placed by
  // their print (AddView keeps it unregistered), the 22.5° views between then place it.
  o.max_views = 10;
  o.test_views = 4;
  auto r = RunTypeStudy(o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << TypeStudyCsv(*r);
  for (const auto& p : r->problems) {
    std::cout << "problem: " << p << "\n";
    EXPECT_NE(p.find("kept unregistered"), std::string::npos) << p;  // nothing else goes wrong
  }
  ASSERT_EQ(r->steps.size(), 20u);
  double rms_before = 0.0, rms_after = 0.0;
  for (std::size_t i = 0; i < r->steps.size(); ++i) {
    const TypeStudyStep& s = r->steps[i];
    if (i % 10 != 0) {
      const TypeStudyStep& prev = r->steps[i - 1];
      EXPECT_GE(s.completeness, prev.completeness - 1e-12) << s.object << " view " << s.views;
      // Every registered view adds knowledge; a waiting one changes nothing.
      if (s.registered) {
        EXPECT_GT(s.completeness, prev.completeness) << s.object << " view " << s.views;
      } else {
        EXPECT_EQ(s.completeness, prev.completeness) << s.object << " view " << s.views;
      }
      EXPECT_GE(s.predicted_gain, -1e-12);
      if (s.ba_observations > 0) {
        // Ceres lowers its robust objective on every view, and the plain reprojection RMS of the
        // observations kept as inliers; over all observations it may rise, since the dropped
        // outliers (wrong track joins) are no longer fitted.
        EXPECT_LE(s.ba_cost_after, s.ba_cost_before) << s.object << " view " << s.views;
        EXPECT_LT(s.ba_rms_inliers_after_px, s.ba_rms_inliers_before_px) << s.object << " view " << s.views;
        EXPECT_LT(s.ba_outliers, s.ba_observations / 5) << s.object << " view " << s.views;
        rms_before += s.ba_rms_inliers_before_px;
        rms_after += s.ba_rms_inliers_after_px;
      }
    }
  }
  EXPECT_LT(rms_after, rms_before);
  // By the last step every view of both boxes is registered (the 22.5° views bridged the ring).
  EXPECT_EQ(r->steps[9].views + r->steps[9].unregistered, 10);
  EXPECT_EQ(r->steps[19].views + r->steps[19].unregistered, 10);
  EXPECT_GE(r->steps[9].views, 8);
  EXPECT_GE(r->steps[19].views, 8);
  ASSERT_EQ(r->accuracy.size(), 10u);
  std::cout << "accuracy by views:";
  for (double a : r->accuracy) std::cout << " " << a;
  std::cout << "\ngain correlation " << r->gain_correlation << " over " << r->gain_pairs << " pairs\n";
  EXPECT_GT(r->accuracy.back(), r->accuracy.front());
  // p(o|c), fitted on each final model's virtual renders (the other model as what must not
  // match), rises with c and separates the held-out test views of the object from the others'.
  ASSERT_EQ(r->calibration.size(), 2u);
  for (const TypeCalibration& c : r->calibration) {
    EXPECT_GT(c.confidence.a, 0.0) << c.object;
    EXPECT_GT(c.view_success.a, 0.0) << c.object;  // p(o_j|θ) falls with the angle
  }
  const CalibrationCheck& k = r->calibration_check;
  EXPECT_EQ(k.cases, 2 * 4 * 2);
  EXPECT_EQ(k.positives, 2 * 4);
  std::cout << "held-out p(o|c): Brier " << k.brier_calibrated << " (raw " << k.brier_raw
            << "), mean p shown " << k.mean_p_positive << ", not shown " << k.mean_p_negative << "\n";
  EXPECT_GT(k.mean_p_positive, k.mean_p_negative);
}

TEST(ObjectCatalogueStudy, UnknownObjectAndBadOptionsAreRefused) {
  TypeStudyOptions o;
  o.objects = {"teapot"};
  auto r = RunTypeStudy(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("teapot"), std::string::npos) << r.error();
  o.objects = {};
  o.max_views = 0;
  EXPECT_EQ(RunTypeStudy(o).error().message(), "TypeStudyOptions::max_views = 0; must be in 1..16");
}

TEST(ObjectCatalogueStudy, TexturingIsOffByDefaultAndOnlyChangesObjectColours) {
  Scene scene;
  PlacedObject o;
  o.id = "o1";
  o.model = *FindModel("milk box");
  scene.objects.push_back(o);
  Camera camera;
  camera.view = camera.LookAt({0.7, 0.0, 0.1});
  Renderer plain, textured;
  textured.set_textured(true);
  Rng a(5), b(5), c(5);
  const RenderedFrame f0 = Renderer{}.Render(scene, camera, a);
  const RenderedFrame f1 = plain.Render(scene, camera, b);
  const RenderedFrame f2 = textured.Render(scene, camera, c);
  EXPECT_EQ(f0.color.pixels, f1.color.pixels);
  EXPECT_EQ(f1.depth.raw, f2.depth.raw);
  EXPECT_EQ(f1.labels, f2.labels);
  int changed_object = 0, changed_background = 0;
  for (std::size_t i = 0; i < f1.labels.size(); ++i) {
    const bool differs = f1.color.pixels[i] != f2.color.pixels[i];
    (f1.labels[i] != 0 ? changed_object : changed_background) += differs ? 1 : 0;
  }
  EXPECT_GT(changed_object, 100);
  EXPECT_EQ(changed_background, 0);
}

}  // namespace
}  // namespace curio::session
