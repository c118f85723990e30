// SPDX-License-Identifier: MIT
#include "curio/perception3d/object_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "curio/core/file.h"
#include "curio/core/log.h"
#include "curio/core/rng.h"
#include "curio/perception3d/io.h"
#include "curio/perception3d/pipeline.h"

namespace curio::perception3d {
namespace {

namespace fs = std::filesystem;

CameraIntrinsics Kinect() {
  CameraIntrinsics k;
  k.fx = 525.0;
  k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

// A textured box (long axis z, centred at the origin): every face carries random colour blobs, so
// that SIFT has something to match, as a printed package does.
struct TexturedBox {
  std::vector<Eigen::Vector3f> points;
  std::vector<Rgb8> colors;
};

TexturedBox MakeBox(std::uint64_t seed, double sx = 0.09, double sy = 0.07, double sz = 0.2,
                    double step = 0.001) {
  Rng rng(seed);
  // Overlapping rotated rectangles of random colours: junctions and corners give distinctive
  // SIFT descriptors, as the print on a package does.
  struct Patch {
    double u, v, c, s, hw, hh;
    Eigen::Vector3d colour;
  };
  TexturedBox box;
  const Eigen::Vector3d half(sx / 2, sy / 2, sz / 2);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      std::vector<Patch> patches;
      const int n = static_cast<int>(4000 * half[a1] * half[a2]) + 10;
      for (int b = 0; b < n; ++b) {
        const double ang = rng.Uniform(0, std::numbers::pi);
        patches.push_back({rng.Uniform(-half[a1], half[a1]), rng.Uniform(-half[a2], half[a2]),
                           std::cos(ang), std::sin(ang), rng.Uniform(0.003, 0.012),
                           rng.Uniform(0.002, 0.006),
                           Eigen::Vector3d(rng.Uniform(0, 255), rng.Uniform(0, 255), rng.Uniform(0, 255))});
      }
      for (double u = -half[a1]; u <= half[a1]; u += step) {
        for (double v = -half[a2]; v <= half[a2]; v += step) {
          Eigen::Vector3d p;
          p[axis] = sign * half[axis];
          p[a1] = u;
          p[a2] = v;
          Eigen::Vector3d c(220, 215, 200);
          for (const Patch& q : patches) {
            const double du = u - q.u, dv = v - q.v;
            if (std::abs(du * q.c + dv * q.s) < q.hw && std::abs(-du * q.s + dv * q.c) < q.hh) c = q.colour;
          }
          box.points.push_back(p.cast<float>());
          box.colors.push_back(Rgb8{static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                                    static_cast<std::uint8_t>(c.z())});
        }
      }
    }
  }
  return box;
}

// Camera 0.7 m from the box, looking at its centre from azimuth `az_deg`, elevation `el_deg`
// (world z up; camera x right, y down, z forward).
Eigen::Isometry3d CameraTWorld(double az_deg, double el_deg, double dist = 0.7) {
  const double az = az_deg * std::numbers::pi / 180, el = el_deg * std::numbers::pi / 180;
  const Eigen::Vector3d c = dist * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                   std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d f = (-c).normalized();
  const Eigen::Vector3d right = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = f.cross(right);
  Eigen::Isometry3d world_T_cam = Eigen::Isometry3d::Identity();
  world_T_cam.linear().col(0) = right;
  world_T_cam.linear().col(1) = down;
  world_T_cam.linear().col(2) = f;
  world_T_cam.translation() = c;
  return world_T_cam.inverse();
}

OrganizedCloud RenderBox(const TexturedBox& box, double az, double el) {
  return RenderPoints(box.points, box.colors, CameraTWorld(az, el), Kinect(), 640, 480);
}

// Random colour noise 0.7 m in front of the camera (a slab 30 x 30 x 6 cm): no object in it.
OrganizedCloud Clutter(std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3f> pts;
  std::vector<Rgb8> cols;
  for (int i = 0; i < 40000; ++i) {
    pts.emplace_back(static_cast<float>(rng.Uniform(-0.15, 0.15)), static_cast<float>(rng.Uniform(-0.15, 0.15)),
                     static_cast<float>(0.7 + rng.Uniform(-0.03, 0.03)));
    cols.push_back(Rgb8{static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256})),
                        static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256})),
                        static_cast<std::uint8_t>(rng.UniformInt(std::uint64_t{256}))});
  }
  return RenderPoints(pts, cols, Eigen::Isometry3d::Identity(), Kinect(), 640, 480);
}

ObjectModelOptions FastOptions() {
  ObjectModelOptions o;
  o.ransac_iterations = 2000;
  o.calibration_axes = 2;
  return o;
}

class ObjectModelSynthetic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { box_ = new TexturedBox(MakeBox(7)); }
  static void TearDownTestSuite() {
    delete box_;
    box_ = nullptr;
  }
  static TexturedBox* box_;
};
TexturedBox* ObjectModelSynthetic::box_ = nullptr;

TEST(ObjectModelOptions, ValidateNamesFieldAndRule) {
  ObjectModelOptions o;
  o.min_inliers = 2;
  EXPECT_EQ(o.Validate().message(), "ObjectModelOptions::min_inliers = 2; must be >= 3");
  o = ObjectModelOptions{};
  o.sift_ratio = 1.5;
  EXPECT_EQ(o.Validate().message(), "ObjectModelOptions::sift_ratio = 1.5; must be in (0, 1]");
  o = ObjectModelOptions{};
  o.ba_track_radius_m = 0.0;
  EXPECT_EQ(o.Validate().message(), "ObjectModelOptions::ba_track_radius_m = 0; must be > 0");
  CompletenessOptions c;
  c.sphere_samples = 2;
  EXPECT_EQ(c.Validate().message(), "CompletenessOptions::sphere_samples = 2; must be >= 8");
}

TEST_F(ObjectModelSynthetic, ViewsAlignToTheirTruePoses) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  const double azimuths[] = {0, 25, 50};
  for (double az : azimuths) {
    OrganizedCloud view = RenderBox(*box_, az, 30);
    auto r = AddView(o, ObjectObservation{&view, {}, Kinect()}, model);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_GT(r->sift_features, 50);
    EXPECT_GT(r->shot_features, 20);
    if (r->view_index > 0) {
      EXPECT_GE(r->alignment_inliers, o.min_inliers);
      const BundleAdjustmentSummary& ba = r->bundle_adjustment;
      EXPECT_TRUE(ba.usable) << ba.termination;
      EXPECT_GT(ba.landmarks, 10);
      std::cout << "view " << r->view_index << ": BA rms " << ba.rms_before_px << " -> "
                << ba.rms_after_px << " px over " << ba.observations << " observations, "
                << ba.time_s * 1e3 << " ms\n";
    }
  }
  ASSERT_EQ(model.views.size(), 3u);
  // Relative poses: view k's camera is the first camera rotated by 25k degrees about world z.
  for (std::size_t k = 1; k < 3; ++k) {
    const Eigen::Isometry3d truth = CameraTWorld(0, 30) * CameraTWorld(azimuths[k], 30).inverse();
    const Eigen::Isometry3d est = model.views[0].model_T_camera.inverse() * model.views[k].model_T_camera;
    // 2 cm at 0.7 m is under 2 degrees of viewing direction.
    EXPECT_LT((est.translation() - truth.translation()).norm(), 0.02) << "view " << k;
    EXPECT_LT(Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle(), 3.0 * std::numbers::pi / 180);
  }
}

// Oracle test of bundle adjustment: views aligned from known poses, then perturbed by about a
// degree and a centimetre; refinement must bring the reprojection error and the pose errors down.
// Three views of the box with their poses replaced by perturbed true ones (1 deg, ~1.2 cm);
// `corrupt_every` > 0 also moves every so many SIFT pixels of the last view by 25 px (wrong
// observations the loss only down-weights). Bundle adjustment must bring the poses back.
void CheckBundleAdjustmentOnPerturbedPoses(const TexturedBox& box, int corrupt_every) {
  ObjectModel model;
  model.label = "box";
  ObjectModelOptions o = FastOptions();
  o.bundle_adjust = false;
  // The perturbation moves features by about 1.3 cm, beyond the default track radius (5 mm,
  // chosen for registered poses): tracks must be allowed to join that far apart.
  o.ba_track_radius_m = 0.02;
  const double azimuths[] = {0, 20, 40};
  for (double az : azimuths) {
    OrganizedCloud view = RenderBox(box, az, 30);
    ASSERT_TRUE(AddView(o, ObjectObservation{&view, {}, Kinect()}, model).ok());
  }
  auto pose_error = [&](std::size_t k) {
    const Eigen::Isometry3d truth = CameraTWorld(0, 30) * CameraTWorld(azimuths[k], 30).inverse();
    const Eigen::Isometry3d est = model.views[0].model_T_camera.inverse() * model.views[k].model_T_camera;
    return (est.translation() - truth.translation()).norm();
  };
  // Replace the estimated poses by perturbed true ones, moving the features with them.
  Rng rng(11);
  for (std::size_t k = 1; k < 3; ++k) {
    auto& v = model.views[k];
    const Eigen::Isometry3d truth_model_T_cam = model.views[0].model_T_camera * CameraTWorld(0, 30) *
                                                CameraTWorld(azimuths[k], 30).inverse();
    Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
    noise.linear() = Eigen::AngleAxisd(1.0 * std::numbers::pi / 180,
                                       Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized())
                         .toRotationMatrix();
    noise.translation() = Eigen::Vector3d(0.01, -0.006, 0.004);
    const Eigen::Isometry3d perturbed = noise * truth_model_T_cam;
    const Eigen::Isometry3d delta = perturbed * v.model_T_camera.inverse();
    for (auto& p : v.sift_points) p = (delta * p.cast<double>()).cast<float>();
    for (auto& p : v.shot_points) p = (delta * p.cast<double>()).cast<float>();
    for (auto& p : v.surface) p = (delta * p.cast<double>()).cast<float>();
    v.model_T_camera = perturbed;
  }
  if (corrupt_every > 0) {
    auto& px = model.views[2].sift_pixels;
    for (std::size_t i = 0; i < px.size(); i += static_cast<std::size_t>(corrupt_every)) {
      px[i] += Eigen::Vector2f(25.0f, -15.0f);
    }
  }
  const double before1 = pose_error(1), before2 = pose_error(2);
  BundleAdjustmentSummary ba = BundleAdjust(o, model);
  ASSERT_TRUE(ba.usable) << ba.termination;
  std::cout << "BA: " << ba.landmarks << " landmarks, " << ba.observations << " observations ("
            << ba.outlier_observations << " outliers), rms " << ba.rms_before_px << " -> "
            << ba.rms_after_px << " px, inliers " << ba.rms_inliers_before_px << " -> "
            << ba.rms_inliers_after_px << " px, pose error " << before1 * 1000 << " / "
            << before2 * 1000 << " -> " << pose_error(1) * 1000 << " / " << pose_error(2) * 1000
            << " mm, " << ba.time_s * 1000 << " ms\n";
  EXPECT_LT(ba.rms_inliers_after_px, 0.5 * ba.rms_inliers_before_px);
  EXPECT_LT(ba.rms_inliers_after_px, 2.0);  // the kept observations fit to sensor noise
  if (corrupt_every == 0) {
    EXPECT_LT(ba.rms_after_px, 0.5 * ba.rms_before_px);
    EXPECT_LT(pose_error(1), 0.5 * before1);
    EXPECT_LT(pose_error(2), 0.5 * before2);
  } else {
    // The moved pixels (25 px off, beyond 4 px) are dropped and stay unfitted; the corrupted view
    // keeps fewer constraints, so its pose is only required to improve (13 mm of 19.7 measured).
    EXPECT_GT(ba.outlier_observations, 0);
    EXPECT_GT(ba.rms_after_px, 2.0 * ba.rms_inliers_after_px);
    EXPECT_LT(pose_error(1), 0.5 * before1);
    EXPECT_LT(pose_error(2), before2);
  }
}

// Tracks are built so that wrong joins do not happen (mutual matches within 5 mm, one keypoint
// per view and track) instead of being dropped after the first solve: on views placed by
// registration, bundle adjustment drops (almost) nothing and lowers the plain reprojection RMS
// over all its observations.
TEST_F(ObjectModelSynthetic, BundleAdjustmentTracksNeedNoOutlierDropping) {
  ObjectModel model;
  model.label = "box";
  ObjectModelOptions o = FastOptions();
  o.bundle_adjust = false;
  for (double az : {0.0, 15.0, 30.0, 45.0}) {
    OrganizedCloud view = RenderBox(*box_, az, 30);
    auto added = AddView(o, ObjectObservation{&view, {}, Kinect()}, model);
    ASSERT_TRUE(added.ok()) << az;
    ASSERT_TRUE(added->registered) << az << ": " << added->why_unregistered;
  }
  auto run = [&](double radius_m) {
    ObjectModel m = model;
    ObjectModelOptions ob = o;
    ob.ba_track_radius_m = radius_m;
    const BundleAdjustmentSummary ba = BundleAdjust(ob, m);
    std::cout << "track radius " << radius_m * 1e3 << " mm: " << ba.observations << " observations, "
              << ba.outlier_observations << " outliers, rms " << ba.rms_before_px << " -> " << ba.rms_after_px
              << " px (kept " << ba.rms_inliers_before_px << " -> " << ba.rms_inliers_after_px << ")\n";
    return ba;
  };
  const BundleAdjustmentSummary wide = run(0.02);  // the former radius, for the record
  const BundleAdjustmentSummary ba = run(o.ba_track_radius_m);
  ASSERT_TRUE(ba.usable) << ba.termination;
  EXPECT_GT(ba.landmarks, 30);
  EXPECT_LE(ba.outlier_observations, ba.observations / 100);
  EXPECT_LT(ba.rms_after_px, ba.rms_before_px);
  EXPECT_LE(ba.outlier_observations, wide.outlier_observations);
}

TEST_F(ObjectModelSynthetic, BundleAdjustmentRecoversPerturbedPoses) {
  CheckBundleAdjustmentOnPerturbedPoses(*box_, 0);
}

TEST_F(ObjectModelSynthetic, BundleAdjustmentDropsWrongObservations) {
  CheckBundleAdjustmentOnPerturbedPoses(*box_, 13);
}

TEST_F(ObjectModelSynthetic, RecognisesLearnedObjectWithCorrectPoseAndRejectsClutter) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  OrganizedCloud view = RenderBox(*box_, 0, 30);
  ASSERT_TRUE(AddView(o, ObjectObservation{&view, {}, Kinect()}, model).ok());
  OrganizedCloud test = RenderBox(*box_, 10, 35);
  auto r = Recognise(o, {&model}, ObjectObservation{&test, {}, Kinect()});
  ASSERT_TRUE(r.ok()) << r.error();
  const Detection& d = r->detections.front();
  EXPECT_TRUE(d.found);
  EXPECT_GE(d.inliers, o.min_inliers);
  // camera_T_model maps model points into the test camera: compare with the true transform.
  const Eigen::Isometry3d truth = CameraTWorld(10, 35) * CameraTWorld(0, 30).inverse() *
                                  model.views[0].model_T_camera.inverse();
  EXPECT_LT((d.camera_T_model.translation() - truth.translation()).norm(), 0.01);

  // A scene of random colour noise at the same distance holds no box.
  OrganizedCloud clutter = Clutter(3);
  auto none = Recognise(o, {&model}, ObjectObservation{&clutter, {}, Kinect()});
  ASSERT_TRUE(none.ok()) << none.error();
  EXPECT_FALSE(none->detections.front().found) << "inliers " << none->detections.front().inliers;
}

TEST_F(ObjectModelSynthetic, CompletenessRisesWithEachViewAndSaturates) {
  ObjectModel model;
  model.label = "box";
  ObjectModelOptions o = FastOptions();
  o.bundle_adjust = false;
  CompletenessOptions co;
  std::vector<double> completeness = {0.0};
  std::vector<double> predicted_gain;
  // 15° steps: registration needs the print of neighbouring views to agree (AddView), which
  // this box's patches give at 15° but not always at 30°.
  std::vector<double> azimuths;
  for (int k = 0; k < 24; ++k) azimuths.push_back(15.0 * k);
  for (double az : azimuths) {
    if (!model.views.empty()) {
      // The gain predicted for the view about to be learned, from the model before learning it.
      const Eigen::Vector3d dir_model =
          (model.views[0].model_T_camera * CameraTWorld(0, 30) * CameraTWorld(az, 30).inverse())
              .translation()
              .normalized();
      auto before = AssessCompleteness(co, model);
      ASSERT_TRUE(before.ok());
      predicted_gain.push_back(CompletenessWithView(co, model, dir_model) - before->completeness);
    }
    OrganizedCloud view = RenderBox(*box_, az, 30);
    auto r = AddView(o, ObjectObservation{&view, {}, Kinect()}, model);
    ASSERT_TRUE(r.ok()) << "azimuth " << az << ": " << r.error();
    if (!r->registered) std::cout << "azimuth " << az << ": " << r->why_unregistered << "\n";
    auto rep = AssessCompleteness(co, model);
    ASSERT_TRUE(rep.ok());
    completeness.push_back(rep->completeness);
    std::cout << "views " << model.views.size() << ": completeness " << rep->completeness << "\n";
  }
  for (std::size_t i = 1; i < completeness.size(); ++i) {
    EXPECT_GE(completeness[i], completeness[i - 1] - 1e-12) << "after view " << i;
  }
  // Saturation: the last views add far less than the second did.
  const double early = completeness[2] - completeness[1];
  const double late = completeness.back() - completeness[completeness.size() - 2];
  EXPECT_GT(early, 5 * late);
  for (double g : predicted_gain) EXPECT_GE(g, -1e-12);
  auto rep = AssessCompleteness(co, model);
  ASSERT_TRUE(rep.ok());
  EXPECT_GT(rep->covered_fraction, 0.5);
  // The bottom of the box was never seen: the gaps must include directions from below, and no
  // direction in the band the views went round.
  bool has_bottom_gap = false;
  bool has_band_gap = false;
  for (const ViewGap& g : rep->gaps) {
    const Eigen::Vector3d world_dir =
        (CameraTWorld(0, 30).inverse() * model.views[0].model_T_camera.inverse()).linear() * g.direction;
    if (world_dir.z() < -0.9) has_bottom_gap = true;
    if (std::abs(world_dir.z() - 0.5) < 0.1) {
      has_band_gap = true;
    }
  }
  EXPECT_TRUE(has_bottom_gap);
  EXPECT_FALSE(has_band_gap);
}

TEST_F(ObjectModelSynthetic, CalibrationLearnsFallingViewSuccessAndRisingConfidenceCurve) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  OrganizedCloud view = RenderBox(*box_, 0, 30);
  ASSERT_TRUE(AddView(o, ObjectObservation{&view, {}, Kinect()}, model).ok());
  ASSERT_TRUE(CalibrateModel(o, model).ok());
  EXPECT_TRUE(model.calibrated);
  // p(o_j|θ) decreases with the out-of-plane angle: positive slope in cos θ.
  EXPECT_GT(model.view_success.a, 0.0);
  EXPECT_GT(model.view_success(1.0), 0.8);
  EXPECT_LT(model.view_success(std::cos(80.0 * std::numbers::pi / 180)), model.view_success(1.0));
  // p(o|c) increases with the confidence.
  EXPECT_GT(model.confidence_calibration.a, 0.0);
}

// p(o|c) fitted on virtual renders of the model must carry over to observations it never saw:
// real views of the box from directions between the calibration's rotations are likely matches,
// another textured box and colour clutter are not, and p(o|c) never falls as c rises.
TEST_F(ObjectModelSynthetic, CalibratedConfidenceMapsHeldOutViewsSensibly) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  // 15° steps: each view's print places it (AddView registers a textured view by SIFT only).
  for (double az : {0.0, 15.0, 30.0, 45.0}) {
    OrganizedCloud view = RenderBox(*box_, az, 30);
    auto added = AddView(o, ObjectObservation{&view, {}, Kinect()}, model);
    ASSERT_TRUE(added.ok()) << az;
    ASSERT_TRUE(added->registered) << az << ": " << added->why_unregistered;
  }
  // Another known object (a box of the same size with another print) is what must not match.
  const TexturedBox known = MakeBox(5);
  ObjectModel other;
  other.label = "other box";
  OrganizedCloud other_view = RenderPoints(known.points, known.colors, CameraTWorld(0, 30), Kinect(), 640, 480);
  ASSERT_TRUE(AddView(o, ObjectObservation{&other_view, {}, Kinect()}, other).ok());
  ASSERT_TRUE(CalibrateModel(o, model, {&other}).ok());
  ASSERT_GT(model.confidence_calibration.a, 0.0);  // monotone: a > 0
  std::cout << "p(o|c) = sigmoid(" << model.confidence_calibration.a << " c + " << model.confidence_calibration.b << ")\n";
  double previous = -1.0;
  for (double c = 0.0; c <= 1.0 + 1e-12; c += 0.05) {
    const double p = model.confidence_calibration(c);
    EXPECT_GE(p, previous) << "c = " << c;
    EXPECT_TRUE(p >= 0.0 && p <= 1.0);
    previous = p;
  }
  // Held-out positives: the box from azimuths and elevations not used anywhere above.
  for (const auto& [az, el] : {std::pair{20.0, 35.0}, std::pair{-15.0, 25.0}, std::pair{60.0, 40.0}}) {
    OrganizedCloud test = RenderBox(*box_, az, el);
    auto r = Recognise(o, {&model}, ObjectObservation{&test, {}, Kinect()});
    ASSERT_TRUE(r.ok()) << r.error();
    const Detection& d = r->detections.front();
    EXPECT_TRUE(d.found) << az << "," << el;
    EXPECT_GT(d.probability, 0.5) << az << "," << el << ": c = " << d.confidence;
    EXPECT_DOUBLE_EQ(d.probability, model.confidence_calibration(d.confidence));
  }
  // Held-out negatives: a box of another size and print, never seen, and clutter with another seed than
  // calibration's.
  const TexturedBox unseen = MakeBox(99, 0.12, 0.05, 0.16);
  OrganizedCloud impostor = RenderPoints(unseen.points, unseen.colors, CameraTWorld(0, 30), Kinect(), 640, 480);
  OrganizedCloud clutter = Clutter(11);
  for (const OrganizedCloud* neg : {&impostor, &clutter}) {
    auto r = Recognise(o, {&model}, ObjectObservation{neg, {}, Kinect()});
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_LT(r->detections.front().probability, 0.5) << "c = " << r->detections.front().confidence;
  }
}

TEST_F(ObjectModelSynthetic, SaveLoadGivesIdenticalRecognition) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  OrganizedCloud view = RenderBox(*box_, 0, 30);
  ASSERT_TRUE(AddView(o, ObjectObservation{&view, {}, Kinect()}, model).ok());
  const std::string path = std::string(CURIO_TEST_OUTPUT_DIR) + "/box.model";
  ASSERT_TRUE(SaveObjectModel(path, model).ok());
  auto loaded = LoadObjectModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  OrganizedCloud test = RenderBox(*box_, 10, 35);
  auto a = Recognise(o, {&model}, ObjectObservation{&test, {}, Kinect()});
  auto b = Recognise(o, {&*loaded}, ObjectObservation{&test, {}, Kinect()});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->detections[0].inliers, b->detections[0].inliers);
  EXPECT_EQ(a->detections[0].camera_T_model.matrix(), b->detections[0].camera_T_model.matrix());
}

TEST_F(ObjectModelSynthetic, ViewWhosePrintDisagreesIsKeptUnregisteredNotStackedByShape) {
  // A box of the same size with another print, seen from the same side: its shape fits the model
  // under several turns (SHOT alone would place it), its print under none.
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  OrganizedCloud view = RenderBox(*box_, 0, 30);
  ASSERT_TRUE(AddView(o, ObjectObservation{&view, {}, Kinect()}, model).ok());
  const TexturedBox other = MakeBox(5);
  OrganizedCloud other_view = RenderPoints(other.points, other.colors, CameraTWorld(0, 30), Kinect(), 640, 480);
  auto added = AddView(o, ObjectObservation{&other_view, {}, Kinect()}, model);
  ASSERT_TRUE(added.ok()) << added.error();
  EXPECT_FALSE(added->registered);
  EXPECT_NE(added->why_unregistered.find("the print does not place the view"), std::string::npos)
      << added->why_unregistered;
  EXPECT_EQ(model.views.size(), 1u);
  ASSERT_EQ(model.unregistered.size(), 1u);
  // The waiting view survives a save and load (model file version 2).
  const std::string path = std::string(CURIO_TEST_OUTPUT_DIR) + "/waiting.model";
  ASSERT_TRUE(SaveObjectModel(path, model).ok());
  auto loaded = LoadObjectModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_EQ(loaded->views.size(), 1u);
  ASSERT_EQ(loaded->unregistered.size(), 1u);
  EXPECT_EQ(loaded->unregistered[0].sift, model.unregistered[0].sift);
  EXPECT_EQ(loaded->unregistered[0].surface, model.unregistered[0].surface);
}

// View-based recognition (§2.4) matches each stored view on its own, so a view that waits for
// registration still recognises the object; its pose is then in that view's own camera frame, and
// completeness (which needs the view's direction θ) ignores it. Fails on the old behaviour, which
// matched registered views only: the box's back is seen by the waiting view alone.
TEST_F(ObjectModelSynthetic, ObjectSeenOnlyByAWaitingViewIsStillRecognised) {
  ObjectModel model;
  model.label = "box";
  const ObjectModelOptions o = FastOptions();
  OrganizedCloud front = RenderBox(*box_, 0, 30);  // the +x face and the top
  ASSERT_TRUE(AddView(o, ObjectObservation{&front, {}, Kinect()}, model).ok());
  OrganizedCloud back = RenderBox(*box_, 180, 0);  // the -x face only: nothing in common
  auto added = AddView(o, ObjectObservation{&back, {}, Kinect()}, model);
  ASSERT_TRUE(added.ok()) << added.error();
  ASSERT_FALSE(added->registered);
  ASSERT_EQ(model.unregistered.size(), 1u);
  ObjectModel registered_only = model;
  registered_only.unregistered.clear();
  const CompletenessOptions co;
  EXPECT_EQ(AssessCompleteness(co, model)->completeness, AssessCompleteness(co, registered_only)->completeness);

  OrganizedCloud test = RenderBox(*box_, 170, 5);
  auto r = Recognise(o, {&model}, ObjectObservation{&test, {}, Kinect()});
  ASSERT_TRUE(r.ok()) << r.error();
  const Detection& d = r->detections.front();
  EXPECT_TRUE(d.found) << d.inliers << " inliers, p " << d.probability;
  EXPECT_FALSE(d.registered);
  EXPECT_EQ(d.best_view, 0);
  EXPECT_FALSE(d.found_registered);  // the registered front view alone does not find it
  // The pose maps the waiting view's own camera frame into the test camera.
  const Eigen::Isometry3d truth = CameraTWorld(170, 5) * CameraTWorld(180, 0).inverse();
  EXPECT_LT((d.camera_T_model.translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(d.camera_T_model.linear().transpose() * truth.linear()).angle(),
            3.0 * std::numbers::pi / 180);
  // Without the waiting view the model does not find it.
  auto old = Recognise(o, {&registered_only}, ObjectObservation{&test, {}, Kinect()});
  ASSERT_TRUE(old.ok()) << old.error();
  EXPECT_FALSE(old->detections.front().found);
  EXPECT_TRUE(old->detections.front().registered);
}

// One saved model file per test case (cases run in parallel processes).
std::string SavedModel(const std::string& name) {
  const TexturedBox box = MakeBox(7, 0.09, 0.07, 0.2, 0.002);
  ObjectModel model;
  model.label = "box";
  OrganizedCloud view = RenderPoints(box.points, box.colors, CameraTWorld(0, 30), Kinect(), 640, 480, 0.002);
  EXPECT_TRUE(AddView(FastOptions(), ObjectObservation{&view, {}, Kinect()}, model).ok());
  const std::string path = std::string(CURIO_TEST_OUTPUT_DIR) + "/" + name + ".model";
  EXPECT_TRUE(SaveObjectModel(path, model).ok());
  return path;
}

TEST(ObjectModelFile, TruncatedFileIsRefusedWithItsName) {
  const std::string path = SavedModel("truncated");
  const std::string bytes = *ReadFile(path);
  ASSERT_TRUE(WriteFileAtomically(path, bytes.substr(0, bytes.size() / 2)).ok());
  auto t = LoadObjectModel(path);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(t.error().message().find("truncated.model: truncated model file"), std::string::npos) << t.error();
}

TEST(ObjectModelFile, FlippedByteFailsTheChecksum) {
  const std::string path = SavedModel("flipped");
  std::string bytes = *ReadFile(path);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5A);
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  auto t = LoadObjectModel(path);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(t.error().message().find("checksum mismatch"), std::string::npos) << t.error();
}

TEST(ObjectModelFile, ForeignFileIsNotAModel) {
  const std::string path = std::string(CURIO_TEST_OUTPUT_DIR) + "/foreign.model";
  ASSERT_TRUE(WriteFileAtomically(path, "not a model").ok());
  auto t = LoadObjectModel(path);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message().find("not a curio object model"), std::string::npos) << t.error();
}

TEST(ObjectModelFile, NewerVersionIsUnsupported) {
  const std::string path = SavedModel("newer");
  std::string bytes = *ReadFile(path);
  bytes[8] = 9;  // the version word follows the 8-byte magic
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  EXPECT_EQ(LoadObjectModel(path).error().code(), StatusCode::kUnsupported);
}

TEST(ObjectModelFile, VersionOneFileWithoutUnregisteredViewsIsStillRead) {
  // A version 1 file is a version 2 file without the trailing count of unregistered views.
  const std::string path = SavedModel("version1");
  std::string bytes = *ReadFile(path);
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + 12, 8);
  const std::string payload = bytes.substr(20, size - 4);
  ASSERT_EQ(bytes.substr(20 + size - 4, 4), std::string(4, '\0'));  // no unregistered view
  const std::uint32_t version = 1;
  const std::uint64_t new_size = payload.size();
  const std::uint64_t checksum = Fnv1a64(payload);
  std::string v1 = bytes.substr(0, 8);
  v1.append(reinterpret_cast<const char*>(&version), 4);
  v1.append(reinterpret_cast<const char*>(&new_size), 8);
  v1 += payload;
  v1.append(reinterpret_cast<const char*>(&checksum), 8);
  ASSERT_TRUE(WriteFileAtomically(path, v1).ok());
  auto old = LoadObjectModel(path);
  ASSERT_TRUE(old.ok()) << old.error();
  EXPECT_EQ(old->views.size(), 1u);
  EXPECT_TRUE(old->unregistered.empty());
}

TEST(ObjectModelFile, MissingFileIsNotFound) {
  EXPECT_EQ(LoadObjectModel(std::string(CURIO_TEST_OUTPUT_DIR) + "/absent.model").error().code(),
            StatusCode::kNotFound);
}

TEST(ObjectModelBadInput, EmptyMaskIsRefused) {
  ObjectModel model;
  OrganizedCloud cloud(640, 480, true);
  auto empty = AddView(FastOptions(), ObjectObservation{&cloud, {}, Kinect()}, model);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message(), "observation mask selects no valid point");
  auto scene = Recognise(FastOptions(), {&model}, ObjectObservation{&cloud, {}, Kinect()});
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().code(), StatusCode::kInvalidData);
}

// A uniformly grey speck of 3 x 3 points: nothing for SIFT or SHOT to describe.
OrganizedCloud GreySpeck() {
  std::vector<Eigen::Vector3f> pts;
  std::vector<Rgb8> cols;
  for (double x = -0.002; x <= 0.0021; x += 0.002)
    for (double y = -0.002; y <= 0.0021; y += 0.002) {
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.8f);
      cols.push_back(Rgb8{120, 120, 120});
    }
  return RenderPoints(pts, cols, Eigen::Isometry3d::Identity(), Kinect(), 640, 480);
}

TEST(ObjectModelBadInput, ViewWithoutFeaturesIsRefused) {
  ObjectModel model;
  OrganizedCloud flat = GreySpeck();
  auto featureless = AddView(FastOptions(), ObjectObservation{&flat, {}, Kinect()}, model);
  ASSERT_FALSE(featureless.ok());
  EXPECT_EQ(featureless.error().code(), StatusCode::kInvalidData);
  EXPECT_NE(featureless.error().message().find("too few features"), std::string::npos) << featureless.error();
  EXPECT_TRUE(model.views.empty());
}

TEST(ObjectModelBadInput, MaskOfTheWrongSizeIsRefused) {
  ObjectModel model;
  OrganizedCloud flat = GreySpeck();
  auto mismatch = AddView(FastOptions(), ObjectObservation{&flat, std::vector<std::uint8_t>(10, 1), Kinect()}, model);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_EQ(mismatch.error().message(), "mask has 10 entries, the cloud 307200 points");
}

TEST(ObjectModelBadInput, ModelWithoutViewsIsRefused) {
  ObjectModel model;
  model.label = "nothing";
  OrganizedCloud flat = GreySpeck();
  auto r = Recognise(FastOptions(), {&model}, ObjectObservation{&flat, {}, Kinect()});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(), "model 'nothing' has no views");
}

// Real data: the segmented milk carton learned as a model is found in the clutter scene of PCL's
// correspondence-grouping tutorial, and not in the office scene. Recognition runs on the SOIs of
// the attention pipeline, as on the robot.
struct SoiSearch {
  Detection best;  // the SOI detection with the highest probability
  int sois = 0;
  int found = 0;   // SOIs where the model was found
};

SoiSearch SearchSois(const ObjectModelOptions& o, const ObjectModel& model, const OrganizedCloud& scene,
                     const AttentionOptions& attention = {}) {
  SoiSearch s;
  auto att = Attend(attention, scene);
  EXPECT_TRUE(att.ok()) << att.error();
  if (!att.ok()) return s;
  s.sois = static_cast<int>(att->sois.size());
  for (const Soi& soi : att->sois) {
    auto r = Recognise(o, {&model}, ObjectObservation{&scene, soi.Mask(scene.width, scene.height), Kinect()});
    EXPECT_TRUE(r.ok()) << r.error();
    if (!r.ok()) continue;
    const Detection& d = r->detections.front();
    s.found += d.found ? 1 : 0;
    if (s.best.best_view < 0 || d.probability > s.best.probability) s.best = d;
  }
  return s;
}

class ObjectModelRealData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::string(CURIO_FIXTURES_DIR) + "/rgbd";
    if (!fs::exists(dir_ + "/pcl_milk_color.pcd")) GTEST_SKIP() << "fixtures absent: " << dir_;
    auto milk = ReadPcd(dir_ + "/pcl_milk_color.pcd");
    ASSERT_TRUE(milk.ok()) << milk.error();
    model_.label = "milk carton";
    auto added = AddView(o_, ObjectObservation{&*milk, {}, Kinect()}, model_);
    ASSERT_TRUE(added.ok()) << added.error();
    std::cout << "milk model: " << added->sift_features << " SIFT, " << added->shot_features << " SHOT\n";
  }
  std::string dir_;
  ObjectModelOptions o_;
  ObjectModel model_;
};

TEST_F(ObjectModelRealData, MilkCartonFoundInTheClutterScene) {
  auto scene = ReadPcd(dir_ + "/pcl_milk_cartoon_all_small_clorox.pcd");
  ASSERT_TRUE(scene.ok()) << scene.error();
  const SoiSearch s = SearchSois(o_, model_, *scene);
  const Detection& d = s.best;
  std::cout << "clutter: " << s.sois << " SOIs, found in " << s.found << "; best inliers=" << d.inliers
            << "/" << d.correspondences << " ratio=" << d.inlier_ratio
            << " residual=" << d.residual_m * 1000 << " mm confidence=" << d.confidence << "\n";
  EXPECT_EQ(s.found, 1);
  EXPECT_TRUE(d.found);
  EXPECT_GT(d.inlier_ratio, 0.3);
  EXPECT_LT(d.residual_m, 0.5 * o_.inlier_threshold_m);
}

TEST_F(ObjectModelRealData, MilkCartonNotFoundInTheOfficeScene) {
  auto office = ReadPcd(dir_ + "/pcl_office1.pcd");
  ASSERT_TRUE(office.ok()) << office.error();
  // The office has no tabletop: its floor, 2.5 m away and mostly hidden by the furniture, is
  // accepted as the support, so that the furniture's SOIs can be searched.
  AttentionOptions attention;
  attention.plane.max_support_distance_m = 3.0;
  attention.plane.min_support_coverage = 0.1;
  const SoiSearch s = SearchSois(o_, model_, *office, attention);
  std::cout << "office: " << s.sois << " SOIs, found in " << s.found << "; best inliers=" << s.best.inliers
            << "/" << s.best.correspondences << " confidence=" << s.best.confidence << "\n";
  EXPECT_GT(s.sois, 0);
  EXPECT_EQ(s.found, 0);
}

}  // namespace
}  // namespace curio::perception3d
