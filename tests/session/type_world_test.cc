// SPDX-License-Identifier: MIT
// The agent asks to be shown the gaps of its view-based type models (issue 11) in the closed loop:
// Table 4's scripted run with TypeModelWorld around the SimWorld.
#include "curio/session/type_world.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "curio/agent/agent.h"
#include "curio/agent/dialogue_interpreter.h"
#include "curio/agent/kde_models.h"
#include "curio/agent/trace.h"
#include "curio/session/type_study.h"

namespace curio::session {
namespace {

struct LoopRun {
  std::string trace;
  std::vector<agent::TraceRecord> records;
  std::map<std::string, int> views;  // per object: views of its type model at the end
  std::vector<std::string> problems;
};

std::vector<std::pair<std::string, std::string>> Vocabulary() {
  std::vector<std::pair<std::string, std::string>> words;
  for (const auto& c : CatalogueColours()) words.push_back({"colour", c});
  for (const auto& m : Catalogue()) words.push_back({"type", m.type});
  return words;
}

// One closed-loop run of Table 4 (seed `seed`). `wrap`: with TypeModelWorld around the SimWorld;
// `max_type_views`: MotivationOptions::max_type_views (0 = the agent never asks for views).
LoopRun RunTable4(std::uint64_t seed, bool wrap, int max_type_views) {
  Rng rng(seed);
  ScenarioDraw draw = DrawTable4(rng);
  SimWorld sim(draw, TutorOptions{}, SimWorldOptions{}, SensorModel{}, seed);
  TypeWorldOptions topt;
  topt.model.seed = seed;
  TypeModelWorld typed(sim, topt, seed);
  agent::World& world = wrap ? static_cast<agent::World&>(typed) : sim;
  auto interpreter = agent::DialogueInterpreter::Create(Vocabulary());
  EXPECT_TRUE(interpreter.ok()) << interpreter.error();
  agent::AgentOptions aopt;
  aopt.motivation.max_type_views = max_type_views;
  auto a = agent::Agent::Create(aopt, std::make_unique<agent::KdeModels>(), std::move(*interpreter));
  EXPECT_TRUE(a.ok()) << a.error();
  LoopRun run;
  const Status st = a->Run(world, [&](const agent::TraceRecord& r) {
    run.records.push_back(r);
    run.trace += agent::TraceLine(r) + "\n";
  });
  EXPECT_TRUE(st.ok()) << st;
  for (const auto& o : draw.objects)
    if (const auto* m = typed.model(o.id)) run.views[o.id] = static_cast<int>(m->views.size());
  run.problems = typed.problems();
  return run;
}

TEST(TypeModelWorld, AgentAsksToSeeTheGapsAndCompletenessRises) {
  const LoopRun run = RunTable4(3, /*wrap=*/true, /*max_type_views=*/3);
  for (const auto& p : run.problems) std::cout << "refused view: " << p << "\n";
  int asks = 0, learned = 0;
  for (std::size_t i = 0; i < run.records.size(); ++i) {
    const agent::TraceRecord& r = run.records[i];
    if (r.kind != "robot") continue;
    if (r.action == "askToShow" && r.outcome == "succeeded") {
      ++asks;
      EXPECT_EQ(r.mechanism, "view_completion");
      EXPECT_EQ(r.concept_name, "type");
      EXPECT_TRUE(r.utterance == "Please show me its other side." ||
                  r.utterance == "Please show me its left side." ||
                  r.utterance == "Please show me its right side.")
          << r.utterance;
    }
    if (r.action == "learnView" && r.outcome == "succeeded") {
      ++learned;
      // The view just shown was learned: the model knows more of its view sphere.
      EXPECT_GE(r.completeness_before, 0.0) << agent::TraceLine(r);
      EXPECT_GT(r.completeness_after, r.completeness_before) << agent::TraceLine(r);
      EXPECT_NE(run.trace.find("\"completeness_after\""), std::string::npos);
    }
  }
  if (std::getenv("CURIO_TYPES_TRACE")) std::cout << run.trace;
  EXPECT_GE(asks, 1) << run.trace;
  EXPECT_GE(learned, 1) << run.trace;
  int grown = 0;
  for (const auto& [id, n] : run.views) {
    EXPECT_LE(n, 3) << id;  // max_type_views bounds the requests
    if (n >= 2) ++grown;
  }
  EXPECT_GE(grown, 1);
}

TEST(TypeModelWorld, SameSeedGivesTheSameTraceByteForByte) {
  const LoopRun a = RunTable4(3, true, 3);
  const LoopRun b = RunTable4(3, true, 3);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_EQ(a.views, b.views);
}

TEST(TypeModelWorld, WithoutViewRequestsTheRunIsTheInnerWorldsRun) {
  // The wrapper learns first views on update(o, type, v) but charges no time and changes nothing
  // the agent sees, so Table 5 runs are undisturbed when the option is off.
  const LoopRun plain = RunTable4(3, /*wrap=*/false, 0);
  const LoopRun wrapped = RunTable4(3, /*wrap=*/true, 0);
  EXPECT_EQ(plain.trace, wrapped.trace);
  EXPECT_EQ(plain.trace.find("askToShow"), std::string::npos);
  EXPECT_FALSE(wrapped.views.empty());  // the models did learn their first views
}

// Issue 11: views of a printed can and mug (rotationally symmetric shapes) must register where
// the renderer turned them. Before the print was required for registration, a 45° turn with too
// few SIFT matches fell back to colour SHOT, which any turn about the axis fits: views landed
// 32–116° off (can) and 35–112° off (mug) and piled onto one another.
TEST(TypeRegistration, TexturedCylindersRegisterWithinTenDegreesOfTheRenderersTruth) {
  TypeStudyOptions o;
  o.objects = {"coke can", "mug"};
  o.max_views = 12;  // azimuths 0, 45, ..., 315, then 22.5, 67.5, 112.5, 157.5
  o.test_views = 1;
  o.calibrate = false;
  auto r = RunTypeStudy(o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << TypeStudyCsv(*r) << TypeStudyViewsCsv(*r);
  std::map<std::string, int> registered;
  for (const TypeStudyView& v : r->final_views) {
    ++registered[v.object];
    EXPECT_LT(v.direction_error_deg, 10.0) << v.object << " view at " << v.azimuth_deg << " deg";
  }
  for (const TypeStudyStep& s : r->steps) {
    if (s.registered) {
      EXPECT_LT(s.direction_error_deg, 10.0) << s.object << " at " << s.azimuth_deg;
    }
  }
  // A refused view is kept for later, not stacked: views + waiting = observations so far.
  for (const std::string& object : o.objects) {
    int seen = 0;
    for (const TypeStudyStep& s : r->steps) {
      if (s.object != object) continue;
      ++seen;
      EXPECT_EQ(s.views + s.unregistered, seen) << object << " at " << s.azimuth_deg;
    }
  }
  // The 22.5° views bridge the 45° ring: waiting views are placed once a neighbour is registered.
  EXPECT_GE(registered["coke can"], 4);
  EXPECT_GE(registered["mug"], 8);
}

TEST(TypeWorldOptions, ValidateNamesTheField) {
  TypeWorldOptions o;
  o.turn_steps = 1;
  EXPECT_EQ(o.Validate().message(), "TypeWorldOptions::turn_steps = 1; must be >= 2");
  o = {};
  o.max_gaps = -1;
  EXPECT_EQ(o.Validate().message(), "TypeWorldOptions::max_gaps = -1; must be >= 0");
}

}  // namespace
}  // namespace curio::session
