// SPDX-License-Identifier: MIT
#include "curio/core/file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <utility>

namespace curio {
namespace {

std::string ErrnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

std::string ParentDir(const std::string& path) {
  std::filesystem::path p(path);
  std::filesystem::path parent = p.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

Status FsyncDir(const std::string& dir) {
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0)
    return IoError(fmt::format("{}: cannot open folder to sync: {}", dir, ErrnoText(errno)));
  int rc = ::fsync(dfd);
  int err = errno;
  ::close(dfd);
  // Some file systems (tmpfs, overlay) refuse fsync on folders; the rename itself is still atomic.
  if (rc != 0 && err != EINVAL && err != EROFS) {
    return IoError(fmt::format("{}: cannot sync folder: {}", dir, ErrnoText(err)));
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> ReadFile(const std::string& path, const ReadFileOptions& options) {
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return NotFound(fmt::format("{}: no such file", path));
  }
  if (std::filesystem::is_directory(status)) {
    return InvalidData(fmt::format("{}: is a folder, expected a file", path));
  }
  // A regular file's size is known up front: refuse a too large one without reading it (pipes
  // and other special files are still counted while reading).
  if (std::filesystem::is_regular_file(status)) {
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > options.max_bytes) {
      return ResourceExhausted(fmt::format("{}: {} bytes, larger than the limit of {} bytes", path,
                                           size, options.max_bytes));
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(fmt::format("{}: cannot open for reading: {}", path, ErrnoText(errno)));
  std::string content;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof(buffer));
    std::streamsize got = in.gcount();
    if (got <= 0) break;
    if (content.size() + static_cast<std::size_t>(got) > options.max_bytes) {
      return ResourceExhausted(
          fmt::format("{}: larger than the limit of {} bytes", path, options.max_bytes));
    }
    content.append(buffer, static_cast<std::size_t>(got));
  }
  if (in.bad()) return IoError(fmt::format("{}: read failed", path));
  return content;
}

Status AtomicWriteOptions::Validate() const {
  if (chunk_bytes == 0) return InvalidArgument("AtomicWriteOptions::chunk_bytes = 0; must be > 0");
  return Status::Ok();
}

AtomicFileWriter::AtomicFileWriter(AtomicFileWriter&& other) noexcept
    : path_(std::move(other.path_)),
      temp_path_(std::move(other.temp_path_)),
      fd_(other.fd_),
      written_(other.written_),
      options_(std::move(other.options_)) {
  other.fd_ = -1;
  other.temp_path_.clear();
}

AtomicFileWriter& AtomicFileWriter::operator=(AtomicFileWriter&& other) noexcept {
  if (this != &other) {
    Abort();
    path_ = std::move(other.path_);
    temp_path_ = std::move(other.temp_path_);
    fd_ = other.fd_;
    written_ = other.written_;
    options_ = std::move(other.options_);
    other.fd_ = -1;
    other.temp_path_.clear();
  }
  return *this;
}

AtomicFileWriter::~AtomicFileWriter() { Abort(); }

Status AtomicFileWriter::Open(const std::string& path, AtomicWriteOptions options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Abort();
  path_ = path;
  options_ = std::move(options);
  written_ = 0;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return IoError(fmt::format("{}: is a folder, cannot write a file there", path));
  }
  // mkstemp gives a unique name in the target's folder, so the final rename stays on one file
  // system and concurrent writers never share a temporary.
  std::string templ = path + ".tmp.XXXXXX";
  fd_ = ::mkstemp(templ.data());
  if (fd_ < 0) {
    return IoError(fmt::format("{}: cannot create temporary file: {}", path, ErrnoText(errno)));
  }
  ::fchmod(fd_, 0644);
  temp_path_ = templ;
  return Status::Ok();
}

Status AtomicFileWriter::Write(std::string_view bytes) {
  if (fd_ < 0) return Internal(fmt::format("{}: Write() without a successful Open()", path_));
  while (!bytes.empty()) {
    if (options_.before_chunk) {
      Status s = options_.before_chunk(written_);
      if (!s.ok()) {
        Abort();
        return IoError(
            fmt::format("{}: write failed after {} bytes: {}", path_, written_, s.message()));
      }
    }
    std::size_t n = std::min(bytes.size(), options_.chunk_bytes);
    ssize_t got = ::write(fd_, bytes.data(), n);
    if (got < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      Abort();
      return IoError(
          fmt::format("{}: write failed after {} bytes: {}", path_, written_, ErrnoText(err)));
    }
    written_ += static_cast<std::size_t>(got);
    bytes.remove_prefix(static_cast<std::size_t>(got));
  }
  return Status::Ok();
}

Status AtomicFileWriter::Commit() {
  if (fd_ < 0) return Internal(fmt::format("{}: Commit() without a successful Open()", path_));
  if (options_.fsync && ::fsync(fd_) != 0) {
    int err = errno;
    Abort();
    return IoError(fmt::format("{}: fsync failed: {}", path_, ErrnoText(err)));
  }
  if (::close(fd_) != 0) {
    int err = errno;
    fd_ = -1;
    Abort();
    return IoError(fmt::format("{}: close failed: {}", path_, ErrnoText(err)));
  }
  fd_ = -1;
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    int err = errno;
    Abort();
    return IoError(
        fmt::format("{}: cannot rename temporary file into place: {}", path_, ErrnoText(err)));
  }
  temp_path_.clear();
  if (options_.fsync) return FsyncDir(ParentDir(path_));
  return Status::Ok();
}

void AtomicFileWriter::Abort() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
    temp_path_.clear();
  }
}

JournalFile::JournalFile(JournalFile&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)), size_(other.size_) {}

JournalFile& JournalFile::operator=(JournalFile&& other) noexcept {
  if (this != &other) {
    Close();
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
  }
  return *this;
}

JournalFile::~JournalFile() { Close(); }

void JournalFile::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status JournalFile::Open(const std::string& path, std::uint64_t keep_bytes) {
  Close();
  path_ = path;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) return IoError(fmt::format("{}: cannot open for appending: {}", path, ErrnoText(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    Close();
    return IoError(fmt::format("{}: cannot stat: {}", path, ErrnoText(err)));
  }
  if (static_cast<std::uint64_t>(st.st_size) < keep_bytes) {
    Close();
    return IoError(fmt::format("{}: holds {} bytes, fewer than the {} a checkpoint recorded", path,
                               st.st_size, keep_bytes));
  }
  if (::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(keep_bytes), SEEK_SET) < 0) {
    const int err = errno;
    Close();
    return IoError(fmt::format("{}: cannot cut back to {} bytes: {}", path, keep_bytes, ErrnoText(err)));
  }
  size_ = keep_bytes;
  return Status::Ok();
}

Status JournalFile::Append(std::string_view bytes) {
  if (fd_ < 0) return Internal(fmt::format("{}: Append() without a successful Open()", path_));
  while (!bytes.empty()) {
    const ssize_t got = ::write(fd_, bytes.data(), bytes.size());
    if (got < 0) {
      if (errno == EINTR) continue;
      return IoError(fmt::format("{}: append failed after {} bytes: {}", path_, size_, ErrnoText(errno)));
    }
    size_ += static_cast<std::uint64_t>(got);
    bytes.remove_prefix(static_cast<std::size_t>(got));
  }
  return Status::Ok();
}

Status JournalFile::Sync() {
  if (fd_ < 0) return Internal(fmt::format("{}: Sync() without a successful Open()", path_));
  if (::fsync(fd_) != 0) return IoError(fmt::format("{}: fsync failed: {}", path_, ErrnoText(errno)));
  return Status::Ok();
}

Status JournalFile::Publish(const std::string& final_path) {
  CURIO_RETURN_IF_ERROR(Sync());
  Close();
  if (::rename(path_.c_str(), final_path.c_str()) != 0)
    return IoError(fmt::format("{}: cannot rename to {}: {}", path_, final_path, ErrnoText(errno)));
  return FsyncDir(ParentDir(final_path));
}

Status WriteFileAtomically(const std::string& path,
                           std::string_view content,
                           const AtomicWriteOptions& options) {
  AtomicFileWriter writer;
  CURIO_RETURN_IF_ERROR(writer.Open(path, options));
  CURIO_RETURN_IF_ERROR(writer.Write(content));
  return writer.Commit();
}

Status EnsureDirectory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Status::Ok();
  std::filesystem::create_directories(path, ec);
  if (ec) return IoError(fmt::format("{}: cannot create folder: {}", path, ec.message()));
  return Status::Ok();
}

std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string Fnv1a64Hex(std::string_view bytes) { return fmt::format("{:016x}", Fnv1a64(bytes)); }

Result<std::string> HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return NotFound(fmt::format("{}: no such file", path));
    return IoError(fmt::format("{}: cannot open for reading", path));
  }
  std::uint64_t h = 14695981039346656037ULL;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof(buffer));
    std::streamsize got = in.gcount();
    for (std::streamsize i = 0; i < got; ++i) {
      h ^= static_cast<unsigned char>(buffer[i]);
      h *= 1099511628211ULL;
    }
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

}  // namespace curio
