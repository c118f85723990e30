// SPDX-License-Identifier: MIT
// Per-frame timings on the real fixtures (one core): curio plane + SOIs, the PCL tutorial
// pipeline (1 cm VoxelGrid, SACSegmentation RANSAC 1 cm, EuclideanClusterExtraction 2 cm), curio
// splitting, GrabCut refinement per object, and RANSAC vs particle swarm plane fits.
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "curio/perception3d/io.h"
#include "curio/perception3d/pipeline.h"

namespace {

namespace p3 = curio::perception3d;

const std::vector<std::string> kScenes = {
    "mosd_learn33", "mosd_test0",  "mosd_test16", "mosd_test24", "mosd_test31",
    "mosd_test45",  "mosd_test50", "mosd_test55", "mosd_test63",
    "pcl_grabber_frame_20121214T142255.814212"};

// Loaded once per process; benchmarks only read it.
const p3::OrganizedCloud* Scene(std::size_t k) {
  static std::map<std::size_t, p3::OrganizedCloud> cache;
  auto it = cache.find(k);
  if (it != cache.end()) return &it->second;
  const std::string path = std::string(CURIO_FIXTURES_DIR) + "/rgbd/" + kScenes[k] + ".pcd";
  if (!std::filesystem::exists(path)) return nullptr;
  auto cloud = p3::ReadPcd(path);
  if (!cloud.ok()) return nullptr;
  return &cache.emplace(k, std::move(cloud).value()).first->second;
}

#define LOAD_OR_SKIP(state, var)                                          \
  const p3::OrganizedCloud* var = Scene(static_cast<std::size_t>(state.range(0))); \
  if (var == nullptr) {                                                   \
    state.SkipWithError("fixtures absent");                               \
    return;                                                               \
  }                                                                       \
  state.SetLabel(kScenes[static_cast<std::size_t>(state.range(0))])

void BM_PlaneSois_Curio(benchmark::State& state) {
  LOAD_OR_SKIP(state, cloud);
  p3::AttentionOptions o;
  o.split_sois = false;
  o.refine_masks = false;
  std::size_t sois = 0;
  for (auto _ : state) {
    auto r = p3::Attend(o, *cloud);
    if (!r.ok()) {
      state.SkipWithError(r.error().ToString().c_str());
      return;
    }
    sois = r->sois.size();
    benchmark::DoNotOptimize(r->sois.data());
  }
  state.counters["sois"] = static_cast<double>(sois);
}

void BM_PlaneSois_Pcl(benchmark::State& state) {
  LOAD_OR_SKIP(state, pc);
  pcl::PointCloud<pcl::PointXYZ>::Ptr input(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pc->points)
    if (p.allFinite()) input->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));  // removeNaN.
  std::size_t clusters = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(input);
    grid.setLeafSize(0.01f, 0.01f, 0.01f);
    grid.filter(*voxels);
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setMaxIterations(100);
    seg.setDistanceThreshold(0.01);
    seg.setInputCloud(voxels);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients coefficients;
    seg.segment(*inliers, coefficients);
    pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    extract.setInputCloud(voxels);
    extract.setIndices(inliers);
    extract.setNegative(true);
    extract.filter(*rest);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(rest);
    std::vector<pcl::PointIndices> found;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.02);
    ec.setMinClusterSize(50);
    ec.setMaxClusterSize(250000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(rest);
    ec.extract(found);
    clusters = found.size();
    benchmark::DoNotOptimize(found.data());
  }
  state.counters["clusters"] = static_cast<double>(clusters);
}

// Splitting touching objects (patches + convexity), on the SOIs of the frame.
void BM_Split_Curio(benchmark::State& state) {
  LOAD_OR_SKIP(state, cloud);
  p3::AttentionOptions o;
  o.split_sois = false;
  o.refine_masks = false;
  auto r = p3::Attend(o, *cloud);
  if (!r.ok()) {
    state.SkipWithError(r.error().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto parts = p3::SplitSois(o.split, *cloud, *r->planes.support(), r->sois);
    benchmark::DoNotOptimize(parts->data());
  }
}

// GrabCut refinement; the reported time is per object (SetItemsProcessed + "per_object" below).
void BM_GrabCut_Curio(benchmark::State& state) {
  LOAD_OR_SKIP(state, cloud);
  p3::AttentionOptions o;
  o.refine_masks = false;
  auto r = p3::Attend(o, *cloud);
  if (!r.ok() || r->sois.empty()) {
    state.SkipWithError("no SOIs");
    return;
  }
  const auto inliers = p3::PlaneInlierMask(o.plane, *r->planes.support(), *cloud);
  for (auto _ : state) {
    auto refined = p3::RefineMasks(o.refine, *cloud, inliers, r->sois);
    benchmark::DoNotOptimize(refined->data());
  }
  state.counters["objects"] = static_cast<double>(r->sois.size());
  state.counters["s_per_object"] = benchmark::Counter(
      static_cast<double>(r->sois.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void PlaneFit(benchmark::State& state, p3::PlaneFitMethod method) {
  LOAD_OR_SKIP(state, cloud);
  p3::PlaneFitOptions o;
  o.method = method;
  double residual = 0;
  for (auto _ : state) {
    auto r = p3::FitPlanes(o, *cloud);
    if (!r.ok() || r->support() == nullptr) {
      state.SkipWithError("no supporting plane");
      return;
    }
    residual = r->support()->rms_residual_m;
  }
  state.counters["rms_mm"] = residual * 1e3;
}
void BM_PlaneFit_CurioRansac(benchmark::State& state) { PlaneFit(state, p3::PlaneFitMethod::kRansac); }
void BM_PlaneFit_CurioPso(benchmark::State& state) { PlaneFit(state, p3::PlaneFitMethod::kPso); }

void Scenes(benchmark::internal::Benchmark* b) {
  for (std::size_t k = 0; k < kScenes.size(); ++k) b->Arg(static_cast<int>(k));
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_PlaneSois_Curio)->Apply(Scenes);
BENCHMARK(BM_PlaneSois_Pcl)->Apply(Scenes);
BENCHMARK(BM_Split_Curio)->Apply(Scenes);
BENCHMARK(BM_GrabCut_Curio)->Apply(Scenes);
BENCHMARK(BM_PlaneFit_CurioRansac)->Apply(Scenes);
BENCHMARK(BM_PlaneFit_CurioPso)->Apply(Scenes);

}  // namespace

BENCHMARK_MAIN();
