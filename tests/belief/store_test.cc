// SPDX-License-Identifier: MIT
// The belief store: events and subscriptions, propagation private -> assumed -> merged and
// attributed -> verified -> merged, entities leaving the scene, deletion, model status, snapshots.
#include <gtest/gtest.h>

#include "curio/belief/store.h"

namespace curio::belief {
namespace {

Belief Percept(std::string entity, double blue) {
  Belief b;
  b.entity = std::move(entity);
  b.category = Category::kPrivate;
  b.frame = {1.0, 2.0, "table", 0.95};
  b.content["colour"] = {{"blue", blue}, {"red", 1.0 - blue}};
  b.content["shape"] = {{"elongated", 0.9}, {"compact", 0.1}};
  return b;
}

Belief Utterance(std::string colour, std::string type) {
  Belief b;
  b.category = Category::kAttributed;
  b.status = {Holder::kAttributed, "robot", {"tutor"}, {}};
  b.frame = {3.0, 4.0, "", 1.0};
  b.content["colour"] = {{colour, 1.0}};
  b.content["type"] = {{type, 1.0}};
  b.referring_features = {"colour"};
  return b;
}

struct Recorder {
  std::vector<std::string> log;
  BeliefStore::Listener Listener() {
    return [this](const ChangeEvent& e, const BeliefStore&) {
      log.push_back(std::string(ChangeKindName(e.kind)) + " " + e.id);
    };
  }
};

TEST(belief_store, PrivatePropagatesToAssumedAndMergedWithEventsInOrder) {
  BeliefStore store;
  Recorder all;
  store.Subscribe({}, all.Listener());
  auto id = store.Add(Percept("obj-1", 0.8));
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_EQ(*id, "private-1");
  EXPECT_EQ(all.log, (std::vector<std::string>{"added private-1", "added assumed-1",
                                               "added merged-1"}));
  const Belief* a = store.Get("obj-1", Category::kAssumed);
  const Belief* m = store.Get("obj-1", Category::kMerged);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(a->ancestors, (std::vector<std::string>{"private-1"}));
  EXPECT_EQ(store.Find("private-1")->offspring, (std::vector<std::string>{"assumed-1"}));
  EXPECT_EQ(m->ancestors, (std::vector<std::string>{"assumed-1"}));
  EXPECT_EQ(m->content, a->content);
  EXPECT_EQ(m->frame, a->frame);

  all.log.clear();
  Belief update = Percept("obj-1", 0.6);
  update.id = "private-1";
  ASSERT_TRUE(store.Update(update).ok());
  EXPECT_EQ(all.log, (std::vector<std::string>{"updated private-1", "updated assumed-1",
                                               "updated merged-1"}));
  EXPECT_DOUBLE_EQ(store.Get("obj-1", Category::kMerged)->content.at("colour").at("blue"), 0.6);
  EXPECT_EQ(store.size(), 3u);
}

TEST(belief_store, SubscriptionsFilterByCategoryAndType) {
  BeliefStore store;
  Recorder merged, models;
  auto sub = store.Subscribe({Category::kMerged, std::nullopt}, merged.Listener());
  store.Subscribe({std::nullopt, std::string(kModelStatusType)}, models.Listener());
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  Belief model;
  model.id = "model-colour";
  model.type = std::string(kModelStatusType);
  model.gains["colour"] = {{"blue", 0.12}, {"red", 0.4}};
  ASSERT_TRUE(store.Add(model).ok());
  EXPECT_EQ(merged.log, (std::vector<std::string>{"added merged-1"}));
  EXPECT_EQ(models.log, (std::vector<std::string>{"added model-colour"}));
  // Model status is plain data: not translated, not merged.
  EXPECT_TRUE(store.Find("model-colour")->offspring.empty());
  EXPECT_EQ(store.size(), 4u);
  store.Unsubscribe(sub);
  ASSERT_TRUE(store.Add(Percept("obj-2", 0.3)).ok());
  EXPECT_EQ(merged.log.size(), 1u);
}

TEST(belief_store, ResolvedAttributionIsVerifiedAndMerged) {
  BeliefStore store;
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  auto att = store.Add(Utterance("blue", "bottle"));
  ASSERT_TRUE(att.ok());
  EXPECT_EQ(store.OfCategory(Category::kVerified).size(), 0u);  // not resolved yet.
  ASSERT_TRUE(store.Resolve(*att, {"", {{"obj-1", 0.97}}, "obj-1", false}).ok());
  const Belief* v = store.Get("obj-1", Category::kVerified);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->content, (Content{{"colour", {{"blue", 1.0}}}}));  // referring part only.
  EXPECT_EQ(v->status.holder, Holder::kShared);
  EXPECT_EQ(v->status.common_ground, (std::vector<std::string>{"robot", "tutor"}));
  EXPECT_EQ(v->ancestors, (std::vector<std::string>{*att}));
  const Belief* m = store.Get("obj-1", Category::kMerged);
  EXPECT_EQ(m->content.at("colour"), (Distribution{{"blue", 1.0}}));
  EXPECT_EQ(m->feature_sources.at("colour"),
            (std::vector<std::string>{"assumed-1", v->id}));
  EXPECT_FALSE(m->content.contains("type"));  // asserted part stays attributed.
  EXPECT_EQ(store.Find(*att)->entity, "obj-1");
  ASSERT_EQ(store.bindings().size(), 1u);
  EXPECT_EQ(store.bindings()[0].attributed, *att);
}

TEST(belief_store, UnresolvedReferenceVerifiesNothing) {
  BeliefStore store;
  auto att = store.Add(Utterance("blue", "bottle"));
  ASSERT_TRUE(store.Resolve(*att, {"", {{"a", 0.5}, {"b", 0.5}}, "", true}).ok());
  EXPECT_TRUE(store.OfCategory(Category::kVerified).empty());
  EXPECT_TRUE(store.bindings()[0].ambiguous);
  EXPECT_EQ(store.Resolve("nope", {}).message(), "no attributed belief \"nope\" to resolve");
}

TEST(belief_store, EntityLeavingTheSceneIsMarkedNotDropped) {
  BeliefStore store;
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  ASSERT_TRUE(store.MarkLeftScene("obj-1", 9.0).ok());
  EXPECT_EQ(store.size(), 3u);
  for (const Belief* b : store.AboutEntity("obj-1")) {
    EXPECT_EQ(b->presence, Presence::kWasVisible) << b->id;
    EXPECT_DOUBLE_EQ(b->frame.end_s, 9.0) << b->id;
  }
  ASSERT_TRUE(store.MarkLeftScene("obj-1", 10.0, /*removed=*/true).ok());
  EXPECT_EQ(store.Get("obj-1", Category::kMerged)->presence, Presence::kRemoved);
  EXPECT_EQ(store.MarkLeftScene("ghost", 1.0).message(), "no beliefs about entity \"ghost\"");
}

TEST(belief_store, DeletingAPerceptRemovesWhatWasDerivedFromItOnly) {
  BeliefStore store;
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  auto att = store.Add(Utterance("blue", "bottle"));
  ASSERT_TRUE(store.Resolve(*att, {"", {{"obj-1", 1.0}}, "obj-1", false}).ok());
  ASSERT_TRUE(store.Delete("private-1").ok());
  EXPECT_EQ(store.Find("assumed-1"), nullptr);
  // The merged belief now rests on the verified belief alone.
  const Belief* m = store.Get("obj-1", Category::kMerged);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->content, (Content{{"colour", {{"blue", 1.0}}}}));
  EXPECT_EQ(store.Delete("private-1").message(), "no belief \"private-1\" to delete");
}

TEST(belief_store, ListenersMayNotModifyTheStore) {
  BeliefStore store;
  Status inner;
  store.Subscribe({Category::kPrivate, std::nullopt},
                  [&](const ChangeEvent&, const BeliefStore& s) {
                    inner = const_cast<BeliefStore&>(s).Add(Percept("x", 0.5)).status();
                  });
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  EXPECT_EQ(inner.code(), StatusCode::kFailedPrecondition);
}

TEST(belief_store, BadBeliefsAreRejected) {
  BeliefStore store;
  Belief b = Percept("obj-1", 0.8);
  b.content["colour"]["blue"] = 1.3;
  auto r = store.Add(b);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(),
            "field \"private-1.content.colour\": probability of \"blue\" is 1.3; must be in "
            "[0, 1]");
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  Belief dup = Percept("obj-2", 0.5);
  dup.id = "assumed-1";
  EXPECT_EQ(store.Add(dup).status().message(), "belief \"assumed-1\" already exists; use Update");
  Belief wrong = *store.Find("assumed-1");
  wrong.category = Category::kMerged;
  EXPECT_EQ(store.Update(wrong).message(),
            "belief \"assumed-1\" is assumed; an update may not change it to merged");
}

TEST(belief_store, SnapshotRoundTrips) {
  BeliefStore store;
  ASSERT_TRUE(store.Add(Percept("obj-1", 0.8)).ok());
  auto att = store.Add(Utterance("blue", "bottle"));
  ASSERT_TRUE(store.Resolve(*att, {"", {{"obj-1", 0.9}}, "obj-1", false}).ok());
  const json::OrderedJson snap = store.Snapshot();
  auto back = BeliefStore::FromSnapshot(json::Json::parse(snap.dump()), "snap.json");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->Snapshot().dump(), snap.dump());
}

}  // namespace
}  // namespace curio::belief
