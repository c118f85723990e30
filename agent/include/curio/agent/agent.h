// SPDX-License-Identifier: MIT
#pragma once

// The agent loop (paper §2.8, §3): perception (proto-objects with features) -> concept models
// (recognition, information gain) -> beliefs -> the tutor's intentions -> goals (motivation) ->
// plans (continual planning) -> actions on the world -> learning / unlearning. One Step() observes
// the world once and carries out at most one robot action, so a run is a deterministic sequence
// for a deterministic world.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "curio/agent/george.h"
#include "curio/agent/motivation.h"
#include "curio/agent/planner.h"
#include "curio/agent/policy.h"
#include "curio/agent/scene.h"
#include "curio/agent/trace.h"
#include "curio/agent/world.h"
#include "curio/core/json.h"
#include "curio/core/progress.h"
#include "curio/core/result.h"

namespace curio::agent {

/// The visual concept models (colour, shape, type learners). KdeModels (kde_models.h) is the
/// odKDE implementation.
class ConceptModels {
 public:
  virtual ~ConceptModels() = default;
  /// Posterior and situated information gain for features `x` of concept `c`.
  virtual Result<Recognition> Recognise(const std::string& c, const std::vector<double>& x) = 0;
  virtual Status Learn(const std::string& c,
                       const std::vector<double>& x,
                       const std::string& value) = 0;
  virtual Status Unlearn(const std::string& c,
                         const std::vector<double>& x,
                         const std::string& value) = 0;
  /// Model status: the non-situated gain of every value model (weakest first).
  virtual std::vector<ModelStatus> Introspect() = 0;
  /// Writes the models into `dir` (atomically, one file per concept).
  virtual Status Save(const std::string& dir) const = 0;
  /// Reads models written by Save; NotFound when `dir` holds none.
  virtual Status Load(const std::string& dir) = 0;
};

/// A tutor utterance after intention recognition.
struct TutorAct {
  enum class Kind : std::uint8_t {
    kTeach,        // tellThis(v)
    kAskOpen,      // askValue(c, v)
    kAskPolar,     // "Is the coke can blue?"
    kAnswerPolar,  // "Yes." / "No."
    kAnswerOpen,   // answerOpen(v)
    kCorrect,      // "No. It is yellow."
    kOther,        // requests and everything else
  };
  Kind kind = Kind::kOther;
  std::string concept_name;  // told / asked concept
  std::string value;         // told value (teach, answerOpen, correct) or hypothesis (askPolar)
  bool polarity = true;
  bool deictic = true;  // "this" / "it": the current object; false: resolve `referring`
  std::vector<std::pair<std::string, std::string>> referring;  // (concept, value) constraints
};

/// Turns a tutor utterance into acts, given what the robot asked last (for answers).
class Interpreter {
 public:
  virtual ~Interpreter() = default;
  /// `pending` is the robot's question awaiting an answer (kind and concept/value), if any.
  virtual Result<std::vector<TutorAct>> Interpret(const std::string& text,
                                                  const std::optional<RobotAction>& pending) = 0;
};

struct AgentOptions {
  Thresholds thresholds;
  MotivationOptions motivation;
  PlannerOptions planner;
  double answer_timeout = 8.0;   // seconds to wait for the tutor's answer to a question
  int action_retries = 2;        // retries of a failed action before the motive fails
  /// Views the robot explores (pan-tilt directions); the default sweeps left, centre, right.
  std::vector<ViewDirection> views = {{0.6, 0.6}, {0.0, 0.6}, {-0.6, 0.6}};
  /// False: the robot never asks the tutor (its domain lacks ask-open, ask-polar and
  /// ask-for-object), so it learns only what it is certain of (autonomous learning alone).
  bool ask_questions = true;
  Status Validate() const;
};

/// Counters for the summary.
struct AgentStats {
  std::int64_t cycles = 0;
  std::int64_t actions = 0;
  std::int64_t failed_actions = 0;
  std::int64_t plans = 0;
  std::int64_t replans = 0;
  std::int64_t utterances = 0;
  std::int64_t not_understood = 0;
  std::int64_t frames = 0;
  std::int64_t frames_missing = 0;
  std::int64_t bad_records = 0;
  std::int64_t learned = 0;
  std::int64_t unlearned = 0;
  std::map<std::string, std::int64_t> by_mechanism;  // robot actions per mechanism
  std::string Summary() const;
  json::OrderedJson ToJson() const;
};

using TraceSink = std::function<void(const TraceRecord&)>;
/// Warnings (a skipped record, an utterance not understood) as located Status.
using WarningSink = std::function<void(const Status&)>;

class Agent {
 public:
  static Result<Agent> Create(AgentOptions options,
                              std::unique_ptr<ConceptModels> models,
                              std::unique_ptr<Interpreter> interpreter);

  /// One cycle. Returns FailedPrecondition("finished") when the world has nothing more.
  Status Step(World& world, const TraceSink& trace, const WarningSink& warn = nullptr);
  /// Steps until the world finishes (or `max_cycles`), reporting progress by world time.
  Status Run(World& world,
             const TraceSink& trace,
             const WarningSink& warn = nullptr,
             std::int64_t max_cycles = 1000000,
             const ProgressFn& progress = nullptr);

  const AgentBeliefs& beliefs() const { return beliefs_; }
  const MotiveManager& motives() const { return motives_; }
  const AgentStats& stats() const { return stats_; }
  ConceptModels& models() { return *models_; }
  /// The beliefs and motives as JSON (a belief snapshot for curio run).
  json::OrderedJson Snapshot() const;

 private:
  Agent(AgentOptions options,
        Domain domain,
        std::unique_ptr<ConceptModels> models,
        std::unique_ptr<Interpreter> interpreter);
  void Perceive(const Observation& obs);
  void Hear(const TutorUtterance& u, const TraceSink& trace, const WarningSink& warn);
  void ApplyAct(const TutorAct& act, const TutorUtterance& u);
  std::string FocusObject() const;
  std::vector<std::pair<std::string, double>> Resolve(
      const std::vector<std::pair<std::string, std::string>>& referring) const;
  void Recognise(ObjectState& o);
  /// Asks the world's type models (if any, and if type-model completion is on) about every
  /// visible analysed object whose type the robot knows.
  Status RefreshTypeModels(World& world);
  Result<Plan> PlanFor(const Motive& m);
  Status Act(World& world, const TraceSink& trace);
  void ApplyEffects(const RobotAction& a, const Motive& m);

  AgentOptions options_;
  Domain domain_;
  std::unique_ptr<ConceptModels> models_;
  std::unique_ptr<Interpreter> interpreter_;
  AgentBeliefs beliefs_;
  MotiveManager motives_;
  AgentStats stats_;
  // Execution state of the active motive.
  std::uint64_t plan_motive_ = 0;
  std::vector<GroundAction> plan_;
  std::map<std::uint64_t, Mechanism> mechanism_of_;
  std::optional<RobotAction> pending_question_;
  std::optional<RobotAction> last_answer_;  // the robot's last answerValue (for corrections)
  std::uint64_t pending_motive_ = 0;
  std::string pending_tutor_question_;  // question id a verification belongs to
  int action_failures_ = 0;
  std::int64_t next_question_ = 1;
  bool started_ = false;
};

}  // namespace curio::agent
