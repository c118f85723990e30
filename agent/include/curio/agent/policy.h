// SPDX-License-Identifier: MIT
#pragma once

// George's decision thresholds (SYSTEM.md "Known parameters", read from the planning domain
// george.domain.year4.mapl): polar question, autonomous learning and the certainty of answers on
// the recognition posterior of the top value, one set for colour / shape and one for type; and the
// reference choice of paper §2.8: describe an object by a unique common-ground property, else
// point at it and verify.

#include <map>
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
  // Cross-concept consistency (curio's own; George judged every concept alone): let another
  // concept of the object corroborate a value so that the robot learns it without asking
  // (Corroborate below). Off by default (`eval table5`, `curio run`); `eval learning` turns it on.
  bool corroborate = false;
  // Novelty: a percept less typical of its top value than this (Recognition::typicality, a
  // chi-square test with the spread the values show within themselves) is never learned alone
  // and is asked about even in George's no-question band (curio's own; George had only the
  // "unknown" model, whose prior mass 1/(N+1) fades as the robot learns: in one run the colour
  // orange was never asked for, and orange objects were learned as red).
  double typicality = 1e-5;
  Status Validate() const;

  double Polar(const std::string& concept_name) const;
  double Autonomous(const std::string& concept_name) const;
  double Certain(const std::string& concept_name) const;
  double Believe(const std::string& concept_name) const;
};

/// George's condition for learning a value alone (the planning fact autonomous-ok): the top value
/// has P >= Autonomous(c) and the normalised uncertainty is <= autonomous_uncertainty, the model
/// knows at least two values (a one-value model's posterior cannot discriminate), the top
/// value's model was learned from at least two samples (a one-sample kernel width is a prior
/// guess, not calibrated) and the percept is typical of it (not Novel); or the value is
/// corroborated (Recognition::corroborated).
bool AutonomousOk(const Recognition& r, const std::string& concept_name, const Thresholds& t);

/// The percept is less typical of the recognised top value than Thresholds::typicality.
bool Novel(const Recognition& r, double typicality);

/// What the robot has learned about each object type: type -> concept -> value -> number of
/// objects of that type labelled with the value (the tutor's word for the object, else the
/// value its models learned from it, else its recognised top value with P >= Certain(c) when not
/// Novel), over every object but the one with id `except` (an object never corroborates itself).
using TypeProfiles = std::map<std::string, std::map<std::string, std::map<std::string, int>>>;
TypeProfiles LearnedTypeProfiles(const std::vector<ObjectState>& objects,
                                 const Thresholds& t,
                                 const std::string& except = "");

/// Cross-concept consistency: sets `corroborated` on o's recognitions (clears it when
/// !t.corroborate); `profiles` must leave o out. The objects of one type so far had one colour and one shape, so
///  - a colour / shape top value v (P >= Polar(c), above "unknown", not denied) is corroborated
///    when o's type is established without it — told by the tutor, or recognised with
///    AutonomousOk on its own evidence (two or more samples) — and every object of that type
///    so far was labelled v;
///  - a type top value T that satisfies AutonomousOk except for its sample count (one sample:
///    its posterior is not calibrated, e.g. a ketchup bottle recognised as the coke can with
///    P = 0.999) is corroborated when o's colour and shape (told, else recognised with
///    P >= Certain(c)) are the single colour and shape every T so far had (every concept o has
///    features for is checked; the ketchup bottle is elongated, the coke can compact: caught)
///    and another known type has that colour and shape too (a rival the type model had to tell
///    T from; without one a pepsi can is taken for the only blue compact type known, the mug);
///    no Novel top value is ever corroborated, of any concept (a one-sample posterior says
///    nothing about an unnamed type near T, e.g. a coke can taken for the apple).
/// The type's `settles` is set when its top value (P >= Polar) is not told and every object of
/// that type so far had one value of each other concept o has features for: the tutor's word
/// on the type may corroborate them, so motivation asks about the type first.
void Corroborate(ObjectState& o, const TypeProfiles& profiles, const Thresholds& t);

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
