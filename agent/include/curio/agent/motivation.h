// SPDX-License-Identifier: MIT
#pragma once

// The motivation framework (paper §2.8, §3.3, Table 1; Hawes 2011): goal generators watch the
// beliefs and raise motives; an attention filter lets only the motives of the highest drive
// present through (interaction > extrospection > introspection; higher drives suppress lower
// ones); goal management ranks the survivors by gain / plan cost and activates the best. An
// interaction motive arriving while another interaction is active is queued (first come, first
// served), never dropped; an active lower-drive motive is suspended when a higher drive surfaces.
// Motive status follows George's lifecycle: unsurfaced, surfaced, possible, impossible, active,
// completed.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "curio/agent/policy.h"
#include "curio/agent/scene.h"
#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::agent {

/// The behaviour mechanisms of paper §3.2 as rows of Table 5 (answering split by disambiguation).
enum class Mechanism : std::uint8_t {
  kAttention,
  kTutorDriven,
  kAutonomous,
  kTutorAssisted,
  kExploration,
  kNonSituated,
  kAnswer,          // answering tutor's requests 1: no disambiguation
  kAnswerVerbal,    // 2: verbal disambiguation
  kAnswerPointing,  // 3: disambiguation by pointing
  kNone,
  kViewCompletion,  // asking to be shown a view-sphere gap of a type model (not in Table 5)
};
/// "attention", "tutor_driven", "autonomous", "tutor_assisted", "exploration", "non_situated",
/// "answer", "answer_verbal", "answer_pointing", "none", "view_completion".
std::string_view MechanismName(Mechanism m);
Result<Mechanism> ParseMechanism(std::string_view name);

/// The drives of Table 1, highest priority first.
enum class Drive : std::uint8_t { kInteraction = 0, kExtrospection = 1, kIntrospection = 2 };
std::string_view DriveName(Drive d);

/// George's motive types.
enum class MotiveKind : std::uint8_t {
  kAnswerQuestion,       // TutorInitiativeMotive (question)
  kTutorDrivenLearning,  // TutorInitiativeMotive (learning)
  kAnalyseProtoObject,   // AnalyzeProtoObjectMotive
  kLearnObjectFeature,   // LearnObjectFeatureMotive (autonomous or tutor-assisted)
  kExploreScene,         // LookAtViewConeMotive
  kNonSituatedLearning,  // RobotNonSituatedMotive
  kCompleteTypeModel,    // fill a gap of an object's view-based type model (seed 002 §2.4)
};
std::string_view MotiveKindName(MotiveKind k);
Drive DriveOf(MotiveKind k);

enum class MotiveStatus : std::uint8_t {
  kUnsurfaced,  // generated but held back by the attention filter
  kSurfaced,    // passed the filter, not yet planned
  kPossible,    // a plan exists (cost known)
  kImpossible,  // no plan, or failed too often
  kActive,      // being executed
  kCompleted,
};
std::string_view MotiveStatusName(MotiveStatus s);

struct Motive {
  std::uint64_t id = 0;
  std::string key;  // identity across cycles, e.g. "learn:o1:colour"
  MotiveKind kind = MotiveKind::kAnalyseProtoObject;
  MotiveStatus status = MotiveStatus::kUnsurfaced;
  double created = 0.0;
  double updated = 0.0;
  double gain = 0.0;  // expected benefit (information gain; 100 for tutor initiative)
  double cost = 0.0;  // planned cost (after planning)
  double rank = 0.0;  // gain / cost, or -created for queued interaction (FIFO)
  int tries = 0;
  std::string object;        // the object it is about, if any
  std::string concept_name;  // the concept, if any
  std::string question;      // the tutor question id, if any
  std::string value;         // non-situated: the value to ask for
  Drive drive() const { return DriveOf(kind); }
};

struct MotivationOptions {
  double exploration_window = 2.0;  // seconds of inactivity before exploring (paper §3.2.1.2)
  /// Seconds after an askForObject before the next one is raised. Checked by the generator, not
  /// by planning: a motive whose plan fails becomes impossible for good, and the cooldown is a
  /// wait, not a failure (with the check in planning, George asked for an object once per run).
  double request_cooldown = 15.0;
  double learn_min_gain = 0.0;      // a learning motive is raised only above this gain
  /// George's learner (SYSTEM.md): autonomous update below a normalised uncertainty of 0.01, ask
  /// the tutor above 0.1 or when "unknown" wins, and in between neither: no learning motive is
  /// raised for a recognition whose top value beats "unknown" with
  /// autonomous_uncertainty < uncertainty <= ask_uncertainty. 0 (the default, used by
  /// `eval table5`) raises one for every concept of every analysed object.
  double ask_uncertainty = 0.0;
  double autonomous_uncertainty = 0.01;  // Agent::Create sets it from Thresholds
  double typicality = 1e-5;  // below it a percept is novel (policy.h Novel); from Thresholds
  int max_tries = 3;                // failures before a motive becomes impossible
  double interaction_gain = 100.0;  // George's goal weight for tutor-initiative motives
  /// Asking to be shown the gaps of view-based type models (World::type_models): a motive is
  /// raised for a visible object whose type model has fewer than `max_type_views` views and whose
  /// best next view is expected to gain at least `view_min_gain` completeness. 0 (the default,
  /// used by `eval table5`) raises none.
  int max_type_views = 0;
  double view_min_gain = 0.01;
  Status Validate() const;
};

// --- goal generators, one per mechanism (each reads beliefs only) --------------------------
/// Answering tutor's requests: one motive per unanswered tutor question.
std::vector<Motive> GenerateAnswerMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Situated tutor-driven learning: one per unsolicited teaching not yet learned.
std::vector<Motive> GenerateTutorDrivenMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Attention: one per visible proto-object not yet analysed.
std::vector<Motive> GenerateAttentionMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Situated autonomous / tutor-assisted learning: one per (analysed visible object, concept with
/// features) not yet learned, gain = the recognition's information gain.
std::vector<Motive> GenerateLearningMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Exploring the scene: after `exploration_window` s without activity, while views are unviewed.
std::vector<Motive> GenerateExplorationMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Non-situated tutor-assisted learning: once the scene is explored, ask for the weakest model.
std::vector<Motive> GenerateNonSituatedMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// Completing type models (extrospection, like situated learning): one per visible object whose
/// type model reports a gap worth a view, gain = the expected completeness gain of the best
/// reachable view (TypeModelReport::best_expected_gain). The key names the number of views, so a
/// learned view completes the motive and the next gap is a new one.
std::vector<Motive> GenerateTypeModelMotives(const AgentBeliefs& b, const MotivationOptions& o);
/// All generators, in Table 1 order (type-model completion after situated learning).
std::vector<Motive> GenerateMotives(const AgentBeliefs& b, const MotivationOptions& o);

/// Goal management with the attention filter.
class MotiveManager {
 public:
  explicit MotiveManager(MotivationOptions options = {}) : options_(std::move(options)) {}

  /// Merges this cycle's generated motives: a new key surfaces as a new motive (created = now);
  /// a known key keeps its id, status and tries and takes the new gain; a motive whose key is no
  /// longer generated and is not active is completed (its generator is satisfied).
  void Update(const std::vector<Motive>& generated, double now);

  /// The attention filter: the highest drive among open motives. Motives of lower drives become
  /// (or stay) unsurfaced; those of the top drive surface.
  void Filter();

  /// Chooses the motive to pursue. Keeps the active one unless a higher drive surfaced (then it
  /// is suspended back to surfaced and returned by SuspendedBy). Otherwise plans each surfaced
  /// motive of the top drive through `plan_cost` (cost, or an error: impossible), ranks
  /// interaction motives first come first served and the others by gain / cost (ties: older
  /// first), and activates the best. Returns it, or null when there is nothing to do.
  Motive* Select(const std::function<Result<double>(const Motive&)>& plan_cost, double now);

  void Complete(std::uint64_t id, double now);
  /// A failed attempt: back to surfaced, or impossible after max_tries.
  void Fail(std::uint64_t id, double now);

  Motive* Active();
  Motive* Find(std::uint64_t id);
  const std::vector<Motive>& motives() const { return motives_; }
  /// Counts per status, for summaries.
  std::size_t Count(MotiveStatus s) const;

 private:
  MotivationOptions options_;
  std::vector<Motive> motives_;
  std::uint64_t next_id_ = 1;
};

}  // namespace curio::agent
