// SPDX-License-Identifier: MIT
// Speed of the session layer: rendering one simulated Kinect frame (issue target <= 20 ms), and
// `curio run`'s open loop on a recording with a frame every tick — perception (plane pop-out,
// SOIs, base-frame tracking, features) per frame with and without GrabCut refinement, and the
// whole replay (perception + agent) per recorded frame, to compare with the 33.3 ms that a 30 Hz
// recording allows. Medians over repetitions; the recording is simulated once (seed 1).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "curio/agent/agent.h"
#include "curio/agent/kde_models.h"
#include "curio/core/rng.h"
#include "curio/session/replay.h"
#include "curio/session/simulate.h"
#include "curio/session/world.h"
#ifdef CURIO_AGENT_HAVE_DIALOGUE
#include "curio/agent/dialogue_interpreter.h"
#endif

namespace curio::session {
namespace {

namespace fs = std::filesystem;

Scene ThreeObjects() {
  Scene s;
  const auto place = [&](const std::string& id, const char* type, double x, double y) {
    PlacedObject o;
    o.id = id;
    o.model = *FindModel(type);
    o.xy = {x, y};
    s.objects.push_back(o);
  };
  place("o1", "coke can", 0.75, 0.1);
  place("o2", "mug", 0.7, -0.12);
  place("o3", "tea box", 0.9, 0.0);
  return s;
}

void BM_Render_Frame(benchmark::State& state) {
  const Scene scene = ThreeObjects();
  Camera cam;
  cam.view = cam.LookAt({0.75, 0.0, 0.05});
  Renderer r;
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(r.Render(scene, cam, rng));
}
BENCHMARK(BM_Render_Frame)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();

/// A Table 4 session with a frame at every 0.5 s tick (made once).
const std::string& EveryTickRecording() {
  static const std::string dir = [] {
    const fs::path out = fs::temp_directory_path() / "curio_bench_session";
    SimulateOptions o;
    o.runs = 1;
    o.seed = 1;
    o.overwrite = true;
    o.world.frames_on_change_only = false;
    auto s = Simulate(o, out.string(), nullptr);
    if (!s.ok()) std::abort();
    return (out / "run_000").string();
  }();
  return dir;
}

/// Per-frame counters: wall milliseconds per recorded frame (the figure to hold against 33.3 ms).
void PerFrame(benchmark::State& state, double frames, double wall_s) {
  state.counters["frames"] = frames;
  state.counters["wall_ms_per_frame"] = frames > 0 ? 1e3 * wall_s / frames : 0.0;
}

// Perception of every recorded frame as curio run does it (load PNGs, back-project, attention,
// tracking, features): one iteration replays the whole recording without an agent.
void Perceive(benchmark::State& state, bool refine) {
  ReplayOptions o;
  o.attention.refine_masks = refine;
  o.tail = 0;
  double frames = 0, wall = 0;
  for (auto _ : state) {
    auto world = ReplayWorld::Open(EveryTickRecording(), o);
    if (!world.ok()) {
      state.SkipWithError(world.status().ToString().c_str());
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (!world->Finished()) benchmark::DoNotOptimize(world->Observe());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    frames += static_cast<double>(world->stats().frames);
  }
  PerFrame(state, frames, wall);
}
void BM_Perceive_NoGrabCut(benchmark::State& s) { Perceive(s, false); }
void BM_Perceive_GrabCut(benchmark::State& s) { Perceive(s, true); }
BENCHMARK(BM_Perceive_NoGrabCut)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly();
BENCHMARK(BM_Perceive_GrabCut)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly();

// The whole open loop of curio run (perception + agent cycles) over the recording; ms per
// recorded frame and the real-time factor (recording seconds per wall second).
void BM_Run_WholeRecording(benchmark::State& state) {
  double frames = 0, seconds = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto world = ReplayWorld::Open(EveryTickRecording(), {});
    if (!world.ok()) {
      state.SkipWithError(world.status().ToString().c_str());
      return;
    }
#ifdef CURIO_AGENT_HAVE_DIALOGUE
    auto interpreter = agent::DialogueInterpreter::Create();
    if (!interpreter.ok()) {
      state.SkipWithError("no interpreter");
      return;
    }
    auto robot = agent::Agent::Create({}, std::make_unique<agent::KdeModels>(), std::move(*interpreter));
    if (!robot.ok()) {
      state.SkipWithError(robot.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(robot->Run(*world, [](const agent::TraceRecord&) {}));
#endif
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    frames += static_cast<double>(world->stats().frames);
    seconds = world->Now();
  }
  PerFrame(state, frames, wall);
  state.counters["recording_s"] = seconds;
}
BENCHMARK(BM_Run_WholeRecording)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly();

}  // namespace
}  // namespace curio::session

BENCHMARK_MAIN();
