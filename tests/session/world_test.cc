// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "curio/session/world.h"

namespace curio::session {
namespace {

TEST(Catalogue, EighteenObjectsWithOnePredominantColour) {
  const auto& c = Catalogue();
  ASSERT_EQ(c.size(), 18u);
  std::set<std::string> types;
  for (const auto& m : c) {
    types.insert(m.type);
    EXPECT_TRUE(m.shape == "compact" || m.shape == "elongated") << m.type;
    EXPECT_GT(m.size.minCoeff(), 0.0);
  }
  EXPECT_EQ(types.size(), 18u);
  EXPECT_EQ(c[*FindModel("banana")].shape, "elongated");
  EXPECT_EQ(c[*FindModel("pepsi can")].shape, "compact");
  EXPECT_EQ(c[*FindModel("ice tea bottle")].colour, "green");
  EXPECT_EQ(FindModel("spoon").error().message(), "no object type \"spoon\" in the catalogue");
  const auto colours = CatalogueColours();
  for (const char* want : {"red", "green", "blue", "yellow"})
    EXPECT_NE(std::find(colours.begin(), colours.end(), want), colours.end()) << want;
}

TEST(Table, TenPlaces) {
  const Table t = Table::Default();
  ASSERT_EQ(t.places.size(), 10u);
  EXPECT_EQ(t.places[0].id, "p1");
  EXPECT_EQ(t.FindPlace("p10")->id, "p10");
  EXPECT_EQ(t.FindPlace("p11").error().code(), StatusCode::kNotFound);
}

TEST(Camera, LookAtCentresThePoint) {
  Camera cam;
  const Eigen::Vector3d p(0.85, -0.3, 0.05);
  cam.view = cam.LookAt(p);
  double u = 0, v = 0;
  ASSERT_TRUE(cam.Project(p, &u, &v));
  EXPECT_NEAR(u, cam.intrinsics.cx, 1e-9);
  EXPECT_NEAR(v, cam.intrinsics.cy, 1e-9);
  EXPECT_FALSE(cam.Project(cam.position - Eigen::Vector3d(1, 0, 0), &u, &v));
}

Scene OneObject(const std::string& type, double x, double y) {
  Scene s;
  s.objects.push_back({"o1", *FindModel(type), {x, y}, 0.3});
  return s;
}

TEST(Renderer, IdealDepthMatchesTheTablePlane) {
  Renderer r;
  Camera cam;
  cam.view = cam.LookAt({0.7, 0.0, 0.0});
  Scene empty;
  Rng rng(1);
  const RenderedFrame f = r.Render(empty, cam, rng, /*ideal=*/true);
  Eigen::Vector3d R, D, F;
  cam.Axes(&R, &D, &F);
  int checked = 0;
  for (int v = 0; v < 480; v += 37)
    for (int u = 0; u < 640; u += 41) {
      const Eigen::Vector3d dir = F + R * ((u - cam.intrinsics.cx) / cam.intrinsics.fx) +
                                  D * ((v - cam.intrinsics.cy) / cam.intrinsics.fy);
      const double t = -cam.position.z() / dir.z();  // the plane z = 0 along the ray
      const Eigen::Vector3d pt = cam.position + t * dir;
      if (pt.x() < empty.table.x_min || pt.x() > empty.table.x_max || t > 4.0) continue;
      EXPECT_NEAR(f.depth.raw[f.depth.Index(u, v)], t * 1000.0, 0.5001) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 50);
}

TEST(Renderer, ObjectAtTheCentreAndFarPlacesOutOfView) {
  Renderer r;
  Camera cam;
  cam.view = cam.LookAt({0.55, 0.6, 0.06});
  Scene s = OneObject("coke can", 0.55, 0.6);
  s.objects.push_back({"o2", *FindModel("mug"), {0.85, -0.3}, 0.0});  // 0.9 m to the right
  Rng rng(2);
  const RenderedFrame f = r.Render(s, cam, rng, true);
  EXPECT_EQ(f.labels[f.depth.Index(320, 240)], 1);
  EXPECT_GT(f.objects[0].visible_pixels, 2000);
  EXPECT_EQ(f.objects[0].visible_pixels, f.objects[0].projected_pixels);
  EXPECT_EQ(f.objects[1].visible_pixels, 0);
  const auto& b = f.objects[0].box;
  EXPECT_LT(b[0], 320);
  EXPECT_GT(b[2], 320);
  const FrameTruth t = f.Truth(4);
  ASSERT_EQ(t.objects.size(), 1u);
  EXPECT_EQ(t.frame, 4);
  auto mask = DecodeMaskRle(t.objects[0].mask_rle, f.labels.size());
  ASSERT_TRUE(mask.ok());
  int n = 0;
  for (auto m : *mask) n += m;
  EXPECT_EQ(n, f.objects[0].visible_pixels);
  // The printed label: dark ink pixels on an object whose predominant colour is red.
  int ink = 0, red = 0;
  for (std::size_t i = 0; i < f.labels.size(); ++i) {
    if (f.labels[i] != 1) continue;
    const auto& p = f.color.pixels[i];
    if (p.r < 40 && p.g < 40 && p.b < 40) ++ink;
    if (p.r > 2 * p.g && p.r > 2 * p.b) ++red;
  }
  EXPECT_GT(ink, 20);
  EXPECT_GT(red, n / 2);
}

TEST(Renderer, OcclusionLowersTheVisibleFraction) {
  Renderer r;
  Camera cam;
  cam.view = cam.LookAt({0.85, 0.0, 0.05});
  Scene s;
  s.objects.push_back({"back", *FindModel("coke can"), {0.85, 0.0}, 0.0});
  s.objects.push_back({"front", *FindModel("corn flakes"), {0.62, 0.0}, 0.0});
  Rng rng(3);
  const RenderedFrame f = r.Render(s, cam, rng, true);
  EXPECT_LT(f.objects[0].visible_pixels, f.objects[0].projected_pixels);
  EXPECT_EQ(f.objects[1].visible_pixels, f.objects[1].projected_pixels);
}

TEST(Renderer, DeterministicForOneSeed) {
  Renderer r;
  Camera cam;
  cam.view = cam.LookAt({0.7, 0.3, 0.0});
  const Scene s = OneObject("banana", 0.7, 0.3);
  Rng a(9), b(9), c(10);
  const RenderedFrame fa = r.Render(s, cam, a), fb = r.Render(s, cam, b), fc = r.Render(s, cam, c);
  EXPECT_EQ(fa.color, fb.color);
  EXPECT_EQ(fa.depth, fb.depth);
  EXPECT_NE(fa.color, fc.color);
}

TEST(Renderer, FrameDoesNotDependOnTheNumberOfThreads) {
  Scene s;
  PlacedObject o;
  o.id = "o1";
  o.model = *FindModel("mug");
  o.xy = {0.7, 0.05};
  s.objects.push_back(o);
  o.id = "o2";
  o.model = *FindModel("tea box");
  o.xy = {0.8, -0.1};
  s.objects.push_back(o);
  Camera cam;
  cam.view = cam.LookAt({0.75, 0.0, 0.05});
  Rng a(5), b(5);
  const RenderedFrame one = Renderer({}, 1).Render(s, cam, a);
  const RenderedFrame three = Renderer({}, 3).Render(s, cam, b);
  EXPECT_EQ(one.depth.raw, three.depth.raw);
  EXPECT_EQ(one.color.pixels, three.color.pixels);
  EXPECT_EQ(one.labels, three.labels);
  ASSERT_EQ(one.objects.size(), three.objects.size());
  for (std::size_t k = 0; k < one.objects.size(); ++k) {
    EXPECT_EQ(one.objects[k].visible_pixels, three.objects[k].visible_pixels);
    EXPECT_EQ(one.objects[k].projected_pixels, three.objects[k].projected_pixels);
    EXPECT_EQ(one.objects[k].box, three.objects[k].box);
  }
  EXPECT_GT(one.objects[0].visible_pixels, 0);
}

TEST(Renderer, BrightnessShiftIsPPrimeEqualsAPlusP) {
  SensorModel base;
  SensorModel bright = base;
  bright.brightness = 30.0;
  Renderer r0(base), r1(bright);
  Camera cam;
  cam.view = cam.LookAt({0.7, 0.0, 0.0});
  const Scene s = OneObject("pepsi can", 0.7, 0.0);
  Rng a(5), b(5);
  const RenderedFrame f0 = r0.Render(s, cam, a), f1 = r1.Render(s, cam, b);
  std::size_t exact = 0, unsaturated = 0;
  for (std::size_t i = 0; i < f0.color.pixels.size(); ++i) {
    const auto& p = f0.color.pixels[i];
    const auto& q = f1.color.pixels[i];
    if (f0.depth.raw[i] == 0 || p.r == 0 || p.g == 0 || p.b == 0 || p.r > 224 || p.g > 224 ||
        p.b > 224)
      continue;
    ++unsaturated;
    if (q.r == p.r + 30 && q.g == p.g + 30 && q.b == p.b + 30) ++exact;
  }
  EXPECT_GT(unsaturated, 100000u);
  EXPECT_EQ(exact, unsaturated);  // same noise draws: exactly A = 30 per channel (eq. 3.1)
}

TEST(Renderer, DepthNoiseGrowsWithZSquared) {
  // Noisy depth of the bare table against the ideal depth, by distance: the spread follows
  // sigma(z) = a + b (z - 0.4)^2 combined with the disparity quantisation step z^2 / (8 f b).
  Renderer noisy;
  Camera cam;
  cam.position.z() = 0.9;
  cam.view = cam.LookAt({1.0, 0.0, 0.0});
  Scene s;
  s.table.x_min = 0.0, s.table.x_max = 5.0, s.table.y_min = -3.0, s.table.y_max = 3.0;
  Rng rng(11), rng2(11);
  const RenderedFrame f = noisy.Render(s, cam, rng), ideal = noisy.Render(s, cam, rng2, true);
  struct Bin { double sum = 0, sum2 = 0; int n = 0; };
  Bin bins[8];
  for (std::size_t i = 0; i < f.depth.raw.size(); ++i) {
    if (f.depth.raw[i] == 0 || ideal.depth.raw[i] == 0) continue;
    const double z = ideal.depth.raw[i] / 1000.0;
    const int b = static_cast<int>((z - 0.5) / 0.25);
    if (b < 0 || b >= 8) continue;
    const double e = (f.depth.raw[i] - ideal.depth.raw[i]) / 1000.0;
    bins[b].sum += e, bins[b].sum2 += e * e, ++bins[b].n;
  }
  const SensorModel& m = noisy.sensor();
  double prev = 0;
  int used = 0;
  for (int b = 0; b < 8; ++b) {
    if (bins[b].n < 2000) continue;
    const double z = 0.5 + 0.25 * (b + 0.5);
    const double sd = std::sqrt(bins[b].sum2 / bins[b].n);
    const double sigma = m.noise_a + m.noise_b * (z - 0.4) * (z - 0.4);
    const double step = z * z / (m.disparity_subpixel * m.disparity_focal * m.baseline);
    const double expect = std::sqrt(sigma * sigma + step * step / 12.0 + 1e-6 / 12.0);
    EXPECT_NEAR(sd, expect, 0.25 * expect) << "z = " << z;
    EXPECT_GT(sd, prev);
    prev = sd;
    ++used;
  }
  EXPECT_GE(used, 4);
}

TEST(Renderer, ProjectorShadowsAndEdgesLoseDepth) {
  SensorModel with;
  SensorModel without = with;
  without.shadows = false;
  without.edge_dropout = 0.0;
  Camera cam;
  cam.view = cam.LookAt({0.55, 0.0, 0.1});
  const Scene s = OneObject("corn flakes", 0.55, 0.0);
  Rng a(4), b(4);
  const RenderedFrame f = Renderer(with).Render(s, cam, a);
  const RenderedFrame g = Renderer(without).Render(s, cam, b);
  auto missing = [](const RenderedFrame& fr) {
    int n = 0;
    for (std::size_t i = 0; i < fr.depth.raw.size(); ++i)
      if (fr.depth.raw[i] == 0 && fr.labels[i] == 0) ++n;
    return n;
  };
  EXPECT_GT(missing(f), missing(g) + 300);
  // Colour is still seen in the shadow.
  int lit = 0, lost = 0;
  for (std::size_t i = 0; i < f.depth.raw.size(); ++i) {
    if (f.depth.raw[i] != 0 || g.depth.raw[i] == 0) continue;
    ++lost;
    lit += f.color.pixels[i].r > 0;
  }
  EXPECT_EQ(lit, lost);
}

TEST(SensorModel, ValidateNamesTheField) {
  SensorModel m;
  EXPECT_TRUE(m.Validate().ok());
  m.edge_dropout = 2;
  EXPECT_EQ(m.Validate().message(), "SensorModel::edge_dropout = 2; must be in [0, 1]");
}

}  // namespace
}  // namespace curio::session
