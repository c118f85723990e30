// SPDX-License-Identifier: MIT
// Recording readers: manifest.json and truth.json (ParseManifest / ParseTruth on the parsed JSON)
// and transcript.jsonl (ReadTranscript, through a temporary file).
#include <cstdint>
#include <string>

#include "curio/core/json.h"
#include "curio/session/recording.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace session = curio::session;
  const std::string_view text = curio::fuzz::AsText(data, size);
  auto j = curio::json::Parse(text, "input.json");
  if (j.ok()) {
    (void)session::ParseManifest(*j, "manifest.json");
    (void)session::ParseTruth(*j, "truth.json");
  }
  curio::fuzz::TempInputFile file(text, "transcript", ".jsonl");
  if (file.written()) (void)session::ReadTranscript(file.path());
  return 0;
}
