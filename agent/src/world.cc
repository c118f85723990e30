// SPDX-License-Identifier: MIT
#include "curio/agent/world.h"

#include <array>
#include <string>
#include <utility>

namespace curio::agent {
namespace {
constexpr std::array<std::pair<ActionKind, std::string_view>, 16> kNames{{
    {ActionKind::kAttend, "attend"},
    {ActionKind::kLookAround, "lookAround"},
    {ActionKind::kPoint, "point"},
    {ActionKind::kRetractArm, "retractArm"},
    {ActionKind::kAskThisOpen, "askThisOpen"},
    {ActionKind::kAskThisPolar, "askThisPolar"},
    {ActionKind::kAskForObject, "askForObject"},
    {ActionKind::kAnswerValue, "answerValue"},
    {ActionKind::kAskIfValue, "askIfValue"},
    {ActionKind::kAskIfPoint, "askIfPoint"},
    {ActionKind::kAcknowledge, "acknowledge"},
    {ActionKind::kUpdate, "update"},
    {ActionKind::kUnlearn, "unlearn"},
    {ActionKind::kSay, "say"},
    {ActionKind::kAskToShow, "askToShow"},
    {ActionKind::kLearnView, "learnView"},
}};
}  // namespace

std::string_view ActionName(ActionKind kind) {
  for (const auto& [k, name] : kNames)
    if (k == kind) return name;
  return "unknown";
}

Result<ActionKind> ParseActionKind(std::string_view name) {
  for (const auto& [k, n] : kNames)
    if (n == name) return k;
  return InvalidData("unknown robot action \"" + std::string(name) + "\"");
}

bool IsSpeechAct(ActionKind kind) {
  switch (kind) {
    case ActionKind::kAskThisOpen:
    case ActionKind::kAskThisPolar:
    case ActionKind::kAskForObject:
    case ActionKind::kAnswerValue:
    case ActionKind::kAskIfValue:
    case ActionKind::kAskIfPoint:
    case ActionKind::kAcknowledge:
    case ActionKind::kSay:
    case ActionKind::kAskToShow: return true;
    default: return false;
  }
}

std::string_view OutcomeName(ActionOutcome outcome) {
  switch (outcome) {
    case ActionOutcome::kSucceeded: return "succeeded";
    case ActionOutcome::kFailed: return "failed";
    case ActionOutcome::kNotReported: return "not_reported";
  }
  return "unknown";
}

}  // namespace curio::agent
