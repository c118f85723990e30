// SPDX-License-Identifier: MIT
#pragma once

// Reading inputs with limits, and writing outputs atomically (STYLE.md §5): an output file is
// written to a temporary file beside it, flushed with fsync, then renamed over the target, so the
// old file survives a failure at any point and no reader ever sees half a file.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "curio/core/result.h"

namespace curio {

struct ReadFileOptions {
  std::size_t max_bytes = std::size_t{1} << 30;  // refuse larger inputs with kResourceExhausted.
};

/// Reads a whole file. NotFound when it does not exist, InvalidData when it is a directory,
/// ResourceExhausted above `max_bytes`, IoError on read failure; every message names the path.
Result<std::string> ReadFile(const std::string& path, const ReadFileOptions& options = {});

struct AtomicWriteOptions {
  bool fsync = true;  // flush file and folder to disk before and after the rename.
  /// Test hook, called before each chunk is written with the bytes written so far; a non-ok
  /// Status aborts the write as an I/O failure would (the target stays untouched).
  std::function<Status(std::size_t bytes_written)> before_chunk;
  std::size_t chunk_bytes = 1 << 16;  // > 0.
  Status Validate() const;
};

/// Writes files atomically. Usage: Open, Write..., Commit. Destroying an uncommitted writer (or a
/// failed Write) removes the temporary file and leaves any existing target as it was.
class AtomicFileWriter {
 public:
  AtomicFileWriter() = default;
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  AtomicFileWriter(AtomicFileWriter&& other) noexcept;
  AtomicFileWriter& operator=(AtomicFileWriter&& other) noexcept;
  ~AtomicFileWriter();

  /// Creates `<path>.tmp.<random>` in the target's folder. IoError names the path and errno text.
  Status Open(const std::string& path, AtomicWriteOptions options = {});
  Status Write(std::string_view bytes);
  /// fsync, close, rename over the target, fsync the folder.
  Status Commit();
  /// Removes the temporary file; the target is untouched. Idempotent.
  void Abort();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_path_; }

 private:
  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
  std::size_t written_ = 0;
  AtomicWriteOptions options_;
};

/// An append-only file for a long run's partial output (a trace, a log of frames): bytes appended
/// with write(2) survive a killed process; Sync() makes them durable at a checkpoint, and Open()
/// with `keep_bytes` cuts the file back to the last checkpoint when a run resumes. The completed
/// output is published atomically by Publish() (fsync + rename).
class JournalFile {
 public:
  JournalFile() = default;
  JournalFile(const JournalFile&) = delete;
  JournalFile& operator=(const JournalFile&) = delete;
  JournalFile(JournalFile&& other) noexcept;
  JournalFile& operator=(JournalFile&& other) noexcept;
  ~JournalFile();

  /// Opens (creating) `path` and truncates it to `keep_bytes` (0: empty). IoError when the file is
  /// shorter than `keep_bytes` or cannot be opened.
  Status Open(const std::string& path, std::uint64_t keep_bytes = 0);
  Status Append(std::string_view bytes);
  /// fsync; the bytes written so far survive a crash of the machine.
  Status Sync();
  /// Sync, close and rename to `final_path` (then fsync its folder).
  Status Publish(const std::string& final_path);
  std::uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  void Close();
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// Open + Write + Commit in one call.
Status WriteFileAtomically(const std::string& path,
                           std::string_view content,
                           const AtomicWriteOptions& options = {});

/// Creates a folder and its parents; IoError if it cannot, or if a file is in the way.
Status EnsureDirectory(const std::string& path);

/// 64-bit FNV-1a of bytes, printed as 16 hex digits; used to identify inputs in --json output.
std::uint64_t Fnv1a64(std::string_view bytes);
std::string Fnv1a64Hex(std::string_view bytes);
/// FNV-1a of a file's content, streamed; NotFound / IoError name the path.
Result<std::string> HashFile(const std::string& path);

}  // namespace curio
