// SPDX-License-Identifier: MIT
// Parser: golden logical forms, the lexicon, broken inputs with their exact messages, and a
// fuzz-style test over random token strings (never a crash, always a clear reason).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "curio/core/rng.h"
#include "curio/dialogue/dialogue.h"
#include "curio/dialogue/parser.h"
#include "test_util.h"

namespace curio::dialogue {
namespace {

std::string Lf(const std::string& text) {
  auto r = Parse(text, Lexicon::Default());
  if (!r.has_value()) return "error: " + r.error().message();
  return r->ToString();
}

TEST(dialogueTokenize, LowerCasesSplitsPunctuationAndExpandsContractions) {
  auto t = Tokenize("What's THAT? It's red, isn't it.");
  ASSERT_TRUE(t.has_value()) << t.error();
  std::vector<std::string> words;
  for (const auto& x : *t) words.push_back(x.text);
  EXPECT_EQ(words, (std::vector<std::string>{"what", "is", "that", "?", "it", "is", "red", ",",
                                             "is", "not", "it", "."}));
  EXPECT_EQ((*t)[2].column, 8u);
}

TEST(dialogueTokenize, RejectsSymbolsWithTheirColumn) {
  auto t = Tokenize("This is #red.");
  ASSERT_FALSE(t.has_value());
  EXPECT_EQ(t.error().message(), "not understood: unexpected character '#' at column 9");
}

TEST(dialogueParse, GoldenLogicalFormsOfTheTutorLines) {
  // §4.1 and Table 2.
  EXPECT_EQ(Lf("Do you know what this is?"), "int:wh(know any; this)");
  EXPECT_EQ(Lf("This is a red object."), "decl:ascribe(this; colour=red)");
  EXPECT_EQ(Lf("What colour is the coke can?"), "int:wh(colour; definite[type=coke can])");
  EXPECT_EQ(Lf("It is yellow."), "decl:ascribe(it; colour=yellow)");
  EXPECT_EQ(Lf("No. This is yellow."), "decl:polarity(no) ; decl:ascribe(this; colour=yellow)");
  EXPECT_EQ(Lf("This is a blue object."), "decl:ascribe(this; colour=blue)");
  EXPECT_EQ(Lf("Yes, it is."), "decl:polarity(yes; it)");
  EXPECT_EQ(Lf("What is the green object?"), "int:wh(type; definite[colour=green])");
  EXPECT_EQ(Lf("What shape it is?"), "int:wh(shape; it)");
  EXPECT_EQ(Lf("What shape is the yellow object?"), "int:wh(shape; definite[colour=yellow])");
  EXPECT_EQ(Lf("Yes."), "decl:polarity(yes)");
  // §3.2.2 and the issue.
  EXPECT_EQ(Lf("The red object is a coke can."), "decl:ascribe(definite[colour=red]; type=coke can)");
  EXPECT_EQ(Lf("Is the coke can blue?"), "int:polar(definite[type=coke can]; colour=blue)");
  EXPECT_EQ(Lf("The blue object is a bottle. It is elongated."),
            "decl:ascribe(definite[colour=blue]; type=bottle) ; decl:ascribe(it; shape=elongated)");
  EXPECT_EQ(Lf("What colour is the tea box?"), "int:wh(colour; definite[type=tea box])");
  EXPECT_EQ(Lf("What shape is it?"), "int:wh(shape; it)");
  EXPECT_EQ(Lf("Is this red?"), "int:polar(this; colour=red)");
  EXPECT_EQ(Lf("Is this a mug?"), "int:polar(this; type=mug)");
  EXPECT_EQ(Lf("Is that one red?"), "int:polar(that; colour=red)");
  EXPECT_EQ(Lf("Is the yellow elongated object a banana?"),
            "int:polar(definite[colour=yellow,shape=elongated]; type=banana)");
  EXPECT_EQ(Lf("This is a yellow elongated object."),
            "decl:ascribe(this; colour=yellow,shape=elongated)");
  EXPECT_EQ(Lf("It is an ice tea bottle."), "decl:ascribe(it; type=ice tea bottle)");
  EXPECT_EQ(Lf("This is not red."), "decl:ascribe(this; not colour=red)");
  EXPECT_EQ(Lf("No, it is not."), "decl:polarity(no; it; not)");
  EXPECT_EQ(Lf("The colour of this object is green."), "decl:ascribe(this; colour=green)");
  EXPECT_EQ(Lf("What is the colour of this object?"), "int:wh(colour; this)");
  EXPECT_EQ(Lf("Is the colour of this object red?"), "int:polar(this; colour=red)");
  EXPECT_EQ(Lf("Please, show me something blue."), "imp:request(show; indefinite[colour=blue])");
  EXPECT_EQ(Lf("Could you point at the red one?"), "imp:request(point; definite[colour=red])");
  EXPECT_EQ(Lf("Look around."), "imp:request(look around)");
  EXPECT_EQ(Lf("Do you mean this one?"), "error: not understood: no sentence form of the "
                                         "tutoring language matches \"do you mean this one\"; "
                                         "unexpected word \"mean\" at column 8");
}

TEST(dialogueParse, RobotQuestionsAreInTheLanguageToo) {
  EXPECT_EQ(Lf("What colour is this object?"), "int:wh(colour; this)");
  EXPECT_EQ(Lf("Is the Pepsi can blue?"), "int:polar(definite[type=pepsi can]; colour=blue)");
}

TEST(dialogueParse, OpenVocabularyInTheAssertedPartOnly) {
  EXPECT_EQ(Lf("This is a stapler."), "decl:ascribe(this; type=stapler) new{type=stapler}");
  EXPECT_EQ(Lf("This is a flower pot."), "decl:ascribe(this; type=flower pot) new{type=flower pot}");
  EXPECT_EQ(Lf("This is a red flower pot."),
            "decl:ascribe(this; colour=red,type=flower pot) new{type=flower pot}");
  EXPECT_EQ(Lf("This is a mauve object."), "decl:ascribe(this; open=mauve) new{open=mauve}");
  EXPECT_EQ(Lf("This is a mauve mug."), "decl:ascribe(this; open=mauve,type=mug) new{open=mauve}");
  EXPECT_EQ(Lf("It is teal."), "decl:ascribe(it; open=teal) new{open=teal}");
  EXPECT_EQ(Lf("Its shape is conical."), "decl:ascribe(it; shape=conical) new{shape=conical}");
  EXPECT_EQ(Lf("The zorg is red."),
            "error: not understood: unknown word \"zorg\" at column 5; new words are learned "
            "only from the asserted part of a teaching sentence (e.g. \"This is a zorg.\")");
  EXPECT_EQ(Lf("Is this a zorg?"),
            "error: not understood: unknown word \"zorg\" at column 11; new words are learned "
            "only from the asserted part of a teaching sentence (e.g. \"This is a zorg.\")");
  EXPECT_EQ(Lf("This is a the."),
            "error: not understood: no sentence form of the tutoring language matches \"this is "
            "a the\"; unexpected word \"the\" at column 11");
}

TEST(dialogueParse, BrokenUtterancesGiveExactReasons) {
  EXPECT_EQ(Lf(""), "error: not understood: empty utterance");
  EXPECT_EQ(Lf("..."), "error: not understood: empty utterance");
  EXPECT_EQ(Lf("What colour is"),
            "error: not understood: the sentence \"what colour is\" ends too early");
  EXPECT_EQ(Lf("red is this"),
            "error: not understood: no sentence form of the tutoring language matches \"red is "
            "this\"; unexpected word \"red\" at column 1");
  EXPECT_EQ(Lf("Show me 42 things!"),
            "error: not understood: unknown word \"42\" at column 9; new words are learned only "
            "from the asserted part of a teaching sentence (e.g. \"This is a 42.\")");
  EXPECT_EQ(Lf("No, ."), "decl:polarity(no)");
  std::string many;
  for (int i = 0; i < 9; ++i) many += "Yes. ";
  EXPECT_EQ(Lf(many), "error: not understood: more than 8 sentences (ParseOptions::max_sentences)");
  EXPECT_EQ(Lf(std::string(2001, 'a')),
            "error: not understood: the utterance has 2001 characters; at most 2000 are accepted "
            "(ParseOptions::max_chars)");
}

TEST(dialogueLexicon, MatchesMultiWordValuesLongestFirstAndGrows) {
  Lexicon lex = Lexicon::Default();
  std::vector<std::string> t{"tea", "box"};
  auto m = lex.MatchesAt(t, 0);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].value, "tea box");
  EXPECT_EQ(m[0].length, 2u);
  EXPECT_TRUE(lex.Add(ConceptSet::kColour, "mauve"));
  EXPECT_FALSE(lex.Add(ConceptSet::kColour, "mauve"));
  EXPECT_TRUE(lex.IsKnownWord("mauve"));
  auto round = Lexicon::FromJson(json::Json::parse(lex.ToJson().dump()));
  ASSERT_TRUE(round.has_value()) << round.error();
  EXPECT_EQ(round->Values(ConceptSet::kColour), lex.Values(ConceptSet::kColour));
  EXPECT_EQ(round->size(), lex.size());
  EXPECT_EQ(round->MatchesAt(std::vector<std::string>{"gray"}, 0).at(0).value, "grey");
}

TEST(dialogueLexicon, FromJsonRejectsBadEntriesNamingTheField) {
  auto bad = [](const char* text) {
    auto r = Lexicon::FromJson(json::Json::parse(text), "lex.json");
    return r.has_value() ? std::string("ok") : r.error().ToString();
  };
  EXPECT_EQ(bad(R"({"colour": "red"})"),
            "lex.json: field \"colour\": expected array of strings, got string");
  EXPECT_EQ(bad(R"({"colour": ["red", 3]})"),
            "lex.json: field \"colour[1]\": expected string, got number");
  EXPECT_EQ(bad(R"({"type": ["Big Box"]})"),
            "lex.json: field \"type[0]\": \"Big Box\" is not a concept word (lower-case words "
            "separated by single spaces, no function word)");
  EXPECT_EQ(bad(R"({"type": ["the"]})"),
            "lex.json: field \"type[0]\": \"the\" is not a concept word (lower-case words "
            "separated by single spaces, no function word)");
  EXPECT_EQ(bad(R"({"aliases": [{"set": "colour", "alias": "rouge", "value": "red"}]})"),
            "lex.json: field \"aliases[0].value\": alias of \"red\", which is not a colour value");
}

// Fuzz: random strings of words of the language, unknown words and punctuation. Each either
// parses or is refused with a "not understood: " reason; Interpret never throws.
TEST(dialogueParseFuzz, RandomTokenStringsNeverCrashAndAlwaysGiveAReason) {
  const std::vector<std::string> vocab{
      "this", "that", "it",  "is",     "a",     "an",    "the",   "what",     "colour", "shape",
      "red",  "blue", "mug", "object", "one",   "yes",   "no",    "not",      "do",     "you",
      "know", "show", "me",  "point",  "at",    "look",  "around", "something", "tea",  "box",
      "zorg", "of",   "and", "please", "could", "?",     ".",     ",",        "!",      "#",
      "elongated", "coke", "can", "its", "type", "kind", "which", "in", "42", "é"};
  DialogueState state = testing::NewState();
  Rng rng(20261213);
  int parsed = 0, refused = 0;
  for (int i = 0; i < 3000; ++i) {
    const auto n = rng.UniformInt(std::int64_t{0}, std::int64_t{9});
    std::string text;
    for (std::int64_t k = 0; k < n; ++k) {
      text += vocab[static_cast<std::size_t>(rng.UniformInt(vocab.size()))];
      text += rng.Bernoulli(0.8) ? " " : "";
    }
    DialogueState s = state;
    std::optional<Result<Intention>> r;
    ASSERT_NO_THROW(r.emplace(Interpret(text, s))) << "seed 20261213, case " << i << ": " << text;
    if (r->has_value()) {
      ++parsed;
    } else {
      ++refused;
      EXPECT_EQ(r->error().message().rfind("not understood: ", 0), 0u)
          << "case " << i << ": \"" << text << "\" -> " << r->error();
      EXPECT_GT(r->error().message().size(), std::string("not understood: ").size() + 5);
    }
  }
  EXPECT_GT(refused, 0);
  RecordProperty("parsed", parsed);
  RecordProperty("refused", refused);
}

TEST(dialogueParseFuzz, RandomBytesNeverCrash) {
  Rng rng(7);
  const Lexicon lex = Lexicon::Default();
  for (int i = 0; i < 2000; ++i) {
    std::string text;
    const auto n = rng.UniformInt(std::int64_t{0}, std::int64_t{40});
    for (std::int64_t k = 0; k < n; ++k) text += static_cast<char>(rng.UniformInt(256));
    std::optional<Result<LogicalForm>> r;
    ASSERT_NO_THROW(r.emplace(Parse(text, lex))) << "case " << i;
    if (!r->has_value()) {
      EXPECT_EQ(r->error().message().rfind("not understood: ", 0), 0u) << r->error();
    }
  }
}

}  // namespace
}  // namespace curio::dialogue
