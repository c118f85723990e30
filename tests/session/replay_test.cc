// SPDX-License-Identifier: MIT
// The open-loop world: a simulated recording replayed through perception. Truth: the recording's
// truth.json (which objects were on the table, when the tutor spoke).
#include "curio/session/replay.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "curio/core/file.h"
#include "curio/session/simulate.h"
#include "test_util.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

/// One simulated Table 4 session (seed 1), made once per test process. ctest runs each case in
/// its own process, possibly in parallel, so the folder is named after the case.
const std::string& Simulated() {
  static const std::string dir = [] {
    const std::string out =
        testing::FreshDir(std::string("replay_sim_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    SimulateOptions o;
    o.runs = 1;
    o.seed = 1;
    o.overwrite = true;
    auto s = Simulate(o, out, nullptr);
    EXPECT_TRUE(s.ok()) << s.status();
    return (fs::path(out) / "run_000").string();
  }();
  return dir;
}

struct Replayed {
  std::vector<agent::Observation> observations;
  ReplayStats stats;
  std::vector<Status> warnings;
  double end = 0;
};

Replayed ReplayAll(const std::string& dir, ReplayOptions options = {}) {
  Replayed r;
  auto world = ReplayWorld::Open(dir, options);
  EXPECT_TRUE(world.ok()) << world.status();
  if (!world.ok()) return r;
  while (!world->Finished()) {
    auto obs = world->Observe();
    EXPECT_TRUE(obs.ok()) << obs.status();
    if (!obs.ok()) break;
    r.observations.push_back(std::move(*obs));
    for (auto& w : world->TakeWarnings()) r.warnings.push_back(w);
  }
  r.stats = world->stats();
  r.end = world->Now();
  EXPECT_EQ(world->Observe().status().code(), StatusCode::kFailedPrecondition);
  return r;
}

TEST(Replay, TutorLinesArriveInOrderAtTheirTimesAndRobotLinesAreNotReplayed) {
  auto rec = ReadRecording(Simulated());
  ASSERT_TRUE(rec.ok()) << rec.status();
  const Replayed r = ReplayAll(Simulated());
  std::vector<std::string> heard;
  double last = -1;
  for (const auto& o : r.observations)
    for (const auto& u : o.utterances) {
      heard.push_back(u.text);
      EXPECT_LE(u.time, o.time + 1e-9);
      EXPECT_GE(u.time, last);
      last = u.time;
      ASSERT_GE(u.line, 1);
      EXPECT_EQ(rec->transcript[static_cast<std::size_t>(u.line - 1)].text, u.text);
    }
  std::vector<std::string> tutor;
  for (const auto& u : rec->transcript)
    if (u.speaker == "tutor") tutor.push_back(u.text);
  EXPECT_EQ(heard, tutor);
  EXPECT_EQ(r.stats.robot_lines, static_cast<std::int64_t>(rec->transcript.size() - tutor.size()));
  // The clock never goes back and the session goes on for the tail after the last event.
  for (std::size_t i = 1; i < r.observations.size(); ++i)
    EXPECT_GE(r.observations[i].time, r.observations[i - 1].time);
  EXPECT_GE(r.end, rec->manifest.frames.back().time + ReplayOptions{}.tail - 1e-9);
}

TEST(Replay, EveryObjectOnTheTableBecomesOneTrackedPercept) {
  auto rec = ReadRecording(Simulated());
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(rec->truth.has_value());
  const Replayed r = ReplayAll(Simulated());
  EXPECT_EQ(r.stats.frames, static_cast<std::int64_t>(rec->manifest.frames.size()));
  EXPECT_EQ(r.stats.frames_missing, 0);
  // Each percept id is matched to the truth object nearest to it (places are >= 20 cm apart).
  std::map<std::string, std::set<std::string>> ids_of_object;
  for (const auto& o : r.observations)
    for (const auto& p : o.percepts) {
      double best = 1e9;
      std::string object;
      for (const auto& e : rec->truth->events) {
        if (e.action != "put") continue;
        for (const auto& place : rec->truth->places)
          if (place.id == e.place) {
            const double d = std::hypot(place.x - p.position.x, place.y - p.position.y);
            if (d < best) best = d, object = e.object;
          }
      }
      EXPECT_LT(best, 0.08) << p.id << " at " << p.position.x << ", " << p.position.y;
      ids_of_object[object].insert(p.id);
      ASSERT_EQ(p.features.at("colour").size(), 3u);
      ASSERT_EQ(p.features.at("shape").size(), 4u);
      EXPECT_GE(p.features.at("shape")[0], p.features.at("shape")[1]);
    }
  std::set<std::string> put;
  for (const auto& e : rec->truth->events)
    if (e.action == "put") put.insert(e.object);
  EXPECT_EQ(ids_of_object.size(), put.size());
  // With the camera's pose in the manifest an object keeps its id while the camera turns.
  for (const auto& [object, ids] : ids_of_object) EXPECT_EQ(ids.size(), 1u) << object;
}

TEST(Replay, UnreadableFrameIsReportedAndSkipped) {
  const std::string dir = testing::FreshDir("replay_missing");
  fs::copy(Simulated(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  auto rec = ReadRecording(dir);
  ASSERT_TRUE(rec.ok());
  fs::remove(fs::path(dir) / rec->manifest.frames[1].color);
  ASSERT_TRUE(WriteFileAtomically((fs::path(dir) / rec->manifest.frames[2].depth).string(), "not a png").ok());
  const Replayed r = ReplayAll(dir);
  EXPECT_EQ(r.stats.frames_missing, 2);
  EXPECT_EQ(r.stats.frames, static_cast<std::int64_t>(rec->manifest.frames.size()) - 2);
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].ToString().find(rec->manifest.frames[1].color), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].ToString().find(rec->manifest.frames[2].depth), std::string::npos) << r.warnings[1];
  int flagged = 0;
  for (const auto& o : r.observations) flagged += o.frame_missing ? 1 : 0;
  EXPECT_GE(flagged, 1);
}

TEST(Replay, GarbageTranscriptLinesAreSkippedWithLocatedWarnings) {
  const std::string dir = testing::FreshDir("replay_garbage");
  fs::copy(Simulated(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  auto rec = ReadRecording(dir);
  ASSERT_TRUE(rec.ok());
  const std::string path = (fs::path(dir) / rec->manifest.transcript).string();
  auto text = ReadFile(path);
  ASSERT_TRUE(text.ok());
  const std::size_t lines = rec->transcript.size();
  ASSERT_TRUE(WriteFileAtomically(path, *text + "this is not JSON\n{\"time\": 999, \"speaker\": \"dog\", \"text\": \"woof\"}\n").ok());
  EXPECT_FALSE(ReadRecording(dir).ok());  // strict reading refuses the recording
  const Replayed r = ReplayAll(dir);
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_EQ(r.stats.bad_lines, 2);
  EXPECT_NE(r.warnings[0].ToString().find("transcript.jsonl:" + std::to_string(lines + 1)), std::string::npos)
      << r.warnings[0];
  EXPECT_NE(r.warnings[1].ToString().find("speaker"), std::string::npos) << r.warnings[1];
  const Replayed clean = ReplayAll(Simulated());
  EXPECT_EQ(r.stats.tutor_lines, clean.stats.tutor_lines);  // the good lines all arrive
}

TEST(Replay, ActionsAreLoggedAndAdvanceTheClock) {
  auto world = ReplayWorld::Open(Simulated(), {});
  ASSERT_TRUE(world.ok());
  ASSERT_TRUE(world->Observe().ok());
  const double t = world->Now();
  agent::RobotAction a;
  a.kind = agent::ActionKind::kPoint;
  a.object = "t0";
  auto res = world->Execute(a);
  ASSERT_TRUE(res.ok());
  EXPECT_EQ(res->outcome, agent::ActionOutcome::kSucceeded);
  EXPECT_DOUBLE_EQ(world->Now(), t + SimWorld::Duration(agent::ActionKind::kPoint));
  EXPECT_FALSE(world->ClosedLoop());
  EXPECT_EQ(world->stats().actions, 1);
}

TEST(Replay, OptionsAreValidated) {
  ReplayOptions o;
  o.tick = 0;
  EXPECT_EQ(ReplayWorld::Open(Simulated(), o).status().code(), StatusCode::kInvalidArgument);
  o = {};
  o.stable_after = -1;
  EXPECT_EQ(ReplayWorld::Open(Simulated(), o).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReplayWorld::Open(testing::FreshDir("replay_empty"), {}).status().code(), StatusCode::kNotFound);
}

TEST(Replay, PerceptCacheRoundTripAndBrokenLines) {
  const std::string dir = testing::FreshDir("replay_cache");
  FramePercepts f;
  f.frame = 3;
  f.sois = 2;
  agent::Percept p;
  p.id = "t7";
  p.position = {0.7, -0.1, 0.05};
  p.direction = {0.1, 0.6};
  p.size = 0.06;
  p.foveated = true;
  p.features["colour"] = {0.1, 0.8, 0.4};
  f.percepts.push_back(p);
  const std::string line = ToJson(f).dump() + "\n";
  const std::string path = dir + "/perception.jsonl";
  // A killed run leaves a last line without its newline: it is dropped.
  ASSERT_TRUE(WriteFileAtomically(path, line + line.substr(0, line.size() / 2)).ok());
  auto back = ReadPerceptCache(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].frame, 3);
  EXPECT_EQ((*back)[0].percepts[0].id, "t7");
  EXPECT_EQ((*back)[0].percepts[0].features.at("colour"), p.features.at("colour"));
  EXPECT_DOUBLE_EQ((*back)[0].percepts[0].position.y, -0.1);
  // A complete but malformed line is an error naming file, line and field.
  ASSERT_TRUE(WriteFileAtomically(path, line + R"({"frame":4,"plane":true,"sois":1,"percepts":[{"id":"t1","position":[1,2],"direction":[0,0],"size":0.1,"foveated":false,"features":{}}]})" "\n").ok());
  auto bad = ReadPerceptCache(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidData);
  EXPECT_NE(bad.status().ToString().find("perception.jsonl:2"), std::string::npos) << bad.status();
  EXPECT_NE(bad.status().ToString().find("percepts[0].position"), std::string::npos) << bad.status();
}

}  // namespace
}  // namespace curio::session
