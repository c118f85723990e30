// SPDX-License-Identifier: MIT
#pragma once
// Helpers shared by the fuzz harnesses: the input as text, and a per-process temporary file for
// readers that take a path. Errors returned by the readers are the expected outcome and are
// ignored; only a crash, a sanitizer report or an escaping exception is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

namespace curio::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The input written to `<tmp>/curio-fuzz-<pid>-<tag><extension>`; removed on destruction.
class TempInputFile {
 public:
  TempInputFile(std::string_view bytes, std::string_view tag, std::string_view extension) {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    path_ = (dir / ("curio-fuzz-" + std::to_string(::getpid()) + "-" + std::string(tag) +
                    std::string(extension)))
                .string();
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    written_ = static_cast<bool>(out);
  }
  ~TempInputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempInputFile(const TempInputFile&) = delete;
  TempInputFile& operator=(const TempInputFile&) = delete;

  const std::string& path() const { return path_; }
  bool written() const { return written_; }

 private:
  std::string path_;
  bool written_ = false;
};

}  // namespace curio::fuzz
