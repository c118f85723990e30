// SPDX-License-Identifier: MIT
// Resource bounds (issue #12): runaway input ends in a clear, located error within bounded memory.
//  * a 100 MB garbage file (random bytes, and 100 MB of '[') given to every reader of the session
//    recording (manifest, transcript, truth) and of the MLN language (.mln, .db);
//  * a pathological MLN whose grounding is astronomically large.
// Each reader runs in a forked child, whose peak RSS is read from wait4's rusage. The garbage
// files are written in the test's own output folder and removed at the end.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "curio/core/file.h"
#include "curio/core/rng.h"
#include "curio/mln/grounding.h"
#include "curio/mln/model.h"
#include "curio/session/recording.h"

namespace {

namespace fs = std::filesystem;
constexpr std::size_t kGarbageBytes = std::size_t{100} << 20;
constexpr long kMaxPeakMb = 700;  // the 100 MB input plus parsing state, well short of an OOM

struct ChildOutcome {
  int exit_code = -1;
  long peak_mb = 0;
  std::string message;  // the reader's Status, as the child wrote it
};

/// Runs `reader` in a child process; it returns the Status text of the read (empty: it succeeded).
ChildOutcome InChild(const fs::path& dir, const std::string& tag, const std::function<std::string()>& reader) {
  const fs::path msg = dir / (tag + ".status");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string text = reader();
    std::FILE* f = std::fopen(msg.c_str(), "w");
    if (f != nullptr) {
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    _exit(text.empty() ? 1 : 0);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  ChildOutcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.peak_mb = usage.ru_maxrss / 1024;
  auto text = curio::ReadFile(msg.string());
  o.message = text.ok() ? *text : "";
  return o;
}

/// Writes `bytes` bytes to `path` in 1 MB chunks: `fill` fills each chunk.
void WriteBig(const fs::path& path, std::size_t bytes, const std::function<void(std::string&)>& fill) {
  std::ofstream out(path, std::ios::binary);
  std::string chunk(std::size_t{1} << 20, '\0');
  for (std::size_t done = 0; done < bytes; done += chunk.size()) {
    fill(chunk);
    out.write(chunk.data(), static_cast<std::streamsize>(std::min(chunk.size(), bytes - done)));
  }
}

class Bounds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(CURIO_TEST_OUTPUT_DIR) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }  // the 100 MB files do not stay
  /// The garbage kinds: random bytes (seeded) and one unbroken nesting of '['.
  void MakeGarbage(const fs::path& path, bool nested) {
    curio::Rng rng(99);
    WriteBig(path, kGarbageBytes, [&](std::string& c) {
      if (nested) {
        std::fill(c.begin(), c.end(), '[');
        return;
      }
      for (std::size_t i = 0; i + 8 <= c.size(); i += 8) {
        const std::uint64_t v = rng.Next();
        std::memcpy(&c[i], &v, 8);
      }
    });
  }
  void Expect(const ChildOutcome& o, const std::string& what, const std::string& file, const std::string& message) {
    EXPECT_EQ(o.exit_code, 0) << what << ": the reader accepted the garbage or crashed";
    EXPECT_NE(o.message.find(file), std::string::npos) << what << ": " << o.message;
    EXPECT_NE(o.message.find(message), std::string::npos) << what << ": " << o.message;
    EXPECT_LT(o.peak_mb, kMaxPeakMb) << what;
    std::printf("%-36s peak %4ld MB  %s\n", what.c_str(), o.peak_mb, o.message.substr(0, 150).c_str());
  }
  fs::path dir_;
};

std::string Text(const curio::Status& s) { return s.ok() ? "" : s.ToString(); }

TEST_F(Bounds, SessionReadersRefuse100MbOfGarbage) {
  for (bool nested : {false, true}) {
    const std::string kind = nested ? "nested" : "random";
    const fs::path rec = dir_ / ("rec-" + kind);
    fs::create_directories(rec);
    MakeGarbage(rec / "manifest.json", nested);
    fs::copy_file(rec / "manifest.json", rec / "truth.json");
    fs::copy_file(rec / "manifest.json", rec / "transcript.jsonl");
    Expect(InChild(dir_, kind + "-manifest",
                   [&] {
                     auto r = curio::session::ReadManifest(rec.string());
                     return r.ok() ? std::string() : r.status().ToString();
                   }),
           "manifest.json (" + kind + ")", "manifest.json:", nested ? "JSON nested deeper than 256 levels" : "invalid JSON");
    Expect(InChild(dir_, kind + "-truth",
                   [&] {
                     auto r = curio::session::ReadTruth((rec / "truth.json").string());
                     return r.ok() ? std::string() : r.status().ToString();
                   }),
           "truth.json (" + kind + ")", "truth.json:", nested ? "JSON nested deeper than 256 levels" : "invalid JSON");
    for (bool skipping : {false, true})
      Expect(InChild(dir_, kind + "-transcript",
                     [&] {
                       std::vector<curio::Status> skipped;
                       const std::string path = (rec / "transcript.jsonl").string();
                       auto r = skipping ? curio::session::ReadTranscriptSkipping(path, &skipped)
                                         : curio::session::ReadTranscript(path);
                       return r.ok() ? std::string() : r.status().ToString();
                     }),
             std::string("transcript.jsonl (") + kind + (skipping ? ", skipping)" : ")"), "transcript.jsonl",
             "larger than the limit of 67108864 bytes");
  }
}

TEST_F(Bounds, SessionTranscriptLineLimit) {
  // Under the file limit, but one line of 1 MB: refused at its line, the other lines kept.
  const fs::path path = dir_ / "transcript.jsonl";
  {
    std::ofstream out(path);
    out << R"({"time": 1.0, "speaker": "tutor", "text": "This is an apple."})" << "\n";
    out << R"({"time": 2.0, "speaker": "tutor", "text": ")" << std::string(1 << 20, 'a') << "\"}\n";
    out << R"({"time": 3.0, "speaker": "tutor", "text": "It is red."})" << "\n";
  }
  auto strict = curio::session::ReadTranscript(path.string());
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.status().ToString(), "transcript.jsonl:2: line is 1048621 bytes, longer than the limit of 65536");
  std::vector<curio::Status> skipped;
  auto lenient = curio::session::ReadTranscriptSkipping(path.string(), &skipped);
  ASSERT_TRUE(lenient.ok()) << lenient.status();
  EXPECT_EQ(lenient->size(), 2u);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped[0].location().line, 2);
}

TEST_F(Bounds, MlnReadersRefuse100MbOfGarbage) {
  curio::mln::Mln model;
  ASSERT_TRUE(model.Parse("Smokes(person)\nFriends(person, person)\n", "model.mln").ok());
  for (bool nested : {false, true}) {
    const std::string kind = nested ? "nested" : "random";
    const fs::path file = dir_ / (kind + ".mln");
    MakeGarbage(file, nested);
    fs::copy_file(file, dir_ / (kind + ".db"));
    Expect(InChild(dir_, kind + "-mln",
                   [&] {
                     curio::mln::Mln m;
                     return Text(m.ParseFile(file.string()));
                   }),
           ".mln (" + kind + ")", kind + ".mln", "larger than the limit of 67108864 bytes");
    Expect(InChild(dir_, kind + "-db",
                   [&] {
                     curio::mln::Mln m = model;
                     curio::mln::Database db;
                     return Text(db.ParseFile(m, (dir_ / (kind + ".db")).string()));
                   }),
           ".db (" + kind + ")", kind + ".db:", nested ? "longer than the limit of 8388608" : "");
  }
}

TEST_F(Bounds, PathologicalMlnStopsAtTheGroundingLimit) {
  // 100,000 constants and a transitivity rule: 10^15 groundings, none pruned (open world).
  curio::mln::Mln m;
  ASSERT_TRUE(m.Parse("n = {0,...,99999}\nR(n, n)\n1 R(x, y) ^ R(y, z) => R(x, z)\n", "huge.mln").ok());
  // As a query predicate, R's 10^10 ground atoms are counted before any is made.
  Expect(InChild(dir_, "ground-query",
                 [&] {
                   curio::mln::GroundingOptions o;
                   o.query_predicates = {m.FindPredicate("R")};
                   auto r = curio::mln::Ground(m, curio::mln::Database{}, o);
                   return r.ok() ? std::string() : r.status().ToString();
                 }),
         "grounding, R a query predicate", "huge.mln:2:1:",
         "grounding would exceed 20000000 atoms (GroundingOptions::max_ground_atoms, --max-ground-atoms): "
         "query predicate 'R' alone has 1e+10 ground atoms");
  // Open world without evidence: the clauses are made one by one until the clause limit.
  for (std::size_t limit : {std::size_t{100'000}, std::size_t{1'000'000}}) {
    Expect(InChild(dir_, fmt::format("ground-{}", limit),
                   [&] {
                     curio::mln::GroundingOptions o;
                     o.max_ground_clauses = limit;
                     auto r = curio::mln::Ground(m, curio::mln::Database{}, o);
                     return r.ok() ? std::string() : r.status().ToString();
                   }),
           fmt::format("grounding, limit {}", limit), "huge.mln:3:1:",
           fmt::format("grounding would exceed {} clauses", limit));
  }
}

}  // namespace
