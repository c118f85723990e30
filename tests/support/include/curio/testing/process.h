// SPDX-License-Identifier: MIT
// Starts the real `curio` binary as a child process (fork + execv) for the tests that kill it,
// wait for it or read its output files: one copy for the run, eval, kde-fit and kill harnesses.
#pragma once

#include <signal.h>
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

/// A waitpid status as an exit code: the code, or 128 + the signal that ended the process.
inline int ExitCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

/// Waits for `pid`: its exit code, or 128 + the signal that ended it; -1 when `pid` is not a
/// child that can be waited for (e.g. already reaped), so a lost status never reads as success.
inline int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return ExitCode(status);
}

/// A started child that is polled while the test watches its files. Running() reaps it without
/// blocking when it has ended and keeps its exit code, so a later Wait() still returns it (a
/// second waitpid of a reaped pid fails) and Kill() never signals a pid that may be reused.
class Child {
 public:
  explicit Child(pid_t pid) : pid_(pid) {}
  bool Running() {
    if (ended_) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == 0) return true;
    rc_ = r == pid_ ? ExitCode(status) : -1;
    ended_ = true;
    return false;
  }
  void Kill() {
    if (Running()) kill(pid_, SIGKILL);
  }
  int Wait() {
    if (!ended_) rc_ = testing::Wait(pid_);
    ended_ = true;
    return rc_;
  }

 private:
  pid_t pid_;
  bool ended_ = false;
  int rc_ = -1;
};

/// The file's bytes, or "<missing: reason>" so that comparisons of absent files fail readably.
inline std::string ContentOrMissing(const std::string& path) {
  auto text = curio::ReadFile(path);
  return text.ok() ? *text : "<missing: " + text.status().ToString() + ">";
}

}  // namespace curio::testing
