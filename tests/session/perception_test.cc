// SPDX-License-Identifier: MIT
// Rendered frames through perception3d, against the renderer's own labels: every visible,
// unoccluded object not cut by the image border gives exactly one SOI, with mask IoU >= 0.8.
// Scenes: random catalogue objects on random places of the table (seeded), seen from the views
// the agent uses.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "curio/core/rng.h"
#include "curio/perception3d/pipeline.h"
#include "curio/session/replay.h"
#include "curio/session/world.h"

namespace curio::session {
namespace {

double Iou(const std::vector<std::uint8_t>& labels, std::uint8_t label, const perception3d::Soi& soi) {
  std::int64_t truth = 0, inter = 0;
  for (std::uint8_t l : labels) truth += l == label ? 1 : 0;
  for (int i : soi.pixels) inter += labels[static_cast<std::size_t>(i)] == label ? 1 : 0;
  const double uni = static_cast<double>(truth + static_cast<std::int64_t>(soi.pixels.size()) - inter);
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

TEST(SimulatedPerception, OneSoiPerVisibleObjectWithMaskIouAboveZeroPointEight) {
  Renderer renderer;
  const Table table = Table::Default();
  int judged = 0;
  double worst = 1.0, sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Rng rng(seed);
    Scene scene;
    std::vector<std::size_t> places(table.places.size());
    std::iota(places.begin(), places.end(), 0);
    std::vector<std::size_t> models(Catalogue().size());
    std::iota(models.begin(), models.end(), 0);
    for (std::size_t k = 0; k < 4; ++k) {  // partial Fisher-Yates draws
      std::swap(places[k], places[k + static_cast<std::size_t>(rng.UniformInt(static_cast<std::uint64_t>(places.size() - k)))]);
      std::swap(models[k], models[k + static_cast<std::size_t>(rng.UniformInt(static_cast<std::uint64_t>(models.size() - k)))]);
      PlacedObject o;
      o.id = "o" + std::to_string(k + 1);
      o.model = models[k];
      o.xy = {table.places[places[k]].x, table.places[places[k]].y};
      o.yaw = rng.Uniform() * 3.14159;
      scene.objects.push_back(o);
    }
    for (double pan : {0.6, 0.0, -0.6}) {
      Camera cam;
      cam.view = {pan, 0.6};
      const RenderedFrame f = renderer.Render(scene, cam, rng);
      auto cloud = perception3d::BackProject(f.depth, cam.intrinsics, &f.color, "rendered");
      ASSERT_TRUE(cloud.ok()) << cloud.status();
      perception3d::AttentionOptions ao = ReplayOptions::DefaultAttention();
      ao.refine_masks = true;  // GrabCut recovers the bottom rim that the plane's band cuts off
      auto attended = perception3d::Attend(ao, *cloud);
      ASSERT_TRUE(attended.ok()) << "seed " << seed << " pan " << pan << ": " << attended.status();
      std::vector<int> owner(attended->sois.size(), -1);
      for (std::size_t k = 0; k < f.objects.size(); ++k) {
        const RenderedObject& ro = f.objects[k];
        if (ro.visible_pixels < 300 || ro.touches_border || ro.visible_pixels < ro.projected_pixels) continue;
        const auto label = static_cast<std::uint8_t>(k + 1);
        double best = 0.0;
        std::size_t at = 0;
        int overlapping = 0;
        for (std::size_t s = 0; s < attended->sois.size(); ++s) {
          const double iou = Iou(f.labels, label, attended->sois[s]);
          if (iou > 0.05) ++overlapping;
          if (iou > best) best = iou, at = s;
        }
        const std::string what = "seed " + std::to_string(seed) + " pan " + std::to_string(pan) + " " +
                                 Catalogue()[scene.objects[k].model].type;
        EXPECT_EQ(overlapping, 1) << what;
        EXPECT_GE(best, 0.8) << what;
        if (best > 0) {
          EXPECT_EQ(owner[at], -1) << what << " shares its SOI with another object";
          owner[at] = static_cast<int>(k);
        }
        worst = std::min(worst, best);
        sum += best;
        ++judged;
      }
    }
  }
  std::printf("%d unoccluded objects judged: mean IoU %.3f, worst %.3f\n", judged, sum / judged, worst);
  EXPECT_GE(judged, 20);
}

}  // namespace
}  // namespace curio::session
