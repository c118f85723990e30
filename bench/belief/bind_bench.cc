// SPDX-License-Identifier: MIT
// Binding benchmark (issue 7): generated scenes of 3-6 objects with noisy colour and shape
// posteriors, 1-2 attribute references to a known true referent, fixed seeds. `--eval` prints
// top-1 accuracy, Brier score and ambiguity-flag rate of the MLN (George weights and weights
// learned from confirmed references), fuzzy-signature and naive binders side by side, and the
// exact vs MC-SAT difference; the Google Benchmark cases time one resolution per binder.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "curio/belief/mln_binder.h"
#include "curio/core/json.h"
#include "curio/core/rng.h"
#include "curio/core/timer.h"

namespace curio::belief {
namespace {

const std::vector<std::string> kColours = {"red", "green", "blue", "yellow"};
const std::vector<std::string> kShapes = {"compact", "elongated"};

/// The noisy recogniser: logits kappa·[v = seen] + sigma·N(0,1), softmax; with probability
/// `confusion` the recogniser "sees" a wrong value (an overconfident mistake, as concept models
/// trained on few samples make).
struct GeneratorOptions {
  double kappa = 2.5;
  double sigma = 1.0;
  double confusion = 0.1;
};

struct Case {
  Scene scene;
  ReferringExpression expression;
  std::string referent;
};

Distribution Recognise(Rng& rng, const std::vector<std::string>& values, std::size_t truth,
                       const GeneratorOptions& g) {
  std::size_t seen = truth;
  if (rng.Bernoulli(g.confusion)) {
    seen = static_cast<std::size_t>(rng.UniformInt(values.size() - 1));
    if (seen >= truth) ++seen;
  }
  std::vector<double> l(values.size());
  double mx = -1e300;
  for (std::size_t v = 0; v < values.size(); ++v) {
    l[v] = (v == seen ? g.kappa : 0.0) + g.sigma * rng.Normal();
    mx = std::max(mx, l[v]);
  }
  double z = 0.0;
  for (double& x : l) z += (x = std::exp(x - mx));
  Distribution d;
  for (std::size_t v = 0; v < values.size(); ++v) d[values[v]] = l[v] / z;
  return d;
}

Case Generate(Rng& rng, int n, const GeneratorOptions& g) {
  Case c;
  c.scene.features = {{"colour", kColours}, {"shape", kShapes}};
  std::vector<std::pair<std::size_t, std::size_t>> truth;
  for (int i = 0; i < n; ++i) {
    SceneObject o;
    o.id = fmt::format("o{}", i + 1);
    const auto colour = static_cast<std::size_t>(rng.UniformInt(kColours.size()));
    const auto shape = static_cast<std::size_t>(rng.UniformInt(kShapes.size()));
    truth.emplace_back(colour, shape);
    o.posteriors["colour"] = Recognise(rng, kColours, colour, g);
    o.posteriors["shape"] = Recognise(rng, kShapes, shape, g);
    c.scene.objects.push_back(std::move(o));
  }
  const auto r = static_cast<std::size_t>(rng.UniformInt(static_cast<std::uint64_t>(n)));
  c.referent = c.scene.objects[r].id;
  const auto kind = rng.UniformInt(3);  // colour, shape, or both
  if (kind != 1) c.expression.constraints.push_back({"colour", kColours[truth[r].first]});
  if (kind != 0) c.expression.constraints.push_back({"shape", kShapes[truth[r].second]});
  for (const auto& k : c.expression.constraints)
    c.expression.text += (c.expression.text.empty() ? "the " : " ") + k.value;
  return c;
}

std::vector<Case> Cases(std::uint64_t seed, int count, const GeneratorOptions& g) {
  Rng rng(seed);
  std::vector<Case> out;
  for (int k = 0; k < count; ++k)
    out.push_back(Generate(rng, 3 + static_cast<int>(rng.UniformInt(4)), g));
  return out;
}

struct Score {
  int cases = 0, correct = 0, ambiguous = 0, no_referent = 0;
  double brier = 0.0;
  double log_loss = 0.0;  // -ln P(true referent), P floored at 1e-12
  std::vector<double> seconds;
  void Add(const Case& c, const BindingResult& r) {
    ++cases;
    double best = -1.0;
    std::string top;
    for (const SceneObject& o : c.scene.objects) {
      const double p = r.Probability(o.id);
      if (p > best) best = p, top = o.id;
      const double y = o.id == c.referent ? 1.0 : 0.0;
      brier += (p - y) * (p - y);
      if (y == 1.0) log_loss -= std::log(std::max(p, 1e-12));
    }
    if (r.outcome != Outcome::kNoReferent && top == c.referent) ++correct;
    if (r.outcome == Outcome::kAmbiguous) ++ambiguous;
    if (r.outcome == Outcome::kNoReferent) ++no_referent;
    seconds.push_back(r.summary.seconds);
  }
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The starting point of learning: the naive product in the MLN's terms (w = 0, so a non-referent
// contributes nothing; e^-u(v,a) = 1 for v = a and e^-3 otherwise, so a referent contributes
// about P(value = a); prior scale 1). George's +1/-2 start is far from the optimum.
BindingWeights NaiveStart() {
  BindingWeights w;
  for (const auto* values : {&kColours, &kShapes}) {
    const std::string f = values == &kColours ? "colour" : "shape";
    for (const auto& v : *values)
      for (const auto& a : *values) {
        w.pairs[{f, v, a}] = 0.0;
        w.negative_pairs[{f, v, a}] = v == a ? 0.0 : 3.0;
      }
  }
  return w;
}

int Evaluate(int count, const std::string& json_path, bool mcsat) {
  const GeneratorOptions gen;
  // Weights learned from 600 confirmed references of an independent seed.
  const std::vector<Case> train = Cases(2026, 600, gen);
  std::vector<ConfirmedReference> examples;
  for (const Case& c : train) examples.push_back({c.scene, c.expression, c.referent});
  WeightLearningSummary ls;
  Timer learn_timer;
  WeightLearningOptions lo;
  lo.iterations = 300;
  lo.learning_rate = 2.0;
  auto learned = LearnBindingWeights({}, lo, examples, NaiveStart(), &ls);
  if (!learned.ok()) {
    fmt::print(stderr, "learning failed: {}\n", learned.status().ToString());
    return 1;
  }
  const double learn_s = learn_timer.ElapsedSeconds();
  const std::vector<Case> test = Cases(7, count, gen);
  MlnBinder george;
  MlnBinder mln({}, *learned);
  FuzzySignatureBinder fuzzy;
  NaiveBinder naive;
  const std::vector<std::pair<std::string, const Binder*>> binders = {
      {"mln (learned weights)", &mln},
      {"mln (George +1/-2)", &george},
      {"fuzzy signature", &fuzzy},
      {"naive product", &naive}};
  std::vector<Score> scores(binders.size());
  std::vector<Score> six(binders.size());
  for (const Case& c : test)
    for (std::size_t b = 0; b < binders.size(); ++b) {
      auto r = binders[b].second->Bind(c.scene, c.expression);
      if (!r.ok()) {
        fmt::print(stderr, "{}: {}\n", binders[b].first, r.status().ToString());
        return 1;
      }
      scores[b].Add(c, *r);
      if (c.scene.objects.size() == 6) six[b].Add(c, *r);
    }
  fmt::print("binding benchmark: {} cases (seed 7), 3-6 objects, 1-2 constraints; learned on 600 "
             "cases (seed 2026) in {:.1f} s, mean log-lik {:.4f} -> {:.4f}\n",
             count, learn_s, ls.initial_log_likelihood, ls.final_log_likelihood);
  fmt::print("recogniser: kappa {}, sigma {}, confusion {}\n", gen.kappa, gen.sigma,
             gen.confusion);
  fmt::print("learned prior scales:");
  for (const auto& [f, a] : learned->prior_scale) fmt::print(" {} {:.3f}", f, a);
  fmt::print("\n");
  fmt::print("{:<24} {:>9} {:>9} {:>9} {:>10} {:>11} {:>16}\n", "binder", "top-1", "Brier",
             "log-loss", "ambiguous", "no-referent", "median µs (n=6)");
  json::OrderedJson j;
  j["cases"] = count;
  j["seed"] = 7;
  j["train_seed"] = 2026;
  j["learned_weights"] = ToJson(*learned);
  for (std::size_t b = 0; b < binders.size(); ++b) {
    const Score& s = scores[b];
    const double acc = static_cast<double>(s.correct) / s.cases;
    const double brier = s.brier / s.cases;
    const double log_loss = s.log_loss / s.cases;
    const double amb = static_cast<double>(s.ambiguous) / s.cases;
    const double none = static_cast<double>(s.no_referent) / s.cases;
    const double med = Median(six[b].seconds) * 1e6;
    fmt::print("{:<24} {:>9.4f} {:>9.4f} {:>9.4f} {:>10.4f} {:>11.4f} {:>16.1f}\n",
               binders[b].first, acc, brier, log_loss, amb, none, med);
    j["binders"].push_back({{"binder", binders[b].first},
                            {"top1_accuracy", acc},
                            {"brier", brier},
                            {"log_loss", log_loss},
                            {"ambiguity_rate", amb},
                            {"no_referent_rate", none},
                            {"median_seconds_6_objects", Median(six[b].seconds)}});
  }
  // Exact vs MC-SAT on the first 200 cases (George's 1000 samples after 200 burn-in, and more).
  for (int samples : {1000, 10000}) {
    if (!mcsat) break;
    MlnBinderOptions o;
    o.samples = samples;
    o.burn_in = 200;
    o.seed = 11;
    MlnBinder sampler(o, *learned);
    double max_diff = 0.0, sum_diff = 0.0;
    int n = 0, failures = 0, over = 0, worst = -1;
    std::vector<double> secs;
    for (int k = 0; k < std::min(count, 200); ++k) {
      const Case& c = test[static_cast<std::size_t>(k)];
      auto e = sampler.Bind(c.scene, c.expression, MlnInference::kExact);
      auto m = sampler.Bind(c.scene, c.expression, MlnInference::kMcSat);
      if (!e.ok() || !m.ok()) {
        ++failures;
        continue;
      }
      secs.push_back(m->summary.seconds);
      bool case_over = false;
      for (const SceneObject& obj : c.scene.objects) {
        const double d = std::abs(e->Probability(obj.id) - m->Probability(obj.id));
        if (d > max_diff) max_diff = d, worst = k;
        case_over = case_over || d > 0.01;
        sum_diff += d;
        ++n;
      }
      over += case_over ? 1 : 0;
    }
    fmt::print("exact vs MC-SAT ({} samples, 200 burn-in), 200 cases: mean |dP| {:.4f}, max |dP| "
               "{:.4f}, median MC-SAT time {:.2f} ms, failures {}\n",
               samples, n ? sum_diff / n : 0.0, max_diff, Median(secs) * 1e3, failures);
    if (worst >= 0) {
      const Case& c = test[static_cast<std::size_t>(worst)];
      fmt::print("  cases with some |dP| > 0.01: {}; worst: case {} ({} objects, \"{}\")\n", over,
                 worst, c.scene.objects.size(), c.expression.text);
    }
    j["mcsat"].push_back({{"samples", samples},
                          {"mean_abs_diff", n ? sum_diff / n : 0.0},
                          {"max_abs_diff", max_diff},
                          {"cases_over_0_01", over},
                          {"failures", failures}});
  }
  if (!json_path.empty()) {
    Status s = json::WriteAtomically(json_path, j);
    if (!s.ok()) {
      fmt::print(stderr, "{}\n", s.ToString());
      return 1;
    }
  }
  return 0;
}

// MC-SAT settings against exact on the first `count` test cases (George weights): samples x
// gibbs_sweeps x walk_sweeps, to see where the sampler's error comes from.
int McSatGrid(int count) {
  const std::vector<Case> test = Cases(7, count, {});
  MlnBinder exact;
  int worst = -1;
  double worst_d = 0.0;
  for (int samples : {10000, 40000}) {
    MlnBinderOptions o;
    o.samples = samples;
    o.burn_in = 200;
    o.seed = 11;
    MlnBinder sampler(o);
    double max_diff = 0.0, sum_diff = 0.0;
    int n = 0;
    for (int k = 0; k < count; ++k) {
      if (samples > 10000 && k != worst) continue;
      const Case& c = test[static_cast<std::size_t>(k)];
      auto e = exact.Bind(c.scene, c.expression, MlnInference::kExact);
      auto m = sampler.Bind(c.scene, c.expression, MlnInference::kMcSat);
      if (!e.ok() || !m.ok()) return 1;
      for (const SceneObject& obj : c.scene.objects) {
        const double d = std::abs(e->Probability(obj.id) - m->Probability(obj.id));
        if (samples > 10000)
          fmt::print("  {} exact {:.4f} mc-sat {:.4f}\n", obj.id, e->Probability(obj.id),
                     m->Probability(obj.id));
        if (d > max_diff) max_diff = d;
        if (samples == 10000 && d > worst_d) worst_d = d, worst = k;
        sum_diff += d;
        ++n;
      }
    }
    fmt::print("samples {}: mean |dP| {:.4f}, max {:.4f} (worst case {})\n", samples,
               sum_diff / n, max_diff, worst);
    std::fflush(stdout);
  }
  return 0;
}

// Timing: one resolution with 6 objects and two constraints.
Case SixObjects() {
  Rng rng(99);
  Case c = Generate(rng, 6, {});
  c.expression.constraints = {{"colour", "blue"}, {"shape", "elongated"}};
  return c;
}

template <typename B>
void Run(benchmark::State& state, const B& binder, MlnInference method = MlnInference::kAuto) {
  const Case c = SixObjects();
  for (auto _ : state) {
    Result<BindingResult> r = [&] {
      if constexpr (std::is_same_v<B, MlnBinder>) return binder.Bind(c.scene, c.expression, method);
      else return binder.Bind(c.scene, c.expression);
    }();
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
    benchmark::DoNotOptimize(r);
  }
}

void BM_Bind_MlnExact(benchmark::State& state) { Run(state, MlnBinder(), MlnInference::kExact); }
void BM_Bind_MlnMcSat(benchmark::State& state) { Run(state, MlnBinder(), MlnInference::kMcSat); }
void BM_Bind_Fuzzy(benchmark::State& state) { Run(state, FuzzySignatureBinder()); }
void BM_Bind_Naive(benchmark::State& state) { Run(state, NaiveBinder()); }
BENCHMARK(BM_Bind_MlnExact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bind_MlnMcSat)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bind_Fuzzy)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bind_Naive)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace curio::belief

int main(int argc, char** argv) {
  int eval = 0;
  bool mcsat = true;
  std::string json_path;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--eval=", 7) == 0) {
      eval = std::atoi(argv[i] + 7);
    } else if (std::strcmp(argv[i], "--eval") == 0) {
      eval = 10000;
    } else if (std::strcmp(argv[i], "--no-mcsat") == 0) {
      mcsat = false;
    } else if (std::strncmp(argv[i], "--mcsat-grid=", 13) == 0) {
      return curio::belief::McSatGrid(std::atoi(argv[i] + 13));
    } else if (std::strncmp(argv[i], "--eval-json=", 12) == 0) {
      json_path = argv[i] + 12;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (eval > 0) return curio::belief::Evaluate(eval, json_path, mcsat);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
