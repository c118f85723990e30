// SPDX-License-Identifier: MIT
// Starts the real `curio` binary as a child process (fork + execv) for the tests that kill it,
// wait for it or read its output files: one copy for the run, eval, kde-fit and kill harnesses.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "curio/core/file.h"

namespace curio::testing {

/// Starts `binary args...`; stdout goes to `stdout_path`, stderr to `stderr_path` (appended when
/// `append_stderr`). Returns the child's pid; the child exits 126 when a stream cannot be opened,
/// 127 when exec fails.
inline pid_t Spawn(const char* binary,
                   const std::vector<std::string>& args,
                   const std::string& stdout_path = "/dev/null",
                   const std::string& stderr_path = "/dev/null",
                   bool append_stderr = false) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> copy = args;
    std::string bin = binary;
    std::vector<char*> argv{bin.data()};
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (std::freopen(stdout_path.c_str(), "w", stdout) == nullptr ||
        std::freopen(stderr_path.c_str(), append_stderr ? "a" : "w", stderr) == nullptr)
      _exit(126);
    execv(binary, argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for `pid`: its exit code, or 128 + the signal that ended it.
inline int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

/// The file's bytes, or "<missing: reason>" so that comparisons of absent files fail readably.
inline std::string ContentOrMissing(const std::string& path) {
  auto text = curio::ReadFile(path);
  return text.ok() ? *text : "<missing: " + text.status().ToString() + ">";
}

}  // namespace curio::testing
