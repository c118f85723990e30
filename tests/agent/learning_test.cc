// SPDX-License-Identifier: MIT
// Measurement and aggregation of the learning curves (agent/learning.h) against hand-computed
// values, and the cross-concept consistency that lets the robot learn alone (policy.h).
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

// Typicality of the top value: a chi-square test of the distance from its sample mean under the
// pooled within-value covariance W (plus a floor of 0.01 per axis), scaled by (1 + 1/n).
TEST(agent_Learning, TypicalityMeasuresDistanceWithTheSpreadOfTheOtherValues) {
  KdeModels models;
  ASSERT_TRUE(models.Learn("type", {0.0, 0.0}, "a").ok());
  ASSERT_TRUE(models.Learn("type", {10.0, 0.0}, "c").ok());
  auto r = models.Recognise("type", {10.1, 0.0});
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->Top().first, "c");
  EXPECT_EQ(r->typicality, 0.0);  // no value has two samples: no spread known yet
  ASSERT_TRUE(models.Learn("type", {0.2, 0.0}, "a").ok());
  ASSERT_TRUE(models.Learn("type", {5.0, 5.0}, "b").ok());
  ASSERT_TRUE(models.Learn("type", {5.0, 5.2}, "b").ok());
  // W = diag(0.01, 0.01) + 0.01 I; c has one sample: (1 + 1/1) W = diag(0.04, 0.04).
  // chi^2 with 2 degrees of freedom: P(D^2 > d^2) = exp(-d^2 / 2).
  r = models.Recognise("type", {10.1, 0.0});
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->Top().first, "c");
  EXPECT_NEAR(r->typicality, std::exp(-0.25 / 2.0), 1e-9);  // d^2 = 0.01 / 0.04
  r = models.Recognise("type", {11.0, 0.0});
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->Top().first, "c");  // still nearest to c, but far outside any value's spread
  EXPECT_NEAR(r->typicality, std::exp(-25.0 / 2.0), 1e-12);
  // So far away that the squared distance overflows: not typical, and no exception.
  r = models.Recognise("type", {1e200, 0.0});
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->typicality, 0.0);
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

// ---- cross-concept consistency (policy.h AutonomousOk, Corroborate) ---------------------------

Recognition Rec(std::vector<std::pair<std::string, double>> ranked,
                double uncertainty = 0.3,
                double top_samples = 5.0) {
  Recognition r;
  r.ranked = std::move(ranked);
  r.unknown = 0.0;
  r.uncertainty = uncertainty;
  r.top_samples = top_samples;
  return r;
}

// An object the robot was taught: the tutor's type and the colour and shape it learned.
ObjectState Known(const std::string& id,
                  const std::string& type,
                  const std::string& colour,
                  const std::string& shape) {
  ObjectState o;
  o.id = id;
  o.told["type"] = type;
  o.labels["colour"] = colour;
  o.labels["shape"] = shape;
  return o;
}

// A new object: features and recognitions of the given concepts.
ObjectState Seen(std::map<std::string, Recognition> rec) {
  ObjectState o;
  o.id = "new";
  for (const auto& [c, r] : rec) o.features[c] = {0.0};
  o.recognition = std::move(rec);
  return o;
}

Thresholds On() {
  Thresholds t;
  t.corroborate = true;
  return t;
}

// A second coke can: one coke can sample so far, recognised at P = 0.999.
Recognition OneSampleCoke() { return Rec({{"coke can", 0.999}, {"apple", 0.001}}, 0.002, 1.0); }

TEST(agent_Learning, AutonomousOkIsGeorgesConditionOrCorroboration) {
  const Thresholds t;
  Recognition r = Rec({{"red", 0.97}, {"orange", 0.03}}, 0.005, 3.0);
  EXPECT_TRUE(AutonomousOk(r, "colour", t));
  EXPECT_FALSE(AutonomousOk(r, "type", t));  // type needs 0.98
  r.top_samples = 1.0;                       // one sample: not calibrated
  EXPECT_FALSE(AutonomousOk(r, "colour", t));
  r.corroborated = true;
  EXPECT_TRUE(AutonomousOk(r, "colour", t));
  Recognition one = Rec({{"red", 0.99}}, 0.005, 3.0);  // a one-value model
  EXPECT_FALSE(AutonomousOk(one, "colour", t));
  Recognition vague = Rec({{"red", 0.99}, {"orange", 0.01}}, 0.05, 3.0);
  EXPECT_FALSE(AutonomousOk(vague, "colour", t));  // above George's 0.01
  // Far outside the spread the colours show (an orange object while "orange" is unnamed).
  Recognition novel = Rec({{"red", 0.97}, {"yellow", 0.03}}, 0.005, 3.0);
  EXPECT_TRUE(AutonomousOk(novel, "colour", t));
  novel.typicality = 1e-6;
  EXPECT_TRUE(Novel(novel, t.typicality));
  EXPECT_FALSE(AutonomousOk(novel, "colour", t));
  EXPECT_FALSE(Novel(Recognition{}, t.typicality));  // nothing recognised: "unknown", not novel
}

TEST(agent_Learning, ProfilesCountWhatEachTypeWasLabelledWith) {
  const Thresholds t = On();
  std::vector<ObjectState> objects = {Known("s1", "coke can", "red", "compact"),
                                      Known("s2", "coke can", "red", "compact"),
                                      Known("s3", "banana", "yellow", "elongated")};
  // s4: type learned, colour not (in George's no-question band) but recognised as certain.
  ObjectState s4 = Seen({{"colour", Rec({{"orange", 0.8}, {"red", 0.2}})},
                         {"shape", Rec({{"compact", 0.7}, {"elongated", 0.3}})}});
  s4.id = "s4";
  s4.labels["type"] = "orange";
  objects.push_back(s4);
  const TypeProfiles p = LearnedTypeProfiles(objects, t);
  EXPECT_EQ(p.at("coke can").at("colour").at("red"), 2);
  EXPECT_EQ(p.at("banana").at("shape").at("elongated"), 1);
  EXPECT_EQ(p.at("orange").at("colour").at("orange"), 1);
  EXPECT_FALSE(p.at("orange").contains("shape"));  // 0.7 < Certain 0.75: not believed
  const TypeProfiles without = LearnedTypeProfiles(objects, t, "s1");
  EXPECT_EQ(without.at("coke can").at("colour").at("red"), 1);
  // A novel percept is not believed, however high its P.
  objects.back().recognition["colour"].typicality = 1e-6;
  EXPECT_FALSE(LearnedTypeProfiles(objects, t).contains("orange"));
}

TEST(agent_Learning, ColourIsCorroboratedByATypeTheTutorNamed) {
  const Thresholds t = On();
  const TypeProfiles p = LearnedTypeProfiles({Known("s1", "coke can", "red", "compact")}, t);
  ObjectState o = Seen({{"colour", Rec({{"red", 0.6}, {"orange", 0.4}})}});
  o.told["type"] = "coke can";
  Corroborate(o, p, t);
  EXPECT_TRUE(o.recognition.at("colour").corroborated);
  EXPECT_TRUE(AutonomousOk(o.recognition.at("colour"), "colour", t));
  // Off (George, eval table5): nothing is corroborated.
  Corroborate(o, p, Thresholds{});
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  // The colour model's top must be the implied value, at least at the polar threshold.
  o.recognition["colour"] = Rec({{"orange", 0.6}, {"red", 0.4}});
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  o.recognition["colour"] = Rec({{"red", 0.45}, {"orange", 0.35}, {"yellow", 0.2}});
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  // A denied value, or a new type (no profile), corroborates nothing.
  o.recognition["colour"] = Rec({{"red", 0.6}, {"orange", 0.4}});
  o.rejected["colour"].insert("red");
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  o.rejected.clear();
  o.told["type"] = "apple";
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  // A novel colour percept: the type's profile does not make it red (the first orange, taken
  // for red, would make every later orange red).
  o.told["type"] = "coke can";
  o.recognition["colour"].typicality = 1e-6;
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
}

TEST(agent_Learning, ColourIsNotCorroboratedByTypesThatDisagreeOrAreNotEstablished) {
  const Thresholds t = On();
  // Two coke cans labelled with different colours: no single colour of coke cans.
  TypeProfiles p = LearnedTypeProfiles(
      {Known("s1", "coke can", "red", "compact"), Known("s2", "coke can", "orange", "compact")}, t);
  ObjectState o = Seen({{"colour", Rec({{"red", 0.9}, {"orange", 0.1}})}});
  o.told["type"] = "coke can";
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  // The type recognised, not told: it must be certain on its own (two samples), not from a
  // one-sample model.
  p = LearnedTypeProfiles({Known("s1", "coke can", "red", "compact")}, t);
  o.told.clear();
  o.recognition["type"] = Rec({{"coke can", 0.999}, {"apple", 0.001}}, 0.002, 2.0);
  Corroborate(o, p, t);
  EXPECT_TRUE(o.recognition.at("colour").corroborated);
  o.recognition["type"] = OneSampleCoke();
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
}

TEST(agent_Learning, OneSampleTypeIsCorroboratedByColourAndShape) {
  const Thresholds t = On();
  // The coke can and a rival of the same colour and shape, the apple.
  const TypeProfiles p = LearnedTypeProfiles(
      {Known("s1", "coke can", "red", "compact"), Known("s2", "apple", "red", "compact")}, t);
  ObjectState o = Seen({{"colour", Rec({{"red", 0.8}, {"orange", 0.2}})},
                        {"shape", Rec({{"compact", 0.9}, {"elongated", 0.1}})},
                        {"type", OneSampleCoke()}});
  Corroborate(o, p, t);
  EXPECT_TRUE(o.recognition.at("type").corroborated);
  EXPECT_TRUE(AutonomousOk(o.recognition.at("type"), "type", t));
  // A percept far outside the spread other types show (a coke can the tutor has not named yet,
  // recognised as the only apple seen so far), or while no spread is known: not corroborated.
  for (double typicality : {1e-6, 0.0}) {
    o.recognition["type"].typicality = typicality;
    Corroborate(o, p, t);
    EXPECT_FALSE(o.recognition.at("type").corroborated) << typicality;
  }
  o.recognition["type"].typicality = 0.3;
  Corroborate(o, p, t);
  EXPECT_TRUE(o.recognition.at("type").corroborated);
  // Without the rival the coke can is the only red compact type known: an apple the tutor has
  // not named yet would look the same to colour and shape, so the robot asks.
  Corroborate(o, LearnedTypeProfiles({Known("s1", "coke can", "red", "compact"),
                                      Known("s3", "ketchup bottle", "red", "elongated")}, t), t);
  EXPECT_FALSE(o.recognition.at("type").corroborated);
  // The colour is not corroborated by that type (one sample: not established without colour).
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  // A ketchup bottle recognised as the coke can: elongated, caught.
  o.recognition["shape"] = Rec({{"elongated", 0.9}, {"compact", 0.1}});
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("type").corroborated);
  // Shape only believed (0.7 < Certain 0.75): not checked, so not corroborated.
  o.recognition["shape"] = Rec({{"compact", 0.7}, {"elongated", 0.3}});
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("type").corroborated);
  // The tutor's word counts as seen.
  o.told["shape"] = "compact";
  Corroborate(o, p, t);
  EXPECT_TRUE(o.recognition.at("type").corroborated);
  // A type known from nothing but this object: no profile, nothing to check.
  Corroborate(o, LearnedTypeProfiles({}, t), t);
  EXPECT_FALSE(o.recognition.at("type").corroborated);
  // Not George's posterior condition (P < 0.98): corroboration does not lower it.
  o.recognition["type"] = Rec({{"coke can", 0.95}, {"apple", 0.05}}, 0.002, 1.0);
  Corroborate(o, p, t);
  EXPECT_FALSE(o.recognition.at("type").corroborated);
}

TEST(agent_Learning, ATypeWithOneColourAndShapeSettlesThem) {
  const Thresholds t = On();
  ObjectState o = Seen({{"colour", Rec({{"red", 0.6}, {"orange", 0.4}})},
                        {"shape", Rec({{"compact", 0.9}, {"elongated", 0.1}})},
                        {"type", Rec({{"coke can", 0.7}, {"apple", 0.3}}, 0.3, 1.0)}});
  Corroborate(o, LearnedTypeProfiles({Known("s1", "coke can", "red", "compact")}, t), t);
  EXPECT_TRUE(o.recognition.at("type").settles);
  EXPECT_FALSE(o.recognition.at("type").corroborated);  // P 0.7: asked, not learned alone
  // Coke cans of two colours: the answer would not settle the colour.
  Corroborate(o, LearnedTypeProfiles({Known("s1", "coke can", "red", "compact"),
                                      Known("s2", "coke can", "orange", "compact")}, t), t);
  EXPECT_FALSE(o.recognition.at("type").settles);
  // Once told, there is nothing left to settle by asking.
  o.told["type"] = "coke can";
  Corroborate(o, LearnedTypeProfiles({Known("s1", "coke can", "red", "compact")}, t), t);
  EXPECT_FALSE(o.recognition.at("type").settles);
  EXPECT_TRUE(o.recognition.at("colour").corroborated);
}

TEST(agent_Learning, AnObjectNeverCorroboratesItself) {
  // An apple the tutor named (a new type) whose colour is recognised, wrongly, as orange: its
  // own recognition must not become the profile of apples that then "corroborates" orange.
  const Thresholds t = On();
  ObjectState o = Seen({{"colour", Rec({{"orange", 0.9}, {"red", 0.1}})}});
  o.id = "s15";
  o.told["type"] = "apple";
  o.labels["type"] = "apple";
  const std::vector<ObjectState> objects = {o};
  Corroborate(o, LearnedTypeProfiles(objects, t, o.id), t);
  EXPECT_FALSE(o.recognition.at("colour").corroborated);
  Corroborate(o, LearnedTypeProfiles(objects, t), t);  // what leaving it in would do
  EXPECT_TRUE(o.recognition.at("colour").corroborated);
}

}  // namespace
}  // namespace curio::agent
