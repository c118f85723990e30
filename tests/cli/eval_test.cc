// SPDX-License-Identifier: MIT
// `curio eval table5` and `curio eval learning` end to end through the binary (small
// configurations): every Table 5 mechanism is present and executed as expected, the same seed gives
// byte-identical traces, the learning curves' CSV and SVG are written and deterministic. Each case
// writes into its own folder under the test's output directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/testing/process.h"

namespace {

namespace fs = std::filesystem;

/// A fresh folder for one test case.
std::string CaseDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(CURIO_TEST_OUTPUT_DIR) / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

/// Runs curio with `args`, stdout into `out_file`, stderr discarded; returns the exit code.
int RunCurio(const std::vector<std::string>& args, const std::string& out_file) {
  return curio::testing::Wait(curio::testing::Spawn(CURIO_BINARY, args, out_file));
}

std::string Content(const std::string& path) { return curio::testing::ContentOrMissing(path); }

curio::json::Json Document(const std::string& path) {
  return curio::json::Json::parse(Content(path), nullptr, /*allow_exceptions=*/false);
}

TEST(CurioEvalTable5, AllNineMechanismsPresentAndExecuted) {
  const std::string dir = CaseDir();
  ASSERT_EQ(RunCurio({"eval", "table5", "--runs", "2", "--seed", "1", "--json", "--out",
                      dir + "/runs"},
                     dir + "/out.json"),
            0)
      << Content(dir + "/out.json");
  const auto doc = Document(dir + "/out.json");
  ASSERT_FALSE(doc.is_discarded()) << Content(dir + "/out.json");
  const auto& table = doc["results"]["table5"];
  EXPECT_EQ(table["runs"], 2);
  const std::set<std::string> expected_rows = {
      "attention",      "tutor_driven", "autonomous",    "tutor_assisted", "exploration",
      "non_situated",   "answer",       "answer_verbal", "answer_pointing"};
  std::set<std::string> seen;
  for (const auto& row : table["rows"]) {
    const std::string m = row["mechanism"];
    seen.insert(m);
    // Present in the runs: the checker expected actions of every mechanism and saw them all.
    EXPECT_GT(row["expected"].get<int>(), 0) << m;
    EXPECT_EQ(row["executed"], row["expected"]) << m << ": " << row["failures"].dump();
  }
  EXPECT_EQ(seen, expected_rows);
  EXPECT_EQ(table["total_executed"], table["total_expected"]);
  for (const char* run : {"run_000", "run_001"}) {
    EXPECT_TRUE(fs::exists(dir + "/runs/" + run + "/trace.jsonl")) << run;
    EXPECT_TRUE(fs::exists(dir + "/runs/" + run + "/truth.json")) << run;
  }
}

TEST(CurioEvalTable5, SameSeedGivesByteIdenticalTraces) {
  const std::string dir = CaseDir();
  for (const char* name : {"a", "b"})
    ASSERT_EQ(RunCurio({"eval", "table5", "--runs", "1", "--seed", "7", "--json", "--out",
                        dir + "/" + name},
                       dir + "/" + name + ".json"),
              0)
        << Content(dir + "/" + name + ".json");
  const std::string trace = Content(dir + "/a/run_000/trace.jsonl");
  EXPECT_GT(trace.size(), 1000U);
  EXPECT_EQ(trace, Content(dir + "/b/run_000/trace.jsonl"));
  EXPECT_EQ(Content(dir + "/a/run_000/truth.json"), Content(dir + "/b/run_000/truth.json"));
  const auto a = Document(dir + "/a.json"), b = Document(dir + "/b.json");
  EXPECT_EQ(a["results"]["runs"][0]["trace_hash"], b["results"]["runs"][0]["trace_hash"]);
}

// A tutor who answers wrongly now and then (--noise 0.05) is recovered from by later corrections.
// "Recovered" here: every label the robot learned that contradicts the scenario truth (an
// update(o, c, v) with v not o's true c) is later unlearned from o (unlearn(o, c, v)) and
// followed by an update(o, c, truth), and every answer the robot gives to the tutor's questions
// (lines 21, 25, 30) is the true value. Seed 1, run 2 has such a noisy label (line 15: the tutor
// tells o3's colour wrongly); the test also requires that at least one wrong label was learned,
// so it cannot pass vacuously.
TEST(CurioEvalTable5, NoisyTutorIsRecoveredFromByLaterCorrections) {
  const std::string dir = CaseDir();
  ASSERT_EQ(RunCurio({"eval", "table5", "--runs", "3", "--seed", "1", "--noise", "0.05", "--json",
                      "--out", dir + "/runs"},
                     dir + "/out.json"),
            0)
      << Content(dir + "/out.json");
  const auto doc = Document(dir + "/out.json");
  ASSERT_FALSE(doc.is_discarded());
  const auto& table = doc["results"]["table5"];
  EXPECT_GT(table["answers_given"].get<int>(), 0);
  EXPECT_EQ(table["answers_correct"], table["answers_given"]);
  int wrong_learned = 0;
  for (const char* run : {"run_000", "run_001", "run_002"}) {
    const auto truth = Document(dir + "/runs/" + run + "/truth.json");
    ASSERT_FALSE(truth.is_discarded()) << run;
    auto true_value = [&](const std::string& o, const std::string& c) -> std::string {
      for (const auto& obj : truth["objects"])
        if (obj["id"] == o) return obj[c];
      return "";
    };
    struct Event {
      std::string action, object, concept_name, value;
    };
    std::vector<Event> events;
    std::istringstream in(Content(dir + "/runs/" + run + "/trace.jsonl"));
    for (std::string line; std::getline(in, line);) {
      const auto r = curio::json::Json::parse(line, nullptr, false);
      ASSERT_FALSE(r.is_discarded()) << line;
      if (r["kind"] != "robot") continue;
      const std::string a = r["action"];
      if (a != "update" && a != "unlearn") continue;
      events.push_back({a, r["args"]["object"], r["args"]["concept"], r["args"]["value"]});
    }
    for (std::size_t i = 0; i < events.size(); ++i) {
      const Event& e = events[i];
      const std::string t = true_value(e.object, e.concept_name);
      if (e.action != "update" || e.value == t) continue;
      ++wrong_learned;
      std::size_t unlearn = events.size(), relearn = events.size();
      for (std::size_t j = i + 1; j < events.size(); ++j) {
        const Event& f = events[j];
        if (f.object != e.object || f.concept_name != e.concept_name) continue;
        if (f.action == "unlearn" && f.value == e.value && unlearn == events.size()) unlearn = j;
        if (f.action == "update" && f.value == t && relearn == events.size()) relearn = j;
      }
      EXPECT_LT(unlearn, events.size())
          << run << ": " << e.object << " " << e.concept_name << "=" << e.value << " never unlearned";
      EXPECT_LT(relearn, events.size())
          << run << ": " << e.object << " " << e.concept_name << " never relearned as " << t;
    }
  }
  EXPECT_GE(wrong_learned, 1);
}

TEST(CurioEvalLearning, WritesDeterministicCsvAndSvg) {
  const std::string dir = CaseDir();
  for (const char* name : {"a", "b"}) {
    const std::string base = dir + "/" + name;
    ASSERT_EQ(RunCurio({"eval", "learning", "--runs", "1", "--objects", "2", "--heldout-views",
                        "1", "--seed", "5", "--modes", "tutor_driven,tutor_assisted", "--json",
                        "--csv", base + ".csv", "--svg", base + ".svg"},
                       base + ".json"),
              0)
        << Content(base + ".json");
  }
  const std::string csv = Content(dir + "/a.csv");
  EXPECT_EQ(csv, Content(dir + "/b.csv"));
  EXPECT_EQ(Content(dir + "/a.svg"), Content(dir + "/b.svg"));
  EXPECT_NE(Content(dir + "/a.svg").find("<svg"), std::string::npos);
  // Header + (2 objects + the point before the first) x 2 modes.
  std::istringstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 7U) << csv;
  EXPECT_EQ(lines[0].rfind("mode,objects,runs,utterances_median", 0), 0U) << lines[0];
  EXPECT_EQ(lines[1].rfind("tutor_driven,0,1,0.0,", 0), 0U) << lines[1];
  // Tutor-driven: the tutor names colour, shape and type of each object: 3 utterances each.
  EXPECT_EQ(lines[3].rfind("tutor_driven,2,1,6.0,", 0), 0U) << lines[3];
  EXPECT_EQ(lines[4].rfind("tutor_assisted,0,1,0.0,", 0), 0U) << lines[4];
  const auto doc = Document(dir + "/a.json");
  ASSERT_FALSE(doc.is_discarded());
  EXPECT_EQ(doc["results"]["modes"].size(), 2U);
  EXPECT_EQ(doc["results"]["heldout_views"], 18);
}

TEST(CurioEvalLearning, BadOptionsAreUsageErrors) {
  const std::string dir = CaseDir();
  EXPECT_EQ(RunCurio({"eval", "learning", "--modes", "tutor_driven,nonsense"}, dir + "/m.txt"), 64);
  EXPECT_EQ(RunCurio({"eval", "learning", "--objects", "0"}, dir + "/o.txt"), 64);
  EXPECT_EQ(RunCurio({"eval", "learning", "--concepts", "size"}, dir + "/c.txt"), 64);
  EXPECT_EQ(RunCurio({"eval", "learning", "--features", "hsv"}, dir + "/f.txt"), 64);
  EXPECT_EQ(RunCurio({"eval", "learning", "--min-gain", "-1"}, dir + "/g.txt"), 64);
}

// --out writes one trace per run and mode; the tutor-driven one holds the tutor's three labels per
// object and the robot's updates with them, the tutor-assisted one the robot's questions.
TEST(CurioEvalLearning, OutWritesTracesPerRunAndMode) {
  const std::string dir = CaseDir();
  ASSERT_EQ(RunCurio({"eval", "learning", "--runs", "1", "--objects", "2", "--heldout-views", "1",
                      "--seed", "5", "--modes", "tutor_driven,tutor_assisted", "--out",
                      dir + "/runs"},
                     dir + "/out.txt"),
            0)
      << Content(dir + "/out.txt");
  for (const char* mode : {"tutor_driven", "tutor_assisted"}) {
    std::istringstream in(Content(dir + "/runs/run_000/" + std::string(mode) + "/trace.jsonl"));
    int tutor = 0, updates = 0, questions = 0;
    for (std::string line; std::getline(in, line);) {
      const auto r = curio::json::Json::parse(line, nullptr, false);
      ASSERT_FALSE(r.is_discarded()) << mode << ": " << line;
      if (r["kind"] == "tutor") ++tutor;
      if (r["kind"] != "robot") continue;
      if (r["action"] == "update") ++updates;
      if (r["action"] == "askThisOpen" || r["action"] == "askThisPolar") ++questions;
    }
    if (std::string(mode) == "tutor_driven") {
      EXPECT_EQ(tutor, 6) << mode;
      EXPECT_EQ(updates, 6) << mode;
      EXPECT_EQ(questions, 0) << mode;
    } else {
      EXPECT_GE(questions, 3) << mode;  // the first object is new in every concept
      EXPECT_EQ(tutor, questions) << mode;
    }
  }
}


// Counts the robot's questions and its autonomous updates in a trace.jsonl.
std::pair<int, int> QuestionsAndAutonomousUpdates(const std::string& trace) {
  std::istringstream in(trace);
  int questions = 0, autonomous = 0;
  for (std::string line; std::getline(in, line);) {
    const auto r = curio::json::Json::parse(line, nullptr, false);
    if (r.is_discarded() || r["kind"] != "robot") continue;
    if (r["action"] == "askThisOpen" || r["action"] == "askThisPolar") ++questions;
    if (r["action"] == "update" && r["mechanism"] == "autonomous") ++autonomous;
  }
  return {questions, autonomous};
}

// --corroborate (policy.h Corroborate): over the same stream of 24 objects (every type once, then
// six again) the robot learns more alone and asks fewer questions; same seed, same trace.
TEST(CurioEvalLearning, CorroborationReplacesQuestionsDeterministically) {
  const std::string dir = CaseDir();
  std::map<std::string, std::string> traces;
  for (const char* name : {"plain", "corroborate", "corroborate2"}) {
    std::vector<std::string> args = {"eval", "learning", "--runs", "1", "--objects", "24",
                                     "--heldout-views", "1", "--seed", "1", "--modes",
                                     "tutor_assisted", "--out", dir + "/" + name};
    if (std::string(name) != "plain") args.push_back("--corroborate");
    ASSERT_EQ(RunCurio(args, dir + "/" + name + ".txt"), 0) << Content(dir + "/" + name + ".txt");
    traces[name] = Content(dir + "/" + name + "/run_000/tutor_assisted/trace.jsonl");
  }
  EXPECT_EQ(traces["corroborate"], traces["corroborate2"]);
  const auto [q0, a0] = QuestionsAndAutonomousUpdates(traces["plain"]);
  const auto [q1, a1] = QuestionsAndAutonomousUpdates(traces["corroborate"]);
  EXPECT_LT(q1, q0);
  EXPECT_GT(a1, a0);
}

}  // namespace
