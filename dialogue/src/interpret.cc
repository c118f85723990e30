// SPDX-License-Identifier: MIT
// Intention recognition by weighted abduction over the intention rules (George paper §2.5;
// Hobbs et al. 1993; assertions after Brenner & Nebel 2009): the logical form of one dialogue act
// becomes observations, the dialogue state becomes facts, and the least-cost proof names the
// intention, binds the referent and leaves the facts to check as open assertions.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <utility>

#include "curio/abduction/format.h"
#include "curio/dialogue/dialogue.h"
#include "rules.h"

namespace curio::dialogue {

using abduction::Literal;
using abduction::Observation;
using abduction::Problem;
using abduction::Proof;
using abduction::Term;

namespace internal {

Term Const(const std::string& name) { return Term::Const(name); }
Literal Lit(std::string predicate, std::vector<Term> args) {
  return Literal{std::move(predicate), std::move(args)};
}

Result<Proof> BestProof(const IntentionRules& rules, const Problem& problem,
                        const std::string& what) {
  std::set<std::string> roots;
  for (const auto& o : problem.observations) roots.insert(o.literal.predicate);
  CURIO_ASSIGN_OR_RETURN(abduction::CompiledKb kb, rules.Relevant(roots));
  CURIO_ASSIGN_OR_RETURN(abduction::AbductionResult r, abduction::Abduce(rules.options, kb, problem));
  if (!r.summary.usable || r.proofs.empty())
    return InvalidData(fmt::format("not understood: no intention rule explains {} ({})", what,
                                   r.summary.message));
  return std::move(r.proofs.front());
}

}  // namespace internal

Result<abduction::CompiledKb> IntentionRules::Relevant(const std::set<std::string>& roots) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = relevant_.find(roots);
  if (it != relevant_.end()) return it->second;
  std::set<std::string> reached = roots;
  std::vector<std::string> todo(roots.begin(), roots.end());
  std::vector<char> used(kb.rules.size(), 0);
  while (!todo.empty()) {
    const std::string pred = todo.back();
    todo.pop_back();
    for (std::size_t i = 0; i < kb.rules.size(); ++i) {
      const auto& rule = kb.rules[i];
      if (used[i] != 0) continue;
      const bool heads = std::any_of(rule.head.begin(), rule.head.end(),
                                     [&](const Literal& h) { return h.predicate == pred; });
      if (!heads) continue;
      used[i] = 1;
      for (const auto& a : rule.body)
        if (!a.literal.IsBuiltin() && reached.insert(a.literal.predicate).second)
          todo.push_back(a.literal.predicate);
    }
  }
  abduction::KnowledgeBase sub;
  for (std::size_t i = 0; i < kb.rules.size(); ++i)
    if (used[i] != 0) sub.rules.push_back(kb.rules[i]);
  for (const auto& f : kb.facts)
    if (reached.count(f.predicate) != 0) sub.facts.push_back(f);
  CURIO_ASSIGN_OR_RETURN(abduction::CompiledKb compiled,
                         abduction::CompiledKb::Compile(std::move(sub), options.max_depth));
  return relevant_.emplace(roots, std::move(compiled)).first->second;
}

namespace {

using internal::Const;
using internal::Lit;

// Rules every intention knowledge base must define (the names Interpret reads back).
constexpr std::array<std::string_view, 12> kRequiredRules{
    "teach",        "teach_negative", "answer_open", "correct",  "correct_particle",
    "answer_polar", "answer_polar_open", "ask_polar", "ask_open", "request",
    "ref_it",       "property"};

constexpr const char* kUtterance = "u";
constexpr const char* kPrevious = "rp";
constexpr const char* kQuestionReferent = "rq";

std::string QuestionAtom(QuestionKind k) {
  switch (k) {
    case QuestionKind::kOpen: return "open";
    case QuestionKind::kPolar: return "polar";
    case QuestionKind::kIfValue: return "if_value";
    case QuestionKind::kIfPoint: return "if_point";
  }
  return "open";
}

std::string DeixisAtom(Deixis d) { return std::string(DeixisName(d)); }

Term SetTerm(ConceptSet set, int& fresh) {
  if (set == ConceptSet::kOpen) return Term::Var(fmt::format("S{}", fresh++));
  return Const(std::string(ConceptSetName(set)));
}

// A dialogue act: an optional answer particle and an optional body clause.
struct Act {
  const Clause* particle = nullptr;
  const Clause* body = nullptr;
};

std::vector<Act> GroupActs(const LogicalForm& lf) {
  std::vector<Act> acts;
  for (std::size_t i = 0; i < lf.clauses.size(); ++i) {
    const Clause& c = lf.clauses[i];
    Act a;
    if (c.kind == ClauseKind::kPolarity) {
      a.particle = &c;
      const bool bare = c.subject.deixis == Deixis::kNone;
      if (bare && i + 1 < lf.clauses.size() && lf.clauses[i + 1].kind != ClauseKind::kPolarity) {
        a.body = &lf.clauses[++i];
      }
    } else {
      a.body = &c;
    }
    acts.push_back(a);
  }
  return acts;
}

bool SameReferent(const DialogueState& s) {
  if (!s.pending_question() || !s.previous_referent()) return false;
  const auto& q = *s.pending_question();
  if (!q.about_id.empty() || !s.previous_referent_id().empty())
    return q.about_id == s.previous_referent_id();
  return q.about == *s.previous_referent();
}

// Builds the abduction problem of one act. Observation indices of interest are recorded.
struct Encoded {
  Problem problem;
  int content = -1;   // index of the first content observation
  int refers = -1;    // index of the refers/3 observation
  std::vector<int> says;  // indices of says/4 observations, in predicate order
};

Encoded Encode(const Act& act, const DialogueState& state) {
  Encoded e;
  Problem& p = e.problem;
  p.name = "act";
  const Term u = Const(kUtterance);
  const Term r = Term::Var("R");
  int fresh = 0;
  auto obs = [&](Literal l) {
    p.observations.push_back(Observation{std::move(l), 10.0});
    return static_cast<int>(p.observations.size()) - 1;
  };
  auto value_fact = [&](const Constraint& c, bool is_new) {
    if (is_new) {
      p.facts.push_back(Lit("new_value", {Const(c.value)}));
    } else if (c.set != ConceptSet::kOpen) {
      p.facts.push_back(Lit("in_set", {Const(c.value), Const(std::string(ConceptSetName(c.set)))}));
    }
  };
  auto is_new = [&](const Clause& c, const Constraint& k) {
    return std::find(c.new_values.begin(), c.new_values.end(), k) != c.new_values.end();
  };
  if (act.particle != nullptr) {
    const bool yes = act.particle->polarity.value_or(false);
    const int i = obs(Lit("particle", {u, Const(yes ? "yes" : "no")}));
    e.content = i;
  }
  const Clause* b = act.body;
  int body_content = -1;
  if (b != nullptr) {
    switch (b->kind) {
      case ClauseKind::kAscription:
        for (const auto& c : b->predicate) {
          const int i = obs(Lit(b->negated ? "denies" : "says",
                                {u, r, SetTerm(c.set, fresh), Const(c.value)}));
          if (!b->negated) e.says.push_back(i);
          if (body_content < 0) body_content = i;
          value_fact(c, is_new(*b, c));
        }
        break;
      case ClauseKind::kPolarQuestion:
        for (const auto& c : b->predicate) {
          const int i = obs(Lit("asks_if", {u, r, SetTerm(c.set, fresh), Const(c.value)}));
          if (body_content < 0) body_content = i;
          value_fact(c, false);
        }
        break;
      case ClauseKind::kOpenQuestion: {
        const Term set = b->asked ? Const(std::string(ConceptSetName(*b->asked))) : Const("any");
        body_content = obs(Lit("asks", {u, r, set}));
        break;
      }
      case ClauseKind::kRequest: {
        std::string verb = b->verb;
        std::replace(verb.begin(), verb.end(), ' ', '_');
        body_content = obs(Lit("requests", {u, Const(verb), r}));
        break;
      }
      case ClauseKind::kPolarity:
        break;
    }
    if (b->subject.deixis != Deixis::kNone) {
      e.refers = obs(Lit("refers", {u, r, Const(DeixisAtom(b->subject.deixis))}));
      for (const auto& c : b->subject.constraints) {
        obs(Lit("described", {r, Const(std::string(ConceptSetName(c.set))), Const(c.value)}));
        value_fact(c, false);
      }
    }
  }
  if (body_content >= 0) e.content = body_content;
  // Context.
  if (state.previous_referent()) p.facts.push_back(Lit("previous", {Const(kPrevious)}));
  if (const auto& q = state.pending_question()) {
    const std::string x = SameReferent(state) ? kPrevious : kQuestionReferent;
    p.facts.push_back(Lit("pending", {Const("q"), Const(QuestionAtom(q->kind)),
                                      Const(std::string(ConceptSetName(q->feature))),
                                      Const(q->hypothesis.empty() ? "none" : q->hypothesis),
                                      Const(x)}));
    if (!q->hypothesis.empty())
      p.facts.push_back(
          Lit("in_set", {Const(q->hypothesis), Const(std::string(ConceptSetName(q->feature)))}));
  }
  return e;
}

std::optional<IntentionKind> KindFromAtom(const std::string& atom) {
  static constexpr std::array<std::pair<std::string_view, IntentionKind>, 7> kAtoms{{
      {"teach", IntentionKind::kTeach},
      {"ask_polar", IntentionKind::kAskPolar},
      {"ask_open", IntentionKind::kAskOpen},
      {"answer_polar", IntentionKind::kAnswerPolar},
      {"answer_open", IntentionKind::kAnswerOpen},
      {"correct", IntentionKind::kCorrect},
      {"request", IntentionKind::kRequest},
  }};
  for (const auto& [a, k] : kAtoms)
    if (a == atom) return k;
  return std::nullopt;
}

// Priority among intent literals of one proof (a correction or answer is the act's point; a
// teaching value riding along is part of it).
int Rank(IntentionKind k) {
  switch (k) {
    case IntentionKind::kCorrect: return 0;
    case IntentionKind::kAnswerOpen: return 1;
    case IntentionKind::kAnswerPolar: return 2;
    case IntentionKind::kAskPolar: return 3;
    case IntentionKind::kAskOpen: return 4;
    case IntentionKind::kRequest: return 5;
    case IntentionKind::kTeach: return 6;
  }
  return 7;
}

// Replaces the subject's term by a readable name in an assertion.
Term Rename(const Term& t, const Term& from, const Term& to) {
  if (t == from) return to;
  Term out = t;
  for (auto& a : out.args) a = Rename(a, from, to);
  return out;
}

std::string AssertionText(const Literal& l, const Term& subject, const Term& name) {
  Literal x = l;
  for (auto& a : x.args) a = Rename(a, subject, name);
  return x.ToString();
}

Result<Intention> InterpretAct(const Act& act, const LogicalForm& lf, DialogueState& state) {
  Encoded e = Encode(act, state);
  if (e.problem.observations.empty() || e.content < 0)
    return InvalidData("not understood: the act has no content");
  CURIO_ASSIGN_OR_RETURN(Proof proof,
                         internal::BestProof(state.rules(), e.problem, "\"" + lf.ToString() + "\""));
  Intention in;
  in.logical_form = lf;
  in.cost = proof.cost;
  // The intention kind: the assumed intent(u, K) literals.
  std::optional<IntentionKind> kind;
  for (const auto& a : proof.assumed) {
    if (a.literal.predicate != "intent" || a.literal.args.size() != 2) continue;
    if (auto k = KindFromAtom(a.literal.args[1].name))
      if (!kind || Rank(*k) < Rank(*kind)) kind = k;
  }
  if (!kind)
    return InvalidData(fmt::format("not understood: the least-cost explanation of \"{}\" assumes "
                                   "no intention (cost {:.2f})",
                                   lf.ToString(), proof.cost));
  in.kind = *kind;
  // The rule that explained the content observation.
  const auto& nodes = proof.nodes;
  auto rule_of = [&](int obs_index) -> std::string {
    if (obs_index < 0 || obs_index >= static_cast<int>(nodes.size())) return "";
    const auto& n = nodes[static_cast<std::size_t>(obs_index)];
    if (n.fate == abduction::ProofNode::Fate::kBackchained) return n.rule;
    if (n.fate == abduction::ProofNode::Fate::kFactored && n.merged_into >= 0 &&
        n.merged_into < static_cast<int>(nodes.size()))
      return nodes[static_cast<std::size_t>(n.merged_into)].rule;
    return "";
  };
  in.rule = rule_of(e.content);
  // The subject under the final substitution: bound to the previous or the question's referent?
  Term subject = Term::Var("R");
  if (e.refers >= 0 && e.refers < static_cast<int>(nodes.size()))
    subject = nodes[static_cast<std::size_t>(e.refers)].literal.args[1];
  else if (!e.says.empty() && e.says[0] < static_cast<int>(nodes.size()))
    subject = nodes[static_cast<std::size_t>(e.says[0])].literal.args[1];
  const bool to_previous = !subject.is_variable() && subject.name == kPrevious;
  const bool to_question = !subject.is_variable() && subject.name == kQuestionReferent;

  const Clause* b = act.body;
  const auto& pending = state.pending_question();
  // Asserted values with their sets resolved from the proof (new adjectives).
  if (b != nullptr && b->kind == ClauseKind::kAscription) {
    for (std::size_t i = 0; i < b->predicate.size(); ++i) {
      Constraint c = b->predicate[i];
      if (c.set == ConceptSet::kOpen && !b->negated && i < e.says.size()) {
        const auto& lit = nodes[static_cast<std::size_t>(e.says[i])].literal;
        auto set = ParseConceptSet(lit.args[2].name);
        if (lit.args[2].is_variable() || !set.has_value() || *set == ConceptSet::kOpen)
          return InvalidData(fmt::format("not understood: cannot tell which concept \"{}\" is "
                                         "(say e.g. \"Its colour is {}.\")",
                                         c.value, c.value));
        c.set = *set;
      } else if (c.set == ConceptSet::kOpen) {
        c.set = ConceptSet::kColour;  // a negated new adjective: the open class (docs)
      }
      in.asserted.push_back(c);
      if (std::find(b->new_values.begin(), b->new_values.end(), b->predicate[i]) !=
          b->new_values.end())
        in.new_values.push_back(c);
    }
  }
  // The referring part.
  if (b != nullptr) in.about = b->subject;
  if (in.about.deixis == Deixis::kIt || to_previous) {
    if (state.previous_referent() && to_previous) {
      const auto& prev = *state.previous_referent();
      // "it" takes the previous referent's description; a deictic/definite keeps its words.
      if (in.about.deixis == Deixis::kIt) in.about = prev;
      in.about_id = state.previous_referent_id();
      in.anaphoric = true;
    }
  }
  const bool answers = in.kind == IntentionKind::kAnswerOpen ||
                       in.kind == IntentionKind::kAnswerPolar || in.kind == IntentionKind::kCorrect;
  if (answers && pending && in.rule != "answer_polar_open") {
    in.answers = *pending;
    if (to_question || to_previous || b == nullptr || b->subject.deixis == Deixis::kIt ||
        b->subject.deixis == Deixis::kThis || b->subject.deixis == Deixis::kNone) {
      in.about = pending->about;
      in.about_id = pending->about_id;
      in.anaphoric = true;
    }
  }
  switch (in.kind) {
    case IntentionKind::kTeach:
      in.type = IntentionType::kAssertion;
      in.subtype = IntentionSubtype::kAscription;
      in.asserted_polarity = !(b != nullptr && b->negated);
      break;
    case IntentionKind::kAnswerOpen:
      in.type = IntentionType::kAssertion;
      in.subtype = IntentionSubtype::kAscription;
      in.asserted_polarity = true;
      break;
    case IntentionKind::kCorrect:
      in.type = IntentionType::kAssertion;
      in.subtype = IntentionSubtype::kPolar;
      in.asserted_polarity = false;
      break;
    case IntentionKind::kAnswerPolar: {
      in.type = IntentionType::kAssertion;
      in.subtype = IntentionSubtype::kPolar;
      bool yes = act.particle != nullptr && act.particle->polarity.value_or(false);
      if (act.particle != nullptr && act.particle->negated) yes = false;
      in.asserted_polarity = yes;
      break;
    }
    case IntentionKind::kAskPolar:
      in.type = IntentionType::kQuestion;
      in.subtype = IntentionSubtype::kPolar;
      break;
    case IntentionKind::kAskOpen:
      in.type = IntentionType::kQuestion;
      in.subtype = IntentionSubtype::kOpen;
      break;
    case IntentionKind::kRequest:
      in.type = IntentionType::kRequest;
      in.subtype = IntentionSubtype::kAction;
      in.action = b != nullptr ? b->verb : "";
      break;
  }
  // Feature and hypothesis.
  if (in.answers) {
    in.feature = in.answers->feature;
    in.hypothesis = in.answers->hypothesis;
  } else if (b != nullptr && b->kind == ClauseKind::kOpenQuestion) {
    in.feature = b->asked;
  } else if (b != nullptr && b->kind == ClauseKind::kPolarQuestion && !b->predicate.empty()) {
    in.feature = b->predicate[0].set;
    in.hypothesis = b->predicate[0].value;
  } else if (!in.asserted.empty()) {
    in.feature = in.asserted[0].set;
  } else if (b != nullptr && b->kind == ClauseKind::kRequest && !b->subject.constraints.empty()) {
    in.feature = b->subject.constraints[0].set;
  }
  // Facts left to check.
  const Term name = Const(in.about_id.empty() ? "r" : in.about_id);
  for (const auto& a : proof.open_assertions)
    in.assertions.push_back(AssertionText(a.literal, subject, name));
  return in;
}

void Commit(const Intention& in, DialogueState& state) {
  if (state.options().learn_new_words)
    for (const auto& c : in.new_values)
      if (c.set != ConceptSet::kOpen) state.lexicon().Add(c.set, c.value);
  if (in.answers) state.ClearPendingQuestion();
  if (in.about.deixis != Deixis::kNone) state.SetPreviousReferent(in.about, in.about_id);
}

// Merges `next` into `first` when both are teaching acts about the same referent.
bool Merge(Intention& first, const Intention& next) {
  if (first.kind != next.kind || !next.anaphoric) return false;
  if (first.kind != IntentionKind::kTeach && first.kind != IntentionKind::kAnswerOpen &&
      first.kind != IntentionKind::kCorrect)
    return false;
  if (!(next.about == first.about && next.about_id == first.about_id)) return false;
  if (first.asserted_polarity != next.asserted_polarity) return false;
  for (const auto& c : next.asserted) first.asserted.push_back(c);
  for (const auto& c : next.new_values) first.new_values.push_back(c);
  for (const auto& a : next.assertions)
    if (std::find(first.assertions.begin(), first.assertions.end(), a) == first.assertions.end())
      first.assertions.push_back(a);
  for (const auto& c : next.logical_form.clauses) first.logical_form.clauses.push_back(c);
  first.cost += next.cost;
  return true;
}

LogicalForm ActForm(const Act& act) {
  LogicalForm lf;
  if (act.particle != nullptr) lf.clauses.push_back(*act.particle);
  if (act.body != nullptr) lf.clauses.push_back(*act.body);
  return lf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string DefaultIntentionRulesPath() {
  if (const char* dir = std::getenv("CURIO_DIALOGUE_DATA_DIR"); dir != nullptr && *dir != '\0')
    return std::string(dir) + "/intentions.kb";
  return std::string(CURIO_DIALOGUE_DATA_DIR) + "/intentions.kb";
}

Result<std::shared_ptr<const IntentionRules>> LoadIntentionRules(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(abduction::Document doc,
                         abduction::ReadDocument(path, abduction::Syntax::kNative));
  for (auto name : kRequiredRules) {
    const bool found = std::any_of(doc.kb.rules.begin(), doc.kb.rules.end(),
                                   [&](const abduction::Rule& r) { return r.name == name; });
    if (!found)
      return FailedPrecondition(
          fmt::format("{}: intention rule \"{}\" is missing (docs/dialogue.md lists the rules "
                      "Interpret reads back)",
                      path, name));
  }
  auto rules = std::make_shared<IntentionRules>();
  rules->kb = std::move(doc.kb);
  rules->path = path;
  rules->options.max_depth = 3;
  rules->options.k_best = 1;
  rules->options.time_limit_s = 0.5;
  rules->options.max_nodes = 200'000;
  return std::shared_ptr<const IntentionRules>(std::move(rules));
}

Status RealiserOptions::Validate() const {
  auto in01 = [](double x) { return x > 0.0 && x <= 1.0; };
  if (!in01(certain_colour_shape))
    return InvalidArgument(fmt::format(
        "RealiserOptions::certain_colour_shape = {}; must be in (0, 1]", certain_colour_shape));
  if (!in01(believe_colour_shape) || believe_colour_shape > certain_colour_shape)
    return InvalidArgument(fmt::format("RealiserOptions::believe_colour_shape = {}; must be in "
                                       "(0, certain_colour_shape]",
                                       believe_colour_shape));
  if (!in01(certain_type))
    return InvalidArgument(
        fmt::format("RealiserOptions::certain_type = {}; must be in (0, 1]", certain_type));
  if (!in01(believe_type) || believe_type > certain_type)
    return InvalidArgument(fmt::format(
        "RealiserOptions::believe_type = {}; must be in (0, certain_type]", believe_type));
  return Status::Ok();
}

Status DialogueOptions::Validate() const {
  CURIO_RETURN_IF_ERROR(parse.Validate());
  return realiser.Validate();
}

Result<DialogueState> DialogueState::Create(const DialogueOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  const std::string path =
      options.rules_path.empty() ? DefaultIntentionRulesPath() : options.rules_path;
  CURIO_ASSIGN_OR_RETURN(auto rules, LoadIntentionRules(path));
  return DialogueState(std::move(rules), options);
}

DialogueState::DialogueState(std::shared_ptr<const IntentionRules> rules, DialogueOptions options)
    : rules_(std::move(rules)), options_(std::move(options)) {
  CURIO_CHECK(rules_ != nullptr) << "DialogueState needs loaded intention rules";
}

void DialogueState::SetPreviousReferent(ReferringExpression ref, std::string id) {
  previous_ = std::move(ref);
  previous_id_ = std::move(id);
}

json::OrderedJson DialogueState::ToJson() const {
  json::OrderedJson j;
  j["previous_referent"] =
      previous_ ? dialogue::ToJson(*previous_) : json::OrderedJson(nullptr);
  j["previous_referent_id"] = previous_id_;
  j["pending_question"] = pending_ ? dialogue::ToJson(*pending_) : json::OrderedJson(nullptr);
  j["lexicon"] = lexicon_.ToJson();
  j["rules"] = rules_->path;
  return j;
}

Result<LogicalForm> ParseUtterance(std::string_view utterance, const DialogueState& state) {
  return Parse(utterance, state.lexicon(), state.options().parse);
}

Result<std::vector<Intention>> InterpretAll(std::string_view utterance, DialogueState& state) {
  CURIO_ASSIGN_OR_RETURN(LogicalForm lf, ParseUtterance(utterance, state));
  DialogueState work = state;
  std::vector<Intention> out;
  for (const Act& act : GroupActs(lf)) {
    CURIO_ASSIGN_OR_RETURN(Intention in, InterpretAct(act, ActForm(act), work));
    Commit(in, work);
    out.push_back(std::move(in));
  }
  state = std::move(work);
  return out;
}

Result<Intention> Interpret(std::string_view utterance, DialogueState& state) {
  CURIO_ASSIGN_OR_RETURN(LogicalForm lf, ParseUtterance(utterance, state));
  const std::vector<Act> acts = GroupActs(lf);
  if (acts.size() == 1) {  // the common case: no copy of the state is needed
    CURIO_ASSIGN_OR_RETURN(Intention in, InterpretAct(acts[0], ActForm(acts[0]), state));
    Commit(in, state);
    return in;
  }
  DialogueState work = state;
  std::optional<Intention> result;
  for (const Act& act : acts) {
    CURIO_ASSIGN_OR_RETURN(Intention in, InterpretAct(act, ActForm(act), work));
    if (result && !Merge(*result, in))
      return InvalidData(fmt::format(
          "not understood: \"{}\" holds several dialogue acts that do not combine ({} and {}); "
          "say them one at a time",
          lf.ToString(), IntentionKindName(result->kind), IntentionKindName(in.kind)));
    Commit(in, work);
    if (!result) result = std::move(in);
  }
  if (!result) return InvalidData("not understood: empty utterance");
  state = std::move(work);
  return *std::move(result);
}

}  // namespace curio::dialogue
