// SPDX-License-Identifier: MIT
#include "curio/core/file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace curio {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(CURIO_TEST_OUTPUT_DIR) /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  int FilesIn() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesNewFile) {
  ASSERT_TRUE(WriteFileAtomically(Path("a.txt"), "hello\n").ok());
  EXPECT_EQ(*ReadFile(Path("a.txt")), "hello\n");
  EXPECT_EQ(FilesIn(), 1);
}

TEST_F(AtomicFileTest, ReplacesExistingFile) {
  ASSERT_TRUE(WriteFileAtomically(Path("a.txt"), "old").ok());
  ASSERT_TRUE(WriteFileAtomically(Path("a.txt"), "new content").ok());
  EXPECT_EQ(*ReadFile(Path("a.txt")), "new content");
}

// Simulates a crash or a full disk half-way through: the old file must survive byte for byte and
// no temporary may be left behind.
TEST_F(AtomicFileTest, FailureMidwayKeepsOldFileIntact) {
  const std::string old_content = "the previous model, which must survive\n";
  ASSERT_TRUE(WriteFileAtomically(Path("model.json"), old_content).ok());
  const std::string big(200000, 'x');
  for (std::size_t fail_after :
       {std::size_t{0}, std::size_t{16}, std::size_t{64}, std::size_t{1024}}) {
    AtomicWriteOptions options;
    options.chunk_bytes = 16;
    options.before_chunk = [fail_after](std::size_t written) {
      return written >= fail_after ? IoError("simulated: no space left on device") : Status::Ok();
    };
    Status s = WriteFileAtomically(Path("model.json"), big, options);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_NE(s.message().find("model.json"), std::string::npos) << s;
    EXPECT_NE(s.message().find("no space left"), std::string::npos) << s;
    EXPECT_EQ(*ReadFile(Path("model.json")), old_content) << "after failing at " << fail_after;
    EXPECT_EQ(FilesIn(), 1) << "a temporary file was left behind";
  }
}

TEST_F(AtomicFileTest, AbandonedWriterLeavesTargetUntouched) {
  ASSERT_TRUE(WriteFileAtomically(Path("a.txt"), "kept").ok());
  {
    AtomicFileWriter w;
    ASSERT_TRUE(w.Open(Path("a.txt")).ok());
    ASSERT_TRUE(w.Write("partial").ok());
    EXPECT_TRUE(fs::exists(w.temp_path()));
    // No Commit: the destructor removes the temporary, as after an exception.
  }
  EXPECT_EQ(*ReadFile(Path("a.txt")), "kept");
  EXPECT_EQ(FilesIn(), 1);
}

TEST_F(AtomicFileTest, ReadersNeverSeeHalfAFile) {
  ASSERT_TRUE(WriteFileAtomically(Path("a.txt"), "version 1").ok());
  AtomicFileWriter w;
  ASSERT_TRUE(w.Open(Path("a.txt")).ok());
  ASSERT_TRUE(w.Write("version 2, long").ok());
  EXPECT_EQ(*ReadFile(Path("a.txt")), "version 1");  // not yet committed
  ASSERT_TRUE(w.Commit().ok());
  EXPECT_EQ(*ReadFile(Path("a.txt")), "version 2, long");
}

TEST_F(AtomicFileTest, UnwritableFolderGivesIoErrorNamingPath) {
  Status s = WriteFileAtomically(Path("no/such/folder/a.txt"), "x");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("no/such/folder/a.txt"), std::string::npos) << s;
}

TEST_F(AtomicFileTest, WritingOverAFolderFails) {
  fs::create_directories(dir_ / "sub");
  EXPECT_EQ(WriteFileAtomically(Path("sub"), "x").code(), StatusCode::kIoError);
}

TEST_F(AtomicFileTest, ReadFileErrors) {
  EXPECT_EQ(ReadFile(Path("missing")).error().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadFile(dir_.string()).error().code(), StatusCode::kInvalidData);
  ASSERT_TRUE(WriteFileAtomically(Path("big"), std::string(1000, 'a')).ok());
  ReadFileOptions limit;
  limit.max_bytes = 100;
  const Status big = ReadFile(Path("big"), limit).error();
  EXPECT_EQ(big.code(), StatusCode::kResourceExhausted);
  // A regular file is refused by its size, before it is read.
  EXPECT_NE(big.ToString().find("1000 bytes, larger than the limit of 100 bytes"),
            std::string::npos)
      << big;
  limit.max_bytes = 1000;
  EXPECT_TRUE(ReadFile(Path("big"), limit).ok());
}

TEST_F(AtomicFileTest, JournalAppendsCutsBackAndPublishes) {
  JournalFile j;
  ASSERT_TRUE(j.Open(Path("trace.part")).ok());
  ASSERT_TRUE(j.Append("line 1\n").ok());
  ASSERT_TRUE(j.Sync().ok());
  const std::uint64_t checkpoint = j.size();
  ASSERT_TRUE(j.Append("line 2 (after the checkpoint, lost on resume)\n").ok());
  EXPECT_EQ(*ReadFile(Path("trace.part")), "line 1\nline 2 (after the checkpoint, lost on resume)\n");
  // A resumed run cuts the journal back to the checkpoint and goes on from there.
  JournalFile resumed;
  ASSERT_TRUE(resumed.Open(Path("trace.part"), checkpoint).ok());
  EXPECT_EQ(resumed.size(), checkpoint);
  ASSERT_TRUE(resumed.Append("line 2\n").ok());
  ASSERT_TRUE(resumed.Publish(Path("trace.jsonl")).ok());
  EXPECT_EQ(*ReadFile(Path("trace.jsonl")), "line 1\nline 2\n");
  EXPECT_FALSE(fs::exists(Path("trace.part")));
}

TEST_F(AtomicFileTest, JournalShorterThanItsCheckpointIsAnError) {
  ASSERT_TRUE(WriteFileAtomically(Path("short.part"), "abc").ok());
  JournalFile j;
  const Status s = j.Open(Path("short.part"), 10);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("fewer than the 10"), std::string::npos) << s;
  EXPECT_EQ(*ReadFile(Path("short.part")), "abc");  // untouched
}

TEST(Hash, Fnv1aKnownValues) {
  EXPECT_EQ(Fnv1a64(""), 14695981039346656037ULL);
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(Fnv1a64Hex("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace curio
