// SPDX-License-Identifier: MIT
// curio::mln benchmarks (docs/mln.md §Figures):
//  * BM_BindingExact/<objects>: one binding query (referent among N objects, exactly-one block)
//    by exact enumeration on a grounded engine; BM_BindingMcSat is the sampling baseline.
//  * BM_CseGround / BM_CseMcSat / BM_CseGibbs: Tuffy's UW-CSE sample, query advisedBy,
//    1000 samples + 100 burn-in; counters: ground/sample seconds, peak RSS.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <time.h>

#include <filesystem>
#include <sstream>

#include "curio/mln/engine.h"

namespace curio::mln {
namespace {

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

Engine BindingEngine(int objects) {
  std::ostringstream mln, db;
  mln << "obj = {";
  for (int i = 1; i <= objects; ++i) mln << (i > 1 ? "," : "") << "O" << i;
  mln << "}\nprop = {Red, Blue, Green, Compact, Elongated}\nHasProp(obj, prop)\nMentioned(prop)\n"
         "RefersTo(obj!)\n1.5 Mentioned(p) ^ HasProp(o,p) => RefersTo(o)\n"
         "1.0 Mentioned(p) ^ !HasProp(o,p) => !RefersTo(o)\n";
  db << "Mentioned(Red)\nMentioned(Compact)\n";
  const char* props[] = {"Red", "Blue", "Green", "Compact", "Elongated"};
  for (int i = 1; i <= objects; ++i) db << "HasProp(O" << i << "," << props[i % 3] << ")\nHasProp(O" << i << "," << props[3 + i % 2] << ")\n";
  EngineOptions eo;
  eo.query_predicates = {"RefersTo"};
  eo.dynamic_predicates = {"HasProp", "Mentioned"};
  auto e = Engine::FromText(mln.str(), db.str(), eo);
  CURIO_CHECK(e.ok()) << e.status();
  return std::move(e).value();
}

void BM_BindingExact(benchmark::State& state) {
  Engine e = BindingEngine(static_cast<int>(state.range(0)));
  InferenceOptions o;
  o.method = Method::kExact;
  bool flip = false;
  for (auto _ : state) {
    // an evidence change each query, as in the online loop
    CURIO_CHECK(e.SetEvidence("HasProp(O1,Red)", flip).ok());
    flip = !flip;
    auto r = e.Query(o);
    CURIO_CHECK(r.ok()) << r.status();
    benchmark::DoNotOptimize(r->front().probability);
  }
  state.counters["groundings"] = e.groundings();
}
BENCHMARK(BM_BindingExact)->Arg(3)->Arg(6)->Arg(12)->Unit(benchmark::kMicrosecond);

void BM_BindingMcSat(benchmark::State& state) {
  Engine e = BindingEngine(static_cast<int>(state.range(0)));
  InferenceOptions o;
  o.method = Method::kMcSat;
  o.samples = 1000;
  o.burn_in = 100;
  for (auto _ : state) {
    auto r = e.Query(o);
    CURIO_CHECK(r.ok()) << r.status();
    benchmark::DoNotOptimize(r->front().probability);
  }
}
BENCHMARK(BM_BindingMcSat)->Arg(6)->Unit(benchmark::kMicrosecond);

const std::string kCse = std::string(CURIO_FIXTURES_DIR) + "/mln/tuffy/cse";

struct Cse {
  Mln mln;
  Database db;
  GroundingOptions g;
};

bool LoadCse(Cse& c, benchmark::State& state) {
  if (!std::filesystem::exists(kCse + "/prog.mln")) {
    state.SkipWithError("fixtures absent");
    return false;
  }
  CURIO_CHECK(c.mln.ParseFile(kCse + "/prog.mln").ok());
  CURIO_CHECK(c.db.ParseFile(c.mln, kCse + "/evidence.db").ok());
  c.g.query_predicates = {c.mln.FindPredicate("advisedBy")};
  return true;
}

void BM_CseGround(benchmark::State& state) {
  Cse c;
  if (!LoadCse(c, state)) return;
  std::size_t clauses = 0, atoms = 0;
  for (auto _ : state) {
    auto net = Ground(c.mln, c.db, c.g);
    CURIO_CHECK(net.ok()) << net.status();
    clauses = static_cast<std::size_t>(net->num_clauses());
    atoms = static_cast<std::size_t>(net->num_atoms());
  }
  state.counters["ground_clauses"] = static_cast<double>(clauses);
  state.counters["atoms"] = static_cast<double>(atoms);
  state.counters["peak_rss_mb"] = PeakRssMb();
}
BENCHMARK(BM_CseGround)->Unit(benchmark::kMillisecond)->Iterations(3);

void CseSample(benchmark::State& state, Method method) {
  Cse c;
  if (!LoadCse(c, state)) return;
  InferenceOptions o;
  o.method = method;
  o.samples = 1000;
  o.burn_in = 100;
  double ground_s = 0, per_sample = 0, ess = 0, ground_cpu = 0, infer_cpu = 0;
  for (auto _ : state) {
    const double t0 = CpuSeconds();
    auto net = Ground(c.mln, c.db, c.g);  // end-to-end: grounding + sampling
    CURIO_CHECK(net.ok()) << net.status();
    const double t1 = CpuSeconds();
    auto m = Infer(*net, o);
    CURIO_CHECK(m.ok()) << m.status();
    const double t2 = CpuSeconds();
    ground_s = net->stats.seconds;
    per_sample = m->summary.seconds_per_sample;
    ess = m->summary.min_ess;
    ground_cpu = t1 - t0;
    infer_cpu = t2 - t1;
  }
  state.counters["ground_s"] = ground_s;
  state.counters["per_sample_ms"] = per_sample * 1e3;  // wall
  state.counters["ground_cpu_s"] = ground_cpu;
  state.counters["per_sample_cpu_ms"] = infer_cpu / (o.samples + o.burn_in) * 1e3;
  state.counters["min_ess"] = ess;
  state.counters["peak_rss_mb"] = PeakRssMb();
}
void BM_CseMcSat(benchmark::State& state) { CseSample(state, Method::kMcSat); }
void BM_CseGibbs(benchmark::State& state) { CseSample(state, Method::kGibbs); }
BENCHMARK(BM_CseMcSat)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_CseGibbs)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace curio::mln

BENCHMARK_MAIN();
