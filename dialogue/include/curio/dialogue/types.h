// SPDX-License-Identifier: MIT
#pragma once

// The vocabulary of curio's dialogue layer: concept sets and values, referring expressions, the
// logical form of a tutor utterance, the tutor's recognised communicative intention and the
// robot's intention to be realised as text (George paper §2.5, §3.2.2, §4.1, Tables 2-3; the
// InterpretedIntention fields of the original system: type, subtype, feature, hypothesis,
// asserted value and polarity, about).
//
// Concept values are lower-case surface words separated by single spaces ("red", "elongated",
// "ice tea bottle"), the same strings the agent and the belief layer use.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"

namespace curio::dialogue {

/// The three concept sets of the paper (§4.2.1). kOpen marks, in a logical form only, a new
/// adjective whose set the sentence does not tell ("This is a mauve object."); intention
/// recognition always resolves it, so an Intention never contains kOpen.
enum class ConceptSet : std::uint8_t { kColour, kShape, kType, kOpen };

/// "colour", "shape", "type", "open".
std::string_view ConceptSetName(ConceptSet set);
/// Inverse of ConceptSetName (also accepts "color"); InvalidData naming the word otherwise.
Result<ConceptSet> ParseConceptSet(std::string_view name);

/// One property of a referent: (concept set, value), e.g. (colour, "red").
struct Constraint {
  ConceptSet set = ConceptSet::kColour;
  std::string value;
  friend bool operator==(const Constraint&, const Constraint&) = default;
};
std::ostream& operator<<(std::ostream& os, const Constraint& c);

/// How a referring expression picks its referent.
enum class Deixis : std::uint8_t {
  kNone,        // no referent (e.g. "Look around.")
  kThis,        // "this", "this object", "this one", "this red object": the attended object
  kThat,        // "that", "that one": a pointed-at or the other salient object
  kIt,          // "it": anaphora to the previous referent of the dialogue
  kDefinite,    // "the yellow elongated object", "the coke can": resolved by its properties
  kIndefinite,  // "something red", "a blue object" (requests: any object with the properties)
};
/// "none", "this", "that", "it", "definite", "indefinite".
std::string_view DeixisName(Deixis deixis);
Result<Deixis> ParseDeixis(std::string_view name);

/// The referring part of an utterance: a deixis kind and the properties it names.
struct ReferringExpression {
  Deixis deixis = Deixis::kNone;
  std::vector<Constraint> constraints;  // in the order spoken
  std::string text;                     // the words, e.g. "the yellow elongated object"
  friend bool operator==(const ReferringExpression&, const ReferringExpression&) = default;
};

// ---------------------------------------------------------------------------------------------
// Logical form (what the parser produces, before intention recognition).

enum class Mood : std::uint8_t { kDeclarative, kInterrogative, kImperative };
std::string_view MoodName(Mood mood);

enum class ClauseKind : std::uint8_t {
  kAscription,     // NP is [not] PRED: "This is a red object.", "It is yellow."
  kPolarQuestion,  // is NP PRED?: "Is the coke can blue?"
  kOpenQuestion,   // "What colour is the tea box?", "What is the green object?",
                   // "Do you know what this is?" (asked set absent: any property)
  kPolarity,       // "Yes.", "No.", "Yes, it is." (an answer particle, possibly with ellipsis)
  kRequest,        // "Show me something red.", "Point at the blue object.", "Look around."
};
std::string_view ClauseKindName(ClauseKind kind);

/// One sentence of an utterance in logical form.
struct Clause {
  ClauseKind kind = ClauseKind::kAscription;
  Mood mood = Mood::kDeclarative;
  ReferringExpression subject;          // the referring part (deixis kNone when there is none)
  std::vector<Constraint> predicate;    // ascription / polar question: the properties said or asked
  bool negated = false;                 // "This is not red.", "No, it is not."
  std::optional<ConceptSet> asked;      // open question: the set asked about; absent = any
  bool know_question = false;           // open question phrased "Do you know what ... is?"
  std::optional<bool> polarity;         // kPolarity: yes = true, no = false
  std::string verb;                     // kRequest: "show", "point", "look", "look around"
  std::vector<Constraint> new_values;   // words not in the lexicon, taken as new values
  std::string text;                     // the sentence as tokenised
  friend bool operator==(const Clause&, const Clause&) = default;
};

/// An utterance in logical form: its sentences in order ("No. This is yellow." has two).
struct LogicalForm {
  std::vector<Clause> clauses;
  /// Compact one-line rendering, e.g. `decl:ascribe(this; colour=red)`; see docs/dialogue.md.
  std::string ToString() const;
  friend bool operator==(const LogicalForm&, const LogicalForm&) = default;
};

// ---------------------------------------------------------------------------------------------
// The robot's pending question (what a tutor answer belongs to).

/// The kinds of robot question a tutor may answer (Table 3).
enum class QuestionKind : std::uint8_t {
  kOpen,       // askThisOpen(c): "What colour is this object?"
  kPolar,      // askThisPolar(v): "Is this red?"
  kIfValue,    // askIfValue(v): "Do you mean the coffee box?"
  kIfPoint,    // askIfPoint: "Do you mean this one?"
};
std::string_view QuestionKindName(QuestionKind kind);

struct PendingQuestion {
  QuestionKind kind = QuestionKind::kOpen;
  ConceptSet feature = ConceptSet::kColour;  // the set asked about (askIfValue: the describing set)
  std::string hypothesis;                    // polar / ifValue: the value asked about
  ReferringExpression about;                 // the object the question is about
  std::string about_id;                      // its belief / object id when known
  friend bool operator==(const PendingQuestion&, const PendingQuestion&) = default;
};

// ---------------------------------------------------------------------------------------------
// The tutor's recognised intention.

enum class IntentionKind : std::uint8_t {
  kTeach,        // tellThis(v): "This is a red object." (situated tutor-driven learning)
  kAskPolar,     // "Is the coke can blue?"
  kAskOpen,      // askValue(c,v): "What shape is the yellow object?"
  kAnswerPolar,  // answerPolar: "Yes." to a pending polar question or reference check
  kAnswerOpen,   // answerOpen(v): "It is yellow." to a pending open question
  kCorrect,      // "No. This is yellow.": falsifies the pending hypothesis and gives the value
  kRequest,      // "Show me something red.", "Point at the blue object."
};
/// "teach", "askPolar", "askOpen", "answerPolar", "answerOpen", "correct", "request".
std::string_view IntentionKindName(IntentionKind kind);
Result<IntentionKind> ParseIntentionKind(std::string_view name);

/// George's InterpretedIntention type and subtype.
enum class IntentionType : std::uint8_t { kAssertion, kQuestion, kRequest };
enum class IntentionSubtype : std::uint8_t { kAscription, kPolar, kOpen, kAction };
std::string_view IntentionTypeName(IntentionType type);
std::string_view IntentionSubtypeName(IntentionSubtype subtype);

/// The tutor's communicative intention: the referring part (`about`) separated from the asserted
/// part (`asserted`, `asserted_polarity`), with the facts still to be checked (`assertions`: the
/// open assertions of the abductive proof, e.g. `colour(r1,red)` for a referent property, or
/// `pending(q,polar,colour,red)` when an answer's question is not in the context).
struct Intention {
  IntentionKind kind = IntentionKind::kTeach;
  IntentionType type = IntentionType::kAssertion;
  IntentionSubtype subtype = IntentionSubtype::kAscription;
  std::optional<ConceptSet> feature;   // the set talked about; absent: any ("Do you know what this is?")
  std::string hypothesis;              // askPolar: value asked; answerPolar/correct: pending value
  std::vector<Constraint> asserted;    // values told (teach, answerOpen, correct), may be several
  std::optional<bool> asserted_polarity;  // answers and teaching: true/false; absent for questions
  ReferringExpression about;           // the referent, anaphora and ellipsis resolved
  std::string about_id;                // the referent's belief/object id, when the state knows it
  bool anaphoric = false;              // `about` was taken from the dialogue context
  std::string action;                  // request: "show", "point", "look", "look around"
  std::optional<PendingQuestion> answers;  // the robot question this utterance answers
  std::vector<std::string> assertions;     // facts to check, as atoms (see docs/dialogue.md)
  std::vector<Constraint> new_values;      // values this utterance added to the lexicon
  std::string rule;                    // the intention rule of the least-cost proof
  double cost = 0.0;                   // its cost (weighted abduction)
  LogicalForm logical_form;

  /// The first asserted value, or "" (George's single asserted-value field).
  std::string asserted_value() const { return asserted.empty() ? std::string() : asserted[0].value; }
  friend bool operator==(const Intention&, const Intention&) = default;
};

// ---------------------------------------------------------------------------------------------
// The robot's intention (to realise as text).

enum class RobotAct : std::uint8_t {
  kAskThisOpen,   // "What colour is this object?"
  kAskThisPolar,  // "Is this red?", "Is the Pepsi can blue?"
  kAskForObject,  // "Please, show me something blue."
  kAnswerValue,   // "It is red." / "I think it is red." / "I don't know." / "No."
  kAnswerPolar,   // "Yes, it is." / "I think so." / "No, it is not." / "I don't know."
  kAskIfValue,    // "Do you mean the coffee box?"
  kAskIfPoint,    // "Do you mean this one?"
  kAcknowledge,   // "OK." / "Thank you." / "Let me see."
};
/// Table 3 names: "askThisOpen", ..., "acknowledge".
std::string_view RobotActName(RobotAct act);
Result<RobotAct> ParseRobotAct(std::string_view name);

enum class Acknowledgement : std::uint8_t { kOk, kThankYou, kLetMeSee };
std::string_view AcknowledgementName(Acknowledgement ack);  // "ok", "thank you", "let me see"

/// A value the robot believes with its recognition posterior.
struct ValueBelief {
  ConceptSet set = ConceptSet::kColour;
  std::string value{};
  double probability = 1.0;  // in [0, 1]
  friend bool operator==(const ValueBelief&, const ValueBelief&) = default;
};

/// What the robot believes about one object: its top value per concept set.
struct ObjectView {
  std::string id{};
  std::vector<ValueBelief> properties{};
  friend bool operator==(const ObjectView&, const ObjectView&) = default;
};

/// A robot intention. Fields used per act:
///   askThisOpen: feature, target; askThisPolar: feature, value, target;
///   askForObject: feature, value; answerValue: values (empty = nothing known), know_question;
///   answerPolar: polarity, probability; askIfValue: target (+ value to force the describing
///   value); askIfPoint: target; acknowledge: acknowledgement.
/// `target` and `distractors` (the other potential referents) drive the reference choice:
/// "this" when there are no distractors, else a unique believed property, else pointing.
struct RobotIntention {
  RobotAct act = RobotAct::kAcknowledge;
  ConceptSet feature = ConceptSet::kColour;
  std::string value{};
  std::vector<ValueBelief> values{};
  bool know_question = false;     // answering "Do you know what this is?": "No." when unknown
  bool polarity = true;
  double probability = 1.0;       // answerPolar: belief in the answer
  Acknowledgement acknowledgement = Acknowledgement::kOk;
  std::optional<ObjectView> target{};
  std::vector<ObjectView> distractors{};
};

/// A realised robot utterance.
struct Realisation {
  std::string text;                // e.g. "Is the pepsi can blue?"
  bool point = false;              // the robot must point at the target while saying it
  std::string reference;           // how the target was referred to: "this", "it", "the pepsi can"
  std::optional<Constraint> describing;  // the unique property used for verbal reference
  std::string certainty;           // answerValue/answerPolar: "certain" | "belief" | "unknown"
  std::string rule;                // the realisation rule of the least-cost proof
  double cost = 0.0;
};

// ---------------------------------------------------------------------------------------------
// JSON (the forms `curio parse --json` prints and `curio say` reads; docs/dialogue.md).

json::OrderedJson ToJson(const ReferringExpression& ref);
json::OrderedJson ToJson(const Clause& clause);
json::OrderedJson ToJson(const LogicalForm& lf);
json::OrderedJson ToJson(const PendingQuestion& q);
json::OrderedJson ToJson(const Intention& intention);
json::OrderedJson ToJson(const RobotIntention& intention);
json::OrderedJson ToJson(const Realisation& realisation);
/// Reads a robot intention, e.g. {"act":"answerValue","values":[{"set":"colour","value":"red",
/// "probability":0.8}]}; InvalidData naming the field (e.g. `field "values[0].probability"`).
Result<RobotIntention> RobotIntentionFromJson(const json::Json& j, const std::string& file = "<input>");
Result<PendingQuestion> PendingQuestionFromJson(const json::Json& j, const std::string& file = "<input>");

}  // namespace curio::dialogue
