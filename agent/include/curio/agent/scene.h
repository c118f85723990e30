// SPDX-License-Identifier: MIT
#pragma once

// The agent's view of its beliefs: what the goal generators read and the problem generator turns
// into planning facts. It is filled from perception (proto-objects), the concept learners
// (recognition posteriors and information gain), the tutor's intentions (told / rejected values,
// questions with their candidate referents) and the robot's own actions. Plain data, so that the
// motivation and planning layers can be tested without the other libraries.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "curio/agent/world.h"

namespace curio::agent {

/// The concept sets of the paper (§4.2.1).
inline const std::vector<std::string>& Concepts() {
  static const std::vector<std::string> kConcepts = {"colour", "shape", "type"};
  return kConcepts;
}

/// Recognition of one concept of one object: values ranked by posterior (largest first), the
/// posterior of "unknown", and the information gain a tutor's label would bring (situated gain).
struct Recognition {
  std::vector<std::pair<std::string, double>> ranked;
  double unknown = 1.0;
  double gain = 0.0;
  double uncertainty = 1.0;  // normalised Gini of the posterior incl. unknown (0 = certain)
  double top_samples = 0.0;  // samples the top value's model was learned from
  /// How typical the percept is of the top value, judged by the spread the values show within
  /// themselves: P(a new member lies farther from the top value's mean) (KdeModels: chi-square
  /// of the pooled within-value covariance; 0 while no value has two samples). 1 when the models
  /// do not measure it.
  double typicality = 1.0;
  /// Another concept of the object implies the top value and the robot may learn it alone
  /// (policy.h Corroborate; off unless Thresholds::corroborate).
  bool corroborated = false;
  /// Type only: the objects of the top type so far had one value of every other concept the
  /// object has features for, so the tutor's word on the type may corroborate them (Corroborate).
  bool settles = false;
  /// The top value and its probability; ("", 0) when nothing is known.
  std::pair<std::string, double> Top() const {
    return ranked.empty() ? std::pair<std::string, double>{"", 0.0} : ranked.front();
  }
  double P(const std::string& value) const {
    for (const auto& [v, p] : ranked)
      if (v == value) return p;
    return 0.0;
  }
};

/// One object the robot believes is (or was) on the table.
struct ObjectState {
  std::string id;
  Point3 position;
  ViewDirection direction;
  double size = 0.0;
  bool visible = false;   // in the current view
  bool analysed = false;  // attended: features extracted at the fovea (a visual object exists)
  std::map<std::string, std::vector<double>> features;    // per concept, from the last analysis
  std::map<std::string, Recognition> recognition;         // per concept
  std::map<std::string, std::string> told;                // per concept: value the tutor gave
  std::map<std::string, std::set<std::string>> rejected;  // per concept: values the tutor denied
  std::set<std::string> learned;    // concepts whose models took this object's features
  std::map<std::string, std::string> labels;  // per concept: the value learned from this object
  std::set<std::string> unlearned;  // "concept=value" corrections already applied
  double last_seen = 0.0;
  /// The world's view-based model of this object's type, once the type is known and the world
  /// has one (World::type_models); refreshed every cycle while the object is in view.
  std::optional<TypeModelReport> type_model;
  bool view_shown = false;  // the tutor turned it to show a gap (askToShow); view not learned yet
};

/// A tutor's question awaiting the robot's answer (askValue of Table 2, or a polar question).
struct TutorQuestion {
  std::string id;  // "q1", ...
  double time = 0.0;
  std::int64_t line = 0;     // transcript / script line
  std::string concept_name;  // the concept asked about
  std::string hypothesis;    // polar question: the value asked about; empty for open
  std::vector<std::pair<std::string, double>> candidates;  // referents, most probable first
  std::string resolved;                                    // the referent once established
  std::set<std::string> excluded;  // candidates the tutor denied ("No." to a verification)
  std::vector<std::pair<std::string, std::string>> referring;  // (concept, value) it named
};

/// What the tutor said about an object that the robot should learn (tellThis / answers).
struct TeachingEvent {
  std::string object;
  std::string concept_name;
  std::string value;
  bool solicited = false;  // answer to the robot's own question (tutor-assisted)
  std::string rejected;    // a value the tutor denied in the same act ("No. It is yellow.")
  double time = 0.0;
};

/// Introspection of one value model (non-situated gain: how weak the model is in general).
struct ModelStatus {
  std::string concept_name;
  std::string value;
  double gain = 0.0;
};

/// The robot's belief state as the agent sees it.
struct AgentBeliefs {
  double now = 0.0;
  ViewDirection view;
  bool arm_resting = true;
  std::string pointed_at;
  std::vector<ObjectState> objects;
  std::vector<ModelStatus> models;
  std::vector<TutorQuestion> questions;  // unanswered, oldest first
  std::vector<TeachingEvent> teachings;  // not yet learned, oldest first
  std::set<std::string> common_ground;   // "concept=value" words shared with the tutor
  std::vector<ViewDirection> unviewed;   // views not looked at since the last new object
  double last_activity = 0.0;            // time of the last robot action or tutor utterance
  double last_request = -1e9;            // time of the robot's last askForObject
  std::string awaiting;                  // non-empty while a robot question awaits an answer
  double awaiting_since = 0.0;

  ObjectState* FindObject(const std::string& id);
  const ObjectState* FindObject(const std::string& id) const;
  /// Visible objects in id order.
  std::vector<const ObjectState*> Visible() const;
};

}  // namespace curio::agent
