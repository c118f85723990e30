// SPDX-License-Identifier: MIT
// Object-type recognition per SOI (issue 11): the milk-carton model learned from PCL's segmented
// pcl_milk_color.pcd, recognised on the SOI masks that the attention pipeline finds in the
// clutter frame pcl_milk_cartoon_all_small_clorox.pcd (one real Kinect frame). The SOI holding
// the carton (the one where it is found) and the largest other SOI are timed, with brute-force
// matching (the default) and FLANN's exact k-d tree in the same run.
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "curio/perception3d/io.h"
#include "curio/perception3d/object_model.h"
#include "curio/perception3d/pipeline.h"

namespace {

namespace p3 = curio::perception3d;

// The Kinect's intrinsics (CameraIntrinsics' defaults) with its 640 x 480 image.
p3::CameraIntrinsics Kinect() { return {.width = 640, .height = 480}; }

struct Fixture {
  p3::ObjectModel model;
  p3::OrganizedCloud scene;
  std::vector<std::uint8_t> carton_mask;  // the SOI where the carton is found
  std::vector<std::uint8_t> other_mask;   // the largest other SOI
  int carton_pixels = 0, other_pixels = 0;
  std::string error;
};

const Fixture& Load() {
  static const std::unique_ptr<Fixture> f = [] {
    auto out = std::make_unique<Fixture>();
    const std::string dir = std::string(CURIO_FIXTURES_DIR) + "/rgbd/";
    if (!std::filesystem::exists(dir + "pcl_milk_color.pcd")) {
      out->error = "fixtures absent";
      return out;
    }
    auto milk = p3::ReadPcd(dir + "pcl_milk_color.pcd");
    auto scene = p3::ReadPcd(dir + "pcl_milk_cartoon_all_small_clorox.pcd");
    if (!milk.ok() || !scene.ok()) {
      out->error = "cannot read the fixtures";
      return out;
    }
    out->model.label = "milk carton";
    const p3::ObjectModelOptions o;
    if (auto added = p3::AddView(o, p3::ObjectObservation{&*milk, {}, Kinect()}, out->model);
        !added.ok()) {
      out->error = added.error().ToString();
      return out;
    }
    out->scene = std::move(scene).value();
    auto att = p3::Attend(p3::AttentionOptions{}, out->scene);
    if (!att.ok()) {
      out->error = att.error().ToString();
      return out;
    }
    int carton = -1;
    double best = -1.0;
    for (std::size_t k = 0; k < att->sois.size(); ++k) {
      std::vector<std::uint8_t> mask = att->sois[k].Mask(out->scene.width, out->scene.height);
      auto r = p3::Recognise(o, {&out->model}, p3::ObjectObservation{&out->scene, mask, Kinect()});
      if (r.ok() && r->detections.front().found && r->detections.front().probability > best) {
        best = r->detections.front().probability;
        carton = static_cast<int>(k);
      }
    }
    for (std::size_t k = 0; k < att->sois.size(); ++k) {
      const p3::Soi& soi = att->sois[k];
      const int n = static_cast<int>(soi.pixels.size());
      if (static_cast<int>(k) == carton) {
        out->carton_mask = soi.Mask(out->scene.width, out->scene.height);
        out->carton_pixels = n;
      } else if (n > out->other_pixels) {
        out->other_mask = soi.Mask(out->scene.width, out->scene.height);
        out->other_pixels = n;
      }
    }
    if (out->carton_mask.empty()) out->error = "the carton was found in no SOI";
    return out;
  }();
  return *f;
}

void Recognise(benchmark::State& state, p3::DescriptorMatcher matcher, bool carton) {
  const Fixture& f = Load();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  p3::ObjectModelOptions o;
  o.matcher = matcher;
  const std::vector<std::uint8_t>& mask = carton ? f.carton_mask : f.other_mask;
  p3::Detection d;
  for (auto _ : state) {
    auto r = p3::Recognise(o, {&f.model}, p3::ObjectObservation{&f.scene, mask, Kinect()});
    if (!r.ok()) {
      state.SkipWithError(r.error().ToString().c_str());
      return;
    }
    d = r->detections.front();
    benchmark::DoNotOptimize(d);
  }
  state.counters["soi_pixels"] = carton ? f.carton_pixels : f.other_pixels;
  state.counters["found"] = d.found ? 1 : 0;
  state.counters["inliers"] = d.inliers;
  state.counters["matches"] = d.correspondences;
}

void BM_RecogniseSoi_Carton_BruteForce(benchmark::State& s) {
  Recognise(s, p3::DescriptorMatcher::kBruteForce, true);
}
void BM_RecogniseSoi_Carton_KdTree(benchmark::State& s) {
  Recognise(s, p3::DescriptorMatcher::kKdTree, true);
}
void BM_RecogniseSoi_Other_BruteForce(benchmark::State& s) {
  Recognise(s, p3::DescriptorMatcher::kBruteForce, false);
}
void BM_RecogniseSoi_Other_KdTree(benchmark::State& s) {
  Recognise(s, p3::DescriptorMatcher::kKdTree, false);
}

BENCHMARK(BM_RecogniseSoi_Carton_BruteForce)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_RecogniseSoi_Carton_KdTree)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_RecogniseSoi_Other_BruteForce)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_RecogniseSoi_Other_KdTree)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
