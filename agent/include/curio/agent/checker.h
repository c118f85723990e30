// SPDX-License-Identifier: MIT
#pragma once

// The independent Table 5 checker (paper §4.2.4). It reads ONLY the robot records of an action
// trace (time, action, arguments, outcome; never the agent's mechanism labels) and the scenario's
// ground truth (the objects with their true colour, shape and type, and the tutor's steps of the
// Table 4 script as they happened: line, time, act, object, concept, value). From the script it
// derives which robot actions were expected where, and counts expected vs executed per mechanism
// with the script lines of Table 5:
//   attention 2;7;14 · tutor-driven 5;10;16;19 · autonomous 3,5;8,10;17,19 · tutor-assisted
//   3,5;8,10;17,19 · exploring 6;11 · non-situated 12 · answering 21 | 23,25 | 27,28,30.
// Only actions with outcome "succeeded" count as executed (George's pointing that never reported
// completion was a failure). Every failure is listed with its run, line and reason.

#include <cstdint>
#include <string>
#include <vector>

#include "curio/agent/motivation.h"
#include "curio/agent/trace.h"
#include "curio/core/json.h"
#include "curio/core/result.h"

namespace curio::agent {

struct TruthObject {
  std::string id;
  std::string colour;
  std::string shape;
  std::string type;
  /// The true value of a concept ("" for an unknown concept).
  std::string Value(const std::string& concept_name) const;
};

/// A tutor step of the Table 4 script as it happened. act: put | remove | tellThis | askValue |
/// answerPolar | answerOpen. For answers and tellThis `object` is the script's current object
/// (o_1 on line 4, ...); for askValue it is the referent, `concept_name` the concept asked and
/// `value` the referring value ("the yellow object"). answerPolar carries `polarity`.
struct TutorStep {
  int line = 0;
  double time = 0.0;
  std::string act;
  std::string object;
  std::string concept_name;
  std::string value;
  bool polarity = true;
};

struct ScenarioTruth {
  std::string scenario = "table4";
  int run = 0;
  std::uint64_t seed = 0;
  std::vector<TruthObject> objects;
  std::vector<TutorStep> tutor;  // in time order
  const TruthObject* Find(const std::string& id) const;
};

/// JSON form (docs/formats.md "## agent": scenario truth).
json::OrderedJson ToJson(const ScenarioTruth& truth);
Result<ScenarioTruth> ParseScenarioTruth(const json::Json& j, const std::string& file);
Result<ScenarioTruth> ReadScenarioTruth(const std::string& path);

/// One row of Table 5.
struct Table5Row {
  Mechanism mechanism = Mechanism::kNone;
  std::string name;   // as printed in the paper
  std::string lines;  // "2;7;14"
  int expected = 0;
  int executed = 0;
  int paper_expected = 0;
  int paper_executed = 0;
  std::vector<std::string> failures;  // "run 3 line 27: no point(o2) after the question"
};

struct Table5Report {
  std::vector<Table5Row> rows;  // the nine rows in paper order
  int runs = 0;
  int answers_correct = 0;  // answerValue with the true value (recognition quality, extra)
  int answers_given = 0;
  int TotalExpected() const;
  int TotalExecuted() const;
  /// Markdown table with the paper's numbers beside curio's.
  std::string Markdown() const;
  json::OrderedJson ToJson() const;
  /// Adds another report's counts (a further run).
  void Add(const Table5Report& other);
};

/// An empty report with the nine rows and the paper's figures (George: 151 of 155).
Table5Report EmptyTable5();

/// Checks one run.
Table5Report CheckTable5(const std::vector<TraceRecord>& trace, const ScenarioTruth& truth);

}  // namespace curio::agent
