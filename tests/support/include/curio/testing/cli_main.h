// SPDX-License-Identifier: MIT
// Runs curio's command framework in process with one library's commands registered, as the binary
// would (exit code, stdout, stderr captured).
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "curio/cli/app.h"

namespace curio::testing {

struct MainRun {
  int code = 0;
  std::string out;
  std::string err;
};

// `args` without the program name; `register_commands` is a Register_<lib> function.
inline MainRun RunCurioMain(const cli::RegisterFn& register_commands,
                            std::vector<std::string> args) {
  args.insert(args.begin(), "curio");
  std::vector<const char*> argv;
  argv.reserve(args.size());
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  MainRun r;
  r.code = cli::RunMain(static_cast<int>(argv.size()), argv.data(), register_commands, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

}  // namespace curio::testing
