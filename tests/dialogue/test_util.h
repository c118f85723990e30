// SPDX-License-Identifier: MIT
#pragma once

// Shared helpers of the dialogue tests: a one-line rendering of an intention for golden checks.

#include <gtest/gtest.h>

#include <string>

#include "curio/dialogue/dialogue.h"

namespace curio::dialogue::testing {

inline std::string Constraints(const std::vector<Constraint>& cs) {
  std::string s;
  for (const auto& c : cs)
    s += (s.empty() ? "" : ",") + std::string(ConceptSetName(c.set)) + "=" + c.value;
  return s;
}

/// e.g. `teach f=colour h= a=[colour=red] p=1 about=this[] act= ans=-`
inline std::string Brief(const Intention& in) {
  std::string s = std::string(IntentionKindName(in.kind));
  s += " f=" + (in.feature ? std::string(ConceptSetName(*in.feature)) : std::string("-"));
  s += " h=" + in.hypothesis;
  s += " a=[" + Constraints(in.asserted) + "]";
  s += " p=" + (in.asserted_polarity ? std::string(*in.asserted_polarity ? "1" : "0") : "-");
  s += " about=" + std::string(DeixisName(in.about.deixis)) + "[" +
       Constraints(in.about.constraints) + "]";
  s += " act=" + in.action;
  s += " ans=" + (in.answers ? std::string(QuestionKindName(in.answers->kind)) : std::string("-"));
  return s;
}

inline DialogueState NewState() {
  auto s = DialogueState::Create();
  if (!s.has_value()) ADD_FAILURE() << s.error();
  return std::move(s).value();
}

}  // namespace curio::dialogue::testing
