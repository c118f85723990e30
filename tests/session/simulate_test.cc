// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "curio/core/file.h"
#include "curio/session/recording.h"
#include "curio/session/simulate.h"
#include "curio/session/validate.h"
#include "test_util.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

std::map<std::string, std::string> HashTree(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      out[fs::relative(e.path(), dir).string()] = *HashFile(e.path().string());
  return out;
}

SimulateOptions Options(std::uint64_t seed, int runs) {
  SimulateOptions o;
  o.seed = seed;
  o.runs = runs;
  return o;
}

TEST(Simulate, SameSeedGivesByteIdenticalRecordings) {
  const std::string a = testing::FreshDir("sim_a"), b = testing::FreshDir("sim_b"),
                    c = testing::FreshDir("sim_c");
  auto sa = Simulate(Options(7, 2), a);
  ASSERT_TRUE(sa.ok()) << sa.error();
  ASSERT_TRUE(Simulate(Options(7, 2), b).ok());
  ASSERT_TRUE(Simulate(Options(8, 2), c).ok());
  const auto ha = HashTree(a), hb = HashTree(b), hc = HashTree(c);
  EXPECT_GT(ha.size(), 10u);
  EXPECT_EQ(ha, hb);
  EXPECT_NE(ha.at("run_000/truth.json"), hc.at("run_000/truth.json"));
  EXPECT_EQ(sa->dirs.size(), 2u);
  // Runs of one seed differ from each other (different objects, places, concepts).
  EXPECT_NE(ha.at("run_000/truth.json"), ha.at("run_001/truth.json"));
}

TEST(Simulate, RecordingsValidateAndFollowTable4) {
  const std::string out = testing::FreshDir("sim_valid");
  auto s = Simulate(Options(1, 3), out);
  ASSERT_TRUE(s.ok()) << s.error();
  for (const std::string& dir : s->dirs) {
    const ValidationReport v = Validate(dir);
    EXPECT_TRUE(v.ok()) << v.Summary() << ": " << (v.ok() ? "" : v.problems[0].ToString());
    auto r = ReadRecording(dir);
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_TRUE(r->truth.has_value());
    const Truth& t = *r->truth;
    EXPECT_EQ(t.objects.size(), 3u);
    EXPECT_EQ(t.places.size(), 10u);
    EXPECT_EQ(t.utterances.size(), r->transcript.size());
    EXPECT_EQ(t.frames.size(), r->manifest.frames.size());
    // Expected robot actions on the Table 4 lines that are always there.
    std::map<int, std::string> by_line;
    for (const auto& a : t.expected_actions) by_line[a.script_line] = a.action;
    const std::map<int, std::string> fixed = {
        {2, "attend"},       {6, "lookAround"}, {7, "attend"},      {11, "lookAround"},
        {12, "askForObject"}, {14, "attend"},    {16, "update"},     {21, "answerValue"},
        {23, "askIfValue"},  {25, "answerValue"}, {27, "point"},     {28, "askIfPoint"},
        {30, "answerValue"}, {5, "update"},      {10, "update"},     {19, "update"}};
    for (const auto& [line, action] : fixed) EXPECT_EQ(by_line[line], action) << "line " << line;
    // The tutor's three questions and the put of o3 are in the truth.
    int puts = 0;
    for (const auto& e : t.events) puts += e.action == "put";
    EXPECT_EQ(puts, 3);
    int questions = 0;
    for (const auto& u : r->transcript)
      if (u.speaker == "tutor" && u.parsed.value("act", "") == "askValue") ++questions;
    EXPECT_EQ(questions, 3);
    // o1 is visible in the first frame, o2 is not (p1 and p2 far apart).
    bool o1 = false, o2 = false;
    for (const auto& o : t.frames[0].objects) o1 |= o.object == "o1", o2 |= o.object == "o2";
    EXPECT_TRUE(o1);
    EXPECT_FALSE(o2);
  }
}

TEST(Simulate, OptionsAreValidated) {
  SimulateOptions o;
  o.scenario = "table9";
  EXPECT_EQ(Simulate(o, testing::FreshDir("sim_bad")).error().message(),
            "SimulateOptions::scenario = \"table9\"; must be \"table4\"");
  o = SimulateOptions();
  o.runs = 0;
  EXPECT_EQ(Simulate(o, testing::FreshDir("sim_bad")).error().message(),
            "SimulateOptions::runs = 0; must be >= 1");
  o = SimulateOptions();
  o.tutor.answer_noise = 1.5;
  EXPECT_EQ(Simulate(o, testing::FreshDir("sim_bad")).error().message(),
            "TutorOptions::answer_noise = 1.5; must be in [0, 1]");
}

}  // namespace
}  // namespace curio::session
