// SPDX-License-Identifier: MIT
#include "curio/agent/world.h"

#include <gtest/gtest.h>

namespace curio::agent {
namespace {

TEST(agent_ActionName, RoundTripsEveryKind) {
  for (int k = 0; k <= static_cast<int>(ActionKind::kSay); ++k) {
    const auto kind = static_cast<ActionKind>(k);
    auto parsed = ParseActionKind(ActionName(kind));
    ASSERT_TRUE(parsed.ok()) << ActionName(kind);
    EXPECT_EQ(*parsed, kind);
  }
}

TEST(agent_ActionName, UsesTable3Names) {
  EXPECT_EQ(ActionName(ActionKind::kAskThisOpen), "askThisOpen");
  EXPECT_EQ(ActionName(ActionKind::kLookAround), "lookAround");
  EXPECT_EQ(ActionName(ActionKind::kAskIfPoint), "askIfPoint");
}

TEST(agent_ParseActionKind, RejectsUnknownName) {
  auto parsed = ParseActionKind("fly");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.error().message(), "unknown robot action \"fly\"");
}

TEST(agent_IsSpeechAct, SeparatesSpeechFromMotion) {
  EXPECT_TRUE(IsSpeechAct(ActionKind::kAskIfPoint));
  EXPECT_FALSE(IsSpeechAct(ActionKind::kPoint));
  EXPECT_FALSE(IsSpeechAct(ActionKind::kUpdate));
}

}  // namespace
}  // namespace curio::agent
