// SPDX-License-Identifier: MIT
#pragma once

// Collecting parsers behind the public readers (recording.h) and Validate (validate.h).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "curio/session/recording.h"
#include "json_lines.h"

namespace curio::session::internal {

// Resource bounds of the readers (docs/reliability.md "Resource bounds"): larger or deeper input
// is refused with a located ResourceExhausted before it is parsed.
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{256} << 20;   // manifest.json, truth.json
inline constexpr std::size_t kMaxTranscriptBytes = std::size_t{64} << 20;  // transcript.jsonl
inline constexpr std::size_t kMaxTranscriptLineBytes = std::size_t{64} << 10;
inline constexpr int kMaxJsonDepth = 256;

Manifest ParseManifestInto(const json::Json& doc, const std::string& file, Problems* problems);
/// `lines`, when given, receives the transcript line of each returned utterance.
std::vector<Utterance> ParseTranscriptInto(std::string_view text, const std::string& file,
                                           Problems* problems, std::vector<int>* lines = nullptr);
Truth ParseTruthInto(const json::Json& doc, const std::string& file, Problems* problems);

/// Reads and parses a JSON file of at most kMaxJsonFileBytes and kMaxJsonDepth levels; adds a
/// located problem and returns null on failure.
json::Json ReadJsonInto(const std::string& path, const std::string& name, Problems* problems,
                        std::string* text);

}  // namespace curio::session::internal
