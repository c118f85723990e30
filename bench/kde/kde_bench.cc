// SPDX-License-Identifier: MIT
// Benchmarks of curio::kde on the real UCI sets of ../shared/fixtures/uci (README protocol:
// stratified 50/50 split, z-scored on the training half, 5 seeds, one sample at a time), with the
// batch baselines (cross-validated batch KDE, Gaussian naive Bayes) computed in the same run.
// Counters: accuracy (mean over seeds), components per class, median microseconds per update.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>
#include <string>

#include "curio/core/file.h"
#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "curio/kde/concept_learner.h"
#include "curio/kde/dataset.h"
#include "curio/kde/evaluation.h"

namespace curio::kde {
namespace {

constexpr int kSeeds = 5;
const char* const kSets[] = {"iris.csv", "wine_data.csv", "breast_cancer.csv"};

// Variants: 0 George's learner defaults (odKDE, diagonal bandwidth, normal-reference pilot),
// 1 exact bandwidth, 2 reconstructive oKDE compression, 3 two-stage pilot, 4 the other
// compression hierarchy (principal split <-> centroid linkage), 5 the shared low-sample kernel.
ConceptLearnerOptions BenchOptions(int variant) {
  ConceptLearnerOptions o;
  if (variant == 1) o.kde.bandwidth_method = BandwidthMethod::kExact;
  if (variant == 2) o.discriminative = false;
  if (variant == 3) o.kde.bandwidth_pilot = BandwidthPilot::kTwoStage;
  if (variant == 4)
    o.kde.compression_hierarchy =
        o.kde.compression_hierarchy == CompressionHierarchy::kPrincipalSplit
            ? CompressionHierarchy::kCentroidLinkage
            : CompressionHierarchy::kPrincipalSplit;
  if (variant == 5) o.kde.low_sample_shared_kernel = true;
  return o;
}

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double Sd(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size() - 1)) : 0.0;
}

// The data set at `path`, or nullopt after SkipWithError.
std::optional<Dataset> Load(benchmark::State& state, const std::string& path) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("data absent: " + path).c_str());
    return std::nullopt;
  }
  Result<Dataset> data = ReadCsvDataset(path);
  if (!data.ok()) {
    state.SkipWithError(data.error().ToString().c_str());
    return std::nullopt;
  }
  return std::move(data).value();
}

// The streaming protocol over `seeds` seeds with the batch baselines on the same split and
// features (CV batch KDE and Gaussian naive Bayes; with `nearest`, 1-NN and 5-NN too).
void StreamBench(benchmark::State& state, const Dataset& data, const ConceptLearnerOptions& opts,
                 int seeds, int pca_dims, bool nearest) {
  for (auto _ : state) {
    std::vector<double> acc, acc_u, unk, batch, gnb, nn1, nn5, all_us, wall_us;
    double comps = 0.0;
    for (int seed = 0; seed < seeds; ++seed) {
      StreamOptions so;
      so.seed = static_cast<std::uint64_t>(seed);
      so.pca_dims = pca_dims;
      Result<StreamResult> r = RunStream(opts, data, so);
      if (!r.ok()) {
        state.SkipWithError(r.error().ToString().c_str());
        return;
      }
      acc.push_back(r->accuracy);
      acc_u.push_back(r->accuracy_with_unknown);
      unk.push_back(r->unknown_rate);
      all_us.insert(all_us.end(), r->update_us.begin(), r->update_us.end());
      wall_us.insert(wall_us.end(), r->update_wall_us.begin(), r->update_wall_us.end());
      comps += std::accumulate(r->components.begin(), r->components.end(), 0.0) /
               static_cast<double>(r->components.size());
      const Split split = StratifiedSplit(data.y, 0.5, so.seed);
      const std::vector<Eigen::VectorXd> xs = PrepareFeatures(data, split, so);
      const int k = static_cast<int>(data.class_names.size());
      batch.push_back(BatchKdeAccuracy(xs, data.y, split, k, so.seed));
      gnb.push_back(GaussianNbAccuracy(xs, data.y, split, k));
      if (nearest) {
        nn1.push_back(NearestNeighbourAccuracy(xs, data.y, split, k, 1));
        nn5.push_back(NearestNeighbourAccuracy(xs, data.y, split, k, 5));
      }
    }
    state.counters["accuracy"] = Mean(acc);
    state.counters["accuracy_sd"] = Sd(acc);
    state.counters["acc_with_unknown"] = Mean(acc_u);
    state.counters["unknown_rate"] = Mean(unk);
    state.counters["batch_kde_acc"] = Mean(batch);
    state.counters["gnb_acc"] = Mean(gnb);
    if (nearest) {
      state.counters["nn1_acc"] = Mean(nn1);
      state.counters["nn5_acc"] = Mean(nn5);
    }
    state.counters["components_per_class"] = comps / seeds;
    state.counters["median_update_us"] = Median(all_us);
    state.counters["mean_update_us"] = Mean(all_us);
    state.counters["median_update_wall_us"] = Median(wall_us);
    state.counters["dim"] = pca_dims > 0 ? pca_dims : data.dim();
  }
}

void BM_Uci_OnlineKde(benchmark::State& state) {
  const std::optional<Dataset> data = Load(
      state,
      std::string(CURIO_FIXTURES_DIR) + "/uci/" + kSets[static_cast<std::size_t>(state.range(0))]);
  if (data) StreamBench(state, *data, BenchOptions(static_cast<int>(state.range(1))), kSeeds, 0, false);
}
// Args: data set (0 iris, 1 wine, 2 breast cancer), variant (see BenchOptions).
BENCHMARK(BM_Uci_OnlineKde)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3, 4, 5}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Few-shot curve (1, 2, 3, 5, 10 labelled samples per class, 5 seeds): accuracy and how often
// "unknown" wins; written as kde_fewshot_<set>.csv in the working directory. Args: data set,
// learner (0 defaults; for the wine dip analysis in docs/kde.md: 1 low-sample prior nu = d instead
// of 1, 2 no low-sample prior, 3 null-space regulariser 0.2 as George, 4 the shared low-sample
// kernel while a model has fewer samples than dimensions).
void BM_FewShot_Uci(benchmark::State& state) {
  const std::string name = kSets[static_cast<std::size_t>(state.range(0))];
  const std::optional<Dataset> data = Load(state, std::string(CURIO_FIXTURES_DIR) + "/uci/" + name);
  if (!data) return;
  ConceptLearnerOptions opts;
  if (state.range(1) == 1) opts.kde.low_sample_prior = data->dim();
  if (state.range(1) == 2) opts.kde.low_sample_prior = 0.0;
  if (state.range(1) == 3) opts.kde.null_regularizer = 0.2;
  if (state.range(1) == 4) opts.kde.low_sample_shared_kernel = true;
  for (auto _ : state) {
    std::string csv = "shots_per_class,seed,accuracy,accuracy_with_unknown,unknown_rate\n";
    for (int k : {1, 2, 3, 5, 10}) {
      double acc = 0.0, unk = 0.0;
      for (int seed = 0; seed < kSeeds; ++seed) {
        StreamOptions so;
        so.seed = static_cast<std::uint64_t>(seed);
        so.max_per_class = k;
        const Result<StreamResult> r = RunStream(opts, *data, so);
        if (!r.ok()) {
          state.SkipWithError(r.error().ToString().c_str());
          return;
        }
        csv += fmt::format("{},{},{:.6f},{:.6f},{:.6f}\n",
                           k,
                           seed,
                           r->accuracy,
                           r->accuracy_with_unknown,
                           r->unknown_rate);
        acc += r->accuracy;
        unk += r->unknown_rate;
      }
      state.counters[fmt::format("acc_{}", k)] = acc / kSeeds;
      state.counters[fmt::format("unknown_{}", k)] = unk / kSeeds;
    }
    const std::string out =
        state.range(1) == 0 ? "kde_fewshot_" + name : fmt::format("kde_fewshot_v{}_{}", state.range(1), name);
    if (Status st = WriteFileAtomically(out, csv); !st.ok())
      state.SkipWithError(st.ToString().c_str());
  }
}
BENCHMARK(BM_FewShot_Uci)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3, 4}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// A further real data set, not in the fixtures: scikit-learn's digits (python3-sklearn, 1797 8x8
// images, d = 64, 10 classes), same protocol (stratified 50/50, z-scored on the training half, one
// sample at a time), optionally projected onto the first k principal components of the training
// half (Args: k, 0 = all 64 pixels; seeds). Batch baselines on the same features in the same run:
// CV batch KDE, Gaussian naive Bayes, 1-NN and 5-NN.
void BM_Digits_OnlineKde(benchmark::State& state) {
  const std::optional<Dataset> data =
      Load(state, "/usr/lib/python3/dist-packages/sklearn/datasets/data/digits.csv.gz");
  if (data)
    StreamBench(state, *data, {}, static_cast<int>(state.range(1)),
                static_cast<int>(state.range(0)), true);
}
BENCHMARK(BM_Digits_OnlineKde)
    ->Args({16, 5})
    ->Args({32, 5})
    ->Args({0, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// One OnlineKde update on a stream from a standard normal in d dimensions (after 200 warm-up
// points), exact and diagonal bandwidth.
void BM_OnlineKde_Update(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  OnlineKdeOptions o = ConceptLearnerOptions::GeorgeKdeOptions();
  o.bandwidth_method = state.range(1) == 0 ? BandwidthMethod::kExact : BandwidthMethod::kDiagonal;
  OnlineKde kde = std::move(OnlineKde::Create(o, d)).value();
  Rng rng(1);
  auto draw = [&]() {
    Eigen::VectorXd x(d);
    for (int i = 0; i < d; ++i) x(i) = rng.Normal();
    return x;
  };
  for (int i = 0; i < 200; ++i) (void)kde.Update(draw());
  for (auto _ : state) {
    const Eigen::VectorXd x = draw();
    benchmark::DoNotOptimize(kde.Update(x));
  }
  state.counters["components"] = kde.num_components();
}
BENCHMARK(BM_OnlineKde_Update)
    ->ArgsProduct({{2, 4, 13, 30}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace curio::kde

BENCHMARK_MAIN();
