// SPDX-License-Identifier: MIT
#pragma once

// Learning curves versus tutor effort (`curio eval learning`): the robot meets a stream of objects
// and after each one its recognition is measured on a fixed held-out set of views; the tutor's
// effort so far (utterances, words) is the x axis. Modes (paper §3.2, Table 5):
//   - tutor-driven: the tutor names every property of every object it shows (one utterance per
//     label); the robot learns what it is told;
//   - tutor-assisted: the robot learns autonomously when it is certain and asks (polar or open)
//     only when its models have a gap; the tutor's utterances are its answers;
//   - autonomous: the tutor never speaks; the robot learns only what it is certain of.
// This header holds the measurement and the aggregation (library logic, testable without a
// world); the closed loop itself is in cli/commands/eval.cc.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "curio/agent/agent.h"
#include "curio/core/json.h"
#include "curio/core/result.h"

namespace curio::agent {

enum class TeachingMode : std::uint8_t { kTutorDriven, kTutorAssisted, kAutonomous };
/// "tutor_driven", "tutor_assisted", "autonomous".
std::string_view TeachingModeName(TeachingMode m);
Result<TeachingMode> ParseTeachingMode(std::string_view name);

/// One held-out view: the feature vector and the true value of each concept.
struct LabelledView {
  std::map<std::string, std::vector<double>> features;
  std::map<std::string, std::string> truth;
};

/// Recognition accuracy per concept over `views`: a view is correct for concept c when the top
/// value of c is the true one and more probable than "unknown" (what the robot would answer with
/// a value). Concepts without a model score 0. InvalidArgument when `views` is empty or a view
/// lacks the features of a concept it has a truth for.
Result<std::map<std::string, double>> RecognitionAccuracy(ConceptModels& models,
                                                          const std::vector<LabelledView>& views);

/// Words in an utterance (maximal runs of letters, digits and apostrophes).
int WordCount(std::string_view text);

/// The state after `objects` objects of the stream (objects = 0: before the first).
struct CurvePoint {
  int objects = 0;
  std::int64_t utterances = 0;  // cumulative tutor utterances
  std::int64_t words = 0;       // cumulative words in them
  std::map<std::string, double> accuracy;  // per concept
  /// Mean over the concepts of `accuracy` (0 when empty).
  double MeanAccuracy() const;
};

/// One closed-loop run of one mode.
struct CurveRun {
  TeachingMode mode = TeachingMode::kTutorDriven;
  int run = 0;
  std::uint64_t seed = 0;
  std::vector<CurvePoint> points;
};

/// Median and mean over runs of one quantity.
struct Spread {
  double median = 0.0;
  double mean = 0.0;
};

struct SummaryPoint {
  int objects = 0;
  Spread utterances;
  Spread words;
  Spread accuracy;                          // of CurvePoint::MeanAccuracy
  std::map<std::string, Spread> by_concept;  // per concept accuracy
};

struct ModeSummary {
  TeachingMode mode = TeachingMode::kTutorDriven;
  int runs = 0;
  std::vector<SummaryPoint> points;
};

/// Median / mean per point over the runs of each mode (modes in enum order). InvalidArgument when
/// the runs of one mode have different lengths or objects counts.
Result<std::vector<ModeSummary>> SummariseCurves(const std::vector<CurveRun>& runs);

/// How much tutor effort a mode needs to reach `fraction` of the reference mode's final accuracy
/// (median curve): the first point whose median accuracy reaches the target.
struct EffortToReach {
  TeachingMode mode = TeachingMode::kTutorDriven;
  double fraction = 1.0;
  double target = 0.0;               // fraction x reference final median accuracy
  std::optional<int> objects;        // first point reaching it (nullopt: never)
  std::optional<double> utterances;  // median cumulative utterances there
  std::optional<double> words;
  /// utterances / the reference mode's utterances for the same target (nullopt when either is
  /// missing or the reference needed none).
  std::optional<double> ratio;
};
std::vector<EffortToReach> EffortToReachTarget(const std::vector<ModeSummary>& summary,
                                               TeachingMode reference,
                                               double fraction);

/// One row per (mode, point): mode, objects, utterances and words (median, mean), mean accuracy
/// (median, mean) and each concept's accuracy (median, mean). Fixed formatting: one input, one text.
std::string CurvesCsv(const std::vector<ModeSummary>& summary);
/// Mean recognition accuracy (median over runs) against the median cumulative tutor utterances,
/// one line per mode (core/plot.h).
Result<std::string> CurvesSvg(const std::vector<ModeSummary>& summary, const std::string& title);
json::OrderedJson ToJson(const std::vector<ModeSummary>& summary);
json::OrderedJson ToJson(const EffortToReach& e);

}  // namespace curio::agent
