// SPDX-License-Identifier: MIT
#include "curio/agent/checker.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "curio/core/file.h"

namespace curio::agent {

std::string TruthObject::Value(const std::string& c) const {
  if (c == "colour") return colour;
  if (c == "shape") return shape;
  if (c == "type") return type;
  return "";
}

const TruthObject* ScenarioTruth::Find(const std::string& id) const {
  for (const auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}

json::OrderedJson ToJson(const ScenarioTruth& t) {
  json::OrderedJson j = json::OrderedJson::object();
  j["scenario"] = t.scenario;
  j["run"] = t.run;
  j["seed"] = t.seed;
  j["objects"] = json::OrderedJson::array();
  for (const auto& o : t.objects)
    j["objects"].push_back(
        {{"id", o.id}, {"colour", o.colour}, {"shape", o.shape}, {"type", o.type}});
  j["tutor"] = json::OrderedJson::array();
  for (const auto& s : t.tutor) {
    json::OrderedJson e = {{"line", s.line}, {"time", s.time}, {"act", s.act}};
    if (!s.object.empty()) e["object"] = s.object;
    if (!s.concept_name.empty()) e["concept"] = s.concept_name;
    if (!s.value.empty()) e["value"] = s.value;
    if (s.act == "answerPolar") e["polarity"] = s.polarity;
    j["tutor"].push_back(e);
  }
  return j;
}

namespace {
Status Opt(const json::Json& o, std::string_view key, const Location& w, std::string& out) {
  if (!o.contains(key)) return Status::Ok();
  CURIO_ASSIGN_OR_RETURN(out, json::GetString(o, key, w));
  return Status::Ok();
}
}  // namespace

Result<ScenarioTruth> ParseScenarioTruth(const json::Json& j, const std::string& file) {
  const Location root{file, 0, 0, ""};
  if (!j.is_object()) return InvalidData("scenario truth must be a JSON object", root);
  ScenarioTruth t;
  CURIO_RETURN_IF_ERROR(Opt(j, "scenario", root, t.scenario));
  if (j.contains("run")) {
    CURIO_ASSIGN_OR_RETURN(auto run, json::GetInteger(j, "run", root));
    t.run = static_cast<int>(run);
  }
  if (j.contains("seed")) {
    CURIO_ASSIGN_OR_RETURN(auto seed, json::GetInteger(j, "seed", root));
    t.seed = static_cast<std::uint64_t>(seed);
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* objs, json::Member(j, "objects", root));
  if (!objs->is_array()) return InvalidData("expected an array", Location{file, 0, 0, "objects"});
  for (std::size_t i = 0; i < objs->size(); ++i) {
    const Location w{file, 0, 0, fmt::format("objects[{}]", i)};
    const json::Json& o = (*objs)[i];
    if (!o.is_object()) return InvalidData("expected an object", w);
    TruthObject to;
    CURIO_ASSIGN_OR_RETURN(to.id, json::GetString(o, "id", w));
    CURIO_ASSIGN_OR_RETURN(to.colour, json::GetString(o, "colour", w));
    CURIO_ASSIGN_OR_RETURN(to.shape, json::GetString(o, "shape", w));
    CURIO_ASSIGN_OR_RETURN(to.type, json::GetString(o, "type", w));
    if (t.Find(to.id) != nullptr)
      return InvalidData("duplicate object id \"" + to.id + "\"", Location{w.file, 0, 0, w.field});
    t.objects.push_back(std::move(to));
  }
  CURIO_ASSIGN_OR_RETURN(const json::Json* steps, json::Member(j, "tutor", root));
  if (!steps->is_array()) return InvalidData("expected an array", Location{file, 0, 0, "tutor"});
  static const std::set<std::string> kActs = {
      "put", "remove", "tellThis", "askValue", "answerPolar", "answerOpen"};
  for (std::size_t i = 0; i < steps->size(); ++i) {
    const Location w{file, 0, 0, fmt::format("tutor[{}]", i)};
    const json::Json& s = (*steps)[i];
    if (!s.is_object()) return InvalidData("expected an object", w);
    TutorStep ts;
    CURIO_ASSIGN_OR_RETURN(auto line, json::GetInteger(s, "line", w));
    if (line < 1 || line > 30)
      return InvalidData(fmt::format("script line {} is outside 1..30", line),
                         Location{file, 0, 0, w.field + ".line"});
    ts.line = static_cast<int>(line);
    CURIO_ASSIGN_OR_RETURN(ts.time, json::GetNumber(s, "time", w));
    CURIO_ASSIGN_OR_RETURN(ts.act, json::GetString(s, "act", w));
    if (!kActs.contains(ts.act))
      return InvalidData("unknown tutor act \"" + ts.act + "\"",
                         Location{file, 0, 0, w.field + ".act"});
    CURIO_RETURN_IF_ERROR(Opt(s, "object", w, ts.object));
    CURIO_RETURN_IF_ERROR(Opt(s, "concept", w, ts.concept_name));
    CURIO_RETURN_IF_ERROR(Opt(s, "value", w, ts.value));
    if (s.contains("polarity")) {
      CURIO_ASSIGN_OR_RETURN(ts.polarity, json::GetBool(s, "polarity", w));
    }
    if (!ts.object.empty() && t.Find(ts.object) == nullptr)
      return InvalidData("unknown object \"" + ts.object + "\"",
                         Location{file, 0, 0, w.field + ".object"});
    if (!t.tutor.empty() && ts.time < t.tutor.back().time)
      return InvalidData("tutor steps must be in time order",
                         Location{file, 0, 0, w.field + ".time"});
    t.tutor.push_back(std::move(ts));
  }
  return t;
}

Result<ScenarioTruth> ReadScenarioTruth(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(json::Json j, json::ReadFile(path));
  return ParseScenarioTruth(j, path);
}

// ---------------------------------------------------------------------------------------------
Table5Report EmptyTable5() {
  Table5Report r;
  auto row = [&r](Mechanism m, const char* name, const char* lines, int pe, int px) {
    Table5Row x;
    x.mechanism = m;
    x.name = name;
    x.lines = lines;
    x.paper_expected = pe;
    x.paper_executed = px;
    r.rows.push_back(x);
  };
  row(Mechanism::kAttention, "Attention mechanism", "2;7;14", 30, 30);
  row(Mechanism::kTutorDriven, "Situated tutor-driven learning", "5;10;16;19", 18, 18);
  row(Mechanism::kAutonomous, "Situated autonomous learning", "3,5;8,10;17,19", 9, 9);
  row(Mechanism::kTutorAssisted, "Situated tutor-assisted learning", "3,5;8,10;17,19", 32, 31);
  row(Mechanism::kExploration, "Exploring the scene", "6;11", 20, 20);
  row(Mechanism::kNonSituated, "Non-sit. tutor-assisted learning", "12", 16, 16);
  row(Mechanism::kAnswer, "Answering tutor's requests 1", "21", 10, 10);
  row(Mechanism::kAnswerVerbal, "Answering tutor's requests 2", "23,25", 10, 10);
  row(Mechanism::kAnswerPointing, "Answering tutor's requests 3", "27,28,30", 10, 7);
  return r;
}

int Table5Report::TotalExpected() const {
  int n = 0;
  for (const auto& r : rows) n += r.expected;
  return n;
}
int Table5Report::TotalExecuted() const {
  int n = 0;
  for (const auto& r : rows) n += r.executed;
  return n;
}

void Table5Report::Add(const Table5Report& o) {
  for (std::size_t i = 0; i < rows.size() && i < o.rows.size(); ++i) {
    rows[i].expected += o.rows[i].expected;
    rows[i].executed += o.rows[i].executed;
    for (const auto& f : o.rows[i].failures) rows[i].failures.push_back(f);
  }
  runs += o.runs;
  answers_correct += o.answers_correct;
  answers_given += o.answers_given;
}

std::string Table5Report::Markdown() const {
  std::string s =
      "| mechanism | lines | #exp. | #exec. | George #exp. | George #exec. |\n"
      "|---|---|---|---|---|---|\n";
  int pe = 0, px = 0;
  for (const auto& r : rows) {
    s += fmt::format("| {} | {} | {} | {} | {} | {} |\n",
                     r.name,
                     r.lines,
                     r.expected,
                     r.executed,
                     r.paper_expected,
                     r.paper_executed);
    pe += r.paper_expected;
    px += r.paper_executed;
  }
  s += fmt::format("| **total** ({} runs) | | {} | {} | {} | {} |\n",
                   runs,
                   TotalExpected(),
                   TotalExecuted(),
                   pe,
                   px);
  return s;
}

json::OrderedJson Table5Report::ToJson() const {
  json::OrderedJson j = json::OrderedJson::object();
  j["runs"] = runs;
  j["rows"] = json::OrderedJson::array();
  for (const auto& r : rows) {
    j["rows"].push_back({{"mechanism", std::string(MechanismName(r.mechanism))},
                         {"name", r.name},
                         {"lines", r.lines},
                         {"expected", r.expected},
                         {"executed", r.executed},
                         {"paper_expected", r.paper_expected},
                         {"paper_executed", r.paper_executed},
                         {"failures", r.failures}});
  }
  j["total_expected"] = TotalExpected();
  j["total_executed"] = TotalExecuted();
  j["answers_given"] = answers_given;
  j["answers_correct"] = answers_correct;
  return j;
}

// ---------------------------------------------------------------------------------------------
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Act {
  double t = 0.0;
  std::string action, object, concept_name, value;
  bool used = false;
};

class Checker {
 public:
  Checker(const std::vector<TraceRecord>& trace, const ScenarioTruth& truth)
      : truth_(truth), report_(EmptyTable5()) {
    for (const auto& r : trace) {
      if (r.kind != "robot" || r.outcome != "succeeded") continue;
      acts_.push_back({r.time, r.action, r.object, r.concept_name, r.value, false});
    }
    report_.runs = 1;
  }

  Table5Report Run() {
    // The objects of the script: o_1, o_2 put at line 1 (in order), o_3 at line 13.
    std::string o1, o2, o3;
    for (const auto& s : truth_.tutor) {
      if (s.act != "put") continue;
      if (s.line == 1 && o1.empty()) {
        o1 = s.object;
      } else if (s.line == 1 && o2.empty()) {
        o2 = s.object;
      } else if (s.line == 13 && o3.empty()) {
        o3 = s.object;
      }
    }
    const double t1 = TimeOf(1).value_or(0.0);
    const double t13 = TimeOf(13).value_or(kInf);
    const double t15 = TimeOf(15).value_or(t13);
    const double t20 = QuestionTime(20).value_or(kInf);
    const double t22 = QuestionTime(22).value_or(kInf);
    const double t26 = QuestionTime(26).value_or(kInf);
    const double end = kInf;

    // Window A: lines 2-12.
    const Act* a1 = Expect(Mechanism::kAttention, 2, "attend", o1, t1, t13, IsAttend(o1));
    const Act* a2 = Expect(Mechanism::kAttention, 7, "attend", o2, t1, t13, IsAttend(o2));
    const double a1t = a1 != nullptr ? a1->t : t1;
    const double a2t = a2 != nullptr ? a2->t : t13;
    Learning(o1, a1t, a2 != nullptr ? a2t : t13, {3, 4, 5});
    const Act* ask12 = nullptr;
    {
      // Line 12 before 6/11 so that the exploration windows can end at it.
      ask12 = Expect(Mechanism::kNonSituated,
                     12,
                     "askForObject",
                     "",
                     a2 != nullptr ? a2t : a1t,
                     t13,
                     [](const Act& a) { return a.action == "askForObject"; });
    }
    Expect(Mechanism::kExploration, 6, "lookAround", "", a1t, a2 != nullptr ? a2t : t13, IsLook());
    Expect(Mechanism::kExploration,
           11,
           "lookAround",
           "",
           a2 != nullptr ? a2t : a1t,
           ask12 != nullptr ? ask12->t : t13,
           IsLook());
    Learning(o2, a2t, ask12 != nullptr ? ask12->t : t13, {8, 9, 10});

    // Window B: lines 14-19.
    const Act* a3 = Expect(Mechanism::kAttention, 14, "attend", o3, t13, t20, IsAttend(o3));
    for (const auto& s : truth_.tutor) {
      if (s.line != 15 || s.act != "tellThis") continue;
      ExpectUpdate(Mechanism::kTutorDriven, 16, s.object, s.concept_name, s.time, t20, s.value);
    }
    Learning(o3, std::max(a3 != nullptr ? a3->t : t13, t15), t20, {17, 18, 19});

    // Windows C, D, E: the tutor's questions.
    for (const auto& s : truth_.tutor) {
      if (s.act != "askValue") continue;
      if (s.line == 20) Answer(Mechanism::kAnswer, s, t20, t22);
      if (s.line == 22) Answer(Mechanism::kAnswerVerbal, s, t22, t26);
      if (s.line == 26) Answer(Mechanism::kAnswerPointing, s, t26, end);
    }
    return report_;
  }

 private:
  using Pred = std::function<bool(const Act&)>;

  static Pred IsAttend(const std::string& o) {
    return [o](const Act& a) { return a.action == "attend" && a.object == o; };
  }
  static Pred IsLook() {
    return [](const Act& a) { return a.action == "lookAround"; };
  }

  std::optional<double> TimeOf(int line) const {
    for (const auto& s : truth_.tutor)
      if (s.line == line) return s.time;
    return std::nullopt;
  }

  // The time of the tutor's question on line 20, 22 or 26 (its askValue, not an answer logged
  // on the same line).
  std::optional<double> QuestionTime(int line) const {
    for (const auto& s : truth_.tutor)
      if (s.line == line && s.act == "askValue") return s.time;
    return std::nullopt;
  }

  Table5Row& Row(Mechanism m) {
    for (auto& r : report_.rows)
      if (r.mechanism == m) return r;
    return report_.rows.front();
  }

  Act* Find(double lo, double hi, const Pred& pred) {
    for (auto& a : acts_)
      if (!a.used && a.t >= lo && a.t < hi && pred(a)) return &a;
    return nullptr;
  }

  void Fail(Mechanism m, int line, const std::string& why) {
    Row(m).failures.push_back(fmt::format("run {} line {}: {}", truth_.run, line, why));
  }

  // One expected action: counted, matched once, failure reported when absent.
  const Act* Expect(Mechanism m,
                    int line,
                    const std::string& action,
                    const std::string& object,
                    double lo,
                    double hi,
                    const Pred& pred) {
    Table5Row& row = Row(m);
    ++row.expected;
    Act* a = Find(lo, hi, pred);
    if (a == nullptr) {
      Fail(m, line, object.empty() ? "no " + action : "no " + action + "(" + object + ")");
      return nullptr;
    }
    a->used = true;
    ++row.executed;
    return a;
  }

  // update(o, c, v) at or after `lo` with the value `expected` (the tutor's word for tutor-driven
  // and tutor-assisted learning, the truth for autonomous learning).
  void ExpectUpdate(Mechanism m,
                    int line,
                    const std::string& o,
                    const std::string& c,
                    double lo,
                    double hi,
                    const std::string& expected) {
    Table5Row& row = Row(m);
    ++row.expected;
    Act* a = Find(lo, hi, [&](const Act& x) {
      return x.action == "update" && x.object == o && x.concept_name == c;
    });
    if (a == nullptr) {
      Fail(m, line, fmt::format("no update({},{},{})", o, c, expected));
      return;
    }
    a->used = true;
    if (a->value != expected) {
      Fail(m,
           line,
           fmt::format("update({},{},{}) learned a wrong value (expected: {})",
                       o,
                       c,
                       a->value,
                       expected));
      return;
    }
    ++row.executed;
  }

  // Lines analyseAsk(o) / answer(o,c,v) / update(o,c,v), counted as Table 5 does: one learning
  // case per concept learned about the object (the paper's 59 situated cases over 30 triples and
  // 10 line-16 updates), whatever number of actions it took. The logged state tells which
  // mechanism was expected: the tutor's first step about (o, c) was an answer (answerOpen /
  // answerPolar) -> tutor-assisted: the matching question about o before it and update(o,c,v)
  // with the value the tutor gave; it was tellThis -> tutor-driven: the update; an update of the
  // object without a tutor step -> autonomous, with the true value. No learning at all about the
  // object is one failed case of autonomous learning.
  void Learning(const std::string& o, double lo, double hi, std::array<int, 3> lines) {
    if (o.empty()) return;
    std::vector<const TutorStep*> first;  // the first step per concept, in time order
    for (const auto& s : truth_.tutor) {
      if (s.line != lines[1] || s.object != o || s.concept_name.empty()) continue;
      if (s.act != "tellThis" && s.act != "answerOpen" && s.act != "answerPolar") continue;
      if (std::none_of(first.begin(), first.end(), [&](const TutorStep* f) {
            return f->concept_name == s.concept_name;
          }))
        first.push_back(&s);
    }
    std::set<std::string> covered;
    for (const TutorStep* s : first) {
      const std::string& c = s->concept_name;
      covered.insert(c);
      if (s->act == "tellThis") {
        ExpectUpdate(Mechanism::kTutorDriven, lines[2], o, c, s->time, hi, s->value);
        continue;
      }
      const std::string ask = s->act == "answerOpen" ? "askThisOpen" : "askThisPolar";
      Act* q = Find(lo, s->time, [&](const Act& a) {
        return (a.action == "askThisOpen" || a.action == "askThisPolar") && a.object == o &&
               a.concept_name == c;
      });
      if (q == nullptr) {
        ++Row(Mechanism::kTutorAssisted).expected;
        Act* wrong = Find(lo, s->time, [&](const Act& a) {
          return (a.action == "askThisOpen" || a.action == "askThisPolar") && a.concept_name == c;
        });
        Fail(Mechanism::kTutorAssisted,
             lines[0],
             wrong != nullptr
                 ? fmt::format("{}({}) asked about {} instead of {}", ask, c, wrong->object, o)
                 : fmt::format("no {}({}) about {}", ask, c, o));
        continue;
      }
      q->used = true;
      ExpectUpdate(Mechanism::kTutorAssisted, lines[2], o, c, s->time, hi, s->value);
    }
    // Autonomous cases: concepts of o learned without a tutor step.
    std::set<std::string> autonomous;
    for (const auto& a : acts_)
      if (!a.used && a.action == "update" && a.object == o && a.t >= lo && a.t < hi &&
          !covered.contains(a.concept_name))
        autonomous.insert(a.concept_name);
    for (const auto& c : autonomous) {
      const TruthObject* obj = truth_.Find(o);
      ExpectUpdate(Mechanism::kAutonomous, lines[2], o, c, lo, hi, obj ? obj->Value(c) : "");
    }
    if (first.empty() && autonomous.empty()) {
      ++Row(Mechanism::kAutonomous).expected;
      Fail(Mechanism::kAutonomous, lines[2], "no learning about " + o + " and no tutor answer");
    }
    // Further updates of a concept already counted are the same case (e.g. a repeated label).
    for (auto& a : acts_)
      if (a.action == "update" && a.object == o && a.t >= lo && a.t < hi) a.used = true;
  }

  void Answer(Mechanism m, const TutorStep& s, double lo, double hi) {
    const int line = s.line;
    const std::string& r = s.object;
    const std::string& c = s.concept_name;
    Table5Row& row = Row(m);
    ++row.expected;
    auto is_answer = [&](const Act& a) {
      return a.action == "answerValue" && a.object == r && a.concept_name == c;
    };
    std::vector<std::string> why;
    double after = lo;
    if (m == Mechanism::kAnswerVerbal) {
      Act* same = Find(
          lo, hi, [&](const Act& a) { return a.action == "askIfValue" && a.concept_name == c; });
      if (same != nullptr)
        why.push_back(
            fmt::format("disambiguated with the property asked about ({}={})", c, same->value));
      Act* v = Find(lo, hi, [&](const Act& a) {
        return a.action == "askIfValue" && a.object == r && a.concept_name != c;
      });
      if (v == nullptr) {
        why.push_back(fmt::format("no askIfValue about {} by another property", r));
      } else {
        v->used = true;
        after = v->t;
      }
      if (Find(lo, hi, [](const Act& a) { return a.action == "point"; }) != nullptr)
        why.push_back("pointed instead of describing");
    } else if (m == Mechanism::kAnswerPointing) {
      Act* p = Find(lo, hi, [&](const Act& a) { return a.action == "point" && a.object == r; });
      if (p == nullptr) {
        why.push_back(fmt::format("no point({})", r));
      } else {
        p->used = true;
        Act* v = Find(p->t, hi, [&](const Act& a) {
          return a.action == "askIfPoint" && (a.object.empty() || a.object == r);
        });
        if (v == nullptr) {
          why.push_back("no askIfPoint after pointing");
        } else {
          v->used = true;
          after = v->t;
        }
      }
    } else {
      Act* extra = Find(lo, hi, [](const Act& a) {
        return a.action == "askIfValue" || a.action == "askIfPoint" || a.action == "point";
      });
      if (extra != nullptr) why.push_back("needless disambiguation (" + extra->action + ")");
    }
    Act* ans = Find(after, hi, is_answer);
    if (ans == nullptr) {
      Act* wrong = Find(lo, hi, [&](const Act& a) { return a.action == "answerValue"; });
      why.push_back(wrong != nullptr ? fmt::format("answered about {} ({}) instead of {} ({})",
                                                   wrong->object,
                                                   wrong->concept_name,
                                                   r,
                                                   c)
                                     : fmt::format("no answerValue about {} ({})", r, c));
    } else {
      ans->used = true;
      ++report_.answers_given;
      const TruthObject* obj = truth_.Find(r);
      if (obj != nullptr && ans->value == obj->Value(c)) ++report_.answers_correct;
    }
    if (why.empty()) {
      ++row.executed;
    } else {
      std::string all;
      for (const auto& w : why) all += (all.empty() ? "" : "; ") + w;
      Fail(m, line, all);
    }
  }

  const ScenarioTruth& truth_;
  std::vector<Act> acts_;
  Table5Report report_;
};

}  // namespace

Table5Report CheckTable5(const std::vector<TraceRecord>& trace, const ScenarioTruth& truth) {
  return Checker(trace, truth).Run();
}

}  // namespace curio::agent
