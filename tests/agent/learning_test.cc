// SPDX-License-Identifier: MIT
// Measurement and aggregation of the learning curves (agent/learning.h) against hand-computed
// values.
#include "curio/agent/learning.h"

#include <cmath>
#include <numbers>

#include "curio/agent/kde_models.h"

#include <gtest/gtest.h>

namespace curio::agent {
namespace {

// Recognises concept c of x by the nearest of two prototypes at 0 ("a") and 1 ("b") in x[0];
// "unknown" wins beyond 2.
class FixedModels : public ConceptModels {
 public:
  Result<Recognition> Recognise(const std::string& c, const std::vector<double>& x) override {
    if (c == "none") return Recognition{};
    Recognition r;
    const bool a = x.at(0) < 0.5;
    r.ranked = {{a ? "a" : "b", 0.8}, {a ? "b" : "a", 0.2}};
    r.unknown = x.at(0) > 2.0 ? 0.9 : 0.1;
    return r;
  }
  Status Learn(const std::string&, const std::vector<double>&, const std::string&) override {
    return Status::Ok();
  }
  Status Unlearn(const std::string&, const std::vector<double>&, const std::string&) override {
    return Status::Ok();
  }
  std::vector<ModelStatus> Introspect() override { return {}; }
  Status Save(const std::string&) const override { return Status::Ok(); }
  Status Load(const std::string&) override { return Status::Ok(); }
};

LabelledView View(double x, const std::string& truth) {
  LabelledView v;
  v.features["colour"] = {x};
  v.truth["colour"] = truth;
  return v;
}

TEST(agent_Learning, AccuracyCountsTopValueAboveUnknown) {
  FixedModels m;
  // 0.1 -> a (right), 0.9 -> b (right), 0.2 -> a (wrong: b), 3.0 -> unknown wins (wrong).
  auto acc = RecognitionAccuracy(m, {View(0.1, "a"), View(0.9, "b"), View(0.2, "b"), View(3.0, "b")});
  ASSERT_TRUE(acc.ok()) << acc.error();
  EXPECT_DOUBLE_EQ(acc->at("colour"), 0.5);
  LabelledView none;
  none.features["none"] = {0.0};
  none.truth["none"] = "a";
  acc = RecognitionAccuracy(m, {none});
  ASSERT_TRUE(acc.ok());
  EXPECT_DOUBLE_EQ(acc->at("none"), 0.0);  // no model yet
}

TEST(agent_Learning, AccuracyRefusesBadHeldOutSets) {
  FixedModels m;
  EXPECT_FALSE(RecognitionAccuracy(m, {}).ok());
  LabelledView v;
  v.truth["shape"] = "compact";
  auto r = RecognitionAccuracy(m, {v});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("held-out view 0: no features for concept \"shape\""),
            std::string::npos)
      << r.error();
}

// The chroma mapping (s cos 2πh, s sin 2πh): the two sides of hue 0 are neighbours, a grey's hue
// does not matter, and units divide afterwards.
TEST(agent_Learning, FeatureSpaceChromaJoinsRedHuesAcrossZero) {
  const FeatureSpace space{0, {0.1, 0.1, 0.1}};
  auto a = space.Map({0.99, 0.8, 0.5}), b = space.Map({0.01, 0.8, 0.5});
  auto orange = space.Map({0.08, 0.8, 0.5});
  ASSERT_TRUE(a.ok() && b.ok() && orange.ok());
  auto dist = [](const std::vector<double>& x, const std::vector<double>& y) {
    double d = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) d += (x[i] - y[i]) * (x[i] - y[i]);
    return std::sqrt(d);
  };
  // The chord of 0.02 turns at radius 0.8 is 2 (0.8) sin(0.02 π); in units of 0.1: 16 sin(0.02 π).
  EXPECT_NEAR(dist(*a, *b), 16.0 * std::sin(0.02 * std::numbers::pi), 1e-9);
  EXPECT_LT(dist(*a, *b), dist(*b, *orange));
  EXPECT_NEAR((*a)[2], 5.0, 1e-12);  // lightness / 0.1
  auto grey1 = space.Map({0.3, 0.0, 0.9}), grey2 = space.Map({0.7, 0.0, 0.9});
  ASSERT_TRUE(grey1.ok() && grey2.ok());
  EXPECT_NEAR(dist(*grey1, *grey2), 0.0, 1e-12);
}

TEST(agent_Learning, FeatureSpaceRefusesBadSpacesAndShortVectors) {
  EXPECT_FALSE((FeatureSpace{-2, {}}).Validate().ok());
  const Status s = FeatureSpace{-1, {1.0, 0.0}}.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("FeatureSpace::unit[1] = 0; must be > 0"), std::string::npos) << s;
  auto r = FeatureSpace{1, {}}.Map({0.5, 0.5});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("dimension 2; the feature space needs >= 3"),
            std::string::npos)
      << r.error();
  // Through KdeModels: the concept is named.
  KdeModels models({}, PerceptFeatureSpaces());
  const Status learn = models.Learn("shape", {0.1, 0.05}, "compact");
  ASSERT_FALSE(learn.ok());
  EXPECT_NE(learn.message().find("concept shape"), std::string::npos) << learn;
}

TEST(agent_Learning, WordCount) {
  EXPECT_EQ(WordCount("No. This is a coke can."), 6);
  EXPECT_EQ(WordCount("Yes."), 1);
  EXPECT_EQ(WordCount(""), 0);
  EXPECT_EQ(WordCount("I don't know"), 3);
}

CurveRun Curve(TeachingMode mode, int run, std::vector<std::pair<int, double>> pts) {
  CurveRun r;
  r.mode = mode;
  r.run = run;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    CurvePoint p;
    p.objects = static_cast<int>(k);
    p.utterances = pts[k].first;
    p.words = 2 * pts[k].first;
    p.accuracy["colour"] = pts[k].second;
    p.accuracy["shape"] = 1.0;
    r.points.push_back(p);
  }
  return r;
}

TEST(agent_Learning, SummaryMediansMeansAndEffort) {
  using M = TeachingMode;
  // Tutor-driven: 3 utterances per object; colour 0, 0.4, 0.8 -> mean accuracy 0.5, 0.7, 0.9.
  // Tutor-assisted (two runs): utterances 0,2,3 and 0,2,5; colour 0,0.6,0.8 and 0,0.2,0.8.
  std::vector<CurveRun> runs = {Curve(M::kTutorAssisted, 0, {{0, 0.0}, {2, 0.6}, {3, 0.8}}),
                                Curve(M::kTutorDriven, 0, {{0, 0.0}, {3, 0.4}, {6, 0.8}}),
                                Curve(M::kTutorAssisted, 1, {{0, 0.0}, {2, 0.2}, {5, 0.8}})};
  auto s = SummariseCurves(runs);
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_EQ(s->size(), 2U);
  EXPECT_EQ((*s)[0].mode, M::kTutorDriven);  // enum order, not input order
  const ModeSummary& ta = (*s)[1];
  EXPECT_EQ(ta.runs, 2);
  EXPECT_DOUBLE_EQ(ta.points[2].utterances.median, 4.0);
  EXPECT_DOUBLE_EQ(ta.points[2].words.mean, 8.0);
  EXPECT_DOUBLE_EQ(ta.points[1].by_concept.at("colour").median, 0.4);
  EXPECT_DOUBLE_EQ(ta.points[1].accuracy.mean, 0.7);
  // 100% of tutor-driven's final 0.9: driven after 6 utterances, assisted after 4 (ratio 2/3).
  auto e = EffortToReachTarget(*s, M::kTutorDriven, 1.0);
  ASSERT_EQ(e.size(), 2U);
  EXPECT_DOUBLE_EQ(e[0].target, 0.9);
  EXPECT_EQ(e[0].objects, 2);
  EXPECT_DOUBLE_EQ(*e[1].utterances, 4.0);
  EXPECT_NEAR(*e[1].ratio, 4.0 / 6.0, 1e-12);
  // 70%: 0.63 is reached by driven at object 2 (0.9; 0.7 at object 1 reaches 0.63 too).
  e = EffortToReachTarget(*s, M::kTutorDriven, 0.7);
  EXPECT_EQ(e[0].objects, 1);
  EXPECT_EQ(e[1].objects, 1);
  // A target nobody reaches stays empty (no ratio).
  e = EffortToReachTarget(*s, M::kTutorDriven, 1.5);
  EXPECT_FALSE(e[1].utterances.has_value());
  EXPECT_FALSE(e[1].ratio.has_value());
}

TEST(agent_Learning, SummaryRefusesRunsOfDifferentLengths) {
  using M = TeachingMode;
  auto s = SummariseCurves(
      {Curve(M::kTutorDriven, 0, {{0, 0.0}, {3, 0.4}}), Curve(M::kTutorDriven, 1, {{0, 0.0}})});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("tutor_driven run 1: 1 points"), std::string::npos)
      << s.error();
}

TEST(agent_Learning, CsvAndSvgAreDeterministic) {
  using M = TeachingMode;
  auto s = SummariseCurves({Curve(M::kTutorDriven, 0, {{0, 0.0}, {3, 0.5}}),
                            Curve(M::kAutonomous, 0, {{0, 0.0}, {0, 0.25}})});
  ASSERT_TRUE(s.ok());
  const std::string csv = CurvesCsv(*s);
  EXPECT_EQ(csv,
            "mode,objects,runs,utterances_median,utterances_mean,words_median,words_mean,"
            "accuracy_median,accuracy_mean,colour_median,colour_mean,shape_median,shape_mean\n"
            "tutor_driven,0,1,0.0,0.00,0.0,0.00,0.5000,0.5000,0.0000,0.0000,1.0000,1.0000\n"
            "tutor_driven,1,1,3.0,3.00,6.0,6.00,0.7500,0.7500,0.5000,0.5000,1.0000,1.0000\n"
            "autonomous,0,1,0.0,0.00,0.0,0.00,0.5000,0.5000,0.0000,0.0000,1.0000,1.0000\n"
            "autonomous,1,1,0.0,0.00,0.0,0.00,0.6250,0.6250,0.2500,0.2500,1.0000,1.0000\n");
  auto a = CurvesSvg(*s, "t");
  auto b = CurvesSvg(*s, "t");
  ASSERT_TRUE(a.ok()) << a.error();
  EXPECT_EQ(*a, *b);
  EXPECT_NE(a->find("tutor-driven"), std::string::npos);
  EXPECT_NE(a->find("autonomous"), std::string::npos);
  auto j = ToJson(*s);
  EXPECT_EQ(j[0]["final"]["accuracy_median"], 0.75);
}

TEST(agent_Learning, ModeNames) {
  for (auto m : {TeachingMode::kTutorDriven, TeachingMode::kTutorAssisted, TeachingMode::kAutonomous})
    EXPECT_EQ(*ParseTeachingMode(TeachingModeName(m)), m);
  EXPECT_FALSE(ParseTeachingMode("driven").ok());
}

}  // namespace
}  // namespace curio::agent
