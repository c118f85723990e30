// SPDX-License-Identifier: MIT
// Kill-and-resume harness (issue #12): each long-running command is killed with SIGKILL at
// pseudo-random moments (seeded) and resumed with --resume until it completes. Every resumed run
// must end with output byte-identical to an uninterrupted run, no temporary or journal file may
// be left behind, and no output file may ever be seen half-written: right after each kill,
// every output that exists must parse completely. A quarter of the moments fall before the first
// checkpoint; the others are anchored to the killed run's own first checkpoint, so that they land
// mid-run on a busy and on a quiet machine alike.
//
// CURIO_KILL_MOMENTS (default 5) sets the moments per command, CURIO_KILL_SEED (default 12) their
// seed. Commands: curio run, curio kde fit, curio mln learn (PLL and discriminative). The ctest
// `reliability.kill_resume_20` (label `slow`, outside the ci preset) runs 20.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "curio/core/file.h"
#include "curio/core/json.h"
#include "curio/core/rng.h"
#include "curio/kde/concept_learner.h"
#include "curio/mln/model.h"
#include "curio/testing/process.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

/// Starts curio with `args`; stderr is appended to `log`.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  return curio::testing::Spawn(CURIO_BINARY, args, "/dev/null", log, /*append_stderr=*/true);
}
using curio::testing::Wait;

std::string Content(const fs::path& path) { return curio::testing::ContentOrMissing(path.string()); }

/// Empty when `path` is a complete file of its kind; otherwise what is wrong with it.
std::string Incomplete(const fs::path& path) {
  auto text = curio::ReadFile(path.string());
  if (!text.ok()) return text.status().ToString();
  const std::string ext = path.extension().string();
  if (ext == ".json") {
    auto j = curio::json::Parse(*text, path.string());
    return j.ok() ? "" : j.status().ToString();
  }
  if (ext == ".jsonl") {
    if (!text->empty() && text->back() != '\n') return "last line is cut";
    const curio::Status st = curio::json::ForEachLine(
        *text, path.string(), [](const curio::json::Json&, int) { return curio::Status::Ok(); });
    return st.ok() ? "" : st.ToString();
  }
  if (ext == ".mln") {
    curio::mln::Mln m;
    const curio::Status st = m.Parse(*text, path.string());
    if (!st.ok()) return st.ToString();
    return text->find("// weights learned by curio mln learn\n") == 0 ? "" : "no header";
  }
  if (ext == ".model" || ext == ".checkpoint") {
    if (ext == ".checkpoint") return text->rfind("curio-kde-fit-checkpoint", 0) == 0 ? "" : "no header";
    auto l = curio::kde::LoadConceptLearner(path.string());
    return l.ok() ? "" : l.status().ToString();
  }
  if (ext == ".csv" || ext == ".dot") return !text->empty() && text->back() == '\n' ? "" : "last line is cut";
  if (ext == ".svg") return text->find("</svg>") != std::string::npos ? "" : "no </svg>";
  return "";
}

/// Files under `dir` whose name marks a temporary of an atomic write or an unpublished journal.
std::vector<std::string> Leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (name.find(".tmp.") != std::string::npos || it->path().extension() == ".part") out.push_back(name);
  }
  return out;
}

/// One command under test. Paths in `args` are built from the run folder.
struct Command {
  std::string name;
  std::function<std::vector<std::string>(const fs::path& dir)> args;
  std::vector<std::string> outputs;      // compared byte for byte, relative to the run folder
  std::string checkpoint;                // relative; its presence means "resumable"
  std::string done_marker;               // relative; written last
  std::vector<std::string> resume_flags = {"--resume"};
  std::vector<std::string> fresh_flags;  // a rerun after a kill that left no checkpoint
  std::function<std::string(const fs::path& dir)> extra;  // more compared content (e.g. models)
};

struct Tally {
  int moments = 0, killed = 0, resumed = 0, restarted = 0, finished_before_kill = 0;
};

/// Kills `cmd` at `moments` seeded moments in [0.8 C, 1.1 T) (T: the uninterrupted run's wall
/// time, C: when it wrote its first checkpoint), resumes each and compares the result with the
/// uninterrupted run.
Tally KillAndResume(const Command& cmd, const fs::path& root, int moments, std::uint64_t seed) {
  Tally t;
  const fs::path ref = root / "reference";
  fs::remove_all(ref);
  fs::create_directories(ref);
  const auto start = Clock::now();
  const pid_t ref_pid = Spawn(cmd.args(ref), (root / "reference.log").string());
  // When the reference wrote its first checkpoint (the process start-up, loading the shared
  // libraries, takes most of a short run).
  double first_checkpoint = -1.0;
  int status = 0;
  while (waitpid(ref_pid, &status, WNOHANG) == 0) {
    std::error_code ec;
    if (first_checkpoint < 0 && fs::exists(ref / cmd.checkpoint, ec))
      first_checkpoint = std::chrono::duration<double>(Clock::now() - start).count();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(rc, 0) << cmd.name << ": the uninterrupted run failed; see " << (root / "reference.log");
  if (rc != 0) return t;
  for (const std::string& o : cmd.outputs) EXPECT_EQ(Incomplete(ref / o), "") << o;
  EXPECT_FALSE(fs::exists(ref / cmd.checkpoint));
  curio::Rng rng(seed);
  // A quarter of the moments fall before the first checkpoint (from the start: the run starts
  // over); the others are anchored to the killed run's own first checkpoint and fall within 0.8 of
  // the reference's remaining time, so they land mid-run whether the machine is busy or quiet.
  const double after = first_checkpoint < 0 ? wall : wall - first_checkpoint;
  for (int k = 0; k < moments; ++k) {
    ++t.moments;
    const double u = rng.Uniform(0.0, 1.0);
    const bool before_checkpoint = first_checkpoint < 0 || u < 0.25;
    const double at = before_checkpoint ? rng.Uniform(0.0, first_checkpoint < 0 ? wall : first_checkpoint)
                                        : (u - 0.25) / 0.75 * 0.8 * after;
    const fs::path dir = root / fmt::format("kill-{:02d}", k);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string log = (root / fmt::format("kill-{:02d}.log", k)).string();
    const auto spawned = Clock::now();
    const pid_t pid = Spawn(cmd.args(dir), log);
    if (!before_checkpoint) {
      // Until this run's first checkpoint (or its end: the output is complete).
      std::error_code ec;
      while (!fs::exists(dir / cmd.checkpoint, ec) && !fs::exists(dir / cmd.done_marker, ec) &&
             Clock::now() - spawned < std::chrono::duration<double>(10.0 * wall + 10.0))
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, SIGKILL);
    const int krc = Wait(pid);
    if (krc == 128 + SIGKILL) {
      ++t.killed;
    } else if (krc == 0) {
      ++t.finished_before_kill;
    } else {
      ADD_FAILURE() << cmd.name << " moment " << k << ": exited " << krc << " before the kill; see " << log;
    }
    // Nothing half-written, even right after the kill.
    for (const std::string& o : cmd.outputs) {
      if (fs::exists(dir / o)) {
        EXPECT_EQ(Incomplete(dir / o), "") << cmd.name << " moment " << k << ": " << o;
      }
    }
    if (fs::exists(dir / cmd.checkpoint)) {
      EXPECT_EQ(Incomplete(dir / cmd.checkpoint), "") << cmd.name << " moment " << k << ": checkpoint";
    }
    // Resume (or start again when the kill came before the first checkpoint).
    if (!fs::exists(dir / cmd.done_marker) || fs::exists(dir / cmd.checkpoint)) {
      std::vector<std::string> args = cmd.args(dir);
      const bool resumable = fs::exists(dir / cmd.checkpoint);
      const auto& more = resumable ? cmd.resume_flags : cmd.fresh_flags;
      args.insert(args.end(), more.begin(), more.end());
      ++(resumable ? t.resumed : t.restarted);
      const int r2 = Wait(Spawn(args, log));
      EXPECT_EQ(r2, 0) << cmd.name << " moment " << k << " (" << at << " s): the "
                       << (resumable ? "resumed" : "restarted") << " run failed; see " << log;
    }
    for (const std::string& o : cmd.outputs)
      EXPECT_EQ(Content(dir / o), Content(ref / o)) << cmd.name << " moment " << k << " (" << at << " s): " << o;
    if (cmd.extra) {
      EXPECT_EQ(cmd.extra(dir), cmd.extra(ref)) << cmd.name << " moment " << k;
    }
    EXPECT_FALSE(fs::exists(dir / cmd.checkpoint)) << cmd.name << " moment " << k;
    EXPECT_EQ(Leftovers(dir), std::vector<std::string>{}) << cmd.name << " moment " << k;
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  }
  std::printf("%s: %d moments (first checkpoint at %.2f s of %.2f s): %d killed mid-run (%d resumed "
              "from a checkpoint, %d restarted before the first), %d finished before the kill\n",
              cmd.name.c_str(), t.moments, first_checkpoint, wall, t.killed, t.resumed, t.restarted,
              t.finished_before_kill);
  ::testing::Test::RecordProperty("moments", t.moments);
  ::testing::Test::RecordProperty("resumed", t.resumed);
  return t;
}

fs::path Root() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path p = fs::path(CURIO_TEST_OUTPUT_DIR) / info->name();
  fs::create_directories(p);
  return p;
}

const int kMoments = EnvInt("CURIO_KILL_MOMENTS", 5);
const std::uint64_t kSeed = static_cast<std::uint64_t>(EnvInt("CURIO_KILL_SEED", 12));

// ---- curio mln learn ---------------------------------------------------------------------------

// Friends & smokers over `people` people, with a training world drawn from a seeded RNG.
void WriteSmokers(const fs::path& dir, int people) {
  std::ofstream mln(dir / "smokers.mln");
  mln << "Friends(person, person)\nSmokes(person)\nCancer(person)\n\n"
         "0 Smokes(x) => Cancer(x)\n0 Friends(x, y) ^ Smokes(x) => Smokes(y)\n0 Smokes(x)\n";
  std::ofstream db(dir / "train.db");
  curio::Rng rng(5);
  for (int i = 0; i < people; ++i) {
    const bool smokes = rng.Bernoulli(0.4);
    if (smokes) db << "Smokes(P" << i << ")\n";
    if (rng.Bernoulli(smokes ? 0.7 : 0.2)) db << "Cancer(P" << i << ")\n";
    for (int f = 0; f < 2; ++f) db << "Friends(P" << i << ",P" << rng.UniformInt(static_cast<std::uint64_t>(people)) << ")\n";
  }
}

Command MlnLearn(const fs::path& data, bool discriminative) {
  Command c;
  c.name = discriminative ? "mln learn (discriminative, sampled)" : "mln learn (pll)";
  c.args = [data, discriminative](const fs::path& dir) {
    std::vector<std::string> a = {"mln", "learn", "-i", (data / "smokers.mln").string(), "-t",
                                  (data / "train.db").string(), "-o", (dir / "learned.mln").string()};
    if (discriminative) {
      for (const char* s : {"--method", "discriminative", "-q", "Smokes,Cancer", "--exact-max-atoms", "0",
                            "--samples", "300", "--rounds", "12", "--checkpoint-every", "1"})
        a.push_back(s);
    } else {
      for (const char* s : {"--method", "pll", "--checkpoint-every", "2"}) a.push_back(s);
    }
    return a;
  };
  c.outputs = {"learned.mln"};
  c.checkpoint = "learned.mln.checkpoint.json";
  c.done_marker = "learned.mln";
  return c;
}

TEST(KillResume, MlnLearnDiscriminative) {
  const fs::path root = Root();
  WriteSmokers(root, 120);
  const Tally t = KillAndResume(MlnLearn(root, true), root, kMoments, kSeed);
  EXPECT_GE(t.resumed, kMoments / 3) << "too few kills landed after a checkpoint";
}

TEST(KillResume, MlnLearnPll) {
  const fs::path root = Root();
  WriteSmokers(root, 150);
  KillAndResume(MlnLearn(root, false), root, kMoments, kSeed + 1);
}

// --resume without a checkpoint, a fresh start over one, and a checkpoint of other options are
// refused; nothing is overwritten.
TEST(KillResume, MlnLearnRefusesToMixRuns) {
  const fs::path root = Root();
  WriteSmokers(root, 60);
  const Command c = MlnLearn(root, false);
  const fs::path dir = root / "refusals";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = (root / "refusals.log").string();
  std::vector<std::string> resume = c.args(dir);
  resume.push_back("--resume");
  EXPECT_EQ(Wait(Spawn(resume, log)), 66);  // nothing to resume
  // A checkpoint left by a killed run (written here as that run would have).
  const std::string ckpt = (dir / c.checkpoint).string();
  ASSERT_TRUE(curio::WriteFileAtomically(ckpt, "{\"schema\": \"curio.mln-learn-checkpoint\", \"identity\": {}}\n").ok());
  EXPECT_EQ(Wait(Spawn(c.args(dir), log)), 65);  // would start over an interrupted run
  EXPECT_EQ(Wait(Spawn(resume, log)), 65);       // another run's checkpoint
  EXPECT_TRUE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(dir / "learned.mln"));
  std::vector<std::string> overwrite = c.args(dir);
  overwrite.push_back("--overwrite");
  EXPECT_EQ(Wait(Spawn(overwrite, log)), 0);
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_EQ(Incomplete(dir / "learned.mln"), "");
  EXPECT_EQ(Wait(Spawn(resume, log)), 65);  // completed: nothing to resume
}

// ---- curio kde fit -----------------------------------------------------------------------------

TEST(KillResume, KdeFit) {
  const fs::path root = Root();
  const std::string wine = std::string(CURIO_FIXTURES_DIR) + "/uci/wine_data.csv";
  if (!fs::exists(wine)) GTEST_SKIP() << "fixtures absent: " << wine;
  Command c;
  c.name = "kde fit";
  c.args = [wine](const fs::path& dir) {
    return std::vector<std::string>{"--seed", "3", "kde", "fit", wine, "--model", (dir / "wine.model").string(),
                                    "--checkpoint-every", "4"};
  };
  c.outputs = {"wine.model"};
  c.checkpoint = "wine.model.checkpoint";
  c.done_marker = "wine.model";
  const Tally t = KillAndResume(c, root, kMoments, kSeed + 3);
  EXPECT_GE(t.resumed, 1) << "no kill landed after a checkpoint";
}

// ---- curio run ---------------------------------------------------------------------------------

std::string Models(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "models", ec)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) all += f.filename().string() + "\n" + Content(f);
  return all;
}

TEST(KillResume, CurioRun) {
  const fs::path root = Root();
  // A small simulated recording of its own (the scripted Table 4 session, seeded).
  const fs::path sim = root / "sim";
  fs::remove_all(sim);
  ASSERT_EQ(Wait(Spawn({"--seed", "3", "simulate", "--out", sim.string(), "--runs", "1"},
                       (root / "simulate.log").string())),
            0);
  const fs::path recording = sim / "run_000";
  Command c;
  c.name = "run";
  c.args = [recording](const fs::path& dir) {
    return std::vector<std::string>{"run", recording.string(), "--out", (dir / "out").string(),
                                    "--checkpoint-every", "3", "--snapshot-every", "4"};
  };
  c.outputs = {"out/trace.jsonl",   "out/perception.jsonl",   "out/gains.csv",
               "out/summary.json",  "out/beliefs.json",       "out/beliefs.dot",
               "out/gains_situated.svg", "out/gains_models.svg", "out/snapshots/final.json"};
  c.checkpoint = "out/checkpoint.json";
  c.done_marker = "out/summary.json";
  c.fresh_flags = {"--overwrite"};
  c.extra = [](const fs::path& dir) { return Models(dir / "out"); };
  const Tally t = KillAndResume(c, root, kMoments, kSeed + 2);
  EXPECT_GE(t.resumed, kMoments / 3) << "too few kills landed after a checkpoint";
}

}  // namespace
