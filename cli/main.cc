// SPDX-License-Identifier: MIT
// The curio binary: subcommands only, no logic of its own. Each library's commands live in
// cli/commands/<library>.cc and are listed in the generated curio_commands.inc.
#include <csignal>
#include <iostream>

#include "curio/cli/app.h"

namespace curio::cli {
#define CURIO_COMMAND(name) void Register_##name(CLI::App& app, CommandRegistry& registry);
#include "curio_commands.inc"
#undef CURIO_COMMAND
}  // namespace curio::cli

namespace {
// The one piece of process-wide state: the SIGINT flag, which a signal handler can only reach
// through a static. Commands poll it through Context::interrupted().
std::atomic<bool> g_interrupted{false};

extern "C" void OnSigint(int /*signal*/) {
  if (g_interrupted.exchange(true)) std::_Exit(130);  // a second Ctrl-C stops at once.
}
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, OnSigint);
  const auto register_all = [](CLI::App& app, curio::cli::CommandRegistry& registry) {
#define CURIO_COMMAND(name) curio::cli::Register_##name(app, registry);
#include "curio_commands.inc"
#undef CURIO_COMMAND
  };
  return curio::cli::RunMain(argc, argv, register_all, std::cout, std::cerr, &g_interrupted);
}
