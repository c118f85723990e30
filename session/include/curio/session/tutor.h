// SPDX-License-Identifier: MIT
#pragma once

// The scripted tutor of the paper's evaluation (§4.2, Tables 2-4) and the closed-loop simulated
// world the agent acts in.
//
// Table 4 (30 lines) with the variables of §4.2.1 drawn per run from a seed: three objects o1..o3
// out of the 18 of the catalogue, three of the ten places (p1 and p2 far apart, so only one is in
// view), the concept c discussed at each learning step and the values v that follow from the
// objects. Two of the three objects share colour and shape (so line 26 can only be disambiguated by
// pointing, line 22 verbally by type), the third has a colour of its own (line 20 needs no
// disambiguation).
//
// Tutor actions (Table 2): put(o,p), tellThis(v), askValue(c,v), answerPolar, answerOpen(v).
// Robot actions it reacts to (Table 3): attend, askThisOpen, askThisPolar, update, lookAround,
// askForObject, answerValue, askIfValue, point, askIfPoint (agent::ActionKind).

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "curio/agent/world.h"
#include "curio/core/rng.h"
#include "curio/session/recording.h"
#include "curio/session/world.h"

namespace curio::session {

/// One question of lines 20, 22 and 26: "What <concept> is the <ref_value> object?".
struct TutorQuestion {
  int script_line = 0;
  std::string referent;       // object id the tutor means
  std::string concept_name;   // asked concept
  std::string ref_concept;    // concept of the referring value (colour)
  std::string ref_value;      // e.g. "yellow"
  std::string disambiguator;  // line 22: the type that verifies the referent; line 26: ""
};

/// The variables of one run (§4.2.1).
struct ScenarioDraw {
  std::array<PlacedObject, 3> objects;      // o1, o2, o3 with catalogue model and position
  std::array<std::string, 3> places;        // p1, p2, p3
  std::array<std::string, 3> learn_concept; // c of answer(o_i, c, v), lines 4, 9, 18
  std::string request_concept;              // c of askForObject(v) / tellThis(v), lines 12, 15
  std::array<TutorQuestion, 3> questions;   // lines 20, 22, 26
  /// Value of concept `c` ("colour" | "shape" | "type") of object `id`.
  std::string Value(const std::string& id, const std::string& c) const;
  const PlacedObject* Object(const std::string& id) const;
  json::Json ToJson() const;
};

/// Draws a run of Table 4 from `rng` (deterministic).
ScenarioDraw DrawTable4(Rng& rng);

/// Natural-language forms of the tutor's and the robot's acts (the examples of Tables 2 and 3).
std::string TellThisText(const std::string& concept_name, const std::string& value);
std::string AnswerOpenText(const std::string& concept_name, const std::string& value);
std::string AskValueText(const std::string& concept_name, const std::string& ref_value);
std::string AskThisOpenText(const std::string& concept_name);
std::string AskThisPolarText(const std::string& concept_name, const std::string& value);
std::string AskForObjectText(const std::string& concept_name, const std::string& value);
std::string AnswerValueText(const std::string& concept_name, const std::string& value);
std::string AskIfValueText(const std::string& concept_name, const std::string& value);

struct TutorOptions {
  double answer_noise = 0.0;   // probability that an answer or a told value is wrong
  double patience = 4.0;       // seconds the tutor waits for the robot before taking initiative
  double response_delay = 1.0; // seconds between the robot's question and the tutor's answer
  double give_up = 30.0;       // seconds after which a question the robot ignores is dropped
  Status Validate() const;
};

/// What the tutor did, for the trace and the truth.
struct TutorEvent {
  double time = 0.0;
  int script_line = 0;
  std::string act;  // put | remove | tellThis | askValue | answerPolar | answerOpen
  std::string object;
  std::string place;
  std::string concept_name;
  std::string value;
  std::string text;  // the utterance (empty for put / remove)
};

/// The tutor's state machine over Table 4. It reacts to robot actions and, when the robot is
/// idle beyond `patience`, takes the initiative as the script says (tellThis, the next question).
class Tutor {
 public:
  Tutor(ScenarioDraw draw, TutorOptions options, Rng rng);
  const ScenarioDraw& draw() const { return draw_; }

  /// Robot action at time `now`; queues the tutor's reactions.
  void OnRobotAction(const agent::RobotAction& action, double now);
  /// Lets time pass: takes initiative when the robot has been idle too long.
  void Tick(double now);
  /// Events that happened up to `now` and were not returned yet (put/remove change the scene).
  std::vector<TutorEvent> TakeEvents(double now);
  bool Finished() const { return stage_ == Stage::kDone && pending_.empty(); }
  /// Objects currently on the table (ids).
  const std::vector<std::string>& on_table() const { return on_table_; }

 private:
  enum class Stage : std::uint8_t {
    kLearnFirst,    // lines 2-11: o1 and o2 on the table, robot analyses them
    kWaitRequest,   // line 12: robot should ask for an object
    kLearnThird,    // lines 13-19
    kQuestion,      // lines 20-30
    kDone,
  };
  void Emit(TutorEvent e);
  void Say(double time, int line, const std::string& act, const std::string& object,
           const std::string& concept_name, const std::string& value, const std::string& text);
  void PutThird(double now, const std::string& requested_concept, const std::string& value);
  void AskQuestion(double now);
  void AskQuestions(double now);  // lines 20-30 begin
  int LearnLine(const std::string& id) const;  // 4, 9 or 18
  std::string Noisy(const std::string& concept_name, const std::string& value);
  bool Learned(const std::string& id) const;

  ScenarioDraw draw_;
  TutorOptions options_;
  Rng rng_;
  Stage stage_ = Stage::kLearnFirst;
  std::vector<std::string> on_table_;
  std::vector<std::string> learned_;       // objects whose learning step is complete
  std::string attended_;                   // object of the last attend
  std::string pointed_;                    // object of the last point
  double last_robot_ = 0.0;                // time of the robot's last action
  double question_time_ = 0.0;
  int question_ = -1;                      // index into draw_.questions
  bool third_told_ = false;
  bool told_third_again_ = false;
  int third_updates_ = 0;
  bool third_learned_ = false;             // lines 16 and 19 done: the questions may begin
  std::string requested_concept_;          // concept of the robot's askForObject (line 12)
  std::vector<std::string> told_;          // objects the tutor told a value unasked
  std::deque<TutorEvent> pending_;
};

/// How the simulator delivers observations.
struct SimWorldOptions {
  double tick = 0.5;             // seconds an Observe() advances the clock
  bool frames_on_change_only = true;  // render a frame only when the view or the scene changed
  bool give_percepts = true;     // also report percepts (id, position, features) of visible objects
  double max_time = 600.0;       // the session ends at this clock time
  double brightness = 0.0;       // A of P' = A + P for this run
  Status Validate() const;
};

/// The closed-loop world: tabletop scene + pan-tilt camera + renderer + scripted tutor
/// (implements agent::World). Rendered frames and the per-frame truth are kept for recordings.
class SimWorld : public agent::World {
 public:
  SimWorld(ScenarioDraw draw, TutorOptions tutor, SimWorldOptions options, SensorModel sensor,
           std::uint64_t seed);

  double Now() const override { return now_; }
  Result<agent::Observation> Observe() override;
  Result<agent::ActionResult> Execute(const agent::RobotAction& action) override;
  bool Finished() const override;
  bool ClosedLoop() const override { return true; }

  const Scene& scene() const { return scene_; }
  const Camera& camera() const { return camera_; }
  Tutor& tutor() { return tutor_; }
  /// Everything the tutor did so far.
  const std::vector<TutorEvent>& tutor_log() const { return tutor_log_; }
  /// The last rendered frame (nullopt before the first).
  const std::optional<RenderedFrame>& last_frame() const { return last_frame_; }
  /// Duration the world charges for an action kind (seconds).
  static double Duration(agent::ActionKind kind);
  /// The tutor turns object `id` in its place about the vertical by `yaw_rad` (counter-clockwise
  /// seen from above), as asked by askToShow; false when it is not on the table.
  bool TurnObject(const std::string& id, double yaw_rad);

 private:
  void ApplyTutorEvents();
  agent::Percept MakePercept(const PlacedObject& o, const RenderedFrame& frame, std::size_t k) const;

  TutorOptions tutor_options_;
  SimWorldOptions options_;
  Renderer renderer_;
  Tutor tutor_;
  Rng noise_rng_;
  Scene scene_;
  Camera camera_;
  double now_ = 0.0;
  bool dirty_ = true;  // view or scene changed since the last frame
  std::int64_t frame_index_ = 0;
  std::optional<RenderedFrame> last_frame_;
  std::vector<TutorEvent> tutor_log_;
  std::vector<agent::TutorUtterance> pending_utterances_;
};

}  // namespace curio::session
