// SPDX-License-Identifier: MIT
#pragma once

// The world as the agent's executor sees it: robot actions go out (paper Table 3), observations
// come back (an RGB-D frame or already extracted percepts, the tutor's utterances with their times)
// and a clock tells the time. Two implementations are planned:
//   - closed loop: the tabletop simulator with the scripted tutor (session library), which reacts
//     to the robot's actions (the tutor answers a question, a pointed-at object is the referent);
//   - open loop: the recording replayer (session library), where the tutor's recorded lines
//     arrive at their recorded times, frames at theirs, and robot actions are only logged.
// The interface deliberately uses plain structs (no belief / dialogue / perception types) so that
// both implementations depend on nothing but this header and curio::core.
//
// Time is in seconds since the start of the session. Identifiers of objects (`Percept::id`,
// `RobotAction::object`) are the world's stable identifiers: the scenario object id in the
// simulator ("o1"), the tracker id of a proto-object in a recording. The evaluation checker maps
// them to the scenario's ground truth, so a world must keep an id stable while the object is on
// the table (a simulator may re-issue the same id when the object comes back into view).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::agent {

/// Robot actions (paper Table 3, plus the arm, speech and learning actions behind them).
enum class ActionKind : std::uint8_t {
  kAttend,        // attend(o): foveate object o with the pan-tilt camera and analyse it
  kLookAround,    // lookAround: turn the pan-tilt camera to an unviewed part of the scene
  kPoint,         // point(o): point at object o with the arm
  kRetractArm,    // bring the arm back to its resting position
  kAskThisOpen,   // askThisOpen(c): "What colour is this object?"
  kAskThisPolar,  // askThisPolar(v): "Is this a mug?"
  kAskForObject,  // askForObject(v): "Please, show me something green."
  kAnswerValue,   // answerValue(v): "It is a mug." / "I think it is red." / "I don't know."
  kAskIfValue,    // askIfValue(v): verify a referent verbally: "Do you mean the coffee box?"
  kAskIfPoint,    // askIfPoint: verify a referent after pointing: "Do you mean this one?"
  kAcknowledge,   // "OK." / "Thank you." after the tutor's information was used
  kUpdate,        // update(o,c,v): learn concept c = v from the features of object o
  kUnlearn,       // unlearn(o,c,v): remove the sample of o from the model of c = v (a correction)
  kSay,           // any other utterance (free text)
  kAskToShow,     // askToShow(o, side): "Please show me its other side." (a view-sphere gap)
  kLearnView,     // learnView(o, v): add the view of o as it lies now to the 3-D model of type v
};

/// The Table 3 name of an action kind, e.g. "askThisOpen", "lookAround", "update".
std::string_view ActionName(ActionKind kind);
/// Inverse of ActionName; InvalidData naming the unknown name.
Result<ActionKind> ParseActionKind(std::string_view name);
/// True for the kinds that produce an utterance for the tutor (asks, answers, acknowledge, say).
bool IsSpeechAct(ActionKind kind);

/// A direction of the pan-tilt camera (radians; pan left positive, tilt down positive).
struct ViewDirection {
  double pan = 0.0;
  double tilt = 0.0;
  friend bool operator==(const ViewDirection&, const ViewDirection&) = default;
};

/// A 3-D point in the robot's base frame (metres: x forward, y left, z up).
struct Point3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  friend bool operator==(const Point3&, const Point3&) = default;
};

/// One action for the world to carry out. Which fields are used depends on `kind`:
///   attend, point, askIf*: object (+ position: where the agent believes it is);
///   askThisOpen: object, concept_name; askThisPolar / askIfValue / answerValue: object,
///   concept_name, value; askForObject: concept_name, value; update / unlearn: object,
///   concept_name, value; lookAround: view; askToShow: object, side (+ turn_rad: the turn the
///   robot expects); learnView: object, value (the type); every speech act: utterance (the
///   realised text, e.g. "Is this red?").
/// For answerValue, `certainty` is "certain" | "belief" | "unknown" (SYSTEM.md certainty levels)
/// and `value` is empty when the robot does not know.
struct RobotAction {
  ActionKind kind = ActionKind::kSay;
  std::string object;
  Point3 position;
  std::string concept_name;  // "colour" | "shape" | "type"
  std::string value;         // a concept value, e.g. "red", "compact", "milk box"
  std::string certainty;
  ViewDirection view;
  std::string utterance;
  Point3 side;            // askToShow: unit direction in the type model's frame to be shown
  double turn_rad = 0.0;  // askToShow: the turn about the vertical that shows it (left > 0)
};

/// What came of an action. A world reports kNotReported when the action was carried out but no
/// completion arrived in time (George's pointing failure in §4.2.4); the executor treats it as a
/// failure and may retry.
enum class ActionOutcome : std::uint8_t { kSucceeded, kFailed, kNotReported };
std::string_view OutcomeName(ActionOutcome outcome);

struct ActionResult {
  ActionOutcome outcome = ActionOutcome::kSucceeded;
  double duration = 0.0;  // seconds the action took; the world's clock advanced by it
  std::string message;    // why it failed, for the trace
};

/// An RGB-D frame from the robot's camera (open loop from a recording, or rendered).
struct RgbdFrame {
  std::int64_t index = 0;  // frame number in the recording
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;                  // width*height*3, row-major, R G B
  std::vector<float> depth;                       // width*height metres; 0 = no reading
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pinhole intrinsics of the depth-aligned image
  ViewDirection view;                             // camera direction when the frame was taken
};

/// An object as perception reports it (a proto-object with features), when the world extracts
/// percepts itself (the simulator) or a recording carries them. `features` maps a concept
/// ("colour", "shape", "type") to the feature vector its learner consumes (e.g. median HSL for
/// colour; perception3d's layout). `foveated` is true when the object was analysed in the centre
/// of the view (after attend), so features are precise.
struct Percept {
  std::string id;
  Point3 position;
  ViewDirection direction;  // where to look to foveate it
  double size = 0.0;        // metres (bounding-sphere radius)
  bool foveated = false;
  std::map<std::string, std::vector<double>> features;
};

/// A line the tutor said (or typed), with the time it was said.
struct TutorUtterance {
  double time = 0.0;
  std::string text;
  std::int64_t line = 0;  // line in the recording's transcript or scenario script; 0 if none
};

/// Everything that arrived since the previous Observe. `frame` is set when the world delivers raw
/// RGB-D (the agent then runs perception); `percepts_given` is true when `percepts` is the world's
/// own extraction (then the list is the complete set of objects currently in view).
struct Observation {
  double time = 0.0;
  ViewDirection view;
  std::optional<RgbdFrame> frame;
  bool percepts_given = false;
  std::vector<Percept> percepts;
  std::vector<TutorUtterance> utterances;
  bool frame_missing = false;  // a frame was due but the recording lacks it (counted, not fatal)
};

/// One uncovered part of the view sphere of a type model: a direction (unit vector in the model's
/// frame) where the model's predicted detection success p(o|θ) is below the gap threshold.
struct TypeModelGap {
  Point3 direction;
  double detection = 0.0;  // p(o|θ) there
  double gain = 0.0;       // g = p̂_{n+1}(o) − p̂_n(o) of a view from there
};

/// What the robot's view-based 3-D model of an object's type knows about itself (seed 002 §2.4),
/// as the world's perception reports it: completeness p̂(o) = Σ_θ p(θ) p(o|θ), its gaps, and the
/// best next view the tutor can show by turning the object about the vertical. The expected gain
/// of a turn is g(θ) · p(o|θ): a view is learned only if it can be registered to the model, which
/// succeeds about as often as the model recognises itself from there.
struct TypeModelReport {
  std::string type;             // the model's label
  int views = 0;                // registered views
  double completeness = 0.0;    // p̂_n(o) in [0, 1]
  double covered_fraction = 0.0;  // prior mass of directions with p(o|θ) >= the gap threshold
  std::vector<TypeModelGap> gaps;  // uncovered directions, largest gain first (at most a few)
  double best_gain = 0.0;       // predicted g of the best reachable next view
  double best_expected_gain = 0.0;  // best_gain · p(o|θ) there (what the turn is chosen by)
  double best_turn_rad = 0.0;   // turn about the vertical that shows it (left = counter-clockwise)
  Point3 best_side;             // its direction in the model frame (unit)
};

/// The robot's view-based type models behind a world (the session simulator implements it with
/// curio::perception3d; the agent sees only this interface). Views are learned when the robot
/// executes update(o, type, v) and learnView(o, v) on the world.
class TypeModels {
 public:
  virtual ~TypeModels() = default;
  /// The model of type `type` learned from object `object`, or nullopt when it has no view yet.
  /// An error Status means the world's perception itself failed.
  virtual Result<std::optional<TypeModelReport>> Report(const std::string& object,
                                                        const std::string& type) = 0;
};

/// The world the executor acts on. Implementations: session's simulator (closed loop) and
/// recording replayer (open loop). Not thread-safe; one agent drives one world.
class World {
 public:
  virtual ~World() = default;

  /// The world's clock (seconds since the session started).
  virtual double Now() const = 0;

  /// Advances the clock to the next observation (next frame, tutor line or simulator tick) and
  /// returns what arrived since the previous call. Once Finished(), returns FailedPrecondition. A
  /// malformed record in a recording is an InvalidData with its location; the caller may skip it
  /// (the next call continues after it).
  virtual Result<Observation> Observe() = 0;

  /// Carries out `action`, advancing the clock by its duration. In open loop the action is only
  /// acknowledged (kSucceeded, duration from the world's action-duration table). An error Status
  /// means the world itself is broken (not that the action failed: that is ActionResult).
  virtual Result<ActionResult> Execute(const RobotAction& action) = 0;

  /// True when the scenario / recording has nothing more to deliver.
  virtual bool Finished() const = 0;

  /// True when the world reacts to actions (simulator); false for a recording replayer.
  virtual bool ClosedLoop() const = 0;

  /// The view-based type models of the world's perception, or null when it has none (the
  /// default: recordings and the plain simulator).
  virtual TypeModels* type_models() { return nullptr; }
};

}  // namespace curio::agent
