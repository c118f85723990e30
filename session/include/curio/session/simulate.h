// SPDX-License-Identifier: MIT
#pragma once

// `curio simulate --scenario table4`: runs the scripted tutor against a scripted robot that
// performs the expected robot actions of Table 4 (choosing, per seed, how it analyses each object:
// open question, polar question, autonomous update, or waiting for the tutor), and writes each run
// as a recording with truth. One seed gives byte-identical recordings.

#include <string>
#include <vector>

#include "curio/core/progress.h"
#include "curio/core/result.h"
#include "curio/session/tutor.h"
#include "curio/session/world.h"

namespace curio::session {

struct SimulateOptions {
  std::string scenario = "table4";  // the only scenario so far
  int runs = 1;                     // >= 1
  std::uint64_t seed = 0;
  double brightness_range = 20.0;   // per-run illumination A of P' = A + P drawn in [-r, r]
  double polar_correct = 0.6;       // scripted robot: probability its polar hypothesis is right
  bool overwrite = false;           // replace existing run folders
  TutorOptions tutor;
  SensorModel sensor;
  SimWorldOptions world;
  Status Validate() const;
};

struct SimulateSummary {
  std::vector<std::string> dirs;  // one recording per run
  int frames = 0;
  int utterances = 0;
  int expected_actions = 0;
  std::string Summary() const;
};

/// Writes runs 0..runs-1 to `<out_dir>/run_NNN/`.
Result<SimulateSummary> Simulate(const SimulateOptions& options, const std::string& out_dir,
                                 const ProgressFn& progress = nullptr);

}  // namespace curio::session
