// SPDX-License-Identifier: MIT
#pragma once

// Logging for libraries: a thin wrapper over spdlog with a stderr sink. Libraries never print to
// stdout (it belongs to the CLI's results). Lines are tagged by component: `[mln] chain 2: ...`.

#include <spdlog/spdlog.h>

#include <string_view>
#include <utility>

namespace curio::log {

enum class Level { kTrace, kDebug, kInfo, kWarn, kError, kOff };

/// Sets the threshold of curio's logger (default kWarn, so libraries are quiet unless asked).
void SetLevel(Level level);
Level GetLevel();

/// The logger all curio libraries write to: named "curio", stderr, pattern "[component] message".
spdlog::logger& Logger();

template <typename... Args>
void Trace(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Logger().trace("[{}] {}", component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Debug(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  if (Logger().should_log(spdlog::level::debug))
    Logger().debug("[{}] {}", component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Info(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  if (Logger().should_log(spdlog::level::info))
    Logger().info("[{}] {}", component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Warn(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  if (Logger().should_log(spdlog::level::warn))
    Logger().warn("[{}] {}", component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Error(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Logger().error("[{}] {}", component, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace curio::log
