// SPDX-License-Identifier: MIT
#pragma once

// Generated plan-recognition knowledge bases shaped like Ng & Mooney's (1992) story-understanding
// set (about 180 rules; 10-15 observations per problem), for benchmarks and stress tests. The real
// set is not bundled; this generator reproduces its structure: plans explain their steps (an
// action predicate plus a step relation), the relations between a step and the role fillers of the
// plan, the types of the role fillers, and sub-plans are steps of higher plans.

#include <cstdint>
#include <vector>

#include "curio/abduction/logic.h"
#include "curio/core/result.h"

namespace curio::abduction {

struct PlanKbOptions {
  int top_plans = 8;        // plans that are not a step of another plan; >= 1
  int sub_plans = 10;       // plans that are steps of a top plan (adds depth); >= 0
  int action_types = 24;    // observable action predicates, shared between plans; >= 1
  int relation_types = 8;   // step-to-filler relations (agent, instrument, ...); >= 1
  int object_types = 16;    // filler types; >= 1
  int min_observations = 10;  // per problem; >= 1
  int max_observations = 15;  // >= min_observations
  bool variable_entities = false;  // observation entities as variables (Phillip style) not constants
  std::uint64_t seed = 1;
  Status Validate() const;
};

struct PlanRecognitionSet {
  KnowledgeBase kb;
  std::vector<Problem> problems;
};

/// `problems` stories, each sampled from one top plan and one of its sub-plans, with the entities
/// named e1.., x1... One seed gives one set.
Result<PlanRecognitionSet> GeneratePlanRecognition(const PlanKbOptions& options, int problems);

}  // namespace curio::abduction
