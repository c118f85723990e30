// SPDX-License-Identifier: MIT
// The Table 5 checker against hand-built runs: a perfect run executes every expected action, and
// each injected failure (a missing point, a question with the wrong referent, an answer
// disambiguated with the very property asked about, a pointing that never reports completion,
// a wrong learned value) is caught on its row with the script line.
#include "curio/agent/checker.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace curio::agent {
namespace {

ScenarioTruth Truth() {
  ScenarioTruth t;
  t.run = 1;
  t.objects = {{"o1", "red", "compact", "mug"},
               {"o2", "yellow", "elongated", "banana"},
               {"o3", "yellow", "compact", "tea box"}};
  t.tutor = {
      {1, 0.0, "put", "o1", "", "", true},
      {1, 0.0, "put", "o2", "", "", true},
      {4, 5.0, "answerOpen", "o1", "colour", "red", true},
      {9, 15.0, "answerPolar", "o2", "shape", "elongated", true},
      {13, 25.0, "put", "o3", "", "", true},
      {15, 28.0, "tellThis", "o3", "type", "tea box", true},
      {20, 40.0, "askValue", "o1", "shape", "red", true},
      {22, 45.0, "askValue", "o3", "shape", "yellow", true},
      {24, 47.0, "answerPolar", "", "", "", true},
      {26, 50.0, "askValue", "o2", "colour", "banana", true},
      {29, 54.0, "answerPolar", "", "", "", true},
  };
  return t;
}

TraceRecord R(double t,
              const std::string& action,
              const std::string& object = "",
              const std::string& c = "",
              const std::string& v = "") {
  TraceRecord r;
  r.time = t;
  r.action = action;
  r.object = object;
  r.concept_name = c;
  r.value = v;
  r.outcome = "succeeded";
  return r;
}

std::vector<TraceRecord> PerfectTrace() {
  return {
      R(1.0, "attend", "o1"),
      R(2.0, "askThisOpen", "o1", "colour"),
      R(6.0, "update", "o1", "colour", "red"),
      R(7.0, "update", "o1", "shape", "compact"),  // autonomous (no tutor step for shape)
      R(10.0, "lookAround"),
      R(11.0, "attend", "o2"),
      R(12.0, "askThisPolar", "o2", "shape", "elongated"),
      R(16.0, "update", "o2", "shape", "elongated"),
      R(18.0, "lookAround"),
      R(20.0, "askForObject", "", "colour", "green"),
      R(26.0, "attend", "o3"),
      R(29.0, "update", "o3", "type", "tea box"),
      R(30.0, "update", "o3", "colour", "yellow"),  // lines 17, 19: autonomous
      R(41.0, "answerValue", "o1", "shape", "compact"),
      R(46.0, "askIfValue", "o3", "type", "tea box"),
      R(48.0, "answerValue", "o3", "shape", "compact"),
      R(51.0, "point", "o2"),
      R(52.0, "askIfPoint", "o2"),
      R(55.0, "answerValue", "o2", "colour", "yellow"),
      R(56.0, "retractArm"),
  };
}

const Table5Row& RowOf(const Table5Report& r, Mechanism m) {
  for (const auto& row : r.rows)
    if (row.mechanism == m) return row;
  return r.rows.front();
}

TEST(agent_Checker, PerfectRunExecutesEverything) {
  auto rep = CheckTable5(PerfectTrace(), Truth());
  for (const auto& row : rep.rows) {
    EXPECT_EQ(row.executed, row.expected) << row.name;
    EXPECT_TRUE(row.failures.empty()) << row.name << ": " << row.failures.front();
  }
  EXPECT_EQ(RowOf(rep, Mechanism::kAttention).expected, 3);
  EXPECT_EQ(RowOf(rep, Mechanism::kExploration).expected, 2);
  EXPECT_EQ(RowOf(rep, Mechanism::kNonSituated).expected, 1);
  EXPECT_EQ(RowOf(rep, Mechanism::kTutorAssisted).expected, 2);  // one per learning case
  EXPECT_EQ(RowOf(rep, Mechanism::kTutorDriven).expected, 1);
  EXPECT_EQ(RowOf(rep, Mechanism::kAutonomous).expected, 2);
  EXPECT_EQ(RowOf(rep, Mechanism::kAnswerPointing).expected, 1);
  EXPECT_EQ(rep.answers_given, 3);
  EXPECT_EQ(rep.answers_correct, 3);
}

TEST(agent_Checker, CatchesMissingPoint) {
  auto trace = PerfectTrace();
  trace.erase(trace.begin() + 16);  // point(o2)
  auto rep = CheckTable5(trace, Truth());
  const auto& row = RowOf(rep, Mechanism::kAnswerPointing);
  EXPECT_EQ(row.executed, 0);
  ASSERT_EQ(row.failures.size(), 1U);
  EXPECT_EQ(row.failures[0], "run 1 line 26: no point(o2)");
}

TEST(agent_Checker, PointingThatNeverReportsCompletionFails) {
  auto trace = PerfectTrace();
  trace[16].outcome = "not_reported";
  auto rep = CheckTable5(trace, Truth());
  EXPECT_EQ(RowOf(rep, Mechanism::kAnswerPointing).executed, 0);
}

TEST(agent_Checker, CatchesQuestionWithWrongReferent) {
  auto trace = PerfectTrace();
  trace[1].object = "o2";  // "What colour is this object?" about o2 while o1 is discussed
  auto rep = CheckTable5(trace, Truth());
  const auto& row = RowOf(rep, Mechanism::kTutorAssisted);
  EXPECT_EQ(row.expected, 2);
  EXPECT_EQ(row.executed, 1);
  ASSERT_EQ(row.failures.size(), 1U);
  EXPECT_EQ(row.failures[0], "run 1 line 3: askThisOpen(colour) asked about o2 instead of o1");
}

TEST(agent_Checker, CatchesAnswerWithWrongReferent) {
  auto trace = PerfectTrace();
  trace[13].object = "o2";
  auto rep = CheckTable5(trace, Truth());
  const auto& row = RowOf(rep, Mechanism::kAnswer);
  EXPECT_EQ(row.executed, 0);
  ASSERT_EQ(row.failures.size(), 1U);
  EXPECT_EQ(row.failures[0], "run 1 line 20: answered about o2 (shape) instead of o1 (shape)");
}

TEST(agent_Checker, CatchesDisambiguationByTheAskedProperty) {
  // H: "What shape is the yellow object?"  R: "Do you mean the compact one?" (George's failure).
  auto trace = PerfectTrace();
  trace[14].concept_name = "shape";
  trace[14].value = "compact";
  auto rep = CheckTable5(trace, Truth());
  const auto& row = RowOf(rep, Mechanism::kAnswerVerbal);
  EXPECT_EQ(row.executed, 0);
  ASSERT_EQ(row.failures.size(), 1U);
  EXPECT_EQ(row.failures[0],
            "run 1 line 22: disambiguated with the property asked about (shape=compact); no "
            "askIfValue about o3 by another property");
}

TEST(agent_Checker, CatchesWrongLearnedValueAndMissingExploration) {
  auto trace = PerfectTrace();
  trace[2].value = "blue";         // learned o1's colour wrongly
  trace.erase(trace.begin() + 8);  // second lookAround
  auto rep = CheckTable5(trace, Truth());
  const auto& ta = RowOf(rep, Mechanism::kTutorAssisted);
  EXPECT_EQ(ta.executed, 1);
  EXPECT_EQ(ta.failures[0],
            "run 1 line 5: update(o1,colour,blue) learned a wrong value (expected: red)");
  const auto& ex = RowOf(rep, Mechanism::kExploration);
  EXPECT_EQ(ex.executed, 1);
  EXPECT_EQ(ex.failures[0], "run 1 line 11: no lookAround");
}

TEST(agent_Checker, CountsOneCasePerConceptLikeThePaper) {
  // The robot asks about o1's colour three times and the tutor answers each time: still one
  // tutor-assisted case (Table 5 counts learning cases, not utterances).
  ScenarioTruth truth = Truth();
  truth.tutor.insert(truth.tutor.begin() + 3, {4, 8.0, "answerOpen", "o1", "colour", "red", true});
  truth.tutor.insert(truth.tutor.begin() + 4, {4, 9.0, "answerOpen", "o1", "colour", "red", true});
  auto trace = PerfectTrace();
  trace.insert(trace.begin() + 3, R(7.5, "askThisOpen", "o1", "colour"));
  trace.insert(trace.begin() + 4, R(8.5, "update", "o1", "colour", "red"));
  trace.insert(trace.begin() + 5, R(8.7, "askThisOpen", "o1", "colour"));
  trace.insert(trace.begin() + 6, R(9.5, "update", "o1", "colour", "red"));
  auto rep = CheckTable5(trace, truth);
  EXPECT_EQ(RowOf(rep, Mechanism::kTutorAssisted).expected, 2);
  EXPECT_EQ(RowOf(rep, Mechanism::kTutorAssisted).executed, 2);
  EXPECT_EQ(RowOf(rep, Mechanism::kAutonomous).expected, 2);
  EXPECT_EQ(rep.TotalExpected(), CheckTable5(PerfectTrace(), Truth()).TotalExpected());
}

TEST(agent_Checker, TutorAssistedLearningUsesTheTutorsWord) {
  // A noisy tutor said "blue" for the red o1: learning "blue" is the expected behaviour (the
  // answer is what the robot was given); answering later with the truth is counted apart.
  ScenarioTruth truth = Truth();
  truth.tutor[2].value = "blue";
  auto trace = PerfectTrace();
  trace[2].value = "blue";
  auto rep = CheckTable5(trace, truth);
  EXPECT_EQ(RowOf(rep, Mechanism::kTutorAssisted).executed, 2);
}

TEST(agent_Checker, ReportsAddUpAndPrintPaperNumbers) {
  Table5Report total = EmptyTable5();
  auto one = CheckTable5(PerfectTrace(), Truth());
  total.Add(one);
  total.Add(one);
  EXPECT_EQ(total.runs, 2);
  EXPECT_EQ(total.TotalExpected(), 2 * one.TotalExpected());
  const std::string md = total.Markdown();
  EXPECT_NE(md.find("| Answering tutor's requests 3 | 27,28,30 | 2 | 2 | 10 | 7 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 155 | 151 |"), std::string::npos) << md;
}

TEST(agent_Checker, TruthRoundTripsThroughJson) {
  const ScenarioTruth t = Truth();
  auto back = ParseScenarioTruth(json::Json::parse(ToJson(t).dump()), "truth.json");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(ToJson(*back).dump(), ToJson(t).dump());
}

TEST(agent_Checker, BrokenTruthIsReportedPrecisely) {
  auto parse = [](const std::string& text) {
    return ParseScenarioTruth(json::Json::parse(text), "truth.json").error().ToString();
  };
  EXPECT_EQ(parse(R"({"tutor":[]})"), "truth.json: field \"objects\": missing required field");
  EXPECT_EQ(parse(R"({"objects":[{"id":"o1","colour":"red","shape":"compact"}],"tutor":[]})"),
            "truth.json: field \"objects[0].type\": missing required field");
  EXPECT_EQ(parse(R"({"objects":[],"tutor":[{"line":31,"time":0,"act":"put"}]})"),
            "truth.json: field \"tutor[0].line\": script line 31 is outside 1..30");
  EXPECT_EQ(parse(R"({"objects":[],"tutor":[{"line":1,"time":0,"act":"dance"}]})"),
            "truth.json: field \"tutor[0].act\": unknown tutor act \"dance\"");
  EXPECT_EQ(parse(R"({"objects":[],"tutor":[{"line":1,"time":0,"act":"put","object":"o9"}]})"),
            "truth.json: field \"tutor[0].object\": unknown object \"o9\"");
}

TEST(agent_Trace, RoundTripsAndIsByteStable) {
  auto trace = PerfectTrace();
  trace[0].mechanism = "attention";
  trace[0].utterance = "";
  TraceRecord tutor;
  tutor.kind = "tutor";
  tutor.time = 5.0;
  tutor.line = 4;
  tutor.text = "It is red.";
  trace.insert(trace.begin() + 2, tutor);
  trace[2].time = 2.0;
  std::string text;
  for (const auto& r : trace) text += TraceLine(r) + "\n";
  EXPECT_EQ(
      TraceLine(trace[0]),
      R"({"t":1.0,"kind":"robot","mechanism":"attention","action":"attend","args":{"object":"o1"},"outcome":"succeeded"})");
  auto back = ParseTrace(text, "trace.jsonl");
  ASSERT_TRUE(back.ok()) << back.error();
  std::string again;
  for (const auto& r : *back) again += TraceLine(r) + "\n";
  EXPECT_EQ(again, text);
}

TEST(agent_Trace, BrokenLinesAreLocated) {
  auto err = [](const std::string& text) {
    return ParseTrace(text, "trace.jsonl").error().ToString();
  };
  EXPECT_EQ(err("{\"t\":1,\"kind\":\"robot\",\"action\":\"fly\",\"outcome\":\"succeeded\"}\n"),
            "trace.jsonl:1: field \"action\": unknown robot action \"fly\"");
  EXPECT_EQ(err("{\"t\":1,\"kind\":\"robot\",\"action\":\"point\",\"outcome\":\"maybe\"}\n"),
            "trace.jsonl:1: field \"outcome\": outcome must be succeeded, failed or not_reported, "
            "got \"maybe\"");
  EXPECT_EQ(err("{\"t\":2,\"kind\":\"tutor\"}\n{\"t\":1,\"kind\":\"tutor\"}\n"),
            "trace.jsonl:2: field \"t\": time 1 is before the previous record's 2");
  EXPECT_EQ(err("{\"t\":1,\"kind\":\"alien\"}\n"),
            "trace.jsonl:1: field \"kind\": kind must be \"robot\" or \"tutor\", got \"alien\"");
  EXPECT_EQ(err("{\"kind\":\"tutor\"}\n"), "trace.jsonl:1: field \"t\": missing required field");
}

}  // namespace
}  // namespace curio::agent
