// SPDX-License-Identifier: MIT
// `curio run` end to end on the bundled demo recording: the outputs exist and are complete, the
// same input gives byte-identical output, a folder holding a run is not overwritten by accident,
// and a run killed with SIGKILL at several moments and resumed ends with exactly the output of an
// uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/testing/process.h"

namespace {

namespace fs = std::filesystem;

const std::string kDemo = std::string(CURIO_SOURCE_DIR) + "/datasets/demo";
constexpr const char* kCompared[] = {"trace.jsonl", "perception.jsonl", "gains.csv", "summary.json",
                                     "beliefs.json", "beliefs.dot", "gains_situated.svg",
                                     "gains_models.svg", "snapshots/final.json"};

std::string Out(const std::string& name) {
  return (fs::path(CURIO_TEST_OUTPUT_DIR) / name).string();
}

/// Starts curio with `args` (output discarded: the test reads the files); returns the pid.
pid_t Spawn(const std::vector<std::string>& args) { return curio::testing::Spawn(CURIO_BINARY, args); }
using curio::testing::Wait;

int RunCurio(const std::vector<std::string>& args) { return Wait(Spawn(args)); }

std::vector<std::string> RunArgs(const std::string& out) {
  return {"run", kDemo, "--out", out, "--checkpoint-every", "3", "--snapshot-every", "4"};
}

std::string Content(const std::string& path) { return curio::testing::ContentOrMissing(path); }

/// Every learned model file of a run, concatenated with its name.
std::string Models(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "models")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) all += f.filename().string() + "\n" + Content(f.string());
  return all;
}

// ctest runs each case in its own process, possibly in parallel: each gets its own folders.
class CurioRun : public ::testing::Test {
 protected:
  void SetUp() override {
    prefix_ = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(Out("reference"));
    reference_rc_ = RunCurio(RunArgs(Out("reference")));
  }
  std::string Out(const std::string& name) const { return ::Out(prefix_ + "/" + name); }
  std::string prefix_;
  int reference_rc_ = -1;
};

TEST_F(CurioRun, WritesEveryOutputAndNoLeftovers) {
  ASSERT_EQ(reference_rc_, 0);
  const fs::path dir = Out("reference");
  for (const char* f : kCompared) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "beliefs.svg"));
  EXPECT_TRUE(fs::exists(dir / "snapshots" / "000000.json"));
  EXPECT_FALSE(fs::is_empty(dir / "models"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.json"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".part") << "journal left behind: " << e.path();

  // The trace holds the tutor's recorded lines and the robot's own actions.
  const std::string trace = Content((dir / "trace.jsonl").string());
  EXPECT_NE(trace.find("\"kind\":\"tutor\""), std::string::npos);
  EXPECT_NE(trace.find("\"kind\":\"robot\""), std::string::npos);
  EXPECT_NE(trace.find("This is an apple."), std::string::npos);
  // Perception found the objects of the scene as tracked proto-objects.
  auto summary = curio::json::ReadFile((dir / "summary.json").string());
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_GE((*summary)["replay"]["frames"].get<int>(), 7);
  EXPECT_GE((*summary)["objects"].size(), 2u);
  EXPECT_GT((*summary)["robot_actions"].get<int>(), 0);
  // The belief graph has the categories of §2.6 that the session produces.
  const std::string dot = Content((dir / "beliefs.dot").string());
  for (const char* c : {"private", "assumed", "attributed", "verified", "merged"})
    EXPECT_NE(dot.find(c), std::string::npos) << c;
  EXPECT_EQ(Content((dir / "gains.csv").string()).rfind("time,kind,object,concept,value,gain,rank\n", 0), 0u);
}

TEST_F(CurioRun, SameInputGivesByteIdenticalOutput) {
  ASSERT_EQ(reference_rc_, 0);
  fs::remove_all(Out("again"));
  ASSERT_EQ(RunCurio(RunArgs(Out("again"))), 0);
  for (const char* f : kCompared)
    EXPECT_EQ(Content(Out("again/") + f), Content(Out("reference/") + f)) << f;
  EXPECT_EQ(Models(Out("again")), Models(Out("reference")));
}

TEST_F(CurioRun, RefusesToOverwriteOrResumeACompletedRun) {
  ASSERT_EQ(reference_rc_, 0);
  const std::string before = Content(Out("reference/trace.jsonl"));
  EXPECT_EQ(RunCurio(RunArgs(Out("reference"))), 65);
  std::vector<std::string> resume = RunArgs(Out("reference"));
  resume.push_back("--resume");
  EXPECT_EQ(RunCurio(resume), 65);
  EXPECT_EQ(Content(Out("reference/trace.jsonl")), before);
  fs::remove_all(Out("fresh"));
  std::vector<std::string> fresh = RunArgs(Out("fresh"));
  fresh.push_back("--resume");
  EXPECT_EQ(RunCurio(fresh), 66);  // nothing to resume
  EXPECT_EQ(RunCurio({"run", Out("no-such-recording"), "--out", Out("x")}), 66);
}

TEST_F(CurioRun, ResumeWithOtherOptionsIsRefused) {
  ASSERT_EQ(reference_rc_, 0);
  const std::string dir = Out("other-options");
  fs::remove_all(dir);
  curio::testing::Child child(Spawn(RunArgs(dir)));
  while (!fs::exists(fs::path(dir) / "checkpoint.json") && child.Running())
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  child.Kill();
  const int rc = child.Wait();
  ASSERT_TRUE(rc == 0 || rc == 128 + SIGKILL) << "curio run exited " << rc;
  if (!fs::exists(fs::path(dir) / "checkpoint.json")) GTEST_SKIP() << "the run ended before a checkpoint";
  std::vector<std::string> other = {"run", kDemo, "--out", dir, "--checkpoint-every", "7", "--resume"};
  EXPECT_EQ(RunCurio(other), 65);
}

// SIGKILL at several moments after the first checkpoint, then --resume (killed again while
// resuming, too): the final output must equal the uninterrupted run's byte for byte.
TEST_F(CurioRun, KilledAndResumedRunsEndWithIdenticalOutput) {
  ASSERT_EQ(reference_rc_, 0);
  int resumed = 0;
  const int delays_ms[] = {0, 5, 20, 60, 150};
  for (int delay : delays_ms) {
    const std::string dir = Out("killed-" + std::to_string(delay));
    fs::remove_all(dir);
    std::vector<std::string> args = RunArgs(dir);
    bool done = false;
    for (int attempt = 0; attempt < 4 && !done; ++attempt) {
      std::vector<std::string> a = args;
      if (fs::exists(fs::path(dir) / "checkpoint.json")) a.push_back("--resume");
      curio::testing::Child child(Spawn(a));
      // Let it reach a checkpoint, then kill it `delay` ms later (the last attempt runs to the end).
      if (attempt < 2) {
        const auto since = fs::exists(fs::path(dir) / "checkpoint.json")
                               ? fs::last_write_time(fs::path(dir) / "checkpoint.json")
                               : fs::file_time_type::min();
        while (child.Running()) {
          const fs::path c = fs::path(dir) / "checkpoint.json";
          std::error_code ec;
          if (fs::exists(c, ec) && fs::last_write_time(c, ec) != since) break;
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        child.Kill();
      }
      const int rc = child.Wait();
      if (a.back() == "--resume") ++resumed;
      done = rc == 0 && fs::exists(fs::path(dir) / "summary.json");
      if (!done && rc != 128 + SIGKILL) FAIL() << "curio run exited " << rc << " (delay " << delay << ")";
    }
    ASSERT_TRUE(done) << "delay " << delay;
    for (const char* f : kCompared)
      EXPECT_EQ(Content(dir + "/" + f), Content(Out("reference/") + f)) << f << ", delay " << delay;
    EXPECT_EQ(Models(dir), Models(Out("reference"))) << "delay " << delay;
  }
  EXPECT_GE(resumed, 3) << "too few kills landed in the middle of a run";
}

}  // namespace
