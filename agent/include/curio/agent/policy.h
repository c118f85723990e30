// SPDX-License-Identifier: MIT
#pragma once

// George's decision thresholds (SYSTEM.md "Known parameters", read from the planning domain
// george.domain.year4.mapl): polar question, autonomous learning and the certainty of answers on
// the recognition posterior of the top value, one set for colour / shape and one for type; and the
// reference choice of paper §2.8: describe an object by a unique common-ground property, else
// point at it and verify.

#include <string>
#include <vector>

#include "curio/agent/scene.h"
#include "curio/core/status.h"

namespace curio::agent {

struct Thresholds {
  // colour and shape
  double polar = 0.5;
  double autonomous = 0.95;
  double certain = 0.75;
  double believe = 0.4;
  // type
  double polar_type = 0.4;
  double autonomous_type = 0.98;
  double certain_type = 0.66;
  double believe_type = 0.33;
  // George's learner updates autonomously only below this normalised uncertainty (SYSTEM.md,
  // 'self_verified' mode), on top of the posterior threshold above.
  double autonomous_uncertainty = 0.01;
  Status Validate() const;

  double Polar(const std::string& concept_name) const;
  double Autonomous(const std::string& concept_name) const;
  double Certain(const std::string& concept_name) const;
  double Believe(const std::string& concept_name) const;
};

/// Certainty of an answer: "It is red." / "I think it is red." / "I don't know."
enum class Certainty { kCertain, kBelief, kUnknown };
/// "certain", "belief", "unknown".
std::string_view CertaintyName(Certainty c);
Certainty AnswerCertainty(const Thresholds& t, const std::string& concept_name, double p);

/// A property by which an object can be described to the tutor.
struct Description {
  std::string concept_name;
  std::string value;
};

/// The unique common-ground descriptions of `target` among `candidates` (target included or not;
/// it is skipped): concept c != `asked_concept`, the target's top value v for c believed
/// (P >= Believe(c)), "c=v" in `common_ground`, and no other candidate sharing v (its top value is
/// v, or P(v) >= Believe(c)). Ordered by the target's P(v), largest first; empty = point instead.
std::vector<Description> UniqueDescriptions(const ObjectState& target,
                                            const std::vector<const ObjectState*>& candidates,
                                            const std::string& asked_concept,
                                            const std::set<std::string>& common_ground,
                                            const Thresholds& t);

}  // namespace curio::agent
