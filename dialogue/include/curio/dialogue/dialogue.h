// SPDX-License-Identifier: MIT
#pragma once

// Intention recognition and realisation (George paper §2.5, §3.2.2): a tutor utterance is parsed
// into a logical form, which becomes a set of abductive observations; the intention rules (an
// abduction knowledge base, dialogue/data/intentions.kb, loaded at start-up) explain them by the
// least-cost proof (weighted abduction, Hobbs et al. 1993), given the dialogue context as facts
// (the previous referent, the robot's pending question, the lexicon). The intention rule used, the
// referring part, the asserted part and the proof's open assertions make up the Intention.
// Realisation runs the realisation rules of the same file backwards: the least-cost way to
// refer to the target (deixis, a unique believed property, or pointing) and the certainty level.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/result.h"
#include "curio/dialogue/lexicon.h"
#include "curio/dialogue/parser.h"
#include "curio/dialogue/types.h"

namespace curio::dialogue {

/// The intention rules loaded from a knowledge base file (opaque; shared between states).
class IntentionRules;

/// The path of the installed intention rules (CMake-defined: the source tree's
/// dialogue/data/intentions.kb, or CURIO_DIALOGUE_DATA_DIR/intentions.kb when that environment
/// variable is set).
std::string DefaultIntentionRulesPath();

/// Loads and checks the intention rules. InvalidData with file:line for a malformed rule,
/// NotFound when the file is missing, FailedPrecondition when a required intention rule is absent.
Result<std::shared_ptr<const IntentionRules>> LoadIntentionRules(const std::string& path);

/// Thresholds on the recognition posterior of the top value (SYSTEM.md "Known parameters",
/// read from George's planning domain): an answer is certain ("It is red.") at >= certain, a
/// belief ("I think it is red.") at >= believe, else "I don't know". Describing an object by a
/// property needs >= believe for that property.
struct RealiserOptions {
  double certain_colour_shape = 0.75;  // in (0, 1]; >= believe_colour_shape.
  double believe_colour_shape = 0.4;   // in (0, 1].
  double certain_type = 0.66;          // in (0, 1]; >= believe_type.
  double believe_type = 0.33;          // in (0, 1].
  Status Validate() const;
};

struct DialogueOptions {
  std::string rules_path;       // empty: DefaultIntentionRulesPath().
  ParseOptions parse;
  RealiserOptions realiser;
  bool learn_new_words = true;  // add the new values of a teaching utterance to the lexicon
  Status Validate() const;
};

/// The dialogue context: the lexicon, the previous referent (for "it"), the robot's pending
/// question, and the loaded rules. Interpret and Realise update it. Copyable (the rules are shared).
class DialogueState {
 public:
  /// Loads the rules at options.rules_path (or the default) and starts with Lexicon::Default().
  static Result<DialogueState> Create(const DialogueOptions& options = {});
  /// The same with given rules (no file access).
  DialogueState(std::shared_ptr<const IntentionRules> rules, DialogueOptions options = {});

  const Lexicon& lexicon() const { return lexicon_; }
  Lexicon& lexicon() { return lexicon_; }
  const DialogueOptions& options() const { return options_; }
  const IntentionRules& rules() const { return *rules_; }

  /// The referent of the previous utterance (robot's or tutor's), if any.
  const std::optional<ReferringExpression>& previous_referent() const { return previous_; }
  const std::string& previous_referent_id() const { return previous_id_; }
  void SetPreviousReferent(ReferringExpression ref, std::string id = "");
  /// The belief layer binds the last referent to a belief id after reference resolution.
  void BindPreviousReferent(std::string id) { previous_id_ = std::move(id); }

  /// The robot's question awaiting an answer (set by Realise for question acts, cleared when a
  /// tutor utterance answers it).
  const std::optional<PendingQuestion>& pending_question() const { return pending_; }
  void SetPendingQuestion(PendingQuestion q) { pending_ = std::move(q); }
  void ClearPendingQuestion() { pending_.reset(); }

  json::OrderedJson ToJson() const;

 private:
  std::shared_ptr<const IntentionRules> rules_;
  DialogueOptions options_;
  Lexicon lexicon_ = Lexicon::Default();
  std::optional<ReferringExpression> previous_;
  std::string previous_id_;
  std::optional<PendingQuestion> pending_;
};

/// Parses and interprets one tutor utterance in the context of `state`, then updates the state:
/// new values join the lexicon (teaching only), the referent becomes the previous referent, an
/// answered pending question is cleared. An utterance of several sentences gives one intention
/// when they combine (a bare "Yes."/"No." with the following sentence; sentences about the same
/// referent, e.g. "The blue object is a bottle. It is elongated."), otherwise the first act is
/// interpreted and the rest refused (use InterpretAll).
/// Errors: InvalidData "not understood: <reason>" for utterances outside the language; the state
/// is then unchanged.
Result<Intention> Interpret(std::string_view utterance, DialogueState& state);

/// Every dialogue act of the utterance, in order, each interpreted in the context left by the one
/// before (so "This is red. That one is blue." gives two intentions).
Result<std::vector<Intention>> InterpretAll(std::string_view utterance, DialogueState& state);

/// The logical form alone (no context, no state change).
Result<LogicalForm> ParseUtterance(std::string_view utterance, const DialogueState& state);

/// Realises a robot intention as text; question acts become the state's pending question and the
/// target the previous referent. InvalidArgument when a field the act needs is missing.
Result<Realisation> Realise(const RobotIntention& intention, DialogueState& state);

}  // namespace curio::dialogue
