// SPDX-License-Identifier: MIT
// Golden tests of `curio parse` and `curio say` through the CLI framework (exit codes, one JSON
// document, located errors).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "curio/cli/app.h"
#include "curio/core/json.h"
#include "curio/testing/cli_main.h"

namespace curio::cli {
void Register_dialogue(CLI::App& app, CommandRegistry& registry);
namespace {

using Outcome = testing::MainRun;

Outcome Curio(std::vector<std::string> args) {
  return testing::RunCurioMain(Register_dialogue, std::move(args));
}

TEST(dialogueCliParse, PrintsTheLogicalFormAndTheIntention) {
  Outcome r = Curio({"parse", "What colour is the coke can?"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("logical form: int:wh(colour; definite[type=coke can])"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("intention:    askOpen (question / open), rule ask_open"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("to check:     has(r, type, coke can)"), std::string::npos) << r.out;
}

TEST(dialogueCliParse, JsonCarriesTheIntentionFieldsAndTheContextAcrossUtterances) {
  Outcome r = Curio({"--json", "parse", "This is a stapler.", "What colour is the stapler?"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto doc = json::Parse(r.out);
  ASSERT_TRUE(doc.has_value()) << doc.error() << "\n" << r.out;
  const auto& u = (*doc)["results"]["utterances"];
  ASSERT_EQ(u.size(), 2u);
  EXPECT_EQ(u[0]["intention"]["kind"], "teach");
  EXPECT_EQ(u[0]["intention"]["new_values"][0]["value"], "stapler");
  EXPECT_EQ(u[1]["intention"]["kind"], "askOpen");
  EXPECT_EQ(u[1]["intention"]["about"]["constraints"][0]["value"], "stapler");
}

TEST(dialogueCliParse, PendingQuestionGivesTheContextOfAnAnswer) {
  Outcome r = Curio({"--json", "parse", "--pending",
                 R"({"kind":"polar","feature":"colour","hypothesis":"red","about_id":"o1"})",
                 "No. This is yellow."});
  ASSERT_EQ(r.code, 0) << r.err;
  auto doc = json::Parse(r.out);
  ASSERT_TRUE(doc.has_value()) << doc.error();
  const auto& in = (*doc)["results"]["utterances"][0]["intention"];
  EXPECT_EQ(in["kind"], "correct");
  EXPECT_EQ(in["hypothesis"], "red");
  EXPECT_EQ(in["asserted_value"], "yellow");
  EXPECT_EQ(in["about_id"], "o1");
  EXPECT_EQ(in["type"], "assertion");
  EXPECT_EQ(in["subtype"], "polar");
}

TEST(dialogueCliParse, NotUnderstoodExits65WithTheReason) {
  Outcome r = Curio({"parse", "banana the is what"});
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("not understood: no sentence form of the tutoring language matches"),
            std::string::npos)
      << r.err;
  // With several utterances a refused one is a located warning (exit 1), listed in the JSON.
  Outcome two = Curio({"--json", "parse", "This is red.", "#?"});
  EXPECT_EQ(two.code, 1) << two.err;
  auto doc = json::Parse(two.out);
  ASSERT_TRUE(doc.has_value()) << doc.error();
  ASSERT_EQ((*doc)["warnings"].size(), 1u) << two.out;
  EXPECT_EQ((*doc)["warnings"][0]["file"], "<utterance 2>");
  EXPECT_EQ((*doc)["warnings"][0]["message"],
            "not understood: unexpected character '#' at column 1");
}

TEST(dialogueCliSay, RealisesRobotIntentions) {
  Outcome r = Curio({"say",
                 R"({"act":"askThisPolar","feature":"colour","value":"blue",)"
                 R"("target":{"id":"o2","properties":[{"set":"type","value":"pepsi can","probability":0.8}]},)"
                 R"("distractors":[{"id":"o3","properties":[{"set":"type","value":"mug","probability":0.7}]}]})"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "Is the Pepsi can blue?\n");
  Outcome p = Curio({"say", R"({"act":"askIfPoint","target":{"id":"o1"}})"});
  EXPECT_EQ(p.out, "(points at o1) Do you mean this one?\n");
  Outcome j = Curio({"--json", "say", R"({"act":"answerValue","values":[{"set":"colour","value":"red","probability":0.6}]})"});
  ASSERT_EQ(j.code, 0) << j.err;
  auto doc = json::Parse(j.out);
  ASSERT_TRUE(doc.has_value()) << doc.error();
  EXPECT_EQ((*doc)["results"]["realisation"]["text"], "I think it is red.");
  EXPECT_EQ((*doc)["results"]["realisation"]["certainty"], "belief");
}

TEST(dialogueCliSay, BadIntentionsAreRefusedNamingTheField) {
  Outcome r = Curio({"say", R"({"act":"answerValue","values":[{"set":"smell","value":"x"}]})"});
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("<intention>: field \"values[0].set\": unknown concept set \"smell\""),
            std::string::npos)
      << r.err;
  Outcome s = Curio({"say", "{not json"});
  EXPECT_EQ(s.code, 65);
  EXPECT_NE(s.err.find("<intention>:1:"), std::string::npos) << s.err;
}

}  // namespace
}  // namespace curio::cli
