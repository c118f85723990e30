// SPDX-License-Identifier: MIT
#pragma once

// A generated corpus of tutor utterances with gold logical forms and gold intentions: templates
// (one per tutor act of Table 2 and its relatives) × vocabulary (the lexicon's values and unseen
// words) × paraphrases (wording, case, punctuation), each with the dialogue context it is said
// in. Used by the accuracy test and the benchmark; deterministic for a seed (curio::Rng).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "curio/core/status.h"
#include "curio/dialogue/dialogue.h"
#include "curio/dialogue/types.h"

namespace curio::dialogue {

/// The parts of an Intention the corpus checks ("exact intention").
struct GoldIntention {
  IntentionKind kind = IntentionKind::kTeach;
  std::optional<ConceptSet> feature;
  std::string hypothesis;
  std::vector<Constraint> asserted;
  std::optional<bool> asserted_polarity;
  Deixis deixis = Deixis::kNone;
  std::vector<Constraint> about;
  std::string action;
  std::optional<QuestionKind> answers;
};

struct CorpusItem {
  std::string template_name;   // e.g. "tell_colour"
  std::string utterance;
  std::optional<PendingQuestion> pending;          // the robot's question before it, if any
  std::optional<ReferringExpression> previous;     // the previous referent, if any
  std::string gold_form;                            // LogicalForm::ToString of the utterance
  GoldIntention gold;
};

struct CorpusOptions {
  std::uint64_t seed = 20261213;
  int size = 1200;  // >= 1
  Status Validate() const;
};

/// Generates `options.size` items (template chosen uniformly, then vocabulary and paraphrase).
Result<std::vector<CorpusItem>> GenerateCorpus(const CorpusOptions& options);

/// Sets up `state` for an item (pending question, previous referent), as the robot would have.
void PrepareState(const CorpusItem& item, DialogueState& state);

/// "" when `in` matches the gold intention, else the differing fields ("kind: teach vs answerOpen").
std::string CompareIntention(const Intention& in, const GoldIntention& gold);

}  // namespace curio::dialogue
