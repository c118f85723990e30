// SPDX-License-Identifier: MIT
#pragma once

// George's planning layer on top of the general planner: the default domain (agent/data/
// george.domain, embedded at build time), the problem generator that compiles a motive and the
// belief state into STRIPS facts (thresholds of policy.h become boolean facts, as George's MAPL
// preprocessing compiled numeric constants away, paper §2.8), and the mapping of plan steps to
// the robot actions of Table 3 with the mechanism of Table 5 they serve.

#include <string>
#include <vector>

#include "curio/agent/motivation.h"
#include "curio/agent/planner.h"
#include "curio/agent/policy.h"
#include "curio/agent/scene.h"
#include "curio/agent/world.h"
#include "curio/core/result.h"

namespace curio::agent {

/// The text of agent/data/george.domain as built into the library.
std::string_view GeorgeDomainText();
/// Parses the built-in domain (cached by the caller).
Result<Domain> GeorgeDomain();

/// Learning costs per concept (SYSTEM.md: learn colour / shape 10, learn type 5).
double LearnCost(const std::string& concept_name);

/// The planning problem for `motive` in belief state `b`. InvalidArgument when the motive refers
/// to an object or question the beliefs do not have.
Result<Problem> BuildProblem(const Motive& motive, const AgentBeliefs& b, const Thresholds& t);

/// The Table 5 mechanism a plan for `motive` serves: learning plans are autonomous when they learn
/// without asking, tutor-assisted when they ask, tutor-driven for tutor-initiative motives;
/// answering plans are split by the disambiguation they use.
Mechanism PlanMechanism(const Motive& motive, const std::vector<GroundAction>& steps);

/// One executable step: the robot action to send to the world, or none (internal bookkeeping such
/// as accepting the sole candidate referent).
struct Step {
  bool has_action = false;
  RobotAction action;
  bool awaits_answer = false;  // a question: the plan continues when the tutor has answered
};

/// Maps a plan step to its robot action, realising the utterance for speech acts.
Result<Step> StepFor(const GroundAction& step, const AgentBeliefs& b, const Thresholds& t);

/// Simple English realisations used for the world's utterances (Table 3 examples).
std::string RealiseQuestionOpen(const std::string& concept_name);
std::string RealiseQuestionPolar(const std::string& concept_name, const std::string& value);
std::string RealiseAnswer(const std::string& concept_name,
                          const std::string& value,
                          Certainty certainty);
std::string RealiseVerifyValue(const std::string& concept_name, const std::string& value);
std::string RealiseAskForObject(const std::string& concept_name, const std::string& value);
/// "Please show me its other side." (|turn| >= 135°), else its left (turn > 0) or right side.
std::string RealiseAskToShow(double turn_rad);

}  // namespace curio::agent
