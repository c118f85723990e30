// SPDX-License-Identifier: MIT
// Runs the real `curio` binary from a test: stdout through a pipe, stderr into a file of the test
// case's own (ctest runs the cases of one suite in parallel processes, so a shared file races).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace curio::testing {

struct CliRun {
  int code = -1;  // the exit code; -1 when the process did not exit normally
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Single-quotes `s` for /bin/sh (an embedded ' becomes '\'').
inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `binary args` through the shell; `args` is already quoted. stderr goes to
// <out_dir>/<Suite>.<Case>.stderr.txt.
inline CliRun RunBinary(const std::string& binary, const std::string& args,
                        const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info == nullptr
                         ? std::string("no_test")
                         : std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';  // parameterised cases
  const std::string err_path = out_dir + "/" + name + ".stderr.txt";
  const std::string cmd = ShellQuote(binary) + " " + args + " 2>" + ShellQuote(err_path);
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err_path);
  return r;
}

// The exit code and every expected piece of the message on stderr.
inline void ExpectFailure(const CliRun& r, int code, const std::vector<std::string>& in_stderr) {
  EXPECT_EQ(r.code, code) << r.err;
  for (const auto& s : in_stderr)
    EXPECT_NE(r.err.find(s), std::string::npos) << "want \"" << s << "\" in: " << r.err;
}

}  // namespace curio::testing
