// SPDX-License-Identifier: MIT
// `curio kde fit --model M` killed with SIGKILL at several moments and continued with --resume
// (killed again while resuming, too) ends with a model file byte-identical to an uninterrupted
// fit's; a checkpoint of another fit is refused. Runs the real curio binary (fork/exec).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "curio/core/file.h"
#include "curio/testing/process.h"

namespace {

namespace fs = std::filesystem;

const std::string kWine = std::string(CURIO_FIXTURES_DIR) + "/uci/wine_data.csv";

std::string Out(const std::string& name) {
  const fs::path dir = fs::path(CURIO_TEST_OUTPUT_DIR) / "fit_resume";
  fs::create_directories(dir);
  return (dir / name).string();
}

pid_t Spawn(const std::vector<std::string>& args) { return curio::testing::Spawn(CURIO_BINARY, args); }
using curio::testing::Wait;

std::vector<std::string> FitArgs(const std::string& model) {
  return {"kde", "fit", kWine, "--seed", "3", "--model", model, "--checkpoint-every", "4"};
}

std::string Content(const std::string& path) { return curio::testing::ContentOrMissing(path); }

class KdeFitResume : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kWine)) GTEST_SKIP() << "fixtures absent: " << kWine;
  }
};

TEST_F(KdeFitResume, KilledAndResumedFitsWriteTheUninterruptedModel) {
  const std::string reference = Out("reference.model");
  fs::remove(reference);
  ASSERT_EQ(Wait(Spawn(FitArgs(reference))), 0);
  ASSERT_FALSE(fs::exists(reference + ".checkpoint")) << "a finished fit leaves no checkpoint";
  int resumed = 0;
  // Kill `delay_us` after a new checkpoint appeared; `kills` runs are killed (the second one while
  // resuming), the next resumes to the end. Each spawn of the binary costs ~0.3 s of CPU.
  struct Moment {
    int delay_us, kills;
  };
  for (const Moment m : {Moment{0, 2}, Moment{700, 1}, Moment{2500, 1}, Moment{7000, 1}}) {
    const int delay_us = m.delay_us;
    const std::string model = Out("killed-" + std::to_string(delay_us) + ".model");
    const std::string checkpoint = model + ".checkpoint";
    fs::remove(model);
    fs::remove(checkpoint);
    bool done = false;
    for (int attempt = 0; attempt <= m.kills + 1 && !done; ++attempt) {
      std::vector<std::string> args = FitArgs(model);
      const bool resuming = fs::exists(checkpoint);
      if (resuming) args.push_back("--resume");
      curio::testing::Child child(Spawn(args));
      if (attempt < m.kills) {
        // Wait for a new checkpoint, then kill `delay_us` later.
        std::error_code ec;
        const auto since = fs::exists(checkpoint, ec) ? fs::last_write_time(checkpoint, ec)
                                                      : fs::file_time_type::min();
        while (child.Running()) {
          if (fs::exists(checkpoint, ec) && fs::last_write_time(checkpoint, ec) != since) break;
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
        std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
        child.Kill();
      }
      const int rc = child.Wait();
      resumed += resuming ? 1 : 0;
      done = rc == 0 && fs::exists(model);
      if (!done && rc != 128 + SIGKILL)
        FAIL() << "curio kde fit exited " << rc << " (delay " << delay_us << " us)";
    }
    ASSERT_TRUE(done) << "delay " << delay_us << " us";
    EXPECT_EQ(Content(model), Content(reference)) << "delay " << delay_us << " us";
    EXPECT_FALSE(fs::exists(checkpoint));
  }
  EXPECT_GE(resumed, 3) << "too few kills landed in the middle of a fit";
}

TEST_F(KdeFitResume, CheckpointOfAnotherFitIsRefused) {
  const std::string model = Out("other.model");
  const std::string checkpoint = model + ".checkpoint";
  fs::remove(checkpoint);
  curio::testing::Child child(Spawn(FitArgs(model)));
  std::error_code ec;
  while (!fs::exists(checkpoint, ec) && child.Running())
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  child.Kill();
  const int rc = child.Wait();
  ASSERT_TRUE(rc == 0 || rc == 128 + SIGKILL) << "curio kde fit exited " << rc;
  if (!fs::exists(checkpoint)) GTEST_SKIP() << "the fit ended before its first checkpoint";
  std::vector<std::string> other = FitArgs(model);
  other[4] = "4";  // another seed
  other.push_back("--resume");
  EXPECT_EQ(Wait(Spawn(other)), 65);
  EXPECT_TRUE(fs::exists(checkpoint)) << "a refused checkpoint is left in place";
}

TEST_F(KdeFitResume, ResumeWithoutCheckpointStartsFresh) {
  const std::string model = Out("fresh.model");
  fs::remove(model);
  fs::remove(model + ".checkpoint");
  std::vector<std::string> args = FitArgs(model);
  args.push_back("--resume");
  ASSERT_EQ(Wait(Spawn(args)), 0);
  const std::string reference = Out("fresh-reference.model");
  ASSERT_EQ(Wait(Spawn(FitArgs(reference))), 0);
  EXPECT_EQ(Content(model), Content(reference));
}

}  // namespace
