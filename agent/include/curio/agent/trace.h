// SPDX-License-Identifier: MIT
#pragma once

// The action trace: one JSON object per line (docs/formats.md "## agent"), in time order:
//   {"t":12.345,"kind":"robot","mechanism":"tutor_assisted","action":"askThisOpen",
//    "args":{"object":"o1","concept":"colour"},"outcome":"succeeded","motive":"learn:o1:colour",
//    "utterance":"What colour is this object?"}
//   {"t":14.000,"kind":"tutor","line":4,"text":"It is red."}
// learnView records add "completeness_before" / "completeness_after" (4 decimals) to args.
// Keys are written in a fixed order and times with millisecond precision, so one run gives one
// byte sequence. The Table 5 checker reads only the robot records' time, action, args and
// outcome (and never the mechanism, which is the agent's opinion of itself).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "curio/agent/world.h"
#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::agent {

struct TraceRecord {
  double time = 0.0;
  std::string kind = "robot";  // "robot" | "tutor"
  // robot
  std::string mechanism;
  std::string action;  // Table 3 name (ActionName)
  std::string object;
  std::string concept_name;
  std::string value;
  std::string certainty;
  std::string outcome;  // "succeeded" | "failed" | "not_reported"
  std::string motive;
  std::string utterance;
  // learnView: the type model's completeness before / after the view (< 0: not reported)
  double completeness_before = -1.0;
  double completeness_after = -1.0;
  // tutor
  std::int64_t line = 0;
  std::string text;
};

/// One line of JSON (no trailing newline), keys in fixed order, empty fields omitted.
std::string TraceLine(const TraceRecord& r);

/// Parses a JSONL trace; the first malformed line is an InvalidData naming file, line and field.
Result<std::vector<TraceRecord>> ParseTrace(std::string_view text, const std::string& file);
Result<std::vector<TraceRecord>> ReadTrace(const std::string& path);

}  // namespace curio::agent
