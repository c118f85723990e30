// SPDX-License-Identifier: MIT
// Realisation of the robot's intentions (paper Table 3, §4.1): the realisation rules of the
// intention knowledge base choose how to refer to the target (deixis, a unique believed property,
// or pointing; George's action costs) and the certainty level of an answer (SYSTEM.md
// thresholds); the chosen content is then put into the words of the tutoring language, so every
// robot question parses back to the intention it came from (tests/dialogue).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "curio/dialogue/dialogue.h"
#include "rules.h"

namespace curio::dialogue {

using abduction::Literal;
using abduction::Observation;
using abduction::Problem;
using abduction::Proof;
using internal::Const;
using internal::Lit;

namespace {

constexpr const char* kTarget = "t";

std::string SetAtom(ConceptSet s) { return std::string(ConceptSetName(s)); }

double BelieveThreshold(const RealiserOptions& o, ConceptSet s) {
  return s == ConceptSet::kType ? o.believe_type : o.believe_colour_shape;
}
double CertainThreshold(const RealiserOptions& o, ConceptSet s) {
  return s == ConceptSet::kType ? o.certain_type : o.certain_colour_shape;
}

// The believed top value of `set` for an object, if any (the highest posterior listed).
const ValueBelief* Top(const ObjectView& o, ConceptSet set) {
  const ValueBelief* best = nullptr;
  for (const auto& p : o.properties)
    if (p.set == set && (best == nullptr || p.probability > best->probability)) best = &p;
  return best;
}

bool StartsWithVowelSound(std::string_view w) {
  if (w.empty()) return false;
  const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(w[0])));
  return c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
}

std::string Article(std::string_view w) { return StartsWithVowelSound(w) ? "an" : "a"; }

std::string Capitalise(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// "the red object", "the Pepsi can".
std::string DefiniteDescription(const Constraint& c, const Lexicon& lex) {
  if (c.set == ConceptSet::kType) return "the " + lex.Display(c.value);
  return "the " + lex.Display(c.value) + " object";
}

enum class RefChoice { kThis, kDescribe, kPoint };
struct Reference {
  RefChoice choice = RefChoice::kThis;
  std::optional<Constraint> describing;
  std::string rule;
  double cost = 0.0;
};

// Abduces the cheapest way to refer to the target (rules refer_*).
Result<Reference> ChooseReference(const RobotIntention& in, std::optional<ConceptSet> excluded,
                                  const DialogueState& state) {
  if (!in.target)
    return InvalidArgument(fmt::format("RobotIntention::target is required for {}",
                                       RobotActName(in.act)));
  const auto& opts = state.options().realiser;
  Problem p;
  p.name = "refer";
  p.observations.push_back(Observation{Lit("refer", {Const(kTarget)}), 10.0});
  if (in.distractors.empty()) p.facts.push_back(Lit("alone", {Const(kTarget)}));
  for (ConceptSet s : {ConceptSet::kType, ConceptSet::kColour, ConceptSet::kShape}) {
    if (excluded && *excluded == s) continue;
    const ValueBelief* top = Top(*in.target, s);
    if (top == nullptr || top->probability < BelieveThreshold(opts, s)) continue;
    bool unique = true;
    for (const auto& d : in.distractors) {
      const ValueBelief* other = Top(d, s);
      // A distractor without a believed value of this set could be meant too (George's domain:
      // every other candidate must have a different *believed* value).
      if (other == nullptr || other->probability < BelieveThreshold(opts, s) ||
          other->value == top->value) {
        unique = false;
        break;
      }
    }
    if (unique)
      p.facts.push_back(Lit("distinguishing", {Const(kTarget), Const(SetAtom(s)), Const(top->value)}));
  }
  CURIO_ASSIGN_OR_RETURN(Proof proof, internal::BestProof(state.rules(), p, "the reference"));
  Reference ref;
  ref.cost = proof.cost;
  if (!proof.nodes.empty()) ref.rule = proof.nodes.front().rule;
  for (const auto& a : proof.assumed) {
    if (a.literal.predicate == "describe" && a.literal.args.size() == 3) {
      ref.choice = RefChoice::kDescribe;
      auto set = ParseConceptSet(a.literal.args[1].name);
      if (set.has_value()) ref.describing = Constraint{*set, a.literal.args[2].name};
    } else if (a.literal.predicate == "point_at") {
      ref.choice = RefChoice::kPoint;
    }
  }
  if (ref.choice == RefChoice::kDescribe && !ref.describing)
    return Internal("realisation rule chose a description without a value");
  return ref;
}

enum class Level { kCertain, kBelief, kUnknown };
std::string_view LevelName(Level l) {
  switch (l) {
    case Level::kCertain: return "certain";
    case Level::kBelief: return "belief";
    case Level::kUnknown: return "unknown";
  }
  return "unknown";
}

// Abduces the certainty level of each value (rules answer_*); returns the levels in order.
Result<std::vector<Level>> AnswerLevels(const std::vector<ValueBelief>& values,
                                        const DialogueState& state, std::string& rule,
                                        double& cost) {
  const auto& opts = state.options().realiser;
  Problem p;
  p.name = "answer";
  for (const auto& v : values) {
    const Literal fact = Lit("", {Const(kTarget), Const(SetAtom(v.set)), Const(v.value)});
    if (v.probability >= CertainThreshold(opts, v.set)) {
      p.facts.push_back(Lit("certain", fact.args));
    } else if (v.probability >= BelieveThreshold(opts, v.set)) {
      p.facts.push_back(Lit("believed", fact.args));
    }
    p.observations.push_back(Observation{Lit("answer", fact.args), 10.0});
  }
  std::vector<Level> levels;
  if (values.empty()) return levels;
  CURIO_ASSIGN_OR_RETURN(Proof proof, internal::BestProof(state.rules(), p, "the answer"));
  cost = proof.cost;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string& r = i < proof.nodes.size() ? proof.nodes[i].rule : std::string();
    if (rule.empty()) rule = r;
    levels.push_back(r == "answer_certain" ? Level::kCertain
                     : r == "answer_belief" ? Level::kBelief
                                            : Level::kUnknown);
  }
  return levels;
}

// "a blue object", "a blue mug", "an elongated red object", "an ice tea bottle".
std::string IndefiniteDescription(const std::vector<ValueBelief>& values, const Lexicon& lex) {
  std::vector<std::string> adjectives;
  std::string noun = "object";
  for (ConceptSet s : {ConceptSet::kColour, ConceptSet::kShape})
    for (const auto& v : values)
      if (v.set == s) adjectives.push_back(lex.Display(v.value));
  for (const auto& v : values)
    if (v.set == ConceptSet::kType) noun = lex.Display(v.value);
  std::string words;
  for (const auto& a : adjectives) words += a + " ";
  words += noun;
  return Article(words) + " " + words;
}

// What goes after "It is": "red", "elongated", "a mug", or a combination.
std::string Complement(const std::vector<ValueBelief>& values, bool know_question,
                       const Lexicon& lex) {
  if (values.size() == 1 && !know_question) {
    const auto& v = values[0];
    if (v.set == ConceptSet::kType) return Article(v.value) + " " + lex.Display(v.value);
    return lex.Display(v.value);
  }
  return IndefiniteDescription(values, lex);
}

PendingQuestion Question(QuestionKind kind, ConceptSet feature, std::string hypothesis,
                         const ReferringExpression& about, const RobotIntention& in) {
  PendingQuestion q;
  q.kind = kind;
  q.feature = feature;
  q.hypothesis = std::move(hypothesis);
  q.about = about;
  q.about_id = in.target ? in.target->id : "";
  return q;
}

ReferringExpression AboutOf(const Reference& ref) {
  ReferringExpression r;
  if (ref.choice == RefChoice::kDescribe && ref.describing) {
    r.deixis = Deixis::kDefinite;
    r.constraints.push_back(*ref.describing);
    r.text = ref.describing->set == ConceptSet::kType ? "the " + ref.describing->value
                                                      : "the " + ref.describing->value + " object";
  } else {
    r.deixis = Deixis::kThis;
    r.text = "this";
  }
  return r;
}

}  // namespace

Result<Realisation> Realise(const RobotIntention& in, DialogueState& state) {
  CURIO_RETURN_IF_ERROR(state.options().realiser.Validate());
  const Lexicon& lex = state.lexicon();
  Realisation out;
  auto need_value = [&]() -> Status {
    if (in.value.empty())
      return InvalidArgument(
          fmt::format("RobotIntention::value is required for {}", RobotActName(in.act)));
    if (in.feature == ConceptSet::kOpen)
      return InvalidArgument("RobotIntention::feature must be colour, shape or type");
    return Status::Ok();
  };
  auto apply_reference = [&](const Reference& ref, bool open) -> std::string {
    out.rule = ref.rule;
    out.cost = ref.cost;
    out.describing = ref.describing;
    if (ref.choice == RefChoice::kDescribe) {
      out.reference = DefiniteDescription(*ref.describing, lex);
      return out.reference;
    }
    out.point = ref.choice == RefChoice::kPoint;
    out.reference = open ? "this object" : "this";
    return out.reference;
  };
  switch (in.act) {
    case RobotAct::kAskThisOpen: {
      if (in.feature == ConceptSet::kOpen)
        return InvalidArgument("RobotIntention::feature must be colour, shape or type");
      CURIO_ASSIGN_OR_RETURN(Reference ref, ChooseReference(in, in.feature, state));
      const std::string np = apply_reference(ref, true);
      out.text = in.feature == ConceptSet::kType
                     ? fmt::format("What is {}?", np)
                     : fmt::format("What {} is {}?", ConceptSetName(in.feature), np);
      state.SetPendingQuestion(Question(QuestionKind::kOpen, in.feature, "", AboutOf(ref), in));
      state.SetPreviousReferent(AboutOf(ref), in.target->id);
      break;
    }
    case RobotAct::kAskThisPolar: {
      CURIO_RETURN_IF_ERROR(need_value());
      CURIO_ASSIGN_OR_RETURN(Reference ref, ChooseReference(in, in.feature, state));
      const std::string np = apply_reference(ref, false);
      const std::string value = in.feature == ConceptSet::kType
                                    ? Article(in.value) + " " + lex.Display(in.value)
                                    : lex.Display(in.value);
      out.text = fmt::format("Is {} {}?", np, value);
      state.SetPendingQuestion(
          Question(QuestionKind::kPolar, in.feature, in.value, AboutOf(ref), in));
      state.SetPreviousReferent(AboutOf(ref), in.target->id);
      break;
    }
    case RobotAct::kAskForObject: {
      CURIO_RETURN_IF_ERROR(need_value());
      const std::string what = in.feature == ConceptSet::kType
                                   ? Article(in.value) + " " + lex.Display(in.value)
                                   : "something " + lex.Display(in.value);
      out.text = fmt::format("Please, show me {}.", what);
      break;
    }
    case RobotAct::kAnswerValue: {
      std::vector<ValueBelief> said;
      std::vector<Level> levels;
      CURIO_ASSIGN_OR_RETURN(levels, AnswerLevels(in.values, state, out.rule, out.cost));
      bool belief = false;
      for (std::size_t i = 0; i < in.values.size(); ++i) {
        if (levels[i] == Level::kUnknown) continue;
        said.push_back(in.values[i]);
        belief = belief || levels[i] == Level::kBelief;
      }
      if (said.empty()) {
        out.text = in.know_question ? "No." : "I don't know.";
        out.certainty = std::string(LevelName(Level::kUnknown));
      } else {
        out.certainty = std::string(LevelName(belief ? Level::kBelief : Level::kCertain));
        out.text = fmt::format("{} {}.", belief ? "I think it is" : "It is",
                               Complement(said, in.know_question, lex));
      }
      out.reference = "it";
      break;
    }
    case RobotAct::kAnswerPolar: {
      if (!(in.probability >= 0.0 && in.probability <= 1.0))
        return InvalidArgument(fmt::format(
            "RobotIntention::probability = {}; must be in [0, 1]", in.probability));
      std::vector<ValueBelief> v{{in.feature == ConceptSet::kOpen ? ConceptSet::kColour : in.feature,
                                  in.polarity ? "yes" : "no", in.probability}};
      CURIO_ASSIGN_OR_RETURN(std::vector<Level> levels, AnswerLevels(v, state, out.rule, out.cost));
      out.certainty = std::string(LevelName(levels[0]));
      if (levels[0] == Level::kCertain)
        out.text = in.polarity ? "Yes, it is." : "No, it is not.";
      else if (levels[0] == Level::kBelief)
        out.text = in.polarity ? "I think so." : "I don't think so.";
      else
        out.text = "I don't know.";
      out.reference = "it";
      break;
    }
    case RobotAct::kAskIfValue: {
      if (!in.value.empty()) {
        CURIO_RETURN_IF_ERROR(need_value());
        Reference ref;
        ref.choice = RefChoice::kDescribe;
        ref.describing = Constraint{in.feature, in.value};
        ref.rule = "given";
        apply_reference(ref, false);
        out.text = fmt::format("Do you mean {}?", out.reference);
        state.SetPendingQuestion(
            Question(QuestionKind::kIfValue, in.feature, in.value, AboutOf(ref), in));
        if (in.target) state.SetPreviousReferent(AboutOf(ref), in.target->id);
        break;
      }
      CURIO_ASSIGN_OR_RETURN(Reference ref, ChooseReference(in, std::nullopt, state));
      apply_reference(ref, false);
      if (ref.choice == RefChoice::kDescribe) {
        out.text = fmt::format("Do you mean {}?", out.reference);
        state.SetPendingQuestion(Question(QuestionKind::kIfValue, ref.describing->set,
                                          ref.describing->value, AboutOf(ref), in));
      } else {
        out.text = "Do you mean this one?";
        out.reference = "this one";
        state.SetPendingQuestion(
            Question(QuestionKind::kIfPoint, ConceptSet::kType, "", AboutOf(ref), in));
      }
      state.SetPreviousReferent(AboutOf(ref), in.target->id);
      break;
    }
    case RobotAct::kAskIfPoint: {
      out.text = "Do you mean this one?";
      out.point = true;
      out.reference = "this one";
      out.rule = "refer_point";
      ReferringExpression about{Deixis::kThis, {}, "this one"};
      PendingQuestion q;
      q.kind = QuestionKind::kIfPoint;
      q.feature = ConceptSet::kType;
      q.about = about;
      q.about_id = in.target ? in.target->id : "";
      state.SetPendingQuestion(q);
      state.SetPreviousReferent(about, q.about_id);
      break;
    }
    case RobotAct::kAcknowledge:
      switch (in.acknowledgement) {
        case Acknowledgement::kOk: out.text = "OK."; break;
        case Acknowledgement::kThankYou: out.text = "Thank you."; break;
        case Acknowledgement::kLetMeSee: out.text = "Let me see."; break;
      }
      break;
  }
  out.text = Capitalise(out.text);
  return out;
}

}  // namespace curio::dialogue
