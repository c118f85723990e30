// SPDX-License-Identifier: MIT
#pragma once

// Collecting parsers behind the public readers (recording.h) and Validate (validate.h).

#include <string>
#include <string_view>
#include <vector>

#include "curio/session/recording.h"
#include "json_lines.h"

namespace curio::session::internal {

Manifest ParseManifestInto(const json::Json& doc, const std::string& file, Problems* problems);
/// `lines`, when given, receives the transcript line of each returned utterance.
std::vector<Utterance> ParseTranscriptInto(std::string_view text, const std::string& file,
                                           Problems* problems, std::vector<int>* lines = nullptr);
Truth ParseTruthInto(const json::Json& doc, const std::string& file, Problems* problems);

/// Reads and parses a JSON file; adds a located problem and returns null on failure.
json::Json ReadJsonInto(const std::string& path, const std::string& name, Problems* problems,
                        std::string* text);

}  // namespace curio::session::internal
