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
// 1 exact bandwidth, 2 reconstructive oKDE compression, 3 two-stage pilot.
ConceptLearnerOptions BenchOptions(int variant) {
  ConceptLearnerOptions o;
  if (variant == 1) o.kde.bandwidth_method = BandwidthMethod::kExact;
  if (variant == 2) o.discriminative = false;
  if (variant == 3) o.kde.bandwidth_pilot = BandwidthPilot::kTwoStage;
  return o;
}

void BM_Uci_OnlineKde(benchmark::State& state) {
  const std::string path =
      std::string(CURIO_FIXTURES_DIR) + "/uci/" + kSets[static_cast<std::size_t>(state.range(0))];
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("fixtures absent: " + path).c_str());
    return;
  }
  Result<Dataset> data = ReadCsvDataset(path);
  if (!data.ok()) {
    state.SkipWithError(data.error().ToString().c_str());
    return;
  }
  const ConceptLearnerOptions opts = BenchOptions(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    std::vector<double> acc, acc_u, unk, batch, gnb, all_us, wall_us;
    double comps = 0.0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      StreamOptions so;
      so.seed = static_cast<std::uint64_t>(seed);
      Result<StreamResult> r = RunStream(opts, *data, so);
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
      // Batch baselines on the same split and standardisation.
      const Split split = StratifiedSplit(data->y, 0.5, so.seed);
      const Standardizer z = Standardizer::Fit(*data, split.train);
      std::vector<Eigen::VectorXd> xs;
      for (const Eigen::VectorXd& x : data->x) xs.push_back(z.Apply(x));
      const int k = static_cast<int>(data->class_names.size());
      batch.push_back(BatchKdeAccuracy(xs, data->y, split, k, so.seed));
      gnb.push_back(GaussianNbAccuracy(xs, data->y, split, k));
    }
    auto mean = [](const std::vector<double>& v) {
      return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    };
    auto sd = [&](const std::vector<double>& v) {
      const double m = mean(v);
      double s = 0.0;
      for (double x : v) s += (x - m) * (x - m);
      return std::sqrt(s / static_cast<double>(v.size() - 1));
    };
    state.counters["accuracy"] = mean(acc);
    state.counters["accuracy_sd"] = sd(acc);
    state.counters["acc_with_unknown"] = mean(acc_u);
    state.counters["unknown_rate"] = mean(unk);
    state.counters["batch_kde_acc"] = mean(batch);
    state.counters["gnb_acc"] = mean(gnb);
    state.counters["components_per_class"] = comps / kSeeds;
    state.counters["median_update_us"] = Median(all_us);
    state.counters["mean_update_us"] = mean(all_us);
    state.counters["median_update_wall_us"] = Median(wall_us);
    state.counters["dim"] = data->dim();
  }
}
// Args: data set (0 iris, 1 wine, 2 breast cancer), variant (see BenchOptions).
BENCHMARK(BM_Uci_OnlineKde)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Few-shot curve (1, 2, 3, 5, 10 labelled samples per class, 5 seeds): accuracy and how often
// "unknown" wins; written as kde_fewshot_<set>.csv in the working directory.
void BM_FewShot_Uci(benchmark::State& state) {
  const std::string name = kSets[static_cast<std::size_t>(state.range(0))];
  const std::string path = std::string(CURIO_FIXTURES_DIR) + "/uci/" + name;
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("fixtures absent: " + path).c_str());
    return;
  }
  const Result<Dataset> data = ReadCsvDataset(path);
  if (!data.ok()) {
    state.SkipWithError(data.error().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    std::string csv = "shots_per_class,seed,accuracy,accuracy_with_unknown,unknown_rate\n";
    for (int k : {1, 2, 3, 5, 10}) {
      double acc = 0.0, unk = 0.0;
      for (int seed = 0; seed < kSeeds; ++seed) {
        StreamOptions so;
        so.seed = static_cast<std::uint64_t>(seed);
        so.max_per_class = k;
        const Result<StreamResult> r = RunStream({}, *data, so);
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
    const std::string out = "kde_fewshot_" + name;
    if (Status st = WriteFileAtomically(out, csv); !st.ok())
      state.SkipWithError(st.ToString().c_str());
  }
}
BENCHMARK(BM_FewShot_Uci)->DenseRange(0, 2)->Iterations(1)->Unit(benchmark::kMillisecond);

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
