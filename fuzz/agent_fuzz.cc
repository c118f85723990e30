// SPDX-License-Identifier: MIT
// Agent readers: the JSONL trace (ParseTrace) and the PDDL planning domain (ParseDomain).
#include <cstdint>

#include "curio/agent/planner.h"
#include "curio/agent/trace.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = curio::fuzz::AsText(data, size);
  (void)curio::agent::ParseTrace(text, "trace.jsonl");
  (void)curio::agent::ParseDomain(text, "domain.pddl");
  return 0;
}
