// SPDX-License-Identifier: MIT
#include "curio/dialogue/types.h"

#include <fmt/format.h>

#include <array>
#include <utility>

namespace curio::dialogue {
namespace {

template <typename E, std::size_t N>
Result<E> ByName(const std::array<std::pair<std::string_view, E>, N>& names, std::string_view name,
                 std::string_view what) {
  for (const auto& [n, v] : names)
    if (n == name) return v;
  std::string known;
  for (const auto& [n, v] : names) known += (known.empty() ? "" : ", ") + std::string(n);
  return InvalidData(fmt::format("unknown {} \"{}\"; expected one of {}", what, name, known));
}

template <typename E, std::size_t N>
std::string_view NameOf(const std::array<std::pair<std::string_view, E>, N>& names, E value) {
  for (const auto& [n, v] : names)
    if (v == value) return n;
  return "?";
}

constexpr std::array<std::pair<std::string_view, ConceptSet>, 4> kSetNames{{
    {"colour", ConceptSet::kColour},
    {"shape", ConceptSet::kShape},
    {"type", ConceptSet::kType},
    {"open", ConceptSet::kOpen},
}};
constexpr std::array<std::pair<std::string_view, Deixis>, 6> kDeixisNames{{
    {"none", Deixis::kNone},
    {"this", Deixis::kThis},
    {"that", Deixis::kThat},
    {"it", Deixis::kIt},
    {"definite", Deixis::kDefinite},
    {"indefinite", Deixis::kIndefinite},
}};
constexpr std::array<std::pair<std::string_view, IntentionKind>, 7> kKindNames{{
    {"teach", IntentionKind::kTeach},
    {"askPolar", IntentionKind::kAskPolar},
    {"askOpen", IntentionKind::kAskOpen},
    {"answerPolar", IntentionKind::kAnswerPolar},
    {"answerOpen", IntentionKind::kAnswerOpen},
    {"correct", IntentionKind::kCorrect},
    {"request", IntentionKind::kRequest},
}};
constexpr std::array<std::pair<std::string_view, RobotAct>, 8> kActNames{{
    {"askThisOpen", RobotAct::kAskThisOpen},
    {"askThisPolar", RobotAct::kAskThisPolar},
    {"askForObject", RobotAct::kAskForObject},
    {"answerValue", RobotAct::kAnswerValue},
    {"answerPolar", RobotAct::kAnswerPolar},
    {"askIfValue", RobotAct::kAskIfValue},
    {"askIfPoint", RobotAct::kAskIfPoint},
    {"acknowledge", RobotAct::kAcknowledge},
}};
constexpr std::array<std::pair<std::string_view, Acknowledgement>, 3> kAckNames{{
    {"ok", Acknowledgement::kOk},
    {"thank you", Acknowledgement::kThankYou},
    {"let me see", Acknowledgement::kLetMeSee},
}};
constexpr std::array<std::pair<std::string_view, QuestionKind>, 4> kQuestionNames{{
    {"open", QuestionKind::kOpen},
    {"polar", QuestionKind::kPolar},
    {"ifValue", QuestionKind::kIfValue},
    {"ifPoint", QuestionKind::kIfPoint},
}};

json::OrderedJson ConstraintsJson(const std::vector<Constraint>& cs) {
  json::OrderedJson a = json::OrderedJson::array();
  for (const auto& c : cs) a.push_back({{"set", ConceptSetName(c.set)}, {"value", c.value}});
  return a;
}

std::string ConstraintsText(const std::vector<Constraint>& cs) {
  std::string s;
  for (const auto& c : cs)
    s += fmt::format("{}{}={}", s.empty() ? "" : ",", ConceptSetName(c.set), c.value);
  return s;
}

std::string RefText(const ReferringExpression& r) {
  std::string s(DeixisName(r.deixis));
  if (!r.constraints.empty()) s += "[" + ConstraintsText(r.constraints) + "]";
  return s;
}

}  // namespace

std::string_view ConceptSetName(ConceptSet set) { return NameOf(kSetNames, set); }
Result<ConceptSet> ParseConceptSet(std::string_view name) {
  if (name == "color") return ConceptSet::kColour;
  return ByName(kSetNames, name, "concept set");
}
std::ostream& operator<<(std::ostream& os, const Constraint& c) {
  return os << ConceptSetName(c.set) << '=' << c.value;
}
std::string_view DeixisName(Deixis deixis) { return NameOf(kDeixisNames, deixis); }
Result<Deixis> ParseDeixis(std::string_view name) { return ByName(kDeixisNames, name, "deixis"); }

std::string_view MoodName(Mood mood) {
  switch (mood) {
    case Mood::kDeclarative: return "decl";
    case Mood::kInterrogative: return "int";
    case Mood::kImperative: return "imp";
  }
  return "?";
}

std::string_view ClauseKindName(ClauseKind kind) {
  switch (kind) {
    case ClauseKind::kAscription: return "ascribe";
    case ClauseKind::kPolarQuestion: return "polar";
    case ClauseKind::kOpenQuestion: return "wh";
    case ClauseKind::kPolarity: return "polarity";
    case ClauseKind::kRequest: return "request";
  }
  return "?";
}

std::string_view QuestionKindName(QuestionKind kind) { return NameOf(kQuestionNames, kind); }
std::string_view IntentionKindName(IntentionKind kind) { return NameOf(kKindNames, kind); }
Result<IntentionKind> ParseIntentionKind(std::string_view name) {
  return ByName(kKindNames, name, "intention kind");
}
std::string_view IntentionTypeName(IntentionType type) {
  switch (type) {
    case IntentionType::kAssertion: return "assertion";
    case IntentionType::kQuestion: return "question";
    case IntentionType::kRequest: return "request";
  }
  return "?";
}
std::string_view IntentionSubtypeName(IntentionSubtype subtype) {
  switch (subtype) {
    case IntentionSubtype::kAscription: return "ascription";
    case IntentionSubtype::kPolar: return "polar";
    case IntentionSubtype::kOpen: return "open";
    case IntentionSubtype::kAction: return "action";
  }
  return "?";
}
std::string_view RobotActName(RobotAct act) { return NameOf(kActNames, act); }
Result<RobotAct> ParseRobotAct(std::string_view name) {
  return ByName(kActNames, name, "robot act");
}
std::string_view AcknowledgementName(Acknowledgement ack) { return NameOf(kAckNames, ack); }

std::string LogicalForm::ToString() const {
  std::string out;
  for (const auto& c : clauses) {
    if (!out.empty()) out += " ; ";
    out += fmt::format("{}:{}(", MoodName(c.mood), ClauseKindName(c.kind));
    switch (c.kind) {
      case ClauseKind::kAscription:
      case ClauseKind::kPolarQuestion:
        out += RefText(c.subject) + "; " + (c.negated ? "not " : "") + ConstraintsText(c.predicate);
        break;
      case ClauseKind::kOpenQuestion:
        out += fmt::format("{}{}; {}", c.know_question ? "know " : "",
                           c.asked ? ConceptSetName(*c.asked) : std::string_view("any"),
                           RefText(c.subject));
        break;
      case ClauseKind::kPolarity:
        out += (c.polarity.value_or(false) ? "yes" : "no");
        if (c.subject.deixis != Deixis::kNone) out += "; " + RefText(c.subject);
        if (c.negated) out += "; not";
        break;
      case ClauseKind::kRequest:
        out += c.verb;
        if (c.subject.deixis != Deixis::kNone) out += "; " + RefText(c.subject);
        break;
    }
    out += ")";
    if (!c.new_values.empty()) out += " new{" + ConstraintsText(c.new_values) + "}";
  }
  return out;
}

json::OrderedJson ToJson(const ReferringExpression& ref) {
  return {{"deixis", DeixisName(ref.deixis)},
          {"constraints", ConstraintsJson(ref.constraints)},
          {"text", ref.text}};
}

json::OrderedJson ToJson(const Clause& c) {
  json::OrderedJson j;
  j["kind"] = ClauseKindName(c.kind);
  j["mood"] = MoodName(c.mood);
  j["subject"] = ToJson(c.subject);
  j["predicate"] = ConstraintsJson(c.predicate);
  j["negated"] = c.negated;
  j["asked"] = c.asked ? json::OrderedJson(ConceptSetName(*c.asked)) : json::OrderedJson(nullptr);
  j["know_question"] = c.know_question;
  j["polarity"] = c.polarity ? json::OrderedJson(*c.polarity) : json::OrderedJson(nullptr);
  j["verb"] = c.verb;
  j["new_values"] = ConstraintsJson(c.new_values);
  j["text"] = c.text;
  return j;
}

json::OrderedJson ToJson(const LogicalForm& lf) {
  json::OrderedJson clauses = json::OrderedJson::array();
  for (const auto& c : lf.clauses) clauses.push_back(ToJson(c));
  return {{"form", lf.ToString()}, {"clauses", clauses}};
}

json::OrderedJson ToJson(const PendingQuestion& q) {
  return {{"kind", QuestionKindName(q.kind)},
          {"feature", ConceptSetName(q.feature)},
          {"hypothesis", q.hypothesis},
          {"about", ToJson(q.about)},
          {"about_id", q.about_id}};
}

json::OrderedJson ToJson(const Intention& in) {
  json::OrderedJson j;
  j["kind"] = IntentionKindName(in.kind);
  j["type"] = IntentionTypeName(in.type);
  j["subtype"] = IntentionSubtypeName(in.subtype);
  j["feature"] = in.feature ? json::OrderedJson(ConceptSetName(*in.feature)) : json::OrderedJson(nullptr);
  j["hypothesis"] = in.hypothesis;
  j["asserted_value"] = in.asserted_value();
  j["asserted"] = ConstraintsJson(in.asserted);
  j["asserted_polarity"] =
      in.asserted_polarity ? json::OrderedJson(*in.asserted_polarity) : json::OrderedJson(nullptr);
  j["about"] = ToJson(in.about);
  j["about_id"] = in.about_id;
  j["anaphoric"] = in.anaphoric;
  j["action"] = in.action;
  j["answers"] = in.answers ? ToJson(*in.answers) : json::OrderedJson(nullptr);
  j["assertions"] = in.assertions;
  j["new_values"] = ConstraintsJson(in.new_values);
  j["rule"] = in.rule;
  j["cost"] = in.cost;
  j["logical_form"] = ToJson(in.logical_form);
  return j;
}

namespace {
json::OrderedJson ValuesJson(const std::vector<ValueBelief>& vs) {
  json::OrderedJson a = json::OrderedJson::array();
  for (const auto& v : vs)
    a.push_back({{"set", ConceptSetName(v.set)}, {"value", v.value}, {"probability", v.probability}});
  return a;
}
json::OrderedJson ObjectJson(const ObjectView& o) {
  return {{"id", o.id}, {"properties", ValuesJson(o.properties)}};
}
}  // namespace

json::OrderedJson ToJson(const RobotIntention& in) {
  json::OrderedJson j;
  j["act"] = RobotActName(in.act);
  j["feature"] = ConceptSetName(in.feature);
  j["value"] = in.value;
  j["values"] = ValuesJson(in.values);
  j["know_question"] = in.know_question;
  j["polarity"] = in.polarity;
  j["probability"] = in.probability;
  j["acknowledgement"] = AcknowledgementName(in.acknowledgement);
  j["target"] = in.target ? ObjectJson(*in.target) : json::OrderedJson(nullptr);
  json::OrderedJson d = json::OrderedJson::array();
  for (const auto& o : in.distractors) d.push_back(ObjectJson(o));
  j["distractors"] = d;
  return j;
}

json::OrderedJson ToJson(const Realisation& r) {
  json::OrderedJson j;
  j["text"] = r.text;
  j["point"] = r.point;
  j["reference"] = r.reference;
  j["describing"] = r.describing ? json::OrderedJson{{"set", ConceptSetName(r.describing->set)},
                                                     {"value", r.describing->value}}
                                 : json::OrderedJson(nullptr);
  j["certainty"] = r.certainty;
  j["rule"] = r.rule;
  j["cost"] = r.cost;
  return j;
}

// ---------------------------------------------------------------------------------------------
// Reading robot intentions.

namespace {

Status Bad(const std::string& file, const std::string& field, const std::string& msg) {
  return InvalidData(msg, Location{file, 0, 0, field});
}

Result<std::string> OptString(const json::Json& j, std::string_view key, const std::string& file,
                              const std::string& prefix, std::string fallback) {
  if (!j.contains(key)) return fallback;
  const auto& v = j.at(std::string(key));
  if (!v.is_string())
    return Bad(file, json::Field(prefix, key),
               fmt::format("expected string, got {}", json::TypeName(v)));
  return v.get<std::string>();
}

Result<double> Probability(const json::Json& j, std::string_view key, const std::string& file,
                           const std::string& prefix, double fallback) {
  if (!j.contains(key)) return fallback;
  const auto& v = j.at(std::string(key));
  if (!v.is_number())
    return Bad(file, json::Field(prefix, key),
               fmt::format("expected number in [0, 1], got {}", json::TypeName(v)));
  const double p = v.get<double>();
  if (!(p >= 0.0 && p <= 1.0))
    return Bad(file, json::Field(prefix, key), fmt::format("expected number in [0, 1], got {}", p));
  return p;
}

Result<ConceptSet> SetField(const json::Json& j, std::string_view key, const std::string& file,
                            const std::string& prefix, ConceptSet fallback) {
  CURIO_ASSIGN_OR_RETURN(std::string name, OptString(j, key, file, prefix, ""));
  if (name.empty()) return fallback;
  auto set = ParseConceptSet(name);
  if (!set.has_value() || *set == ConceptSet::kOpen)
    return Bad(file, json::Field(prefix, key),
               fmt::format("unknown concept set \"{}\"; expected colour, shape or type", name));
  return *set;
}

Result<std::vector<ValueBelief>> ValuesFrom(const json::Json& j, std::string_view key,
                                            const std::string& file, const std::string& prefix) {
  std::vector<ValueBelief> out;
  if (!j.contains(key)) return out;
  const auto& a = j.at(std::string(key));
  const std::string field = json::Field(prefix, key);
  if (!a.is_array())
    return Bad(file, field, fmt::format("expected array, got {}", json::TypeName(a)));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string f = fmt::format("{}[{}]", field, i);
    if (!a[i].is_object())
      return Bad(file, f, fmt::format("expected object, got {}", json::TypeName(a[i])));
    ValueBelief v;
    CURIO_ASSIGN_OR_RETURN(v.set, SetField(a[i], "set", file, f, ConceptSet::kColour));
    CURIO_ASSIGN_OR_RETURN(v.value, OptString(a[i], "value", file, f, ""));
    if (v.value.empty()) return Bad(file, json::Field(f, "value"), "expected a non-empty value");
    CURIO_ASSIGN_OR_RETURN(v.probability, Probability(a[i], "probability", file, f, 1.0));
    out.push_back(std::move(v));
  }
  return out;
}

Result<ObjectView> ObjectFrom(const json::Json& j, const std::string& file,
                              const std::string& field) {
  if (!j.is_object())
    return Bad(file, field, fmt::format("expected object, got {}", json::TypeName(j)));
  ObjectView o;
  CURIO_ASSIGN_OR_RETURN(o.id, OptString(j, "id", file, field, ""));
  CURIO_ASSIGN_OR_RETURN(o.properties, ValuesFrom(j, "properties", file, field));
  return o;
}

}  // namespace

Result<RobotIntention> RobotIntentionFromJson(const json::Json& j, const std::string& file) {
  if (!j.is_object())
    return Bad(file, "", fmt::format("expected a JSON object, got {}", json::TypeName(j)));
  for (const auto& [key, value] : j.items()) {
    static constexpr std::array<std::string_view, 11> kKeys{
        "act",         "feature",        "value",           "values",  "know_question", "polarity",
        "probability", "acknowledgement", "target", "distractors",   "comment"};
    bool known = false;
    for (auto k : kKeys) known = known || k == key;
    if (!known) return Bad(file, key, "unknown field (see docs/dialogue.md for the fields)");
  }
  RobotIntention in;
  CURIO_ASSIGN_OR_RETURN(std::string act, OptString(j, "act", file, "", ""));
  if (act.empty()) return Bad(file, "act", "missing field; expected a Table 3 act name");
  auto parsed = ParseRobotAct(act);
  if (!parsed.has_value()) return Bad(file, "act", parsed.error().message());
  in.act = *parsed;
  CURIO_ASSIGN_OR_RETURN(in.feature, SetField(j, "feature", file, "", ConceptSet::kColour));
  CURIO_ASSIGN_OR_RETURN(in.value, OptString(j, "value", file, "", ""));
  CURIO_ASSIGN_OR_RETURN(in.values, ValuesFrom(j, "values", file, ""));
  if (j.contains("know_question")) {
    if (!j["know_question"].is_boolean()) return Bad(file, "know_question", "expected boolean");
    in.know_question = j["know_question"].get<bool>();
  }
  if (j.contains("polarity")) {
    if (!j["polarity"].is_boolean()) return Bad(file, "polarity", "expected boolean");
    in.polarity = j["polarity"].get<bool>();
  }
  CURIO_ASSIGN_OR_RETURN(in.probability, Probability(j, "probability", file, "", 1.0));
  CURIO_ASSIGN_OR_RETURN(std::string ack, OptString(j, "acknowledgement", file, "", "ok"));
  auto a = ByName(kAckNames, ack, "acknowledgement");
  if (!a.has_value()) return Bad(file, "acknowledgement", a.error().message());
  in.acknowledgement = *a;
  if (j.contains("target") && !j["target"].is_null()) {
    CURIO_ASSIGN_OR_RETURN(ObjectView t, ObjectFrom(j["target"], file, "target"));
    in.target = std::move(t);
  }
  if (j.contains("distractors")) {
    const auto& d = j["distractors"];
    if (!d.is_array()) return Bad(file, "distractors", "expected array");
    for (std::size_t i = 0; i < d.size(); ++i) {
      CURIO_ASSIGN_OR_RETURN(ObjectView o, ObjectFrom(d[i], file, fmt::format("distractors[{}]", i)));
      in.distractors.push_back(std::move(o));
    }
  }
  return in;
}

Result<PendingQuestion> PendingQuestionFromJson(const json::Json& j, const std::string& file) {
  if (!j.is_object())
    return Bad(file, "", fmt::format("expected a JSON object, got {}", json::TypeName(j)));
  PendingQuestion q;
  CURIO_ASSIGN_OR_RETURN(std::string kind, OptString(j, "kind", file, "", "open"));
  auto k = ByName(kQuestionNames, kind, "question kind");
  if (!k.has_value()) return Bad(file, "kind", k.error().message());
  q.kind = *k;
  CURIO_ASSIGN_OR_RETURN(q.feature, SetField(j, "feature", file, "", ConceptSet::kColour));
  CURIO_ASSIGN_OR_RETURN(q.hypothesis, OptString(j, "hypothesis", file, "", ""));
  CURIO_ASSIGN_OR_RETURN(q.about_id, OptString(j, "about_id", file, "", ""));
  q.about.deixis = Deixis::kThis;
  q.about.text = "this";
  return q;
}

}  // namespace curio::dialogue
