// SPDX-License-Identifier: MIT
// The generated corpus (>= 1,000 tutor utterances, fixed seed): gold logical forms and exact
// intentions. Prints the accuracy and lists every failure; writes them to
// CURIO_TEST_OUTPUT_DIR/corpus_report.txt.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <map>

#include "curio/dialogue/corpus.h"
#include "test_util.h"

namespace curio::dialogue {
namespace {

TEST(dialogueCorpus, IsDeterministicForASeed) {
  auto a = GenerateCorpus({.seed = 5, .size = 200});
  auto b = GenerateCorpus({.seed = 5, .size = 200});
  ASSERT_TRUE(a.has_value() && b.has_value());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i].utterance, (*b)[i].utterance);
  EXPECT_EQ(GenerateCorpus({.seed = 5, .size = 0}).error().message(),
            "CorpusOptions::size = 0; must be >= 1");
}

TEST(dialogueCorpus, AtLeast99PercentExactIntentionsAndGoldForms) {
  auto corpus = GenerateCorpus({.seed = 20261213, .size = 1200});
  ASSERT_TRUE(corpus.has_value()) << corpus.error();
  const DialogueState base = testing::NewState();
  int form_ok = 0, intention_ok = 0;
  std::map<std::string, std::pair<int, int>> per_template;  // ok, total
  std::string failures;
  for (std::size_t i = 0; i < corpus->size(); ++i) {
    const CorpusItem& item = (*corpus)[i];
    DialogueState s = base;
    PrepareState(item, s);
    auto lf = ParseUtterance(item.utterance, s);
    const std::string form = lf.has_value() ? lf->ToString() : "error: " + lf.error().message();
    if (form == item.gold_form) {
      ++form_ok;
    } else {
      failures += fmt::format("#{} [{}] \"{}\": form {} (gold {})\n", i, item.template_name,
                              item.utterance, form, item.gold_form);
    }
    auto in = Interpret(item.utterance, s);
    const std::string diff = in.has_value() ? CompareIntention(*in, item.gold) : in.error().message();
    auto& [ok, total] = per_template[item.template_name];
    ++total;
    if (diff.empty()) {
      ++intention_ok;
      ++ok;
    } else {
      failures += fmt::format("#{} [{}] \"{}\": intention {}\n", i, item.template_name,
                              item.utterance, diff);
    }
  }
  const double n = static_cast<double>(corpus->size());
  std::string report = fmt::format("corpus seed 20261213: {} utterances, {} templates\n",
                                   corpus->size(), per_template.size());
  report += fmt::format("gold logical forms: {}/{} ({:.2f}%)\n", form_ok, corpus->size(),
                        100.0 * form_ok / n);
  report += fmt::format("exact intentions:   {}/{} ({:.2f}%)\n", intention_ok, corpus->size(),
                        100.0 * intention_ok / n);
  for (const auto& [name, counts] : per_template)
    report += fmt::format("  {:<14} {}/{}\n", name, counts.first, counts.second);
  report += "failures:\n" + (failures.empty() ? std::string("  none\n") : failures);
  std::ofstream(std::string(CURIO_TEST_OUTPUT_DIR) + "/corpus_report.txt") << report;
  std::cout << report;
  EXPECT_GE(corpus->size(), 1000u);
  EXPECT_GE(intention_ok / n, 0.99) << failures;
  EXPECT_GE(form_ok / n, 0.99) << failures;
}

// The same at five further seeds (10,000 utterances), so the figure is not one lucky draw.
TEST(dialogueCorpus, FurtherSeedsStayAbove99Percent) {
  const DialogueState base = testing::NewState();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    auto corpus = GenerateCorpus({.seed = seed, .size = 2000});
    ASSERT_TRUE(corpus.has_value()) << corpus.error();
    int ok = 0;
    std::string failures;
    for (const CorpusItem& item : *corpus) {
      DialogueState s = base;
      PrepareState(item, s);
      auto in = Interpret(item.utterance, s);
      const std::string diff =
          in.has_value() ? CompareIntention(*in, item.gold) : in.error().message();
      if (diff.empty()) {
        ++ok;
      } else {
        failures += fmt::format("  [{}] \"{}\": {}\n", item.template_name, item.utterance, diff);
      }
    }
    std::cout << fmt::format("seed {}: {}/{} exact intentions\n{}", seed, ok, corpus->size(),
                             failures);
    EXPECT_GE(ok, 1980) << "seed " << seed << "\n" << failures;
  }
}

}  // namespace
}  // namespace curio::dialogue
