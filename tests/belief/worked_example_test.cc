// SPDX-License-Identifier: MIT
// The worked example of seed 002 §2.6: "The blue object is a bottle". Golden JSON of the whole
// belief store plus explicit checks of the five beliefs the paper describes for the object.
#include <gtest/gtest.h>

#include <filesystem>

#include "curio/belief/graph.h"
#include "curio/belief/json_util.h"
#include "curio/belief/mln_binder.h"
#include "curio/belief/reference.h"
#include "curio/core/file.h"

namespace curio::belief {
namespace {

const std::string kDir = std::string(CURIO_TEST_DATA_DIR) + "/belief/worked_example";

struct Example {
  BeliefStore store;
  BindingResult binding;
};

Example RunExample() {
  auto input = json::ReadFile(kDir + "/input.json");
  CURIO_CHECK(input.ok()) << input.status();
  const json::Json& j = *input;
  StoreOptions options;
  options.mapping = SymbolMappingFromJson(j["mapping"], {"input.json", 0, 0, "mapping"}).value();
  BeliefStore store(options);
  for (std::size_t i = 0; i < j["percepts"].size(); ++i) {
    Belief b = BeliefFromJson(j["percepts"][i], {"input.json", 0, 0, "percepts"}).value();
    CURIO_CHECK(store.Add(b).ok());
  }
  Belief said = BeliefFromJson(j["utterance"], {"input.json", 0, 0, "utterance"}).value();
  const std::string att = store.Add(said).value();
  std::map<std::string, std::vector<std::string>> vocabulary;
  for (const auto& [f, values] : j["vocabulary"].items())
    vocabulary[f] = values.get<std::vector<std::string>>();
  MlnBinder binder;
  BindingResult r = ResolveReference(store, binder, att, vocabulary).value();
  return {std::move(store), std::move(r)};
}

TEST(belief_worked_example, TheFiveBeliefsOfSection26) {
  Example ex = RunExample();
  ASSERT_EQ(ex.binding.outcome, Outcome::kResolved);
  EXPECT_EQ(ex.binding.referent, "obj-1");
  EXPECT_GT(ex.binding.Probability("obj-1"), 0.9);
  const BeliefStore& s = ex.store;
  const Belief* priv = s.Get("obj-1", Category::kPrivate);
  const Belief* assumed = s.Get("obj-1", Category::kAssumed);
  const Belief* attributed = s.Get("obj-1", Category::kAttributed);
  const Belief* verified = s.Get("obj-1", Category::kVerified);
  const Belief* merged = s.Get("obj-1", Category::kMerged);
  ASSERT_TRUE(priv && assumed && attributed && verified && merged);
  // Private: modal symbols for "blue" and "elongated".
  EXPECT_EQ(TopValue(priv->content.at("vis-colour"))->first, "vis:blue");
  EXPECT_EQ(TopValue(priv->content.at("vis-shape"))->first, "vis:elongated");
  EXPECT_EQ(priv->status.holder, Holder::kPrivate);
  // Assumed: the amodal blue and elongated, through the learned mapping.
  EXPECT_EQ(TopValue(assumed->content.at("colour"))->first, "blue");
  EXPECT_EQ(TopValue(assumed->content.at("shape"))->first, "elongated");
  EXPECT_EQ(assumed->ancestors, (std::vector<std::string>{priv->id}));
  // Attributed to the tutor: "blue" referring, "bottle" asserted.
  EXPECT_EQ(attributed->status.attributed_to, (std::vector<std::string>{"tutor"}));
  EXPECT_EQ(attributed->referring_features, (std::vector<std::string>{"colour"}));
  EXPECT_EQ(attributed->AssertedFeatures(), (std::vector<std::string>{"type"}));
  // Verified: the referring information only, common ground of robot and tutor.
  EXPECT_EQ(verified->content, (Content{{"colour", {{"blue", 1.0}}}}));
  EXPECT_EQ(verified->status.common_ground, (std::vector<std::string>{"robot", "tutor"}));
  EXPECT_EQ(verified->ancestors, (std::vector<std::string>{attributed->id}));
  // Merged: elongated from the assumed belief, blue from both; the asserted "bottle" is not
  // merged (it stays attributed, where learning takes it from).
  EXPECT_EQ(merged->feature_sources.at("shape"), (std::vector<std::string>{assumed->id}));
  EXPECT_EQ(merged->feature_sources.at("colour"),
            (std::vector<std::string>{assumed->id, verified->id}));
  EXPECT_FALSE(merged->content.contains("type"));
  EXPECT_EQ(TopValue(merged->content.at("colour"))->first, "blue");
  EXPECT_EQ(TopValue(merged->content.at("shape"))->first, "elongated");
  // The other objects were not touched by the utterance.
  EXPECT_EQ(s.Get("obj-2", Category::kVerified), nullptr);
  EXPECT_EQ(s.OfCategory(Category::kVerified).size(), 1u);
}

TEST(belief_worked_example, SnapshotMatchesGolden) {
  Example ex = RunExample();
  const std::string produced = ex.store.Snapshot().dump(2) + "\n";
  const std::string out = std::string(CURIO_TEST_OUTPUT_DIR) + "/worked_example.json";
  ASSERT_TRUE(WriteFileAtomically(out, produced).ok());
  auto golden = ReadFile(kDir + "/golden.json");
  ASSERT_TRUE(golden.ok()) << golden.status() << " (produced: " << out << ")";
  EXPECT_EQ(produced, *golden) << "produced " << out << "; if the change is intended, review it "
                               << "and copy it over " << kDir << "/golden.json";
}

TEST(belief_worked_example, GraphHasProvenanceAndBindingEdges) {
  Example ex = RunExample();
  BeliefGraph g = BeliefGraph::FromStore(ex.store);
  EXPECT_EQ(g.num_nodes(), ex.store.size());
  int binding = 0;
  for (const GraphEdge& e : g.Edges())
    if (e.kind == EdgeKind::kBinding) {
      ++binding;
      EXPECT_EQ(e.from, "attributed-1");
    }
  EXPECT_EQ(binding, 3);  // one per candidate object, labelled with P(referent).
  const Belief* priv = ex.store.Get("obj-1", Category::kPrivate);
  const Belief* merged = ex.store.Get("obj-1", Category::kMerged);
  auto down = g.Descendants(priv->id);
  EXPECT_NE(std::find(down.begin(), down.end(), merged->id), down.end());
  const std::string dot = g.ToDot();
  EXPECT_NE(dot.find("shape=note"), std::string::npos);  // attributed drawn as a note
  EXPECT_NE(dot.find("peripheries=2"), std::string::npos);  // merged doubly framed
  EXPECT_NE(dot.find("P(ref)="), std::string::npos);
}

}  // namespace
}  // namespace curio::belief
